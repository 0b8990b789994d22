"""How robust is a stable gait? Basin of attraction, gait sensitivity norm, uncertainty corners.

* **Basin of attraction** along each eigenvector of DP(x*) and along seeded random directions
  of the section's tangent plane: the fraction of perturbed starts that return to the cycle
  within N steps, and per direction the largest amplitude up to which every start returns.
  The starts are cut into chunks and run by an executor of the sweep machinery
  (:class:`bipedlab.sweep.executors.LocalPool`, or ``DaskExecutor`` for a cluster).
* **Gait sensitivity norm** (Hobbelen & Wisse 2007): the 2-norm, summed over the steps
  after a one-time disturbance, of the gait indicators' deviations (step time, step length)
  per unit disturbance, for a step down and for a horizontal push at the hip right after an
  impact. Computed from simulated walks with a small disturbance (the linear regime).
* **Uncertainty corners** (Tzafestas et al. 1996, Table III, §4.4): the spectral radius of
  the plant perturbed by each corner pattern (heavy, light, torso-heavy, torso-light).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _validation as check
from ..sweep.executors import LocalPool
from ..terrain import HeightFunction, Staircase
from .poincare import _Chart, _scale, positive_values
from .section import START_TREAD

__all__ = ["Basin", "basin", "basin_slice", "gait_sensitivity", "corner_multipliers", "CORNERS"]

CORNERS = ("heavy", "light", "torso-heavy", "torso-light")


@dataclass
class Basin:
    """Which perturbed starts came back to the cycle."""

    directions: list  # names
    amplitudes: np.ndarray
    returned: np.ndarray  # (directions, signs, amplitudes) bool
    steps: int
    tolerance: float
    rows: list = field(default_factory=list, repr=False)
    vectors: np.ndarray = field(default=None, repr=False)  # the unit directions (tangent coordinates)

    @property
    def fraction(self) -> float:
        """Fraction of all perturbed starts that returned."""
        return float(self.returned.mean())

    def radius(self) -> np.ndarray:
        """Per direction (both signs): the largest amplitude up to which every start returned
        (0 when the smallest did not)."""
        out = np.zeros(len(self.directions))
        for i in range(len(self.directions)):
            ok = self.returned[i].all(axis=0)
            bad = np.flatnonzero(~ok)
            k = bad[0] if bad.size else ok.size
            out[i] = self.amplitudes[k - 1] if k > 0 else 0.0
        return out

    def to_dict(self) -> dict:
        return {
            "fraction": self.fraction,
            "steps": self.steps,
            "tolerance": self.tolerance,
            "amplitudes": self.amplitudes.tolist(),
            "directions": {
                name: {"radius": float(r), "fraction": float(self.returned[i].mean())}
                for i, (name, r) in enumerate(zip(self.directions, self.radius(), strict=True))
            },
        }


@dataclass
class _BasinJob:
    """What a worker needs (picklable when the map's plant, controller and terrain are)."""

    pmap: object
    x: np.ndarray
    scale: np.ndarray
    starts: np.ndarray  # tangent coordinates z
    steps: int
    tolerance: float


def _basin_chunk(job: _BasinJob, chunk: list) -> list:
    """The task of the executor: walk the chunk's starts up to ``job.steps`` steps together."""
    chart = _Chart(job.pmap, job.x, job.scale)
    xs, alive = [], []
    for i in chunk:
        try:
            xs.append(chart.point(job.starts[i]))
            alive.append(True)
        except (ValueError, ZeroDivisionError, FloatingPointError):
            xs.append(np.full(job.x.size, np.nan))
            alive.append(False)
    xs = np.array(xs)
    back = np.full(len(chunk), -1)
    dist = np.full(len(chunk), np.nan)
    for k in range(1, job.steps + 1):
        live = np.flatnonzero((back < 0) & np.isfinite(xs).all(axis=1))
        if not live.size:
            break
        xs[live] = job.pmap.many(xs[live])
        for j in live:
            d = float(np.linalg.norm(chart.coords(xs[j]))) if np.isfinite(xs[j]).all() else np.inf
            dist[j] = d
            if d < job.tolerance:
                back[j] = k
    return [
        {"run_index": int(i), "returned": bool(back[j] > 0), "steps_to_return": int(back[j]),
         "distance": float(dist[j])}
        for j, i in enumerate(chunk)
    ]  # fmt: skip


def basin(pmap, result, *, amplitudes=(0.01, 0.03, 0.1, 0.3), random: int = 4, seed: int = 0, steps: int = 30,
          tolerance: float = 1e-3, executor=None, chunk: int = 16) -> Basin:  # fmt: skip
    """Perturbed starts along each eigenvector and ``random`` seeded random directions.

    Parameters
    ----------
    pmap : ReturnMap
    result : GaitStability
        A converged analysis (its fixed point and Jacobian).
    amplitudes : sequence of float
        Distances from x* in the section's scaled tangent coordinates (angles in rad, rates
        in units of the cycle's rms rate); each direction is tried with both signs.
    random : int
        Number of random unit directions (``numpy.random.default_rng(seed)``).
    steps : int
        N: a start returns if it comes within ``tolerance`` of x* within N steps.
    executor : LocalPool or DaskExecutor, optional
        Where the chunks run (default: this process).
    """
    # Checked first: a negative or NaN amplitude, a negative count of random directions and zero
    # steps were each taken silently (a basin of nothing, or of NaN starts: fraction 0).
    amplitudes = positive_values("amplitudes", amplitudes)
    random = check.count("random", random, minimum=0)
    steps = check.count("steps", steps)
    tolerance = check.positive("tolerance", tolerance)
    fp = result.fixed_point
    if not fp.converged or result.study is None:
        raise ValueError("basin needs a converged fixed point with its Jacobian")
    x = fp.x
    scale = _scale(x, pmap.n)
    J = result.study.jacobian
    w, V = np.linalg.eig(J)
    order = np.argsort(-np.abs(w), kind="stable")
    dirs, names = [], []
    seen = set()
    for k in order:
        v = V[:, k]
        if abs(w[k].imag) > 1e-12:
            key = (round(abs(w[k]), 9), round(abs(w[k].imag), 9))
            if key in seen:
                continue
            seen.add(key)
            for part, label in ((v.real, "re"), (v.imag, "im")):
                dirs.append(part / np.linalg.norm(part))
                names.append(f"eig{len(names) + 1} {label} |lambda|={abs(w[k]):.3g}")
        else:
            dirs.append(v.real / np.linalg.norm(v.real))
            names.append(f"eig{len(names) + 1} lambda={w[k].real:+.3g}")
    rng = np.random.default_rng(seed)
    for r in range(random):
        d = rng.standard_normal(J.shape[0])
        dirs.append(d / np.linalg.norm(d))
        names.append(f"random{r + 1}")
    amps = np.asarray(amplitudes, dtype=float)
    starts = np.array([sign * a * d for d in dirs for sign in (1.0, -1.0) for a in amps])
    rows = _run_starts(pmap, x, scale, starts, steps, tolerance, executor, chunk)
    returned = np.array([r["returned"] for r in rows]).reshape(len(dirs), 2, amps.size)
    b = Basin(names, amps, returned, int(steps), float(tolerance), rows)
    b.vectors = np.array(dirs)
    return b


def _run_starts(pmap, x, scale, starts, steps, tolerance, executor, chunk) -> list:
    """Rows of the starts (tangent coordinates), through the executor, in start order. An
    inline executor evaluates P here (``pmap.evaluations`` counts them); a pool's workers
    count in their own copies."""
    job = _BasinJob(pmap, x, scale, np.asarray(starts, dtype=float), int(steps), float(tolerance))
    idx = list(range(len(job.starts)))
    chunks = [idx[i : i + chunk] for i in range(0, len(idx), chunk)]
    rows: list = []
    (executor or LocalPool(0)).run(_basin_chunk, job, chunks, rows.extend)
    rows.sort(key=lambda r: r["run_index"])
    return rows


def basin_slice(pmap, result, basin_: Basin, *, first: int = 0, second: int = 1, extent: float = 0.3,
                grid: int = 9, executor=None) -> dict:  # fmt: skip
    """Which starts return on a grid of the plane of two of ``basin_``'s directions (a 2-D
    slice of the basin through x*), over [-extent, extent]^2 in scaled coordinates."""
    x = result.fixed_point.x
    scale = _scale(x, pmap.n)
    u, v = basin_.vectors[first], basin_.vectors[second]
    a = np.linspace(-extent, extent, int(grid))
    starts = np.array([p * u + q * v for q in a for p in a])
    rows = _run_starts(pmap, x, scale, starts, basin_.steps, basin_.tolerance, executor, 16)
    ok = np.array([r["returned"] for r in rows]).reshape(a.size, a.size)
    return {"axes": [basin_.directions[first], basin_.directions[second]], "values": a.tolist(),
            "returned": ok.tolist()}  # fmt: skip


def _indicators_walk(pmap, x, steps, first=None):
    """Gait indicators (step time, step length) of ``steps`` steps from ``x``; ``first``: a
    map for the first step (a disturbed terrain)."""
    out = []
    for k in range(steps):
        m = first if (k == 0 and first is not None) else pmap
        x = m.many(np.atleast_2d(x))[0]
        pmap.evaluations += m.evaluations if m is not pmap else 0
        out.append(m.indicators[0].copy())
        if not np.isfinite(x).all():
            break
    return np.array(out)


def gait_sensitivity(pmap, result, *, step_down: float = 1e-3, push: float = 1e-2, steps: int = 40) -> dict:
    """The gait sensitivity norm (Hobbelen & Wisse 2007) for a step down and a push.

    GSN = sqrt(sum_k sum_i ((g_i,k - g_i*) / e)^2) over the ``steps`` steps after the
    disturbance of size e, g = (step time, step length); a step down of ``step_down`` m
    halfway through the first step; a horizontal impulse of ``push`` N s at the hip right
    after the impact (Delta dtheta = D^-1 J_hip^T [p, 0], the stance foot pinned).
    """
    steps = check.count("steps", steps)  # 0 was numpy's broadcast error
    for name, value in (("step_down", step_down), ("push", push)):
        if check.finite(name, value) == 0.0:  # the norm divides by it
            raise ValueError(f"{name} must be a nonzero finite number, got {value!r}")
    fp = result.fixed_point
    if not fp.converged:
        raise ValueError("gait_sensitivity needs a converged fixed point")
    x = fp.x
    nominal = _indicators_walk(pmap, x, 1)[0]
    out = {"indicators": ["step time (s)", "step length (m)"], "nominal": nominal.tolist()}
    e = float(step_down)
    if pmap.flight is not None:
        # on stairs: the next tread, and every one after it, e lower (its riser e shorter)
        f = pmap.flight
        rises = (f.rise,) * START_TREAD + (f.rise - e,) + (f.rise,) * (steps + 2)
        drop = Staircase(rises=rises, tread=f.tread, start=f.start)
    else:
        # step down: the ground falls by e from halfway along the nominal step
        half = 0.5 * float(nominal[1])
        drop = HeightFunction(lambda s, half=half, e=e: np.where(np.asarray(s) > half, -e, 0.0), x_min=-2.0,
                              x_max=4.0, resolution=1e-4)  # fmt: skip
    first = pmap.with_terrain(drop)
    g = _indicators_walk(pmap, x, steps, first=first)
    dev = (g - nominal) / e
    out["step_down"] = {"size_m": e, "gsn": float(np.sqrt(np.nansum(dev**2))), "completed": int(len(g)),
                        "per_step": dev.tolist()}  # fmt: skip
    # push at the hip right after the impact
    n = pmap.n
    th = x[:n]
    D = pmap.eng.mass_matrix(th, 0)
    Jh = pmap.eng.point_jacobian("hip", th, 0)
    dth = np.linalg.solve(D, Jh.T @ np.array([float(push), 0.0]))
    xp = x.copy()
    xp[n : 2 * n] += dth
    g = _indicators_walk(pmap, xp, steps)
    dev = (g - nominal) / float(push)
    out["push"] = {"size_Ns": float(push), "gsn": float(np.sqrt(np.nansum(dev**2))), "completed": int(len(g)),
                   "per_step": dev.tolist()}  # fmt: skip
    return out


def corner_multipliers(scenario, *, uncertainty: float = 0.45, corners=CORNERS, **analyze_options) -> dict:
    """Spectral radius of the cycle on each uncertainty corner's plant (Tzafestas §4.4,
    Table III: masses and inertias by 1 + e or 1/(1+e)); the controller keeps the nominal model. A corner
    whose walk falls before its first section point is a row with verdict ``"falls"`` (radius and error NaN,
    why in ``"message"``), and the worst corner."""
    from .poincare import NoSectionPoint, analyze

    rows = {}
    for c in corners:
        try:
            r = analyze(scenario.replace(uncertainty=float(uncertainty), pattern=c), **analyze_options)
        except NoSectionPoint as e:  # the corner's plant falls before a cycle exists: its row says so
            rows[c] = {"verdict": "falls", "spectral_radius": float("nan"), "error": float("nan"),
                       "evaluations": 0, "message": str(e)}  # fmt: skip
            continue
        rows[c] = {"verdict": r.verdict, "spectral_radius": r.spectral_radius, "error": r.error,
                   "evaluations": r.evaluations}  # fmt: skip
    radii = [v["spectral_radius"] for v in rows.values()]
    fallen = [c for c in rows if rows[c]["verdict"] == "falls"]
    radius = {c: r if np.isfinite(r := v["spectral_radius"]) else -np.inf for c, v in rows.items()}
    worst = fallen[0] if fallen else max(rows, key=radius.get)
    return {"uncertainty": float(uncertainty), "corners": rows, "largest": float(np.nanmax(radii)) if
            np.isfinite(radii).any() else float("nan"), "worst_corner": worst}  # fmt: skip
