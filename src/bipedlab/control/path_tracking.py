"""Path tracking of all five angles for any 5-link biped: Chevallereau, Formal'sky & Djoudi (2004) §III.B.

The generalisation of :class:`~bipedlab.control.time_scaling.TimeScaling` (RABBIT's quartic path in
its relative angles) to a path given per step in the engine's own absolute angles, q_r(s) =
theta_r(s) of the five links (a :class:`~bipedlab.gaits.stair_path.SteppedPath`), s in [0, 1] a step
and the touchdown posture at s = 1 (Chevallereau et al. 2004, eq. (21)-(24)). The joints follow
theta_r(s(t)); the path parameter's acceleration s_ddot is the fifth input, chosen so that the
unactuated row holds (eq. (28)-(30)); s restarts at each impact (s -> s - 1), and s_dot is set by the
least-squares projection (31) of the post-impact rates on the next path's slope (the model may be
wrong, §VI.B), or kept.

The feedback on the path error e = theta_r(s) - theta (25) is one of: the finite-time law (27) of
Bhat & Bernstein, computed torque (52), or a sliding-mode feedback on Tzafestas et al.'s (1996)
surface sigma = e_dot + lambda e with a boundary layer Phi (their eq. (42)): lambda e_dot + k
sat(sigma / Phi).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _validation as check
from .base import AbstractController, Measurement
from .time_scaling import finite_time_feedback

__all__ = ["PathTracking", "unactuated_row"]

LAWS = ("finite-time", "computed-torque", "sliding-mode")


def unactuated_row(input_matrix) -> np.ndarray:
    """w with w^T B = 0, w[0] = 1: the row of D theta_ddot + h = B tau that no torque enters.

    For a 5-link biped with 4 joint torques the left null space of B is one-dimensional; on the
    engine's absolute angles it is the rigid rotation about the stance foot (w^T (D theta_ddot + h)
    = 0 is the angular momentum balance about the foot, Chevallereau eq. (10)).
    """
    B = np.asarray(input_matrix, float)
    u, sv, _ = np.linalg.svd(B)
    if B.shape[1] != B.shape[0] - 1 or sv[-1] < 1e-9 * sv[0]:
        raise ValueError(f"the input matrix must have one unactuated direction, got shape {B.shape}")
    w = u[:, -1]
    return w / w[0]


class PathTracking(AbstractController):
    """Path tracking of theta_r(s) with s_ddot from the unactuated row (Chevallereau et al. 2004, eq. (30)).

    Parameters
    ----------
    estimate : BipedModel
        The controller's model (the plant itself for the exact case, the nominal model for §VI.B).
    path : SteppedPath
        ``path.step(k)`` is step k's path: ``q(s)``, ``dq(s)``, ``ddq(s)`` of the five angles.
    law : {"finite-time", "computed-torque", "sliding-mode"}
        The feedback added to q_ddot_d (module docstring): psi / eps^2 (27), Kv e_dot + Kp e (52), or
        lam e_dot + k sat((e_dot + lam e) / phi).
    nu, eps : float
        Parameters of (27).
    kp, kv : float
        Gains of (52) (1/s^2, 1/s).
    lam, phi, k : float
        The sliding surface's lambda (1/s), the boundary layer (rad/s) and the switching amplitude
        (rad/s^2); ``k`` defaults to lam * phi, so that inside the layer the feedback is computed
        torque with a double pole at -lam.
    at_impact : {"project", "continue"}
        s_dot after the impact: eq. (31) from the post-impact rates, or kept.
    singular_tol : float
        Guard of §III.C on |w^T D theta_r'| (kg m^2).
    """

    n_inputs = 4
    internal_names = ("s", "sdot", "sddot")

    def __init__(self, estimate, path, *, law="computed-torque", nu=0.9, eps=0.02, kp=22500.0, kv=300.0,
                 lam=150.0, phi=1.0, k=None, at_impact="project", singular_tol=1e-3):  # fmt: skip
        if estimate.n_links != 5 or estimate.n_inputs != 4:
            raise ValueError(f"estimate must be a 5-link biped with 4 actuators, got {estimate.name!r}")
        if law not in LAWS:
            raise ValueError(f"law must be one of {', '.join(map(repr, LAWS))}, got {law!r}")
        if not 0.0 < float(nu) < 1.0:
            raise ValueError(f"nu must be in (0, 1), got {nu!r}")
        if at_impact not in ("continue", "project"):
            raise ValueError(f"at_impact must be 'continue' or 'project', got {at_impact!r}")
        for name in ("q", "dq", "ddq"):
            if not callable(getattr(path.step(0), name, None)):
                raise ValueError(f"path.step(k) must have {name}(s), got {type(path.step(0)).__name__}")
        self.estimate, self.path, self.law, self.at_impact = estimate, path, law, at_impact
        self.nu = float(nu)
        self.eps = check.positive("eps", eps)
        self.kp = check.positive("kp", kp)
        self.kv = check.positive("kv", kv)
        self.lam = check.positive("lam", lam)
        self.phi = check.positive("phi", phi)
        self.k = self.lam * self.phi if k is None else check.positive("k", k)
        self.singular_tol = check.positive("singular_tol", singular_tol)
        self._eng = estimate.engine
        B = np.asarray(self._eng.input_matrix, float)
        self._w = unactuated_row(B)
        self._B_pinv = np.linalg.pinv(B)
        self._BT = B.T  # actuated joint coordinates: q_j = B^T theta (virtual work)
        self._reset_state()

    def _reset_state(self):
        self.s, self.sdot, self.sddot = 0.0, math.nan, 0.0
        self.k_step = 0
        self._t_last = None
        self.singular_hits = 0
        self._ref = None

    def reset(self, model_info) -> None:
        self._reset_state()

    def _advance(self, t):
        """Carry (s, s_dot) to time t under the held s_ddot (exact for a constant input)."""
        if self._t_last is not None:
            dt = t - self._t_last
            if dt > 0:
                self.s += self.sdot * dt + 0.5 * self.sddot * dt * dt
                self.sdot += self.sddot * dt
        self._t_last = t

    def project(self, dtheta, s, k=None) -> float:
        """Eq. (31): the s_dot minimising |theta_dot - theta_r'(s) s_dot|^2 on step k's path."""
        slope = self.path.step(self.k_step if k is None else k).dq(s)
        return float(np.asarray(dtheta) @ slope / (slope @ slope))

    def on_impact(self, m: Measurement) -> None:
        self._advance(m.t)
        self.s -= 1.0
        self.k_step += 1
        if self.at_impact == "project":
            self.sdot = self.project(m.dtheta, self.s)

    def feedback(self, e, de):
        """The correction added to q_ddot_d (rad/s^2, per angle)."""
        if self.law == "finite-time":
            return finite_time_feedback(e, de, self.nu, self.eps) / self.eps**2
        if self.law == "computed-torque":
            return self.kv * de + self.kp * e
        sigma = de + self.lam * e  # Tzafestas et al. 1996, eq. (42)'s surface
        return self.lam * de + self.k * np.clip(sigma / self.phi, -1.0, 1.0)

    def solve(self, theta, dtheta, stance, s, sdot):
        """(tau, s_ddot, (theta_r, theta_r' s_dot, e)) of Chevallereau et al. 2004, eq. (28)-(30), at a state
        and a path point."""
        p = self.path.step(self.k_step)
        qr, dqr, ddqr = p.q(s), p.dq(s), p.ddq(s)
        e = qr - theta  # eq. (25)
        de = dqr * sdot - dtheta
        v = ddqr * sdot * sdot + self.feedback(e, de)  # eq. (28) without the s_ddot term
        D = self._eng.mass_matrix(theta, stance)
        h = self._eng.bias(theta, dtheta, stance)
        Dv_h = D @ v + h
        den = float(self._w @ D @ dqr)  # N(q) dq_r/ds, eq. (30)
        if abs(den) < self.singular_tol:
            self.singular_hits += 1
            den = math.copysign(self.singular_tol, den if den != 0 else 1.0)
        sddot = -float(self._w @ Dv_h) / den  # first line of (30): the unactuated row
        tau = self._B_pinv @ (D @ (dqr * sddot) + Dv_h)  # the other four
        return tau, sddot, (qr, dqr * sdot, e)

    def compute(self, m: Measurement) -> np.ndarray:
        if math.isnan(self.sdot):
            self.s = 0.0
            self.sdot = self.project(m.dtheta, 0.0)
            self._t_last = m.t
        else:
            self._advance(m.t)
        tau, self.sddot, self._ref = self.solve(m.theta, m.dtheta, m.stance, self.s, self.sdot)
        return tau

    def reference(self, m: Measurement):
        """(q_d, dq_d, e) of the actuated joints q_j = B^T theta."""
        qr, dqr, e = self._ref
        return self._BT @ qr, self._BT @ dqr, self._BT @ e

    def state(self) -> np.ndarray:
        return np.array([self.s, self.sdot, self.sddot])
