"""Adaptive control: inverse dynamics with parameter adaptation (Yang §II, §IV.1).

The law, the Lyapunov matrix, projection and the dead zone are unit-tested
(``tests/test_adaptive.py``), and the Lyapunov function x'Px + p~'Gamma p~ is checked along a
run against a derived discretisation bound (``tests/test_yang.py``). Slotine–Li
passivity-based adaptation is the comparison the paper's conclusion invites. The study
``yang-adaptive`` (``studies/yang.py``, ``docs/reproductions/yang.md``) uses both.

Both act in the link angles theta (Yang's eq. (1) is written in theta with the generalized
forces T_theta), estimate the parameters p of the linear parameterisation
D theta_ddot + h + G = Y(theta, dtheta, theta_ddot) p (Yang eq. (2), (9); the engine's
``regressor``), and keep a separate estimate for each physical stance leg (Yang §4.1: P_r
and P_l, carried from cycle to cycle).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _validation as check
from ..gaits.reference import as_reference, reference_eval
from .base import AbstractController, Measurement


def _per_column(field: str, value, m: int, *, positive: bool) -> np.ndarray:
    """``value`` (one number or ``m``) as ``m`` finite gains, positive or non-negative: a NaN passed
    numpy's ``< 0`` test and the walk ended NONFINITE at its first sample (D167)."""
    try:
        arr = np.broadcast_to(np.asarray(value, float), (m,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be a number or {m} numbers, got {value!r}") from None
    if not np.isfinite(arr).all() or np.any(arr <= 0 if positive else arr < 0):
        what = "positive" if positive else "non-negative"
        raise ValueError(f"{field} must be {what} and finite, got {value!r}")
    return arr


def _bounds(value) -> tuple[float, float]:
    """The projection's ``(lo, hi)`` factors on the nominal parameters, 0 < lo <= 1 <= hi."""
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"bounds must be a pair (lo, hi) of numbers, got {value!r}") from None
    if not (0 < lo <= 1 <= hi < math.inf):
        raise ValueError(f"bounds must satisfy 0 < lo <= 1 <= hi (finite), got {value!r}")
    return lo, hi


class _Estimates:
    """Per-stance parameter estimates with projection onto [lower, upper]."""

    def __init__(self, p0, lower, upper):
        self.p = np.array([p0[0].copy(), p0[1].copy()])
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)

    def update(self, stance, rate, dt):
        """Euler step of p_dot = rate with projection (Yang §4.1).

        A parameter at a bound stops there, and resumes as soon as its derivative points
        back inside.
        """
        p = self.p[stance]
        lo, hi = self.lower[stance], self.upper[stance]
        frozen = ((p <= lo) & (rate < 0)) | ((p >= hi) & (rate > 0))
        step = np.where(frozen, 0.0, rate * dt)
        self.p[stance] = np.clip(p + step, lo, hi)


class AdaptiveInverseDynamics(AbstractController):
    """Inverse dynamics with estimated parameters and the adaptation law of Yang §II.

    tau: T = Y(theta, dtheta, a) p_hat with a = theta_ddot_d - K_v e_dot - K_p e (eq. (8), (9));
    update p_hat_dot = -Gamma^-1 Phi^T B^T P x with Phi = D_hat^-1 Y(theta, dtheta, theta_ddot)
    and P from A^T P + P A = -Q (eq. (13)-(16)); projection onto known bounds; no adaptation
    during the first ``dead_zone`` seconds after each support exchange (§4.1).

    Parameters
    ----------
    estimate : BipedModel
        The nominal model: structure of the regressor and the initial estimates.
    reference : PiecewisePolynomial or StepReference
        Desired link angles theta_d (stance labelling) as functions of the time in the step.
    kv, kp : float or array
        Yang: K_v = 6.325 I, K_p = 10 I.
    gamma_inv : float or array
        Gamma^-1 (Yang: 0.14, 0.05, 0.13, 0.12, 0.10 I_10 per case).
    Q : float
        Q = Q I_2n in the Lyapunov equation (Yang: 10^4).
    bounds : (float, float)
        Each estimate stays within [lo, hi] times its nominal value (sign-aware).
    dead_zone : float
        Seconds without adaptation after each exchange (Yang: 0.2 s).
    adapt : bool
        False: the same law with the nominal estimates frozen ("without adaptation").
    acceleration : {"measured", "filtered"}
        theta_ddot in Phi from the plant (measured, Yang's assumption) or from a first-order
        filter of dtheta with time constant ``filter_tau`` (§II's practical variant).
    kind : {"rowwise", "symmetric"}
        Parameterisation; Yang counts rows separately (10 parameters for 3 links).
    """

    def __init__(
        self,
        estimate,
        reference,
        *,
        kv=6.325,
        kp=10.0,
        gamma_inv=0.14,
        Q=1e4,
        bounds=(0.5, 1.5),
        dead_zone=0.2,
        adapt=True,
        acceleration="measured",
        filter_tau=0.01,
        kind="rowwise",
    ):
        check.model_like("AdaptiveInverseDynamics's estimate", estimate)
        eng = estimate.engine
        self.eng = eng
        self.n = n = estimate.n_links
        if estimate.n_inputs != n:
            raise ValueError(
                f"AdaptiveInverseDynamics needs a fully actuated model; {estimate.name!r} is not"
            )
        self.n_inputs = n
        self.E_inv = np.linalg.inv(estimate.input_matrix)
        self.reference_signal = as_reference(reference, n)
        self._rp = self.reference_signal.packed()
        self.kv = _per_column("kv", kv, n, positive=True)
        self.kp = _per_column("kp", kp, n, positive=True)
        self.kind = kind
        self.cols = eng.regressor_columns(kind)
        m = self.cols.shape[0]
        self.gamma_inv = _per_column("gamma_inv", gamma_inv, m, positive=False)
        self.A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(self.kp), -np.diag(self.kv)]])
        self.Q = check.positive("Q", Q) * np.eye(2 * n)
        from scipy.linalg import solve_continuous_lyapunov  # here: importing bipedlab skips scipy.linalg

        self.P = solve_continuous_lyapunov(self.A.T, -self.Q)  # A^T P + P A = -Q (eq. (16))
        self.PB = self.P[:, n:]  # P B with B = [0; I]
        nominal = [eng.parameters(kind, 0), eng.parameters(kind, 1)]
        lo, hi = _bounds(bounds)
        lower = [np.minimum(lo * p, hi * p) for p in nominal]
        upper = [np.maximum(lo * p, hi * p) for p in nominal]
        self._nominal = nominal
        self._bounds = (lower, upper)
        self.dead_zone = check.nonnegative("dead_zone", dead_zone)
        self.adapt = bool(adapt)
        if acceleration not in ("measured", "filtered"):
            raise ValueError(f"acceleration must be 'measured' or 'filtered', got {acceleration!r}")
        self.acceleration = acceleration
        self.needs_acceleration = acceleration == "measured"
        self.filter_tau = check.positive("filter_tau", filter_tau)
        self.internal_names = tuple(f"p{s}_{k}" for s in ("r", "l") for k in range(m)) + ("lyapunov",)
        self.reset()

    # -- AbstractController -------------------------------------------------------------
    def reset(self, model_info=None):
        self.est = _Estimates(self._nominal, *self._bounds)
        self._last = None  # (t, dtheta, tau, stance) of the previous sample
        self._ddth_f = np.zeros(self.n)
        self._V = 0.0

    def on_impact(self, measurement):
        self._last = None
        self._ddth_f[:] = 0.0

    def _ref(self, m: Measurement):
        qd, dqd, ddqd = np.empty(self.n), np.empty(self.n), np.empty(self.n)
        reference_eval(self._rp, m.t_step, m.step, qd, dqd, ddqd)
        return qd, dqd, ddqd

    def _acceleration(self, m, dt):
        """theta_ddot at the previous sample: measured (the accelerometer) or filtered."""
        if self._last is None:
            return None
        if self.acceleration == "measured":
            return m.ddtheta if np.isfinite(m.ddtheta).all() else None
        raw = (m.dtheta - self._last[1]) / dt
        a = dt / (self.filter_tau + dt)
        self._ddth_f += a * (raw - self._ddth_f)
        return self._ddth_f

    def compute(self, m: Measurement) -> np.ndarray:
        stance = m.stance
        qd, dqd, ddqd = self._ref(m)
        e = m.theta - qd
        de = m.dtheta - dqd
        p_hat = self.est.p[stance]
        # Adaptation from the last sample's data (outside the dead zone).
        if self.adapt and self._last is not None and m.t_step >= self.dead_zone:
            dt = m.t - self._last[0]
            if dt > 0:
                ddth = self._acceleration(m, dt)
                if ddth is not None:
                    th0 = self._last_theta
                    Y = self.eng.regressor(th0, self._last[1], ddth, self.kind, stance)
                    Dh = self._D_hat(th0, p_hat, stance)
                    Phi = np.linalg.solve(Dh, Y)
                    x = self._last_x
                    rate = -self.gamma_inv * (Phi.T @ (self.PB.T @ x))
                    self.est.update(stance, rate, dt)
                    p_hat = self.est.p[stance]
        elif self.acceleration == "filtered" and self._last is not None:
            dt = m.t - self._last[0]
            if dt > 0:
                self._acceleration(m, dt)
        a = ddqd - self.kv * de - self.kp * e
        T = self.eng.regressor(m.theta, m.dtheta, a, self.kind, stance) @ p_hat
        tau = self.E_inv @ T
        x = np.concatenate([e, de])
        self._V = float(x @ self.P @ x)
        self._last = (m.t, m.dtheta.copy(), tau.copy(), stance)
        self._last_theta = m.theta.copy()
        self._last_x = x
        self._last_ref = (qd, dqd, e)
        return tau

    def _D_hat(self, theta, p_hat, stance):
        """D(theta) with the estimated parameters: the regressor with unit accelerations."""
        n = self.n
        zero = np.zeros(n)
        cols = [self.eng.regressor(theta, zero, np.eye(n)[k], self.kind, stance) @ p_hat for k in range(n)]
        G = self.eng.regressor(theta, zero, zero, self.kind, stance) @ p_hat
        return np.stack([c - G for c in cols], axis=1)

    def reference(self, m):
        qd, dqd, e = self._last_ref
        return qd, dqd, e

    def state(self):
        return np.concatenate([self.est.p[0], self.est.p[1], [self._V]])


def slotine_li_regressor(engine, theta, dtheta, v, a, kind="rowwise", stance=0):
    """Y(theta, dtheta, v, a) with Y p = D(theta) a + C(theta, dtheta) v + G(theta).

    The regressor of Slotine & Li (1987), built from the engine's closed form: D_ij =
    M_ij px cos(theta_i - r theta_j) and C_ij = M_ij py sin(theta_i - r theta_j) dtheta_j (the
    Christoffel C, for which D_dot - 2C is skew). With v = dtheta, a = theta_ddot it is the
    ordinary regressor.
    """
    lay = engine.layout(stance)
    sx, sy = lay.frames[:, 0], lay.frames[:, 1]
    th = np.asarray(theta, float)
    cols = engine.regressor_columns(kind)
    Y = np.zeros((engine.n, cols.shape[0]))
    g = engine.model.gravity
    for k, (i, j, code) in enumerate(cols):
        if code == 1:
            Y[i, k] = a[i]
        elif code == 3:
            Y[i, k] = -g * sy[i] * np.sin(th[i])
        else:
            px, py = sx[i] * sx[j], sy[i] * sy[j]
            r = px * py
            Y[i, k] = (
                px * np.cos(th[i] - r * th[j]) * a[j] + py * np.sin(th[i] - r * th[j]) * dtheta[j] * v[j]
            )
            if code == 0:
                Y[j, k] = (
                    px * np.cos(th[j] - r * th[i]) * a[i] + py * np.sin(th[j] - r * th[i]) * dtheta[i] * v[i]
                )
    return Y


class SlotineLi(AbstractController):
    """Passivity-based adaptive control of Slotine & Li (1987), for comparison with Yang §II.

    s = e_dot + Lambda e, dtheta_r = dtheta_d - Lambda e, theta_ddot_r = theta_ddot_d -
    Lambda e_dot; T = Y(theta, dtheta, dtheta_r, theta_ddot_r) p_hat - K_D s;
    p_hat_dot = -Gamma^-1 Y^T s, with the same projection and dead zone as
    :class:`AdaptiveInverseDynamics`. It needs no acceleration measurement and no D_hat^-1;
    its proof uses the skew-symmetry of D_dot - 2C, which holds for this C in single support
    (tested), and which Yang's conclusion says fails for bipeds.
    """

    def __init__(self, estimate, reference, *, lam=3.0, kd=20.0, gamma_inv=0.1, bounds=(0.5, 1.5),
                 dead_zone=0.2, adapt=True, kind="rowwise"):  # fmt: skip
        check.model_like("SlotineLi's estimate", estimate)
        eng = estimate.engine
        self.eng = eng
        self.n = n = estimate.n_links
        if estimate.n_inputs != n:
            raise ValueError(f"SlotineLi needs a fully actuated model, not {estimate.name!r}")
        self.n_inputs = n
        self.E_inv = np.linalg.inv(estimate.input_matrix)
        self.reference_signal = as_reference(reference, n)
        self._rp = self.reference_signal.packed()
        self.lam = check.positive("lam", lam)
        self.kd = check.positive("kd", kd)
        self.kind = kind
        m = eng.regressor_columns(kind).shape[0]
        self.gamma_inv = _per_column("gamma_inv", gamma_inv, m, positive=False)
        nominal = [eng.parameters(kind, 0), eng.parameters(kind, 1)]
        lo, hi = _bounds(bounds)
        self._nominal = nominal
        self._bounds = (
            [np.minimum(lo * p, hi * p) for p in nominal],
            [np.maximum(lo * p, hi * p) for p in nominal],
        )
        self.dead_zone = check.nonnegative("dead_zone", dead_zone)
        self.adapt = bool(adapt)
        self.internal_names = tuple(f"p{s}_{k}" for s in ("r", "l") for k in range(m))
        self.reset()

    def reset(self, model_info=None):
        self.est = _Estimates(self._nominal, *self._bounds)
        self._t = None

    def on_impact(self, measurement):
        self._t = None

    def compute(self, m: Measurement) -> np.ndarray:
        n = self.n
        qd, dqd, ddqd = np.empty(n), np.empty(n), np.empty(n)
        reference_eval(self._rp, m.t_step, m.step, qd, dqd, ddqd)
        e, de = m.theta - qd, m.dtheta - dqd
        s = de + self.lam * e
        v = dqd - self.lam * e
        a = ddqd - self.lam * de
        Y = slotine_li_regressor(self.eng, m.theta, m.dtheta, v, a, self.kind, m.stance)
        if self.adapt and self._t is not None and m.t_step >= self.dead_zone:
            self.est.update(m.stance, -self.gamma_inv * (Y.T @ s), m.t - self._t)
        self._t = m.t
        T = Y @ self.est.p[m.stance] - self.kd * s
        self._last_ref = (qd, dqd, e)
        return self.E_inv @ T

    def reference(self, m):
        return self._last_ref

    def state(self):
        return np.concatenate([self.est.p[0], self.est.p[1]])
