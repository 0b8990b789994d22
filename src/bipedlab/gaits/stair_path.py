"""Geometric step paths q_r(s) of all five angles from a nominal walk (Chevallereau et al. 2004 §III.A).

A time-indexed stair reference fails the torso corners of Table III's box even under a perfect-model
law (docs/decisions.md D49): the unactuated stance-leg angle runs ahead of or behind the clock. A
path-tracking law (:class:`~bipedlab.control.path_tracking.PathTracking`) instead follows a path
q_r(s), s in [0, 1] a step, whose speed s_dot is whatever the unactuated row leaves (Chevallereau
et al. 2004, eq. (21)-(24), (30)): the posture at s = 1 is the designed touchdown whatever the plant.

The path of each step is the motion the nominal model makes under computed torque on the design's
time-indexed reference (all five angles sampled at the control period, the engine's absolute angles
in the stance labelling), reparametrised by s = (t - t_k) / T_k, T_k the nominal step's duration, and
interpolated by a clamped cubic spline (C2, the end slopes T_k theta_dot exactly, so that eq. (22)'s
continuity at the impact holds on the nominal: the post-impact rates lie along the next path's
q_r'(0)). The starting step and the steps that converge to the periodic one each get their own
path; every later step uses the last one.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np

__all__ = ["StepPath", "SteppedPath", "Bumped", "nominal_path", "path_from_walk", "path_of_plan",
           "impact_continuity", "walk_path", "touchdown_margins", "Sloped", "redirect_touchdown",
           "design_path", "PATH_SETTINGS", "jet"]


class StepPath:
    """One step's path q_r(s) (five angles): a cubic spline in s on [0, 1], extrapolated beyond.

    Parameters
    ----------
    spline : scipy spline (CubicSpline or BSpline) of s, values (n,)
    duration : float
        The nominal step time T (s): on the nominal motion s_dot = 1 / T.
    """

    def __init__(self, spline, duration):
        self.duration = float(duration)
        self._q = spline
        self._dq = spline.derivative(1)
        self._ddq = spline.derivative(2)
        # Each cubic piece's Taylor coefficients at its left end (rows d^3, d^2, d, 1) for :meth:`jet`:
        # (q^(3)/6, q''/2, q', q), evaluated from the right as the spline itself does at a breakpoint.
        cubic = getattr(spline, "k", None) == 3 or np.shape(getattr(spline, "c", ()))[:1] == (4,)
        self._c = None
        if cubic:
            left = np.unique(np.asarray(spline.x if hasattr(spline, "x") else spline.t, float))[:-1]
            self._left = [float(v) for v in left]
            self._x = self._left[1:]  # the interior breakpoints: bisect picks the piece
            self._c = np.stack([spline.derivative(3)(left) / 6.0, self._ddq(left) / 2.0, self._dq(left),
                                spline(left)], axis=1)  # fmt: skip

    @classmethod
    def fitted(cls, s, theta, slope0, slope1, duration, knots=None):
        """Through the samples (``knots`` None: the clamped interpolating cubic, C2) or their least-squares
        cubic spline on ``knots`` uniform intervals (:func:`smoothed`), both with the ends and the end
        slopes q_r'(0) = ``slope0``, q_r'(1) = ``slope1`` exact."""
        from scipy.interpolate import BSpline, CubicSpline

        s = np.asarray(s, float)
        theta = np.asarray(theta, float)
        if s[0] != 0.0 or abs(s[-1] - 1.0) > 1e-12 or np.any(np.diff(s) <= 0.0):
            raise ValueError("knots s must increase from 0 to 1")
        slope0, slope1 = np.asarray(slope0, float), np.asarray(slope1, float)
        if knots is None:
            sp = CubicSpline(s, theta, axis=0, bc_type=((1, slope0), (1, slope1)), extrapolate=True)
        else:
            t, c = smoothed(s, theta, slope0, slope1, int(knots))
            sp = BSpline(t, c, 3, extrapolate=True)
        return cls(sp, duration)

    def q(self, s):
        """q_r(s)."""
        return self._q(s)

    def dq(self, s):
        """dq_r/ds."""
        return self._dq(s)

    def ddq(self, s):
        """d^2 q_r/ds^2."""
        return self._ddq(s)

    def jet(self, s):
        """(q_r, dq_r/ds, d^2 q_r/ds^2) at s as the rows of one (3, n) array, in one small product.

        The spline's own cubic on the piece holding s (the end pieces beyond [0, 1], as ``q`` extrapolates),
        from its Taylor coefficients at the piece's left end: the values of ``q``, ``dq``, ``ddq`` to
        rounding, at a fraction of three spline calls' cost (the path-tracking law asks for all three at
        every control sample).
        """
        if self._c is None:  # not a cubic: the spline's own three evaluations
            return np.array([self.q(s), self.dq(s), self.ddq(s)], float)
        s = float(s)
        i = bisect_right(self._x, s)
        d = s - self._left[i]
        dd = d * d
        basis = np.array([[dd * d, dd, d, 1.0], [3.0 * dd, 2.0 * d, 1.0, 0.0], [6.0 * d, 2.0, 0.0, 0.0]])
        return basis @ self._c[i]


class Bumped:
    """A step's path with one angle raised by ``amount`` * 16 s^2 (1 - s)^2 (peak ``amount`` at s = 1/2).

    The bump and its slope vanish at s = 0 and s = 1, so the touchdown posture, the post-impact start
    and Chevallereau et al.'s eq. (22) are those of the path itself; on the torso (``index`` 2) it
    leans the torso further forward mid-step (D54: the torso-heavy corner's normal force).
    """

    def __init__(self, path, index, amount):
        self.path, self.index, self.amount = path, int(index), float(amount)
        self.duration = path.duration

    def _b(self, s):
        x = min(max(float(s), 0.0), 1.0)
        return (16.0 * x * x * (1 - x) ** 2, 32.0 * x * (1 - x) * (1 - 2 * x),
                32.0 * (1 - 6 * x + 6 * x * x))  # fmt: skip

    def _add(self, base, j, s):
        out = np.array(base, float)
        out[self.index] += self.amount * self._b(s)[j]
        return out

    def q(self, s):
        """q_r(s) with the bump."""
        return self._add(self.path.q(s), 0, s)

    def dq(self, s):
        """dq_r/ds with the bump's."""
        return self._add(self.path.dq(s), 1, s)

    def ddq(self, s):
        """d^2 q_r/ds^2 with the bump's."""
        return self._add(self.path.ddq(s), 2, s)

    def jet(self, s):
        """(q_r, dq_r/ds, d^2 q_r/ds^2) with the bump's, as :meth:`StepPath.jet`."""
        out = jet(self.path, s)
        b0, b1, b2 = self._b(s)
        a, i = self.amount, self.index
        out[0, i] += a * b0
        out[1, i] += a * b1
        out[2, i] += a * b2
        return out


class SteppedPath:
    """The path of each step: ``paths[k]`` for step k, the last one for every later step."""

    def __init__(self, paths):
        self.paths = tuple(paths)
        if not self.paths:
            raise ValueError("a stepped path needs at least one step's path")

    def step(self, k: int) -> StepPath:
        """Step k's path (the last one for k beyond)."""
        return self.paths[min(max(int(k), 0), len(self.paths) - 1)]

    def __len__(self):
        return len(self.paths)


def smoothed(s, theta, slope0, slope1, knots):
    """Least-squares cubic spline of ``theta`` against ``s`` on ``knots`` uniform intervals, with q(0), q(1),
    q'(0) = ``slope0`` and q'(1) = ``slope1`` held exactly (the KKT system of the constrained fit).

    Returns the spline as (knot vector, coefficients) for :class:`scipy.interpolate.BSpline`.
    """
    from scipy.interpolate import BSpline

    k = 3
    t = np.r_[[0.0] * k, np.linspace(0.0, 1.0, knots + 1), [1.0] * k]
    nb = len(t) - k - 1
    basis = BSpline(t, np.eye(nb), k, extrapolate=True)
    A = basis(s)
    C = np.vstack([basis([0.0, 1.0]), basis.derivative(1)([0.0, 1.0])])
    kkt = np.block([[A.T @ A, C.T], [C, np.zeros((4, 4))]])
    rhs = np.vstack([A.T @ theta, np.vstack([theta[0], theta[-1], slope0, slope1])])
    return t, np.linalg.solve(kkt, rhs)[:nb]


def path_from_walk(model, result, knots=None) -> SteppedPath:
    """The stepped path of a simulated walk: each step's five angles against s = (t - t_k) / T_k.

    The step's first sample is the post-impact state in the new labelling (the log's sample at the
    impact time); its last knot the pre-impact posture of the impact record, whose rates
    (``dtheta_minus``) clamp the end: q_r'(1) = T_k theta_dot^-. The walk's last step, cut by the
    end of the run, is not used.
    """
    starts = [0.0] + [float(i.time) for i in result.impacts]
    paths = []
    for k, imp in enumerate(result.impacts):
        t0, t1 = starts[k], starts[k + 1]
        T = t1 - t0
        sel = (result.step == k) & (result.t >= t0 - 1e-12) & (result.t < t1 - 1e-9)
        t, th, dth = result.t[sel], result.theta[sel], result.dtheta[sel]
        if len(t) < 4 or abs(t[0] - t0) > 1e-9:
            raise ValueError(f"step {k}: the log has no sample at its start (t = {t0:g} s)")
        s = (t - t0) / T
        if 1.0 - s[-1] < 0.25 * (s[1] - s[0]):  # a sample too close to the touchdown knot: drop it
            s, th = s[:-1], th[:-1]
        s = np.append(s, 1.0)
        th = np.vstack([th, imp.theta])
        paths.append(StepPath.fitted(s, th, T * dth[0], T * np.asarray(imp.dtheta_minus), T, knots))
    return SteppedPath(paths)


#: Intervals of the starting step's path: 3 (about 0.1 s of its 0.33 s) smooths its vertical bounce
#: (the swing knee's lift and the torso's ramp), which the torso-light corner's faster starting motion
#: (s_dot up 26 %) turns into a slip on 8 intervals (D54).
START_KNOTS = 3
#: The torso's mid-step lean added to every steady step's path (rad, :class:`Bumped`): without it the
#: torso-heavy corner's steps speed up (0.43 -> 0.35 s) and its normal force falls below zero in step 1.
TORSO_BUMP = 0.1
#: Uniform intervals of each step's least-squares path (:func:`smoothed`): 8 (about 50 ms of a 0.43 s
#: step) smooths out the nominal walk's post-impact transient (computed torque's burst of torque
#: settling the rates, 10-20 ms, whose normal force the interpolated path reproduces a few ms off and
#: slips on: docs/decisions.md D54), while the path keeps the touchdown posture and eq. (22).
KNOTS = 8


def path_of_plan(model, plan, terrain, *, steps=20, knots=KNOTS, start_knots=START_KNOTS,
                 torso_bump=TORSO_BUMP, stance_bump=0.0, bandwidth=None, mu=None):  # fmt: skip
    """The stepped path of ``plan`` walked ``steps + 1`` steps on ``terrain``, ``model``, computed torque.

    Computed torque at the stair table's bandwidth (lambda = 150) and friction (mu = 0.66) by default.
    The starting step's path is smoothed on ``start_knots`` intervals, the others on ``knots``, and
    every step after the first has the torso bump ``torso_bump`` and the stance shank's ``stance_bump``
    (:class:`Bumped`; 0: none).
    Returns (path, result); a ValueError names the nominal walk's first violation if it is not clean.
    """
    from ..control import ComputedTorque
    from ..sim import simulate
    from . import stair_designs as SD
    from . import stair_envelope as SE

    ctrl = ComputedTorque(model, plan.reference, bandwidth=SD.BANDWIDTH if bandwidth is None else bandwidth,
                          outputs=plan.outputs, blend=plan.blend)  # fmt: skip
    r = simulate(model, ctrl, initial=(plan.theta0, plan.dtheta0), terrain=terrain, steps=steps + 1,
                 mu=SD.MU if mu is None else mu, contact="record")  # fmt: skip
    bad = SE.first_violation(r)
    if bad is not None or not r.status.success or len(r.impacts) < steps:
        raise ValueError(f"the nominal walk that gives the path is not clean: {bad or r.status.message}")
    paths = list(path_from_walk(model, r, knots).paths[:steps])
    if start_knots != knots:
        paths[0] = path_from_walk(model, r, start_knots).paths[0]
    torso = model.n_links // 2  # the engine's absolute angles: stance leg, torso, swing leg
    if torso_bump:
        paths[1:] = [Bumped(p, torso, torso_bump) for p in paths[1:]]
    if stance_bump:  # the stance shank (link 0) leaning further forward mid-step: the knee bends more
        paths[1:] = [Bumped(p, 0, stance_bump) for p in paths[1:]]
    return SteppedPath(paths), r


def nominal_path(model, rise, tread, options=None, *, steps=20, knots=KNOTS, start_knots=START_KNOTS,
                 torso_bump=TORSO_BUMP, stance_bump=0.0):  # fmt: skip
    """The stepped path of the tabulated stair design (or ``options``) at ``rise``: its nominal walk.

    The design's gait (:func:`~bipedlab.gaits.stair_designs.staircase_gait`) is walked on ``model``
    (:func:`path_of_plan`, a uniform flight from 0.2 m). Returns (path, plan, result).
    """
    from ..terrain import Staircase
    from . import stair_designs as SD

    opts = dict(SD.stair_design(model.name, rise, tread) if options is None else options)
    plan = SD._gait(model, rise, tread, opts)
    terrain = Staircase(rises=(rise,) * (steps + 3), tread=tread, start=0.2)
    path, r = path_of_plan(model, plan, terrain, steps=steps, knots=knots, start_knots=start_knots,
                           torso_bump=torso_bump, stance_bump=stance_bump)  # fmt: skip
    if not all(abs(i.step_height - rise) < 1e-6 for i in r.impacts):
        raise ValueError(f"the nominal walk at rise {rise:g} m does not climb one stair a step")
    return path, plan, r


def impact_continuity(model, path: SteppedPath, stance=0):
    """Chevallereau et al. 2004, eq. (22), at each step's end on ``model``.

    The post-impact rates of q_r^k(1) moving along q_r^k'(1), relabelled, against the next path's
    q_r^{k+1}'(0).

    Returns an array (len(path) - 1, 2): the sine of the angle between the two vectors (0: the
    post-impact velocity lies along the next path, s_dot continuous) and the ratio of s_dot after to
    before (eq. (31)'s projection of the post-impact rates on q_r^{k+1}'(0), with s_dot^- = 1).
    """
    eng = model.engine
    out = []
    for k in range(len(path) - 1):
        a, b = path.step(k), path.step(k + 1)
        th, dth = a.q(1.0), a.dq(1.0)
        dtp = eng.impact(th, dth, stance).dtheta
        _, v = eng.relabel(th, dtp)
        w = b.dq(0.0)
        along = float(v @ w / (w @ w))
        # the sine as the residual's norm (1 - cos^2 loses half the digits)
        out.append((float(np.linalg.norm(v - along * w) / np.linalg.norm(v)), along))
    return np.array(out)


def walk_path(model, rise, tread, *, plant=None, estimate=None, law="sliding-mode", steps=20, mu=None,
              path=None, **options):  # fmt: skip
    """Climb (or descend) ``steps`` stairs of ``rise`` on ``plant`` (default ``model``) under path tracking.

    The path is :func:`design_path` of the tabulated design on ``model`` (or ``path`` = (path, plan));
    the law (:class:`~bipedlab.control.path_tracking.PathTracking`, ``law``, ``options``) computes with
    ``estimate`` (default ``model``: the nominal one; the plant itself for a perfect-model law); the
    uniform flight starts 0.2 m ahead, contact="record", mu = 0.66 by default.
    """
    from ..control.path_tracking import PathTracking
    from ..sim import simulate
    from ..terrain import Staircase
    from . import stair_designs as SD

    path, plan = path if path is not None else design_path(model, rise, tread, steps=steps)[:2]
    ctrl = PathTracking(model if estimate is None else estimate, path, law=law, **options)
    terrain = Staircase(rises=(rise,) * (steps + 2), tread=tread, start=0.2)
    mu = SD.MU if mu is None else mu
    return simulate(model if plant is None else plant, ctrl, initial=(plan.theta0, plan.dtheta0),
                    terrain=terrain, steps=steps, mu=mu, contact="record")  # fmt: skip


def touchdown_margins(plant, path: SteppedPath, k=0, mu=0.66, stance=0):
    """Chevallereau eq. (20)'s margins of step k's touchdown on ``plant``, tracked exactly along the path.

    A law that holds the path lands at theta_r^k(1) moving along theta_r^k'(1) (times s_dot, which
    scales the impulse and the trailing foot's velocity alike), whatever the plant: whether that impact
    is admissible is the plant's impact map's, and no gain changes it. Returns
    ``[Ix + mu Iy, -Ix + mu Iy, vy_trailing]`` per unit s_dot (positive: admissible).
    """
    p = path.step(k)
    return plant.engine.impact(p.q(1.0), p.dq(1.0), stance).margins(mu)


class Sloped:
    """A step's path with its end slopes changed, the ends themselves kept: q_r(s) + a phi(s) + b psi(s).

    phi(s) = s^2 (s - 1) (phi(0) = phi(1) = phi'(0) = 0, phi'(1) = 1) adds ``a`` to q_r'(1);
    psi(s) = s (1 - s)^2 (psi(0) = psi(1) = psi'(1) = 0, psi'(0) = 1) adds ``b`` to q_r'(0).
    """

    def __init__(self, path, a=None, b=None):
        self.path, self.duration = path, path.duration
        n = len(path.q(0.0))
        self.a = np.zeros(n) if a is None else np.asarray(a, float)
        self.b = np.zeros(n) if b is None else np.asarray(b, float)

    def _f(self, s, j):
        x = float(s)
        phi = (x * x * (x - 1), 3 * x * x - 2 * x, 6 * x - 2)[j]
        psi = (x * (1 - x) ** 2, (1 - x) * (1 - 3 * x), 6 * x - 4)[j]
        return self.a * phi + self.b * psi

    def q(self, s):
        """q_r(s) + a phi(s) + b psi(s)."""
        return self.path.q(s) + self._f(s, 0)

    def dq(self, s):
        """Its s-derivative."""
        return self.path.dq(s) + self._f(s, 1)

    def ddq(self, s):
        """Its second s-derivative."""
        return self.path.ddq(s) + self._f(s, 2)

    def jet(self, s):
        """(q_r, dq_r/ds, d^2 q_r/ds^2) with the slopes' terms, as :meth:`StepPath.jet`."""
        out = jet(self.path, s)
        for j in range(3):
            out[j] += self._f(s, j)
        return out


def jet(path, s):
    """(q, dq, ddq) of a step's path at s, a (3, n) array of the caller's: ``path.jet(s)`` where the path
    has one (:meth:`StepPath.jet`), else its ``q``, ``dq``, ``ddq`` stacked."""
    fast = getattr(path, "jet", None)
    if fast is not None:
        return fast(s)
    return np.array([path.q(s), path.dq(s), path.ddq(s)], float)


def redirect_touchdown(model, path: SteppedPath, plants, lift, *, k=0, links=(3, 4), mu=0.66, most=1.0):
    """Step k's touchdown rates re-chosen so that its impact is admissible on every plant of ``plants``.

    Chevallereau et al. (2004) eq. (20)'s margins at a fixed posture are linear in the pre-impact rates
    (the impact map is), so the least change a of q_r^k'(1), on the swing leg's ``links`` only, that
    gives every plant a trailing foot lifting off at ``lift`` (m/s per unit s_dot) or more and keeps the
    cone margins at least half their unchanged values is a small quadratic programme (SLSQP); the swing
    foot must still arrive moving down at half its speed or more, and no rate may change by more than
    ``most`` (rad per unit s: at s_dot ~ 2.3 /s, about 2.3 rad/s). Step k + 1's start slope changes by
    the nominal impact map of that change (times T_{k+1} / T_k), so eq. (22) still holds on ``model``
    (:class:`Sloped`).

    Returns (path, a); ValueError if no such change is found.
    """
    from scipy.optimize import minimize

    p0, p1 = path.step(k), path.step(k + 1)
    th, v0 = p0.q(1.0), p0.dq(1.0)
    n = len(v0)
    free = list(links)
    rows = {}
    for name, pl in plants.items():
        eng = pl.engine
        rows[name] = np.array([eng.impact(th, e, 0).margins(mu) for e in np.eye(n)]).T  # (3, n), linear

    def full(y):
        d = np.zeros(n)
        d[free] = y
        return d

    cons = []
    for a in rows.values():
        lo = np.array([0.5 * (a[0] @ v0), 0.5 * (a[1] @ v0), lift])
        cons.append({"type": "ineq", "fun": lambda y, a=a, lo=lo: a @ (v0 + full(y)) - lo})
    down0 = model.engine.impact(th, v0, 0).swing_foot_velocity[1]

    def arriving(y):  # the swing foot's vertical velocity before the impact, negative: moving down
        return 0.5 * down0 - model.engine.impact(th, v0 + full(y), 0).swing_foot_velocity[1]

    cons.append({"type": "ineq", "fun": arriving})
    res = minimize(lambda y: y @ y, np.zeros(len(free)), constraints=cons, method="SLSQP",
                   bounds=[(-most, most)] * len(free))  # fmt: skip
    d = full(res.x)
    if not res.success or min(float(np.min(c["fun"](res.x))) for c in cons) < -1e-9:
        raise ValueError(f"no touchdown rates on links {links} lift the trailing foot at {lift:g} m/s on "
                         "every plant")  # fmt: skip
    _, dw = model.engine.relabel(th, model.engine.impact(th, d, 0).dtheta)  # linear in the rates
    b = (p1.duration / p0.duration) * dw
    paths = list(path.paths)
    paths[k], paths[k + 1] = Sloped(p0, a=d), Sloped(p1, b=b)
    return SteppedPath(paths), d


#: Per tabulated (model, rise in cm, tread in mm): the path's settings that walk the most 45 % corners
#: (:func:`design_path`; a small grid over ``start_knots`` 2-8, ``torso_bump`` 0-0.15 rad and ``lift``
#: 0-3 mm/s, 6 steps scored on CT exact and the sliding feedback on the four corners, the first that
#: walks all five kept if it also walks 20; then for torso-heavy at 0.05-0.09 m ``stance_bump``
#: 0.02-0.1 rad with ``torso_bump`` -0.05-0.1, 20 steps; D54). Torso-heavy at 0.05 and 0.07 m is still
#: not found with other handles (D79 (pathheavy)): ``knots`` 5-20, ``start_knots`` 2-8, the nominal
#: walk's bandwidth, the law's lambda, a reparametrised timing (no effect: the motion is the geometric
#: path's), or the path of a plant moved 0.15-0.2 toward torso-heavy (torso-heavy walks; the exact model
#: and torso-light slip in step 1). ``lift``: the first touchdown redirected
#: (:func:`redirect_touchdown`) so that the trailing foot lifts off at ``lift`` m/s per unit s_dot on the
#: exact model and on every corner (0: not redirected). Rises not listed take the defaults.
PATH_SETTINGS: dict = {
    ("tzafestas-small", 5, 362): dict(torso_bump=0.05),
    ("tzafestas-small", 6, 362): dict(torso_bump=0.0, stance_bump=0.06),
    ("tzafestas-small", 7, 362): dict(torso_bump=0.0, lift=0.001),
    ("tzafestas-small", 8, 362): dict(torso_bump=0.0, stance_bump=0.06, lift=0.001),
    ("tzafestas-small", 9, 362): dict(torso_bump=0.05, stance_bump=0.06, lift=0.001),
    ("tzafestas-small", 10, 362): dict(torso_bump=0.1),
    ("tzafestas-small", 11, 362): dict(torso_bump=0.1, lift=0.001),
    # the low climbs (D69 (lowsmall) rows; D79 (pathheavy), measured 2026-12-24, 20 stairs): 0.01 and 0.02 m
    # the defaults; 0.03 and 0.04 m 5 intervals a step (on 8 or 12, with the torso bump 0-0.15 rad or the
    # starting step on 8, the exact model itself slips in step 1-2). No redirection helps torso-heavy there:
    # its map pushes the trailing foot down at 2.1-6.4 mm/s per unit s_dot, and no change of the swing
    # leg's touchdown rates (nor of all five's, but at 0.01 m, where the exact model then slips in step 0)
    # lifts it.
    ("tzafestas-small", 1, 362): dict(),
    ("tzafestas-small", 2, 362): dict(),
    ("tzafestas-small", 3, 362): dict(knots=5),
    ("tzafestas-small", 4, 362): dict(knots=5),
    # tzafestas-human at its tread (the defaults with the first touchdown redirected: the torso-light
    # map pushes the trailing foot down at 2.4 mm/s per unit s_dot at 0.14 m otherwise); 0.01-0.11 m the
    # same (D70 (lowhuman): without the redirection torso-light's first impact is inadmissible at 0.08 m)
    **{("tzafestas-human", cm, 533): dict(lift=0.001) for cm in range(1, 17)},
    # descents (held touchdown, torso vertical): 6 steps scored with the bump 0 and 0.1 only
    ("tzafestas-small", -1, 362): dict(torso_bump=0.1),
    ("tzafestas-small", -2, 362): dict(torso_bump=0.0),
    ("tzafestas-small", -3, 362): dict(torso_bump=0.0),
    ("tzafestas-small", -4, 362): dict(torso_bump=0.0),
}


def design_path(model, rise, tread, *, steps=20, plan=None):
    """The path-tracked stair step at ``rise``: :data:`PATH_SETTINGS`' settings on the design's nominal walk.

    ``plan`` (default: the tabulated design's gait, :func:`~bipedlab.gaits.stair_designs.staircase_gait`)
    is walked on ``model`` (:func:`path_of_plan`) and, where the settings ask it, its first touchdown is
    redirected over the exact model and Table III's four 45 % corners
    (:func:`~bipedlab.gaits.stair_envelope.corner_plant`). Returns (path, plan, nominal result).
    """
    from ..terrain import Staircase
    from . import stair_designs as SD
    from . import stair_envelope as SE

    key = SD._key(model.name.split("~")[0], rise, tread)
    whole = abs(rise * 100.0 - key[1]) < 1e-6 and abs(tread * 1000.0 - key[2]) < 1e-6
    opts = dict(PATH_SETTINGS.get(key, {}) if whole else {})
    lift = opts.pop("lift", 0.0)
    if plan is None:
        plan = SD.staircase_gait(model, (rise,), tread)
    terrain = Staircase(rises=(rise,) * (steps + 3), tread=tread, start=0.2)
    path, r = path_of_plan(model, plan, terrain, steps=steps, **opts)
    if lift > 0.0:
        plants = {"exact": model, **{c: SE.corner_plant(model, c) for c in SE.CORNERS}}
        path, _ = redirect_touchdown(model, path, plants, lift)
    return path, plan, r
