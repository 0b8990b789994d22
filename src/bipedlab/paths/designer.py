"""A path designer: fourth-order joint paths that meet Chevallereau's conditions (§III.A, §IV-V).

From a few gait parameters (:class:`GaitSpec`) it solves, with ``scipy.optimize`` (SLSQP), for
the quartic path q_r(s) of §VI such that

* q_r(1) = E q_r(0) (leg exchange, §III.A) and dq_r/ds(0+) = E I(q_r(1)) dq_r/ds(1-) (eq. (22)),
  both by construction: the unknowns are q_r(1), dq_r/ds(1-) and q_r(1/2);
* the swing foot lands ``step_length`` ahead at s = 1 and is above the ground for 0 < s < 1,
  ``clearance`` high at s = 1/2;
* the impact is admissible, eq. (23); f(s) = N(q_r) dq_r/ds >= ``f_min``;
* a stable cycle exists (Theorem 2 and the corollary of §V): (f(0+)/f(1-))^2 <= ``max_ratio`` and
  s_dot_c >= (1 + ``existence_margin``) s_dot_m;
* the ground reaction stays in the friction cone (48)-(51) for every s_dot(k) in
  [s_dot_c, (1 + ``reaction_margin``) s_dot_c] (so that the cycle and its neighbourhood from
  above are admissible).

The objective is the path's smoothness (integral of |q_r''|^2) or, with
``objective="stability"``, the linear convergence ratio (f(0+)/f(1-))^2 itself.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .. import _validation as check
from ..models.coordinates import CHEVALLEREAU_EXCHANGE
from .kinematics import along, impact_margins, impact_slope
from .polynomial import Q_FROM_THETA, PolynomialPath

__all__ = ["GaitSpec", "DesignResult", "design_path", "path_from_parameters"]

_GRID = np.linspace(0.0, 1.0, 41)


@dataclass(frozen=True)
class GaitSpec:
    """Gait parameters of a designed path (SI units, radians).

    Attributes
    ----------
    step_length : float
        Distance from the stance foot to the landing swing foot, m.
    hip_height : float
        Hip height at impact, m.
    torso_lean : float
        Trunk angle q5 at impact, clockwise (forward) from the vertical, rad.
    clearance : float
        Swing-foot height at s = 1/2, m.
    knee_min : float
        Least knee flexion q3, q4 along the path (no hyper-extension), rad.
    f_min : float
        Least f(s) allowed (keeps the law (30) away from its singularity), kg m^2.
    max_ratio : float
        Largest convergence ratio (f(0+)/f(1-))^2 allowed (< 1 for stability, Theorem 3).
    min_ratio : float
        Least ratio allowed (> 1 designs a path whose cycle is unstable, for the tests).
    existence_margin : float
        Required relative margin of s_dot_c over s_dot_m (Theorem 2 with a margin).
    mu : float
        Friction coefficient of the impact admissibility (23).
    reaction_margin : float
        Relative range of s_dot(k) above s_dot_c over which the reaction must stay in the cone.
    impact_margin : float
        Least friction-cone margin of the impact impulse per unit s_dot, N s (Chevallereau et
        al. 2004, eq. (23)); the trailing foot must also lift off at >= 0.02 m/s per unit s_dot.
    objective : {"smooth", "stability"}
        Minimise the integral of |q_r''(s)|^2, or the ratio (f(0+)/f(1-))^2.
    """

    step_length: float = 0.4
    hip_height: float = 0.74
    torso_lean: float = 0.1
    clearance: float = 0.04
    knee_min: float = 0.05
    f_min: float = 5.0
    max_ratio: float = 0.8
    min_ratio: float = 0.0
    existence_margin: float = 0.1
    mu: float = 0.66
    impact_margin: float = 0.5
    reaction_margin: float = 0.1
    objective: str = "smooth"

    def __post_init__(self):
        check.positive("step_length", self.step_length)
        check.positive("hip_height", self.hip_height)
        check.finite("torso_lean", self.torso_lean)
        check.positive("clearance", self.clearance)
        check.finite("knee_min", self.knee_min)
        check.positive("f_min", self.f_min)
        check.positive("max_ratio", self.max_ratio)
        check.nonnegative("min_ratio", self.min_ratio)
        if self.min_ratio >= self.max_ratio:
            raise ValueError(f"min_ratio ({self.min_ratio}) must be below max_ratio ({self.max_ratio})")
        check.nonnegative("existence_margin", self.existence_margin)
        check.positive("mu", self.mu)
        check.nonnegative("impact_margin", self.impact_margin)
        check.nonnegative("reaction_margin", self.reaction_margin)
        if self.objective not in ("smooth", "stability"):
            raise ValueError(f"objective must be 'smooth' or 'stability', got {self.objective!r}")


@dataclass(frozen=True)
class DesignResult:
    """A designed path, the optimiser's outcome and the spec it met."""

    path: PolynomialPath
    parameters: np.ndarray
    spec: GaitSpec
    success: bool
    message: str
    constraint_violation: float

    def to_dict(self) -> dict:
        """The result as plain data (JSON-ready)."""
        return {
            "path": self.path.to_dict(),
            "parameters": self.parameters.tolist(),
            "spec": asdict(self.spec),
            "success": self.success,
            "message": self.message,
            "constraint_violation": self.constraint_violation,
        }


def path_from_parameters(model, p) -> PolynomialPath:
    """The quartic path of p = [q_r(1), dq_r/ds(1-), q_r(1/2)] (15 numbers, paper's q).

    q_r(0) = E q_r(1) and dq_r/ds(0+) = E I(q_r(1)) dq_r/ds(1-) (Chevallereau et al. 2004,
    eq. (22)) close the path.
    """
    p = check.vector("parameters", p, 15)
    q1, dq1, qh = p[:5], p[5:10], p[10:]
    q0 = CHEVALLEREAU_EXCHANGE @ q1
    dq0 = impact_slope(model, q1, dq1)
    return PolynomialPath.quartic(q0, dq0, q1, dq1, qh)


def _leg_angles(foot_to_hip_x, height, length=0.4):
    """Stance-type leg from foot to hip: (lower angle, upper angle), knee forward."""
    d = np.hypot(foot_to_hip_x, height)
    alpha = np.arccos(min(d / (2 * length), 1.0))
    phi = np.arctan2(foot_to_hip_x, height)
    return phi + alpha, phi - alpha


def initial_guess(spec: GaitSpec, length=0.4) -> np.ndarray:
    """A symmetric impact posture (hip midway between the feet) and a plausible motion."""
    half = spec.step_length / 2
    t1, t2 = _leg_angles(half, spec.hip_height, length)  # stance shank, thigh
    t5, t4 = _leg_angles(half, spec.hip_height, length)  # swing: thigh leads the shank
    theta = np.array([t1, t2, spec.torso_lean, t4, t5])
    q1 = Q_FROM_THETA @ theta
    phi = np.arctan2(half, spec.hip_height)
    dtheta = np.array([2 * phi, 2 * phi, 0.0, 0.3 * phi, 0.3 * phi])
    dq1 = Q_FROM_THETA @ dtheta
    q0 = CHEVALLEREAU_EXCHANGE @ q1
    qh = 0.5 * (q0 + q1)
    qh[3] += 0.4  # bend the swing knee at mid-step for clearance
    return np.concatenate([q1, dq1, qh])


def _sdot_bounds(f, phi):
    """(s_dot_m, s_dot_c) from f and Phi on the grid (Theorems 1 and 2); nan if none."""
    f0, f1 = f[0], f[-1]
    sm = np.sqrt(max(-phi.min(), 0.0)) / f0
    den = f1**2 - f0**2
    sc2 = phi[-1] / den if den != 0 else np.nan
    return sm, (np.sqrt(sc2) if sc2 > 0 else np.nan), sc2


def _phi(model, a):
    """Phi(s) of eq. (36) on the grid by cumulative Simpson (the designer's coarse estimate)."""
    from scipy.integrate import cumulative_simpson

    integrand = 2 * model.total_mass * model.gravity * a["com"][:, 0] * a["f"]
    return cumulative_simpson(integrand, x=a["s"], initial=0.0)


def _reaction(model, path, mu):
    """J, L of (50) on the designer's grid (the analysis' own computation, 41 points)."""
    from ..analysis.cyclic import CyclicAnalysis  # late: analysis imports paths

    return CyclicAnalysis(model, path, mu=mu, n=_GRID.size).reaction


def design_path(model, spec: GaitSpec | None = None, *, x0=None, maxiter=200) -> DesignResult:
    """Solve for a quartic path meeting ``spec`` and the conditions of §III-V (SLSQP).

    Returns
    -------
    DesignResult
        ``success`` is the optimiser's, and the constraint violation is reported; check the
        path with :class:`bipedlab.analysis.CyclicAnalysis` before use.
    """
    spec = GaitSpec() if spec is None else spec
    if not isinstance(spec, GaitSpec):
        raise ValueError(f"spec must be a GaitSpec, got {spec!r}")
    x0 = initial_guess(spec) if x0 is None else check.vector("x0", x0, 15)
    inner = _GRID[1:-1]
    cache = {}

    def evaluate(p):
        key = p.tobytes()
        if key not in cache:
            path = path_from_parameters(model, p)
            a = along(model, path, _GRID)
            cache.clear()
            cache[key] = (path, a, _phi(model, a))
        return cache[key]

    def equalities(p):
        path, a, _ = evaluate(p)
        half = np.searchsorted(_GRID, 0.5)
        return np.array([
            a["swing_foot"][-1, 0] - spec.step_length,
            a["swing_foot"][-1, 1],
            a["hip"][-1, 1] - spec.hip_height,
            path.q(1.0)[4] - spec.torso_lean,
            a["swing_foot"][half, 1] - spec.clearance,
        ])  # fmt: skip

    def inequalities(p):
        path, a, phi = evaluate(p)
        q = path.q(_GRID)
        foot_y = a["swing_foot"][1:-1, 1]
        f = a["f"]
        sm, sc, sc2 = _sdot_bounds(f, phi)
        ratio = (f[0] / f[-1]) ** 2 if f[-1] > 0 else 10.0
        margins = impact_margins(model, p[:5], p[5:10], spec.mu)
        exist = sc2 - ((1 + spec.existence_margin) * sm) ** 2 if np.isfinite(sc2) else -1.0
        weight = model.total_mass * model.gravity
        if np.isfinite(sc) and sc > 0:
            # the cone margins are affine in s_dot(k)^2 (50): both ends of the range suffice
            rb = _reaction(model, path, spec.mu)
            cone = np.concatenate([(rb.J * v**2 + rb.L).min(axis=0) / weight
                                   for v in (sc, (1 + spec.reaction_margin) * sc)])  # fmt: skip
        else:
            cone = -np.ones(2 * _GRID.size)
        return np.concatenate([
            foot_y - 0.25 * spec.clearance * 4 * inner * (1 - inner),
            q[:, 2] - spec.knee_min,
            q[:, 3] - spec.knee_min,
            (f - spec.f_min) / spec.f_min,
            [(margins[0] - spec.impact_margin) / 5.0, (margins[1] - spec.impact_margin) / 5.0,
             (margins[2] - 0.02) / 0.1],
            [spec.max_ratio - ratio, ratio - spec.min_ratio, exist],
            [-a["com"][0, 0], a["com"][-1, 0]],
            cone,
        ])  # fmt: skip

    def objective(p):
        path, a, _ = evaluate(p)
        if spec.objective == "stability":
            return (a["f"][0] / a["f"][-1]) ** 2
        return float(simpson(np.sum(path.ddq(_GRID) ** 2, axis=1), x=_GRID)) / 100.0

    from scipy.integrate import simpson  # here, as minimize: importing bipedlab skips scipy.integrate
    from scipy.optimize import minimize  # here: importing bipedlab should not pay for scipy.optimize

    res = minimize(
        objective,
        x0,
        method="SLSQP",
        constraints=[{"type": "eq", "fun": equalities}, {"type": "ineq", "fun": inequalities}],
        options={"maxiter": maxiter, "ftol": 1e-10},
    )
    p = res.x
    viol = max(float(np.max(np.abs(equalities(p)))), float(max(0.0, -np.min(inequalities(p)))))
    return DesignResult(path_from_parameters(model, p), p, spec, bool(res.success), str(res.message), viol)
