"""Is this gait stable? The Poincaré return map of any biped, controller, gait and terrain.

The step-to-step map P (:class:`~.section.ReturnMap`, evaluated by the simulator) is analysed as
walking-robot research analyses a limit cycle (McGeer 1990; Goswami, Thuilot & Espiau 1998;
Garcia, Chatterjee, Ruina & Coleman 1998; Grizzle, Abba & Plestan 2001; Westervelt et al. 2007,
ch. 4):

* the period-one fixed point x* = P(x*), by Newton's method on P(x) - x, and its residual; a
  period-two cycle (P^2(x*) = x*, P(x*) != x*) is looked for when no period-one cycle exists;
* the Jacobian DP(x*) by central differences in the coordinates of the section's tangent plane,
  with a step-size study: the step in the plateau where the multipliers change least, and the
  change between neighbouring steps as the error estimate;
* its eigenvalues, the Floquet multipliers, and the verdict: stable when all lie inside the
  unit circle by more than their error, unstable when one lies outside, marginal otherwise.

Examples
--------
>>> from bipedlab.analysis.poincare import analyze              # doctest: +SKIP
>>> a = analyze(scenario=Scenario(model="tzafestas-small", controller="ct"))  # doctest: +SKIP
>>> a.verdict, a.dominant                                        # doctest: +SKIP
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import null_space

from .. import _validation as check
from .section import ReturnMap

__all__ = ["analyze", "NoSectionPoint", "GaitStability", "FixedPoint", "fixed_point", "jacobian",
           "JacobianStudy", "ReturnMap", "return_map", "tread_offset"]  # fmt: skip

#: Step sizes of the Jacobian's study (in the section's scaled coordinates).
STEPS = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6)


def positive_values(field: str, values) -> tuple:
    """``values`` (a sequence, or one number) as a non-empty tuple of positive finite floats, else a
    ValueError naming ``field``: an empty study was numpy's "argmin of an empty sequence", a NaN step
    an initial state "must be finite" from inside the simulator (D167)."""
    try:
        vals = tuple(float(v) for v in np.atleast_1d(np.asarray(values, dtype=object)))
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be positive numbers, got {values!r}") from None
    if not vals or not all(0.0 < v < np.inf for v in vals):
        raise ValueError(f"{field} must be one or more positive finite numbers, got {values!r}")
    return vals


class NoSectionPoint(ValueError):
    """The walk to the first section point did not complete (it fell, slipped or diverged first): there is no
    cycle to analyse on that plant. A ValueError, as before;
    :func:`~bipedlab.analysis.robustness.corner_multipliers` reports it as a corner's row."""


@dataclass
class FixedPoint:
    """A cycle of P: ``x`` with P^period(x) = x."""

    x: np.ndarray
    period: int
    residual: float  # max |P^period(x) - x| in the scaled coordinates
    iterations: int
    converged: bool
    orbit: np.ndarray  # the cycle's ``period`` points
    message: str = ""


@dataclass
class JacobianStudy:
    """DP at a point by central differences, for each step of a study."""

    steps: np.ndarray
    jacobians: list  # (d, d) in the tangent coordinates, per step
    multipliers: list  # sorted by modulus, per step
    best: int  # index of the chosen step
    error: float  # |multipliers(best) - multipliers(neighbour)|, max over the multipliers

    @property
    def jacobian(self) -> np.ndarray:
        return self.jacobians[self.best]

    @property
    def step(self) -> float:
        return float(self.steps[self.best])


@dataclass
class GaitStability:
    """What :func:`analyze` found."""

    fixed_point: FixedPoint
    study: JacobianStudy | None
    multipliers: np.ndarray  # sorted by decreasing modulus
    error: float
    verdict: str
    names: tuple
    controller_note: str
    evaluations: int
    wall_time: float
    settings: dict = field(default_factory=dict)
    extras: dict = field(default_factory=dict)
    #: The map analysed (for basin, gait_sensitivity, walk_decay).
    return_map: ReturnMap | None = field(default=None, repr=False)

    @property
    def dominant(self) -> complex:
        return complex(self.multipliers[0]) if self.multipliers.size else complex("nan")

    @property
    def spectral_radius(self) -> float:
        return float(np.abs(self.multipliers[0])) if self.multipliers.size else float("nan")

    def to_dict(self) -> dict:
        fp = self.fixed_point
        st = self.study
        return {
            "verdict": self.verdict,
            "period": fp.period,
            "fixed_point": dict(zip(self.names, map(float, fp.x), strict=True)),
            "residual": fp.residual,
            "newton_iterations": fp.iterations,
            "converged": fp.converged,
            "message": fp.message,
            "multipliers": [[float(z.real), float(z.imag)] for z in self.multipliers],
            "spectral_radius": self.spectral_radius,
            "multiplier_error": self.error,
            "controller_state": self.controller_note,
            "jacobian_step": None if st is None else st.step,
            "step_study": None if st is None else [
                {"step": float(h), "spectral_radius": float(np.abs(m[0])) if len(m) else None,
                 "multipliers": [[float(z.real), float(z.imag)] for z in m]}
                for h, m in zip(st.steps, st.multipliers, strict=True)
            ],
            "one_step_simulations": self.evaluations,
            "wall_time": self.wall_time,
            "settings": self.settings,
            **self.extras,
        }  # fmt: skip

    def table(self) -> str:
        """The summary table of ``bipedlab analyze gait``."""
        fp = self.fixed_point
        lines = [
            f"verdict                      {self.verdict}",
            f"cycle period                 {fp.period} step(s), Newton iterations {fp.iterations}, "
            f"residual {fp.residual:.2e}",
            f"spectral radius              {self.spectral_radius:.6f} +- {self.error:.1e}",
            f"controller state             {self.controller_note}",
            f"one-step simulations         {self.evaluations} ({self.wall_time:.1f} s)",
        ]
        if self.study is not None:
            lines.append(f"Jacobian step                {self.study.step:.0e} (plateau of the step study)")
        lines.append("multipliers (Floquet)        |lambda|    lambda")
        for z in self.multipliers:
            lines.append(f"                             {abs(z):.6f}    {z.real:+.6f} {z.imag:+.6f}i")
        if "tread_offset" in self.extras:
            t = self.extras["tread_offset"]
            why = ("landing feedback: the reference reads it" if self.return_map is not None
                   and getattr(self.return_map, "landing_feedback", False)
                   else "carried: the state does not depend on it")  # fmt: skip
            lines.append(f"foot on the tread            multiplier {t['multiplier']:.6f} ({why}, "
                         f"|dP/du| {t['feedback']:.1e})")
            lines.append(f"                             drifts {1e3 * t['drift']:+.3f} mm a stair; climbs "
                         f"from u in [{t['window'][0]:.3f}, {t['window'][1]:.3f}] m: "
                         f"{t['stairs_to_edge']:.0f} stairs to its edge")
        lines.append("fixed point")
        for name, v in zip(self.names, fp.x, strict=True):
            lines.append(f"  {name:<26} {v:+.8f}")
        return "\n".join(lines)


class _Chart:
    """Coordinates z of the section's tangent plane at a base point: x = S (xi_b + B z), then
    the angles moved along the constraint's normal onto the section; z = B^T (S^-1 x - xi_b)."""

    def __init__(self, pmap: ReturnMap, base: np.ndarray, scale: np.ndarray):
        self.pmap, self.base, self.scale = pmap, np.asarray(base, float), scale
        n, dim = pmap.n, pmap.dim
        g = np.zeros(dim)
        held = list(pmap.held)
        rows = [np.eye(dim)[held]]
        if pmap.constrained:
            g[:n] = pmap.constraint_gradient(base[:n], offset=pmap.offset(base)) * scale[:n]
            g[held] = 0.0
            g /= np.linalg.norm(g)
            rows.insert(0, g[None, :])
        # Orthonormal basis of the plane orthogonal to the constraint's normal (in scaled
        # coordinates), without the frozen and carried coordinates (ReturnMap.held).
        rows = np.vstack(rows)
        self.normal = g
        self.B = null_space(rows) if rows.shape[0] else np.eye(dim)
        self.nu = g[:n] * scale[:n]  # the normal as a direction in the angles

    def point(self, z) -> np.ndarray:
        xi = self.base / self.scale + self.B @ np.asarray(z, float)
        return self.pmap.project(xi * self.scale, direction=self.nu)

    def coords(self, x) -> np.ndarray:
        return self.B.T @ (np.asarray(x, float) / self.scale - self.base / self.scale)


def _scale(x: np.ndarray, n: int) -> np.ndarray:
    """Scales of the coordinates: 1 rad for angles, the rates' size, the controller states' size."""
    s = np.ones_like(x)
    rate = max(1.0, float(np.sqrt(np.mean(x[n : 2 * n] ** 2))))
    s[n : 2 * n] = rate
    s[2 * n :] = np.maximum(1.0, np.abs(x[2 * n :]))
    return s


def _residual(pmap: ReturnMap, px, x, scale) -> float:
    """max |P(x) - x| in the scaled coordinates, the carried ones (the tread offset) left out:
    they drift by design (:class:`~.section.ReturnMap`)."""
    r = np.abs((np.asarray(px) - x) / scale)
    if pmap.carried:
        r = np.delete(r, list(pmap.carried))
    return float(np.max(r))


def _iterate(pmap: ReturnMap, x, period: int) -> np.ndarray:
    for _ in range(period):
        x = pmap(x)
    return x


def _iterate_many(pmap: ReturnMap, xs, period: int) -> np.ndarray:
    for _ in range(period):
        xs = pmap.many(xs)
    return xs


def jacobian(pmap: ReturnMap, x, *, steps=STEPS, period: int = 1, scale=None) -> JacobianStudy:
    """DP^period at the section point ``x`` by central differences, for each step in ``steps``.

    Each step costs 2 (2n + m - 1) one-step simulations (``period`` times as many), run in one
    batch for a built-in controller. The chosen step is the one of the plateau: where the
    multipliers differ least from the neighbouring step's (truncation error ~h^2 above it,
    the simulator's round-off and event-location noise ~1/h below); that difference is the
    error estimate. With one step the error is unknown (nan).
    """
    x = np.asarray(x, dtype=float)
    scale = _scale(x, pmap.n) if scale is None else scale
    chart = _Chart(pmap, x, scale)
    d = chart.B.shape[1]
    steps = np.asarray(sorted(np.atleast_1d(np.asarray(steps, dtype=float)), reverse=True))
    points = []
    for h in steps:
        for j in range(d):
            e = np.zeros(d)
            e[j] = h
            points += [chart.point(e), chart.point(-e)]
    images = _iterate_many(pmap, np.array(points), period)
    jacs, mults = [], []
    for k, h in enumerate(steps):
        J = np.empty((d, d))
        for j in range(d):
            plus, minus = images[(k * d + j) * 2], images[(k * d + j) * 2 + 1]
            J[:, j] = (chart.coords(plus) - chart.coords(minus)) / (2 * h)
        jacs.append(J)
        mults.append(_sorted_eig(J))
    if len(steps) == 1:
        return JacobianStudy(steps, jacs, mults, 0, float("nan"))
    diffs = []
    for k in range(len(steps)):
        near = [i for i in (k - 1, k + 1) if 0 <= i < len(steps)]
        diffs.append(min(_distance(mults[k], mults[i]) for i in near))
    best = int(np.nanargmin(np.where(np.isfinite(diffs), diffs, np.inf)))
    return JacobianStudy(steps, jacs, mults, best, float(diffs[best]))


def _sorted_eig(J) -> np.ndarray:
    if not np.isfinite(J).all():
        return np.full(J.shape[0], np.nan + 0j)
    w = np.linalg.eigvals(J)
    return w[np.argsort(-np.abs(w), kind="stable")]


def _distance(a, b) -> float:
    """Largest distance between two spectra, matched greedily by nearness."""
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        return float("inf")
    left = list(b)
    worst = 0.0
    for z in a:
        k = int(np.argmin([abs(z - w) for w in left]))
        worst = max(worst, abs(z - left.pop(k)))
    return worst


def fixed_point(pmap: ReturnMap, x0, *, period: int = 1, tol: float = 1e-10, max_iter: int = 12,
                step: float = 1e-5) -> FixedPoint:  # fmt: skip
    """Newton's method on P^period(x) - x in the section's tangent coordinates.

    The Jacobian is recomputed by central differences (``step``) at each iteration until the
    residual falls by 1e-3, then kept (a chord iteration) while it keeps contracting.
    """
    x = np.asarray(x0, dtype=float)
    scale = _scale(x, pmap.n)
    J = None
    last = np.inf
    px = _iterate(pmap, x, period)
    r = float("nan")

    def failed(it, r, why):
        return FixedPoint(x, period, r, it, False, np.array([x]), why)

    for it in range(max_iter + 1):
        if not np.isfinite(px).all():
            return failed(it, float("nan"), "a step from the iterate failed")
        r = _residual(pmap, px, x, scale)
        if r < tol:
            return FixedPoint(x, period, r, it, True, _cycle(pmap, x, period), "converged")
        if it == max_iter:
            break
        chart = _Chart(pmap, x, scale)
        if J is None or r > 0.1 * last:
            J = jacobian(pmap, x, steps=(step,), period=period, scale=scale).jacobian
        res = chart.coords(px)
        try:
            dz = np.linalg.solve(J - np.eye(J.shape[0]), -res)
        except np.linalg.LinAlgError:
            return failed(it, r, "singular Newton matrix (a multiplier at 1)")
        # Damped: halve the step until the residual decreases (at most 4 times).
        for _ in range(5):
            xn = chart.point(dz)
            pn = _iterate(pmap, xn, period)
            rn = _residual(pmap, pn, xn, scale) if np.isfinite(pn).all() else np.inf
            if rn < r:
                break
            dz = dz / 2
            J = None  # a poor step: a fresh Jacobian at the next iterate
        if not np.isfinite(rn):
            return failed(it, r, "Newton's step left the region where steps complete")
        last = r
        x, px = xn, pn
    return failed(max_iter, r, f"no convergence in {max_iter} iterations")


def _cycle(pmap, x, period):
    pts = [x]
    for _ in range(period - 1):
        pts.append(pmap(pts[-1]))
    return np.array(pts)


def verdict(multipliers, error: float, tol: float = 1e-3) -> str:
    """stable / unstable / marginal from the multipliers' moduli and their error."""
    if not len(multipliers) or not np.isfinite(multipliers).all():
        return "unknown"
    rho = float(np.abs(multipliers[0]))
    margin = max(tol, error if np.isfinite(error) else tol)
    if rho < 1.0 - margin:
        return "stable"
    if rho > 1.0 + margin:
        return "unstable"
    return "marginal"


def return_map(scenario=None, *, plant=None, controller=None, adaptation="frozen", **options):
    """(ReturnMap, theta0, dtheta0) of a :class:`~bipedlab.scenario.Scenario`, or of a plant and
    controller given directly (then ``options`` are those of :func:`bipedlab.simulate`, with
    ``initial``: the walk's start)."""
    if scenario is not None:
        plant, ctrl, kw = scenario.build()
        theta0, dtheta0 = kw.pop("initial")
        for k in ("steps", "duration", "seed"):
            kw.pop(k, None)
        kw.update(options)
        pmap = ReturnMap(plant, ctrl, adaptation=adaptation, **kw)
        pmap.recipe = (scenario.to_dict(), adaptation, dict(options))
        return pmap, np.asarray(theta0), np.asarray(dtheta0)
    if plant is None or controller is None:
        raise ValueError("give a scenario, or plant= and controller=")
    initial = options.pop("initial", None)
    if initial is None:
        raise ValueError("initial must be given with plant= and controller=: the walk's start")
    theta0, dtheta0 = initial
    pmap = ReturnMap(plant, controller, adaptation=adaptation, **options)
    return pmap, np.asarray(theta0, dtype=float), np.asarray(dtheta0, dtype=float)


def analyze(scenario=None, *, plant=None, controller=None, initial=None, warmup: int = 4, steps=STEPS,
            newton_step: float = 1e-5, tol: float = 1e-10, adaptation: str = "frozen", start=None,
            lead_in: int | None = None, **options) -> GaitStability:  # fmt: skip
    """Fixed point, Jacobian and Floquet multipliers of a walk's step-to-step map.

    Parameters
    ----------
    scenario : Scenario, optional
        The walk as ``bipedlab walk`` takes it (model, controller, gait, terrain, uncertainty,
        seed). Or give ``plant``, ``controller`` and ``initial`` (and simulate's options).
    warmup : int
        Steps walked from the first step's end before Newton starts (a stable gait's iterates
        approach its cycle; if the walk fails, Newton starts from the first step's end).
    steps : sequence of float
        The Jacobian's step-size study (scaled coordinates); one value for no study.
    newton_step : float
        Central-difference step of Newton's Jacobian.
    tol : float
        Newton's tolerance on max |P(x) - x| (scaled coordinates).
    start : array, optional
        A section point to start Newton from instead of the walk's.
    lead_in : int, optional
        Steps of the walk from its own start, through its reference's own per-step tables,
        before the warm-up. Default: up to the reference's last table (one step for a
        (start, steady) reference; 21 for the step planner's 22-table ramp walk), which is the
        step P repeats (:data:`~.section.STEP_INDEX`).
    **options
        :func:`bipedlab.simulate` keywords (control_period, substep, mu, terrain, ...).

    Returns
    -------
    GaitStability
    """
    t0 = time.perf_counter()
    # Checked here, before the walk to the first section point (the command line checks its flags
    # itself; from Python a bad value met numpy or the simulator deep inside, or was taken silently).
    steps = positive_values("steps (the Jacobian's step-size study)", steps)
    warmup = check.count("warmup", warmup, minimum=0)
    if lead_in is not None:
        lead_in = check.count("lead_in", lead_in, minimum=1)
    newton_step = check.positive("newton_step", newton_step)
    tol = check.positive("tol", tol)
    if initial is not None:
        options["initial"] = initial
    pmap, theta0, dtheta0 = return_map(scenario, plant=plant, controller=controller, adaptation=adaptation,
                                       **options)  # fmt: skip
    if start is None:
        # A reference with per-step tables (the step planner's walk: each step planned from the
        # last one's designed state, converging to the periodic step) is walked through its own
        # tables up to the last, the one P repeats; a (start, steady) reference walks one step.
        lead = max(pmap.period, pmap.reference_steps() - 1) if lead_in is None else int(lead_in)
        x = pmap.first_step(theta0, dtheta0, steps=lead)
        if not np.isfinite(x).all():
            raise NoSectionPoint(f"the walk's first {lead} step(s) did not complete: no section point to "
                                 "start from")
        walk = pmap.orbit(x, warmup)
        ok = np.isfinite(walk).all(axis=1)
        x = walk[np.flatnonzero(ok)[-1]]
    else:
        # A start of another length, or not finite, ended "no cycle found" with numpy's warnings.
        x = check.vector(f"start (a section point: {', '.join(pmap.names)})", start, len(pmap.names))
    fp = fixed_point(pmap, x, period=pmap.period, tol=tol, step=newton_step)
    if not fp.converged:
        # No period-one cycle from here: look for a period-two cycle (period doubling).
        two = fixed_point(pmap, x, period=2 * pmap.period, tol=tol, step=newton_step)
        if two.converged:
            fp = two
            fp.message = "no period-one cycle found; a period-two cycle: " + fp.message
    study = None
    mult = np.zeros(0, complex)
    err = float("nan")
    if fp.converged:
        study = jacobian(pmap, fp.x, steps=steps, period=fp.period)
        mult, err = study.multipliers[study.best], study.error
    extras = {}
    flip = mult.size and mult[0].real < -1.0 and abs(mult[0].imag) < 1e-9
    if fp.converged and fp.period == pmap.period and flip:
        # A flip (period-doubling) instability: look for the period-two cycle it spawns.
        two = period_two(pmap, fp, study, tol=tol, step=newton_step)
        if two is not None:
            st2 = jacobian(pmap, two.x, steps=(newton_step,), period=two.period)
            extras["period_two"] = {
                "points": two.orbit.tolist(), "residual": two.residual,
                "multipliers": [[float(z.real), float(z.imag)] for z in st2.multipliers[0]],
                "spectral_radius": float(np.abs(st2.multipliers[0][0])),
            }  # fmt: skip
    if fp.converged and pmap.flight is not None:
        extras["tread_offset"] = tread_offset(pmap, fp)
    settings = dict(options)
    settings.pop("initial", None)
    settings["terrain"] = repr(settings.get("terrain", pmap.terrain))
    if scenario is not None:
        settings["scenario"] = scenario.to_dict()
    return GaitStability(
        fixed_point=fp, study=study, multipliers=mult, error=err,
        verdict=verdict(mult, err) if fp.converged else "no cycle found", names=pmap.names,
        controller_note=pmap.state.note, evaluations=pmap.evaluations, wall_time=time.perf_counter() - t0,
        settings={k: _plain(v) for k, v in settings.items()}, extras=extras, return_map=pmap,
    )  # fmt: skip


def period_two(pmap, fp: FixedPoint, study: JacobianStudy, *, walk: int = 150, tol: float = 1e-10,
               step: float = 1e-5) -> FixedPoint | None:  # fmt: skip
    """The period-two cycle next to a period-one cycle that lost stability by a flip (a
    multiplier through -1): walk from x* nudged along the flip's eigenvector until the walk
    alternates, then Newton on P^2 (Goswami, Thuilot & Espiau 1998; Garcia et al. 1998, §4).
    None if the walk fails or settles elsewhere."""
    w, V = np.linalg.eig(study.jacobian)
    k = int(np.argmin(w.real))
    chart = _Chart(pmap, fp.x, _scale(fp.x, pmap.n))
    x = chart.point(1e-3 * V[:, k].real / np.linalg.norm(V[:, k].real))
    for _ in range(walk):
        x = pmap(x)
        if not np.isfinite(x).all():
            return None
    two = fixed_point(pmap, x, period=2 * fp.period, tol=tol, step=step)
    if not two.converged or len(two.orbit) < 2:
        return None
    scale = _scale(fp.x, pmap.n)
    if _residual(pmap, two.orbit[1], two.orbit[0], scale) < 1e-6:
        return None  # Newton went back to the period-one cycle
    return two


def tread_offset(pmap: ReturnMap, fp: FixedPoint, *, delta: float = 1e-3, grid: int = 73) -> dict:
    """On stairs: how the stance foot's place on its tread, u, moves under P at the cycle.

    u' = u + L(x) - d (L the step length, d the tread). Measured by the simulator: the drift
    u' - u at x*; the column of DP for u by central differences (``delta`` m): ``feedback`` is
    max |dP_x/du| over the other coordinates (scaled; 0 for a gait that touches down wherever the
    tread meets the foot: the rest of the state does not see u) and ``multiplier`` du'/du (1 for
    such a gait); and the ``window`` of offsets, on a grid of ``grid`` points over the tread,
    from which P^period completes (every step one stair up or down), around u*. ``stairs_to_edge``:
    how many stairs the drift takes the foot from u* to the window's edge (inf without drift).
    """
    if pmap.flight is None:
        raise ValueError("tread_offset is for a map on stairs (ReturnMap.flight)")
    x = np.asarray(fp.x, dtype=float)
    k = pmap.dim - 1
    d = pmap.flight.tread
    scale = _scale(x, pmap.n)
    us = (np.arange(grid) + 0.5) * d / grid
    rows = [x.copy() for _ in range(2 + grid)]
    rows[0][k] += delta
    rows[1][k] -= delta
    for j, u in enumerate(us):
        rows[2 + j][k] = u
    rows = [pmap.project(r) for r in rows]
    px = _iterate_many(pmap, np.vstack([x[None, :], *rows]), fp.period)
    drift = float(px[0, k] - x[k])
    col = (px[1] - px[2]) / (2 * delta)
    feedback = float(np.max(np.abs(np.delete(col / scale, list(pmap.held))))) if np.isfinite(col).all() \
        else float("nan")
    ok = np.isfinite(px[3:]).all(axis=1)
    j0 = int(np.argmin(np.abs(us - x[k])))
    lo = hi = j0
    if ok[j0]:
        while lo > 0 and ok[lo - 1]:
            lo -= 1
        while hi < grid - 1 and ok[hi + 1]:
            hi += 1
        window = (float(us[lo]), float(us[hi]))
    else:
        window = (float("nan"), float("nan"))
    room = (window[1] - x[k]) if drift > 0 else (x[k] - window[0])
    stairs = float("inf") if drift == 0.0 else max(0.0, room) / abs(drift) * fp.period
    return {"offset": float(x[k]), "drift": drift / fp.period, "multiplier": float(col[k]),
            "feedback": feedback, "window": list(window), "stairs_to_edge": stairs, "grid": int(grid),
            "climbed": [bool(v) for v in ok]}  # fmt: skip


def _plain(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, int | float | str | bool | type(None) | dict | list):
        return v
    return repr(v)


def walk_decay(pmap: ReturnMap, result: GaitStability, *, amplitude: float = 2e-2, steps: int = 30,
               skip: int = 1) -> dict:  # fmt: skip
    """The decay rate of a perturbation in one long simulated walk (:meth:`ReturnMap.walk`:
    the simulator's loop, its control clock running on through the impacts), against the
    dominant multiplier.

    The walk starts at x* moved by ``amplitude`` along the dominant eigenvector (a controller's
    state starts as the controller starts it: another perturbation). Its post-impact states
    x_k give the differences d_k = x_(k+1) - x_k, which decay as |lambda_1|^k whatever small
    bias the walk's own cycle has from x* (the map restarts the control clock at each impact,
    the walk does not); the rate is exp of the least-squares slope of log |d_k| over the steps
    from ``skip`` on while |d_k| stays above 20 times the walk's noise floor (the median |d_k| of
    its last five steps: the per-step jitter of a sampled controller whose impacts fall at a
    different phase of its clock each step).
    """
    fp = result.fixed_point
    n = pmap.n
    scale = _scale(fp.x, n)
    chart = _Chart(pmap, fp.x, scale)
    w, V = np.linalg.eig(result.study.jacobian)
    v = V[:, int(np.argmax(np.abs(w)))].real
    x = chart.point(amplitude * v / np.linalg.norm(v))
    r = pmap.walk(x, steps)
    first = int(r.step[0])
    starts = [0] + [int(np.flatnonzero(r.step == k)[0]) for k in range(first + 1, int(r.step.max()) + 1)]
    xs = np.array([np.concatenate([r.theta[i], r.dtheta[i]]) for i in starts]) / scale[: 2 * n]
    d = np.linalg.norm(np.diff(xs, axis=0), axis=1)
    floor = 20.0 * float(np.median(d[-5:]))
    end = skip
    while end < d.size and d[end] > floor:  # the steps above the floor, from ``skip`` on
        end += 1
    k = np.arange(skip, end)
    rate = float(np.exp(np.polyfit(k, np.log(d[skip:end]), 1)[0])) if k.size >= 3 else float("nan")
    return {"rate": rate, "predicted": result.spectral_radius, "differences": d.tolist(),
            "steps_used": int(k.size), "noise_floor": floor / 20.0, "status": r.status.name}  # fmt: skip
