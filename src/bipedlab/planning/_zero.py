"""The zero dynamics of an exactly tracked step, compiled (the planner's inner loop).

With the outputs z = z_d(t) imposed, the free coordinate x = theta1 obeys the unactuated row
w' (D theta'' + h + G) = 0 of the single-support dynamics, theta'' = R^-1 [x''; z_d''] (the
1-DOF reduction of Chevallereau et al. 2004, §III; the same integration as
``gaits.tzafestas._stance_fall``, here compiled and recording the motion for the planner's
constraint checks).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..dynamics import kernels as K
from ..gaits.reference import reference_eval

#: Outcomes of :func:`zero_dynamics`.
TOUCHDOWN, STOPPED, EARLY, NO_TOUCHDOWN = 0, 1, 2, 3
#: Record columns: t, theta (5), dtheta (5), reaction (2), swing foot position (2), velocity (2).
REC_T, REC_TH, REC_DTH, REC_R, REC_FOOT, REC_VEL = 0, 1, 6, 11, 13, 15
REC_WIDTH = 17


@njit(cache=True, nogil=True)
def _accel(P, rp, Rinv, w, t, x, dx, th, dth, ddth, s, c, D, b, q, dq, ddq):
    n = th.size
    reference_eval(rp, t, 0, q, dq, ddq)
    for i in range(n):
        a = Rinv[i, 0] * x
        v = Rinv[i, 0] * dx
        for j in range(1, n):
            a += Rinv[i, j] * q[j - 1]
            v += Rinv[i, j] * dq[j - 1]
        th[i] = a
        dth[i] = v
    K.trig_into(th, s, c)
    K.mass_matrix_into(P, s, c, D)
    K.bias_into(P, s, c, dth, b)
    # theta'' = Rinv[:, 0] x'' + Rinv[:, 1:] ddq: the unactuated row fixes x''.
    num = 0.0
    den = 0.0
    for i in range(n):
        part = 0.0
        for j in range(1, n):
            part += Rinv[i, j] * ddq[j - 1]
        ddth[i] = part
    for r in range(n):
        rest = b[r]
        col = 0.0
        for i in range(n):
            rest += D[r, i] * ddth[i]
            col += D[r, i] * Rinv[i, 0]
        num += w[r] * rest
        den += w[r] * col
    ddx = -num / den
    for i in range(n):
        ddth[i] += Rinv[i, 0] * ddx
    return ddx


@njit(cache=True, nogil=True)
def _record(P, rec, k, t, th, dth, ddth, s, c, R):
    rec[k, REC_T] = t
    n = th.size
    for i in range(n):
        rec[k, REC_TH + i] = th[i]
        rec[k, REC_DTH + i] = dth[i]
    K.trig_into(th, s, c)
    K.ground_reaction_into(P, s, c, dth, ddth, R)
    rec[k, REC_R] = R[0]
    rec[k, REC_R + 1] = R[1]
    pos, vel = K.swing_foot(P, th, dth)
    rec[k, REC_FOOT] = pos[0]
    rec[k, REC_FOOT + 1] = pos[1]
    rec[k, REC_VEL] = vel[0]
    rec[k, REC_VEL + 1] = vel[1]


@njit(cache=True, nogil=True)
def zero_dynamics(P, rp, Rinv, w, x0, dx0, x_td, t_hold, t_max, h, rec):
    """Integrate x'' of the exactly tracked reference ``rp`` (RK4, step h) from (x0, dx0) until
    x reaches ``x_td`` at or after ``t_hold`` (the outputs held: the designed touchdown).

    Returns (outcome, touchdown time, x' there, rows recorded); ``rec`` gets one row per step
    (see REC_*). Outcomes: TOUCHDOWN; STOPPED (x' <= 0 first); EARLY (x reached x_td before
    the hold); NO_TOUCHDOWN (t_max, or the record full).
    """
    n = Rinv.shape[0]
    nz = n - 1
    th = np.empty(n)
    dth = np.empty(n)
    ddth = np.empty(n)
    s = np.empty(n)
    c = np.empty(n)
    D = np.empty((n, n))
    b = np.empty(n)
    q = np.empty(nz)
    dq = np.empty(nz)
    ddq = np.empty(nz)
    R = np.empty(2)
    t = 0.0
    x = x0
    dx = dx0
    _accel(P, rp, Rinv, w, t, x, dx, th, dth, ddth, s, c, D, b, q, dq, ddq)
    _record(P, rec, 0, t, th, dth, ddth, s, c, R)
    k = 1
    cap = rec.shape[0]
    while t < t_max and k < cap:
        a1 = _accel(P, rp, Rinv, w, t, x, dx, th, dth, ddth, s, c, D, b, q, dq, ddq)
        v2 = dx + 0.5 * h * a1
        a2 = _accel(P, rp, Rinv, w, t + 0.5 * h, x + 0.5 * h * dx, v2, th, dth, ddth, s, c, D, b, q, dq, ddq)
        v3 = dx + 0.5 * h * a2
        a3 = _accel(P, rp, Rinv, w, t + 0.5 * h, x + 0.5 * h * v2, v3, th, dth, ddth, s, c, D, b, q, dq, ddq)
        v4 = dx + h * a3
        a4 = _accel(P, rp, Rinv, w, t + h, x + h * v3, v4, th, dth, ddth, s, c, D, b, q, dq, ddq)
        xn = x + h / 6.0 * (dx + 2.0 * v2 + 2.0 * v3 + v4)
        dxn = dx + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        if xn >= x_td:
            if t + h < t_hold:
                return EARLY, t + h, dxn, k
            # Touchdown inside this step: x is monotone here, so a few secant refinements of
            # the step length land on x_td (the remainder is below 1e-12 rad).
            k0, f0, k1, f1 = 0.0, x - x_td, h, xn - x_td
            dk = dxn
            for _ in range(30):
                kk = k1 - f1 * (k1 - k0) / (f1 - f0)
                b1 = a1
                u2 = dx + 0.5 * kk * b1
                b2 = _accel(P, rp, Rinv, w, t + 0.5 * kk, x + 0.5 * kk * dx, u2, th, dth, ddth, s, c, D, b,
                            q, dq, ddq)  # fmt: skip
                u3 = dx + 0.5 * kk * b2
                b3 = _accel(P, rp, Rinv, w, t + 0.5 * kk, x + 0.5 * kk * u2, u3, th, dth, ddth, s, c, D, b,
                            q, dq, ddq)  # fmt: skip
                u4 = dx + kk * b3
                b4 = _accel(P, rp, Rinv, w, t + kk, x + kk * u3, u4, th, dth, ddth, s, c, D, b, q, dq, ddq)
                xk = x + kk / 6.0 * (dx + 2.0 * u2 + 2.0 * u3 + u4)
                dk = dx + kk / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                k0, f0, k1, f1 = k1, f1, kk, xk - x_td
                if abs(f1) < 1e-13:
                    break
            _accel(P, rp, Rinv, w, t + k1, x_td, dk, th, dth, ddth, s, c, D, b, q, dq, ddq)
            _record(P, rec, k, t + k1, th, dth, ddth, s, c, R)
            return TOUCHDOWN, t + k1, dk, k + 1
        # Before the hold the reference may stop the stance leg for a moment (the knee's push
        # restarts it); held, the biped is a rigid pendulum that never restarts.
        if dxn <= 0.0 and (t + h >= t_hold or xn < x0 - 0.5):
            return STOPPED, t + h, dxn, k
        t += h
        x = xn
        dx = dxn
        _accel(P, rp, Rinv, w, t, x, dx, th, dth, ddth, s, c, D, b, q, dq, ddq)
        _record(P, rec, k, t, th, dth, ddth, s, c, R)
        k += 1
    return NO_TOUCHDOWN, t, dx, k
