"""Path tracking by time scaling: Chevallereau, Formal'sky & Djoudi (2004) §III.B and §VI.B.

Only the geometry of the motion is controlled: the joints follow q_r(s(t)), and the path
parameter's acceleration s_ddot is a fifth, "supplementary" input chosen so that the
unactuated equation (10) holds (eq. (28)-(30)). The controller integrates s and s_dot itself
between samples; it restarts the path at each impact (s -> s - 1, s_dot kept: the path
satisfies (22), so s_dot is continuous across the impact).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _validation as check
from ..paths.polynomial import Q_FROM_THETA, THETA_FROM_Q
from .base import AbstractController, Measurement

__all__ = ["TimeScaling", "finite_time_feedback"]

#: Clockwise rigid rotation of the whole robot about the stance foot in the engine's angles
#: (stance links and torso +1, swing links -1; see models/coordinates.py). It spans the left
#: null space of the input matrix, so w^T (D theta_ddot + h) = 0 is the unactuated equation
#: (10) and w^T D theta_dot is sigma, the clockwise angular momentum about the stance foot.
_ROTATION = np.array([1.0, 1.0, 1.0, -1.0, -1.0])


def finite_time_feedback(e, de, nu, eps):
    """psi of eq. (27), the finite-time feedback of Bhat & Bernstein (1998), per joint.

    With e = q_r - q (eq. (25)) and the closed loop q_ddot = q_ddot_d + psi/eps^2 (26),
    e_ddot = -psi/eps^2. Writing x1 = e, x2 = eps e_dot, the stabilising feedback of
    Bhat & Bernstein is x1'' = -sign(x2)|x2|^nu - sign(phi)|phi|^(nu/(2-nu)), with
    phi = x1 + sign(x2)|x2|^(2-nu)/(2-nu) (the paper's phi_l); hence

        psi = sign(eps e_dot)|eps e_dot|^nu + sign(phi)|phi|^(nu/(2-nu)).

    The paper prints psi_l = -sign(eps e_dot |eps e_dot|^nu - sign(phi)|phi|^nu): the
    exponent nu/(2-nu) of |phi| and the signs are garbled (docs/paper-notes.md); this is the
    form that converges in finite time with e = q_r - q.
    """
    x2 = eps * np.asarray(de, dtype=float)
    phi = np.asarray(e, dtype=float) + np.sign(x2) * np.abs(x2) ** (2.0 - nu) / (2.0 - nu)
    return np.sign(x2) * np.abs(x2) ** nu + np.sign(phi) * np.abs(phi) ** (nu / (2.0 - nu))


class TimeScaling(AbstractController):
    """The time-scaling path-tracking law (30), or its computed-torque variant (52).

    Parameters
    ----------
    estimate : BipedModel
        The controller's model of the robot (the true one for §VI.A, a wrong one for §VI.B).
    path : PolynomialPath
        The reference joint path q_r(s), restarted at s = 0 at each step.
    law : {"finite-time", "computed-torque"}
        "finite-time": q_ddot = q_ddot_d + psi/eps^2 with psi of (27) (Chevallereau et al. 2004, eq. (26)).
        "computed-torque": q_ddot = q_ddot_d + Kv e_dot + Kp e (eq. (52)).
    nu, eps : float
        Parameters of (27): 0 < nu < 1, eps > 0 (settling time proportional to eps). The
        default 0.02 keeps a robot sampled at 0.5 ms within ~2e-5 rad of the path.
    kp, kv : float
        Gains of (52), 1/s^2 and 1/s.
    sdot0 : float, optional
        Initial s_dot; by default eq. (31), the least-squares fit of the measured rates.
    singular_tol : float
        Guard of §III.C: when |N(q) dq_r/ds| falls below this (kg m^2), the denominator of
        (30) is held at +-singular_tol, so s_ddot stays bounded (the step is then not exact).
    at_impact : {"continue", "project"}
        Keep s_dot across the impact (eq. (22) makes it continuous on the path), or reset it
        by (31) from the post-impact rates (useful when the model is wrong, §VI.B).

    Notes
    -----
    Eq. (30) in the engine's angles: with theta_ddot = theta_r' s_ddot + v_theta (28), the
    five equations D theta_ddot + h = B tau have the unknowns (s_ddot, tau); the row w^T
    (w the rigid rotation, w^T B = 0) gives s_ddot = -w^T (D v + h) / (w^T D theta_r'), and
    the other four tau, which is (30) (w^T D theta_r' = N(q_c) dq_r/ds).
    """

    n_inputs = 4
    internal_names = ("s", "sdot", "sddot")

    def __init__(self, estimate, path, *, law="finite-time", nu=0.9, eps=0.02, kp=400.0, kv=40.0,
                 sdot0=None, singular_tol=1.0, at_impact="continue"):  # fmt: skip
        check.model_like("TimeScaling's estimate", estimate)
        if estimate.n_links != 5 or estimate.n_inputs != 4:
            raise ValueError(f"estimate must be a 5-link biped with 4 actuators, got {estimate.name!r}")
        if law not in ("finite-time", "computed-torque"):
            raise ValueError(f"law must be 'finite-time' or 'computed-torque', got {law!r}")
        if not 0.0 < float(nu) < 1.0:
            raise ValueError(f"nu must be in (0, 1), got {nu!r}")
        if at_impact not in ("continue", "project"):
            raise ValueError(f"at_impact must be 'continue' or 'project', got {at_impact!r}")
        for name in ("q", "dq", "ddq"):  # else the first sample's AttributeError, inside the run
            if not callable(getattr(path, name, None)):
                raise ValueError(f"path must be a joint path q_r(s) with q, dq and ddq (a PolynomialPath: "
                                 f"the gait plan's path), got {type(path).__name__} {path!r}")  # fmt: skip
        self.estimate = estimate
        self.path = path
        self.law = law
        self.nu = float(nu)
        self.eps = check.positive("eps", eps)
        self.kp = check.positive("kp", kp)
        self.kv = check.positive("kv", kv)
        self.sdot0 = None if sdot0 is None else check.positive("sdot0", sdot0)
        self.singular_tol = check.positive("singular_tol", singular_tol)
        self.at_impact = at_impact
        self._eng = estimate.engine
        B = self._eng.input_matrix
        if np.max(np.abs(_ROTATION @ B)) > 1e-12:  # pragma: no cover - model layout changed
            raise ValueError("the rigid rotation is not in the input matrix's left null space")
        self._B_pinv = np.linalg.pinv(B)
        self.singular_hits = 0
        self._reset_state()

    def _reset_state(self):
        self.s, self.sdot, self.sddot = 0.0, math.nan, 0.0
        self._t_last = None
        self.singular_hits = 0

    def reset(self, model_info) -> None:
        self._reset_state()

    # -- s(t): the controller's own integrator ---------------------------------------------------
    def _advance(self, t):
        """Carry (s, s_dot) to time t under the held s_ddot (exact for a constant input)."""
        if self._t_last is not None:
            dt = t - self._t_last
            if dt > 0:
                self.s += self.sdot * dt + 0.5 * self.sddot * dt * dt
                self.sdot += self.sddot * dt
        self._t_last = t

    def _project(self, dq, s):
        """Eq. (31): s_dot minimising |q_dot - dq_r/ds s_dot|^2."""
        slope = self.path.dq(s)
        return float(dq @ slope / (slope @ slope))

    def on_impact(self, m: Measurement) -> None:
        self._advance(m.t)
        self.s -= 1.0
        if self.at_impact == "project":
            self.sdot = self._project(Q_FROM_THETA @ m.dtheta, self.s)

    # -- the law ----------------------------------------------------------------------------------
    def feedback(self, e, de):
        """The closed-loop correction added to q_ddot_d: psi/eps^2 (26) or Kv e_dot + Kp e (52)."""
        if self.law == "finite-time":
            return finite_time_feedback(e, de, self.nu, self.eps) / self.eps**2
        return self.kv * de + self.kp * e

    def compute(self, m: Measurement) -> np.ndarray:
        q = Q_FROM_THETA @ m.theta
        dq = Q_FROM_THETA @ m.dtheta
        if math.isnan(self.sdot):
            self.s = 0.0
            self.sdot = self.sdot0 if self.sdot0 is not None else self._project(dq, 0.0)
            self._t_last = m.t
        else:
            self._advance(m.t)
        s, sdot = self.s, self.sdot
        c = self.path.coefficients
        powers = s ** np.arange(5)
        qr = c @ powers
        dqr = c[:, 1:] @ (np.arange(1, 5) * powers[:4])
        ddqr = c[:, 2:] @ (np.array([2.0, 6.0, 12.0]) * powers[:3])
        e = qr - q  # eq. (25)
        de = dqr * sdot - dq
        v = ddqr * sdot * sdot + self.feedback(e, de)  # eq. (28)
        th, dth = m.theta, m.dtheta
        D = self._eng.mass_matrix(th, m.stance)
        h = self._eng.bias(th, dth, m.stance)
        v_th = THETA_FROM_Q @ v
        slope_th = THETA_FROM_Q @ dqr
        Dv_h = D @ v_th + h
        den = float(_ROTATION @ D @ slope_th)  # N(q_c) dq_r/ds, eq. (30)
        if abs(den) < self.singular_tol:
            self.singular_hits += 1
            den = math.copysign(self.singular_tol, den if den != 0 else 1.0)
        self.sddot = -float(_ROTATION @ Dv_h) / den  # first line of (30)
        self._ref = (qr, dqr * sdot, e)
        return self._B_pinv @ (D @ (slope_th * self.sddot) + Dv_h)  # second line of (30)

    def reference(self, m: Measurement):
        """(q_r, dq_r/ds s_dot, e) in the paper's q1..q4 (the actuated joints)."""
        qr, dqr, e = self._ref
        return qr[:4], dqr[:4], e[:4]

    def state(self) -> np.ndarray:
        return np.array([self.s, self.sdot, self.sddot])
