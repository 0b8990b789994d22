"""Tzafestas's walking and stair-climbing references (000_9bdf4c9d576ef264.txt §4.1, §4.3).

The paper's reference figures (Fig. 6-8, 20-23) are not in the text; these references are
designed from the properties it states, with piecewise quintics (C² at every knot):

* the tracked outputs are z = [q1, theta3, q3, q4] (eq. (59): q_r2 = theta2 keeps the torso
  vertical, so the stance hip's output is the torso angle theta3, reference 0; see
  :func:`bipedlab.control.computed_torque.torso_vertical_outputs`);
* the same reference is fed at every step (§4.1 (ii)); a distinct starting step from the
  upright posture (Fig. 8);
* before touchdown q_r1, q_r3, q_r4 are held at q_rs1 = 0, q_rs3 = q_h, q_rs4 = q_k (§4.1
  (iii)), so that the touchdown posture, and with it the stride, is the same at every step
  (eq. (60)-(61), :func:`touchdown_posture`);
* the swing hip is brought forward fast (§4.1 (iv)): a quintic over ``swing_fraction`` of
  the step time;
* each step starts from the posture the impact map leaves: the new stance knee bent at q_k
  (it straightens to q_rs1 = 0, which raises the hip and pushes the body forward), the new
  swing leg straight at q3 = -q_rs2 (it flexes its knee to ``knee_lift`` at mid-swing to
  clear the ground);
* and, on flat ground, at the post-impact *rates* of its own periodic touchdown
  (:func:`walking_cycle`: the fixed point of the exactly tracked step's zero dynamics and the
  nominal impact map, cf. Chevallereau eq. (22)), with the start accelerations that keep the
  ground reaction static; the starting step's push is chosen so that it lands on that cycle.

Stairs (§4.3): a touchdown posture with the swing foot ``rise`` above the stance foot and a
stride equal to the tread; a larger q_h for clearance; and q_r3 decreasing just before
contact (§4.3 (iii)), so that the foot arrives moving down and back. The rise is built into
the reference from the known stair geometry (see :func:`stair_gait`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import _validation as check
from .reference import PiecewisePolynomial, StepReference

__all__ = [
    "touchdown_posture", "stair_posture", "walking_gait", "walking_cycle", "WalkingCycle", "stair_gait",
    "plot_reference",
]

#: Names of the outputs z = R_out theta that the references drive (torso-vertical outputs).
OUTPUT_NAMES = ("q1 stance knee", "theta3 torso", "q3 swing hip", "q4 swing knee")


def _fraction(field, value):
    x = check.positive(field, value)
    if x >= 1.0:
        raise ValueError(f"{field} must be in (0, 1), got {value!r}")
    return x


def _lengths(model):
    """(l1, l2, l4, l5): stance shank, stance thigh, swing thigh, swing shank (Table I, II)."""
    if model.n_links != 5:
        raise ValueError(f"Tzafestas gaits are for 5-link bipeds; {model.name!r} has {model.n_links} links")
    (shank, thigh), (shank_b, thigh_b) = model.legs
    return shank.length, thigh.length, thigh_b.length, shank_b.length


def touchdown_posture(model, q_h=0.52, q_k=0.52, rise=0.0):
    """The posture at touchdown and the stride, Tzafestas eq. (60)-(61) generalised.

    With the stance knee straight (q_rs1 = 0), the torso vertical, the swing hip at
    q3 = theta4 = q_h and the swing knee at q4 = q_k (theta5 = q_h - q_k), the swing foot is
    ``rise`` above the stance foot when the stance leg leans forward by phi with

        (l1 + l2) cos(phi) = l4 cos(q_h) + l5 cos(q_h - q_k) + rise,
        stride = (l1 + l2) sin(phi) + l4 sin(q_h) + l5 sin(q_h - q_k).

    For q_k = q_h and rise = 0 (the paper's example) these are eq. (60)-(61) with
    phi = q_rs2. The paper writes q_rs2 for phi, the stance leg's angle from the vertical;
    with the torso vertical (theta3 = 0) it equals the stance hip's q2 = theta2 - theta3,
    which is why eq. (59) and (60) share the name.

    Returns
    -------
    theta : ndarray (5,)
        Absolute angles [phi, phi, 0, q_h, q_h - q_k] at touchdown.
    stride : float
        Horizontal distance from the stance foot to the swing foot (m).

    Examples
    --------
    >>> from bipedlab import models
    >>> th, stride = touchdown_posture(models.get("tzafestas-small"))
    >>> round(float(th[0]), 4), round(stride, 4)
    (0.3567, 0.3715)
    """
    l1, l2, l4, l5 = _lengths(model)
    qh = check.finite("q_h", q_h)
    qk = check.finite("q_k", q_k)
    h = check.finite("rise", rise)
    c = (l4 * math.cos(qh) + l5 * math.cos(qh - qk) + h) / (l1 + l2)
    if not 0.0 < c < 1.0:
        raise ValueError(
            f"no touchdown posture for q_h = {qh}, q_k = {qk}, rise = {h}: the swing foot cannot "
            f"reach the stance foot's level + rise with a straight stance leg (cos phi = {c:.4g})"
        )
    phi = math.acos(c)
    stride = (l1 + l2) * math.sin(phi) + l4 * math.sin(qh) + l5 * math.sin(qh - qk)
    return np.array([phi, phi, 0.0, qh, qh - qk]), stride


class _Ramp:
    """z(t) going from z0 at t0 to z1 at t1 along 10s³ - 15s⁴ + 6s⁵, constant outside.

    The quintic starts and ends at rest (zero rate and acceleration): C² everywhere.
    """

    def __init__(self, z0, z1, t0, t1):
        self.z0, self.z1, self.t0, self.t1 = z0, z1, t0, t1

    def breaks(self):
        return (self.t0, self.t1)

    def __call__(self, t):
        span = self.t1 - self.t0
        s = min(max((t - self.t0) / span, 0.0), 1.0)
        d = self.z1 - self.z0
        v = s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
        dv = 30.0 * s * s * (1.0 - s) ** 2 / span
        ddv = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / span**2
        return self.z0 + d * v, d * dv, d * ddv


class _Chain:
    """Ramps one after the other: the sum of each ramp's change, from a starting value."""

    def __init__(self, z0, *ramps):
        self.z0, self.ramps = z0, ramps

    def breaks(self):
        return tuple(t for r in self.ramps for t in r.breaks())

    def __call__(self, t):
        out = np.array([self.z0, 0.0, 0.0])
        for r in self.ramps:
            out += np.array(r(t)) - (r.z0, 0.0, 0.0)
        return tuple(out)


def _table(signals, extra_breaks=()) -> PiecewisePolynomial:
    """The signals as one quintic Hermite table, knots at every break of every signal.

    Each signal is a quintic between consecutive knots of the union, so the Hermite fit
    through its (value, rate, acceleration) at the knots reproduces it exactly.
    """
    knots = sorted({0.0, *extra_breaks, *(t for s in signals for t in s.breaks())})
    data = np.array([[s(t) for t in knots] for s in signals], dtype=float)  # (outputs, knots, 3)
    return PiecewisePolynomial.hermite(knots, data[:, :, 0].T, data[:, :, 1].T, data[:, :, 2].T)


def _step_table(start, touchdown, t_swing, t_knee, knee_lift, dip=None, lift_at=0.5):
    """One step's reference of z = [q1, theta3, q3, q4].

    ``start``: (q1, q3, q4) the step begins from; ``touchdown``: (0, q_h, q_k). The stance
    knee straightens over [0, t_knee]; the swing hip goes forward over [0, t_swing]; the
    swing knee flexes to ``knee_lift`` by ``lift_at * t_swing`` and extends to q_k by
    t_swing; all are then held (§4.1 (iii)).

    ``dip`` = (t_d0, t_d1, delta), for stairs (§4.3 (iii)): the swing hip goes forward to
    q_h + delta instead, the knee stays at ``knee_lift`` (the foot high above the next
    tread), and over [t_d0, t_d1] the hip falls back to q_h while the knee extends to q_k:
    the foot comes down onto the tread moving down and back.
    """
    q1a, q3a, q4a = start
    q1b, q3b, q4b = touchdown
    tm = lift_at * t_swing
    q1 = _Ramp(q1a, q1b, 0.0, t_knee)
    torso = _Ramp(0.0, 0.0, 0.0, t_swing)
    if dip is None:
        q3 = _Ramp(q3a, q3b, 0.0, t_swing)
        q4 = _Chain(q4a, _Ramp(q4a, knee_lift, 0.0, tm), _Ramp(knee_lift, q4b, tm, t_swing))
    else:
        t_d0, t_d1, delta = dip
        q3 = _Chain(q3a, _Ramp(q3a, q3b + delta, 0.0, t_swing), _Ramp(q3b + delta, q3b, t_d0, t_d1))
        q4 = _Chain(q4a, _Ramp(q4a, knee_lift, 0.0, tm), _Ramp(knee_lift, q4b, t_d0, t_d1))
    return _table([q1, torso, q3, q4])


class _Launch:
    """z(t) leaving z0 at t0 with rate v0 (at zero acceleration) and arriving at rest at z1 at t1.

    p(s) = z0 + (z1 - z0) S(s) + v0 (t1 - t0) H(s), s = (t - t0) / (t1 - t0), with the
    quintic Hermite bases S = 10s³ - 15s⁴ + 6s⁵ (value 0 -> 1, rest to rest) and
    H = s - 6s³ + 8s⁴ - 3s⁵ (H(0) = 0, H'(0) = 1, H''(0) = 0, H = H' = H'' = 0 at s = 1).
    Constant z1 after t1; for v0 = 0 it is :class:`_Ramp`.
    """

    def __init__(self, z0, z1, t0, t1, v0=0.0, a0=0.0):
        self.z0, self.z1, self.t0, self.t1, self.v0, self.a0 = z0, z1, t0, t1, v0, a0

    def breaks(self):
        return (self.t0, self.t1)

    def __call__(self, t):
        h = self.t1 - self.t0
        s = min(max((t - self.t0) / h, 0.0), 1.0)
        d = self.z1 - self.z0
        s2, s3 = s * s, s**3
        S = s3 * (10.0 - 15.0 * s + 6.0 * s2)
        dS = 30.0 * s2 * (1.0 - s) ** 2
        ddS = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
        H = s - 6.0 * s3 + 8.0 * s3 * s - 3.0 * s3 * s2
        dH = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s3 * s
        ddH = -36.0 * s + 96.0 * s2 - 60.0 * s3
        # A = s²(1 - s)³ / 2: A''(0) = 1, all else zero at both ends (the start acceleration).
        A = 0.5 * s2 * (1.0 - s) ** 3
        dA = s * (1.0 - s) ** 2 * (1.0 - 2.5 * s)
        ddA = (1.0 - s) * (1.0 - 8.0 * s + 10.0 * s2)
        if s >= 1.0:
            dH = ddH = dA = ddA = 0.0
        return (
            self.z0 + d * S + self.v0 * h * H + self.a0 * h * h * A,
            d * dS / h + self.v0 * dH + self.a0 * h * dA,
            d * ddS / h**2 + self.v0 * ddH / h + self.a0 * ddA,
        )


def _launched_step_table(start, rates, touchdown, t_swing, t_knee, knee_lift, lift_at, accels=(0.0,) * 4):
    """The steady walking step of z = [q1, theta3, q3, q4] leaving ``start`` at ``rates``.

    As the flat-ground ``_step_table``, but each output's first quintic starts at the
    post-impact rate (``rates`` = dz(0+)) instead of at rest: the stance knee straightens from
    q_k over [0, t_knee], the torso returns to 0 over [0, t_swing] (the impact makes it
    rotate), the swing hip goes from -phi to q_h over [0, t_swing], the swing knee flexes to
    ``knee_lift`` by ``lift_at * t_swing`` and extends to q_k by t_swing; then all are held.
    """
    (q1a, q3a, q4a), (v1, v2, v3, v4), (a1, a2, a3, a4) = start, rates, accels
    q1b, q3b, q4b = touchdown
    tm = lift_at * t_swing
    q1 = _Launch(q1a, q1b, 0.0, t_knee, v1, a1)
    torso = _Launch(0.0, 0.0, 0.0, t_swing, v2, a2)
    q3 = _Launch(q3a, q3b, 0.0, t_swing, v3, a3)
    q4 = _Chain(q4a, _Launch(q4a, knee_lift, 0.0, tm, v4, a4), _Launch(knee_lift, q4b, tm, t_swing))
    return _table([q1, torso, q3, q4])


@dataclass(frozen=True)
class WalkingCycle:
    """The periodic step of the exactly tracked reference on the nominal model.

    Attributes
    ----------
    theta_minus, dtheta_minus : ndarray (5,)
        State just before touchdown: the held posture of eq. (60)-(61), every output at rest
        (§4.1 (iii)), the whole biped rotating rigidly about the stance foot at ``omega``.
    theta_plus, dtheta_plus : ndarray (5,)
        The same state after the impact map (eq. (18)-(20)) and the relabelling.
    omega : float
        Stance-leg rate theta1' before touchdown (rad/s), the fixed point.
    start_rates : ndarray (4,)
        dz(0+) = R_out dtheta_plus over the tracked outputs: the steady reference's start rates.
    start_accels : ndarray (4,)
        The reference's start accelerations: the least-norm ones that make the ground reaction
        static (0, M g) at the post-impact state (see ``_static_reaction_accels``).
    step_time : float
        Time from the impact to the next touchdown along the cycle (s).
    """

    theta_minus: np.ndarray
    dtheta_minus: np.ndarray
    theta_plus: np.ndarray
    dtheta_plus: np.ndarray
    omega: float
    start_rates: np.ndarray
    start_accels: np.ndarray
    step_time: float


def _unactuated_row(model):
    """w with w' E = 0: the generalised-force direction the joint torques cannot reach (ankle)."""
    E = model.input_matrix
    _, _, vt = np.linalg.svd(E.T)
    return vt[-1]


def _free_accel(model, R, theta, dtheta, ddz):
    """theta'' for the outputs' accelerations ``ddz``, the free one from the unactuated row."""
    Rinv = np.linalg.inv(R)
    w = _unactuated_row(model)
    D = model.mass_matrix(theta)
    rest = D @ (Rinv[:, 1:] @ ddz) + model.bias(theta, dtheta)
    ddx = -(w @ rest) / (w @ (D @ Rinv[:, 0]))
    return Rinv @ np.concatenate(([ddx], ddz))


def _static_reaction_accels(model, R, theta, dtheta):
    """The least-norm output accelerations at (theta, dtheta) that make the ground reaction
    (0, M g), its static value (zero centre-of-mass acceleration).

    The reaction is affine in the outputs' accelerations (Chevallereau eq. (11)-(14), with the
    free coordinate's acceleration from the unactuated row), so two linear conditions on four
    accelerations: right after the impact the post-impact rates alone would need a negative
    normal force (the shank's centripetal term exceeds g), which the reference must not ask.
    """
    eng = model.engine
    n = R.shape[0] - 1
    f0 = eng.ground_reaction(theta, dtheta, ddtheta=_free_accel(model, R, theta, dtheta, np.zeros(n)))
    J = np.empty((2, n))
    for k in range(n):
        ddth = _free_accel(model, R, theta, dtheta, np.eye(n)[k])
        J[:, k] = eng.ground_reaction(theta, dtheta, ddtheta=ddth) - f0
    target = np.array([0.0, model.total_mass * model.gravity])
    return np.linalg.lstsq(J, target - f0, rcond=None)[0]


def _stance_fall(model, table, R, x0, dx0, x_td, t_hold, t_max, h=1e-3, strict=True):
    """Integrate the zero dynamics of an exactly tracked table until theta1 reaches ``x_td``.

    With z = z_d(t) imposed, the free coordinate x = theta1 (R's row 0) obeys the unactuated
    row of D theta'' + h + G = E tau: w' (D theta'' + h + G) = 0 with
    theta'' = R^-1 [x''; z_d''] (Chevallereau's 1-DOF reduction, §3.3). RK4 with step ``h``;
    the touchdown instant is refined by a secant on the last step's length.

    Returns (time, dx) at touchdown. Raises ValueError when the stance leg stops before
    reaching x_td, or (``strict``) reaches it before every output is held (t < t_hold).
    """
    from ..gaits.reference import StepReference, reference_eval

    eng = model.engine
    K, P = eng.K, eng.packed(0)
    Rinv = np.linalg.inv(R)
    w = _unactuated_row(model)
    rp = StepReference((table,)).packed()
    nz = R.shape[0] - 1
    q, dq, ddq = np.empty(nz), np.empty(nz), np.empty(nz)
    n = R.shape[0]
    s, c, D, b = np.empty(n), np.empty(n), np.empty((n, n)), np.empty(n)
    col0 = Rinv[:, 0]

    def accel(t, x, dx):
        reference_eval(rp, t, 0, q, dq, ddq)
        th = Rinv @ np.concatenate(([x], q))
        dth = Rinv @ np.concatenate(([dx], dq))
        K.trig_into(th, s, c)
        K.mass_matrix_into(P, s, c, D)
        K.bias_into(P, s, c, dth, b)
        rest = D @ (Rinv[:, 1:] @ ddq) + b
        return -(w @ rest) / (w @ (D @ col0))

    def rk4(t, x, dx, k):
        a1 = accel(t, x, dx)
        v2 = dx + k / 2 * a1
        a2 = accel(t + k / 2, x + k / 2 * dx, v2)
        v3 = dx + k / 2 * a2
        a3 = accel(t + k / 2, x + k / 2 * v2, v3)
        v4 = dx + k * a3
        a4 = accel(t + k, x + k * v3, v4)
        return x + k / 6 * (dx + 2 * v2 + 2 * v3 + v4), dx + k / 6 * (a1 + 2 * a2 + 2 * a3 + a4)

    t, x, dx = 0.0, x0, dx0
    while t < t_max:
        xn, dxn = rk4(t, x, dx, h)
        if t + h < t_hold:
            # Before the hold the swing foot must stay above the ground once ahead of the stance foot.
            reference_eval(rp, t + h, 0, q, dq, ddq)
            foot = eng.swing_foot(Rinv @ np.concatenate(([xn], q)))
            if strict and foot[0] > 0.0 and foot[1] < 0.0:
                raise ValueError(
                    f"the swing foot reaches the ground at t = {t + h:.3f} s, before the reference holds "
                    f"the touchdown posture (t = {t_hold:.3f} s)"
                )
        elif xn >= x_td:
            k0, f0, k1, f1 = 0.0, x - x_td, h, xn - x_td
            dxk = dxn
            for _ in range(30):
                k = k1 - f1 * (k1 - k0) / (f1 - f0)
                xk, dxk = rk4(t, x, dx, k)
                k0, f0, k1, f1 = k1, f1, k, xk - x_td
                if abs(f1) < 1e-14:
                    break
            return t + k1, dxk
        elif dxn <= 0.0:
            raise ValueError(
                f"the stance leg stops at theta1 = {xn:.4f} rad before the touchdown angle {x_td:.4f}"
            )
        t, x, dx = t + h, xn, dxn
    raise ValueError(f"no touchdown within {t_max} s")


def walking_cycle(model, *, step_time=0.4, q_h=0.52, q_k=0.52, swing_fraction=0.75, knee_fraction=1.0,
                  knee_lift=None, lift_fraction=0.5, omega_guess=None, tol=1e-12):
    """The impact-consistent steady step: its start rates are those its own end produces.

    Before touchdown the outputs are held (§4.1 (iii)), so the pre-impact state is the
    posture of eq. (60)-(61) with dz = 0 and the stance leg rotating at omega: dtheta_minus =
    R^-1 [omega, 0, 0, 0, 0]. The nominal impact map (eq. (18)-(20)) and the relabelling give
    dtheta_plus, linear in omega, and the reference's start rates dz(0+) = (R dtheta_plus)[1:]
    (the ankle rate (R dtheta_plus)[0] is whatever the impact gives; it is not tracked). With
    that reference exactly tracked, the zero dynamics (:func:`_stance_fall`) carry the stance
    leg from theta_plus to the touchdown angle phi, where it arrives at a rate g(omega). The
    cycle is the fixed point omega = g(omega) (found by secant iteration); the same idea as
    Chevallereau's impact-compatible path, eq. (22).

    Parameters are those of :func:`walking_gait`; ``omega_guess`` starts the iteration.

    Returns
    -------
    WalkingCycle
    """
    from ..control.computed_torque import torso_vertical_outputs

    T = check.positive("step_time", step_time)
    qh = check.positive("q_h", q_h)
    qk = check.nonnegative("q_k", q_k)
    frac = check.positive("swing_fraction", swing_fraction)
    if frac > 1.0:
        raise ValueError(f"swing_fraction must be in (0, 1], got {swing_fraction!r}")
    tkn = check.positive("knee_fraction", knee_fraction) * T
    lift = qk + 0.4 if knee_lift is None else check.nonnegative("knee_lift", knee_lift)
    lf = _fraction("lift_fraction", lift_fraction)
    tsw = frac * T
    R = torso_vertical_outputs(model)
    Rinv = np.linalg.inv(R)
    theta_td, _ = touchdown_posture(model, qh, qk)
    x_td = float((R @ theta_td)[0])
    u_minus = Rinv[:, 0]  # dtheta_minus per unit omega
    th_plus, u_plus = model.relabel(theta_td, model.impact(theta_td, u_minus).dtheta)
    z_plus = (R @ th_plus)[1:]
    x_plus = float((R @ th_plus)[0])
    touch = (0.0, qh, qk)
    start = (z_plus[0], z_plus[2], z_plus[3])

    def table(omega):
        dth = omega * u_plus
        acc = _static_reaction_accels(model, R, th_plus, dth)
        return _launched_step_table(start, omega * (R @ u_plus)[1:], touch, tsw, tkn, lift, lf, acc)

    def g(omega, strict=False):
        return _stance_fall(model, table(omega), R, x_plus, omega * (R @ u_plus)[0], x_td,
                            max(tsw, tkn), 10.0 * T, strict=strict)

    leg = sum(s.length for s in model.legs[0])
    w0 = 1.2 * math.sqrt(leg / 0.634) if omega_guess is None else check.positive("omega_guess", omega_guess)
    # Too slow a guess lets the stance leg stop before touchdown: raise it until it passes.
    for _ in range(8):
        try:
            a, ga = w0, g(w0)[1]
            break
        except ValueError:
            w0 *= 1.25
    else:
        raise ValueError(f"no touchdown from any stance rate up to {w0:.3g} rad/s")
    b = ga
    gb = g(b)[1]
    for _ in range(50):
        if abs(gb - b) < tol:
            break
        fa, fb = ga - a, gb - b
        nxt = b - fb * (b - a) / (fb - fa) if fb != fa else gb
        a, ga = b, gb
        b = nxt
        gb = g(b)[1]
    else:
        raise ValueError(f"no periodic step found (omega = {b}, g(omega) = {gb})")
    t_step, _ = g(b, strict=True)
    acc = _static_reaction_accels(model, R, th_plus, b * u_plus)
    return WalkingCycle(theta_td, b * u_minus, th_plus, b * u_plus, b, b * (R @ u_plus)[1:], acc, t_step)


def walking_gait(
    model,
    *,
    step_time=0.4,
    q_h=0.52,
    q_k=0.52,
    swing_fraction=0.75,
    knee_fraction=1.0,
    knee_lift=None,
    lift_fraction=0.5,
    start_rate=None,
    start_knee=0.2,
    blend=0.0,
    post_impact_rates=True,
):
    """Steady walking on flat ground (Tzafestas §4.1, eq. (59)-(61), Fig. 6-8).

    Parameters
    ----------
    model : BipedModel
        A 5-link biped (``tzafestas-small``, ``tzafestas-human``); only its lengths are read.
    step_time : float
        Nominal step time T (s); the hold of q_rs1, q_rs3, q_rs4 starts at
        ``swing_fraction * T`` and lasts until touchdown, whose instant the dynamics decide.
    q_h, q_k : float
        Swing hip and swing knee at touchdown (rad); 0.52 rad (30°) in the paper.
    swing_fraction : float
        Fraction of T over which the swing hip goes from -q_rs2 to q_h (§4.1 (iv): fast).
    knee_fraction : float
        Fraction of T over which the stance knee straightens from q_k to q_rs1 = 0.
    knee_lift : float, optional
        Largest swing-knee flexion (rad), default q_k + 0.4 (ground clearance).
    lift_fraction : float
        Fraction of the swing at which the swing knee is most flexed (early: the foot
        clears the ground before the thigh swings forward, which lowers it).
    start_rate : float, optional
        Forward rate of the stance leg in the upright starting posture (rad/s; the pendulum
        needs a push to start, Fig. 8). Default: with ``post_impact_rates`` the rate whose
        starting step touches down at the cycle's omega (falling back to the per-leg-length
        push when there is none), else the per-leg-length push.
    start_knee : float
        Swing-knee flexion of the starting posture (rad): every link vertical but the swing
        shank, lifted so that the swing foot is clear of the ground (the upright posture
        with both feet at one point would scuff at the first instant).
    blend : float
        Seconds over which each step's starting errors are faded out (computed torque's
        ``blend``); 0, the default, is the paper's law. The reference starts each step at the
        state the impact leaves, so no blend is needed on these gaits.
    post_impact_rates : bool
        True (default): the steady step starts at the post-impact *rates* as well as the
        posture, those the nominal impact map gives from its own held touchdown state on the
        periodic cycle (:func:`walking_cycle`), so that on the nominal model the tracking
        error is zero right after every impact. False: it starts at rest (the earlier gait,
        kept for comparison), and the impact leaves the joint rates up to ~7 rad/s off.

    Returns
    -------
    GaitPlan
        reference: StepReference (starting step, steady step); theta0 upright; outputs:
        torso-vertical R_out.

    Examples
    --------
    >>> from bipedlab import models
    >>> plan = walking_gait(models.get("tzafestas-small"))
    >>> len(plan.reference.tables), plan.theta0.tolist()
    (2, [0.0, 0.0, 0.0, 0.0, -0.2])
    """
    from ..control.computed_torque import torso_vertical_outputs
    from ..scenario import GaitPlan

    T = check.positive("step_time", step_time)
    frac = check.positive("swing_fraction", swing_fraction)
    if frac > 1.0:
        raise ValueError(f"swing_fraction must be in (0, 1], got {swing_fraction!r}")
    qh = check.positive("q_h", q_h)
    qk = check.nonnegative("q_k", q_k)
    lift = qk + 0.4 if knee_lift is None else check.nonnegative("knee_lift", knee_lift)
    theta_td, _ = touchdown_posture(model, qh, qk)
    phi = theta_td[0]
    tsw = frac * T
    touch = (0.0, qh, qk)
    # After the impact the old swing leg stands with its knee at q_k and the old stance leg
    # (straight, at phi) swings from q3 = theta4 = -phi (relabelling, Tzafestas §2.4).
    tkn = check.positive("knee_fraction", knee_fraction) * T
    lf = _fraction("lift_fraction", lift_fraction)
    if not isinstance(post_impact_rates, bool):
        raise ValueError(f"post_impact_rates must be True or False, got {post_impact_rates!r}")
    if post_impact_rates:
        cycle = _cycle(model, T, qh, qk, frac, tkn / T, lift, lf)
        R = torso_vertical_outputs(model)
        z_plus = (R @ cycle.theta_plus)[1:]
        start_z = (z_plus[0], z_plus[2], z_plus[3])
        acc = cycle.start_accels
        steady = _launched_step_table(start_z, cycle.start_rates, touch, tsw, tkn, lift, lf, acc)
    else:
        steady = _step_table((qk, -phi, 0.0), touch, tsw, tkn, lift, None, lf)
    if post_impact_rates and start_rate is None:
        try:
            start_rate = _matched_start_rate(model, cycle, start_knee, touch, tsw, tkn, lift, lf)
        except ValueError:
            start_rate = None  # no such starting step: the default push (first impact off-cycle)
    theta0, dtheta0, start = _start(model, start_knee, start_rate, touch, tsw, tkn, lift, None, lf)
    return GaitPlan(
        StepReference((start, steady)), theta0, dtheta0, torso_vertical_outputs(model),
        check.nonnegative("blend", blend),
    )  # fmt: skip


def _matched_start_rate(model, cycle, start_knee, touch, tsw, tkn, lift, lf):
    """The upright start rate whose starting step touches down at the cycle's omega.

    The starting step (Fig. 8) then ends in the cycle's pre-impact state, so the first impact
    too leaves the biped at the steady reference's start. Secant on the zero dynamics.
    """
    from ..control.computed_torque import torso_vertical_outputs

    R = torso_vertical_outputs(model)
    x_td = float(cycle.theta_minus[0])

    def end_rate(w):
        _, _, table = _start(model, start_knee, w, touch, tsw, tkn, lift, None, lf)
        return _stance_fall(model, table, R, 0.0, w, x_td, max(tsw, tkn), 20.0, strict=False)[1] - cycle.omega

    leg = sum(s.length for s in model.legs[0])
    a = 0.75 * math.sqrt(leg / 0.634)
    fa = end_rate(a)
    b = 1.1 * a
    fb = end_rate(b)
    for _ in range(40):
        if abs(fb) < 1e-12:
            break
        a, fa, b = b, fb, b - fb * (b - a) / (fb - fa)
        fb = end_rate(b)
    else:
        raise ValueError(f"no start rate makes the starting step end at omega = {cycle.omega:.4f} rad/s")
    _, _, table = _start(model, start_knee, b, touch, tsw, tkn, lift, None, lf)
    _stance_fall(model, table, R, 0.0, b, x_td, max(tsw, tkn), 20.0, strict=True)
    return b


@lru_cache(maxsize=64)
def _cycle(model, step_time, q_h, q_k, swing_fraction, knee_fraction, knee_lift, lift_fraction):
    """:func:`walking_cycle`, cached: studies build the same gait for every run."""
    return walking_cycle(
        model, step_time=step_time, q_h=q_h, q_k=q_k, swing_fraction=swing_fraction,
        knee_fraction=knee_fraction, knee_lift=knee_lift, lift_fraction=lift_fraction,
    )  # fmt: skip


def _start(model, start_knee, start_rate, touch, tsw, tkn, lift, dip_span, lf):
    """Fig. 8: the starting posture, its rates and the starting step's reference.

    Stance leg, torso and swing thigh vertical, the swing knee flexed by ``start_knee``; the
    stance leg rotating forward at ``start_rate`` with the torso and the swing leg not
    rotating (every output rate zero at t = 0).
    """
    k0 = check.nonnegative("start_knee", start_knee)
    leg = sum(s.length for s in model.legs[0])
    w = 0.75 * math.sqrt(leg / 0.634) if start_rate is None else check.finite("start_rate", start_rate)
    theta0 = np.array([0.0, 0.0, 0.0, 0.0, -k0])
    dtheta0 = np.array([w, w, 0.0, 0.0, 0.0])
    return theta0, dtheta0, _step_table((0.0, 0.0, k0), touch, tsw, tkn, lift, dip_span, lf)


def stair_gait(
    model,
    rise=0.10,
    *,
    tread=0.40,
    lean=0.30,
    step_time=0.39,
    swing_fraction=0.58,
    knee_fraction=0.76,
    knee_lift=None,
    lift_fraction=0.64,
    dip=0.15,
    dip_fraction=0.71,
    start_rate=0.86,
    start_knee=0.15,
    blend=0.0,
):
    """Stair climbing (Tzafestas §4.3, Fig. 20-23): one stair of height ``rise`` per step.

    The touchdown posture puts the swing foot ``rise`` above the stance foot with the
    stride equal to ``tread`` (so the feet land at the same place on every stair), the
    stance leg straight and leaning forward by ``lean``: q_h and q_k follow from
    :func:`stair_posture`. The swing hip is raised past q_h by ``dip`` with the knee flexed
    at ``knee_lift`` (§4.3 (i): the foot clears the stair); the torso is kept vertical
    (§4.3 (ii)); from ``dip_fraction * step_time`` to ``step_time`` the hip falls back to
    q_h while the knee extends to q_k, so that the foot comes down onto the tread moving
    down and back (§4.3 (iii)).

    The rise is built into the reference from the known stair geometry rather than read
    from the Measurement's ``terrain_ahead`` at run time: the paper's stairs are "of fixed
    height h", constant and known, so the sensor would report the same h at every step, and
    the compiled reference evaluator is a function of (time in step, step index) only.

    Parameters
    ----------
    model : BipedModel
    rise, tread : float
        Stair height and depth (m); 0.10 m rise in the paper.
    lean : float
        Stance-leg angle from the vertical at touchdown (rad).
    step_time, swing_fraction, knee_fraction, knee_lift, lift_fraction, start_rate,
    start_knee, blend
        As :func:`walking_gait` (knee_lift default: q_h + dip, the shank hanging vertical).
    dip : float
        How far the swing hip is raised past q_h before falling back to it (rad).
    dip_fraction : float
        Fraction of step_time at which the fall starts (after the swing).

    Examples
    --------
    >>> from bipedlab import models
    >>> plan = stair_gait(models.get("tzafestas-small"), 0.10)
    >>> len(plan.reference.tables)
    2
    """
    from ..control.computed_torque import torso_vertical_outputs
    from ..scenario import GaitPlan

    h = check.positive("rise", rise)
    d = check.positive("tread", tread)
    T = check.positive("step_time", step_time)
    frac = check.positive("swing_fraction", swing_fraction)
    dfrac = check.positive("dip_fraction", dip_fraction)
    if not frac <= dfrac < 1.0:
        raise ValueError(f"dip_fraction must lie in [swing_fraction, 1), got {dip_fraction!r}")
    delta = check.nonnegative("dip", dip)
    qh, qk = stair_posture(model, h, d, check.positive("lean", lean))
    lift = qh + delta if knee_lift is None else check.nonnegative("knee_lift", knee_lift)
    phi = lean
    tsw = frac * T
    touch = (0.0, qh, qk)
    dip_span = (dfrac * T, T, delta)
    tkn = check.positive("knee_fraction", knee_fraction) * T
    lf = _fraction("lift_fraction", lift_fraction)
    steady = _step_table((qk, -phi, 0.0), touch, tsw, tkn, lift, dip_span, lf)
    theta0, dtheta0, start = _start(model, start_knee, start_rate, touch, tsw, tkn, lift, dip_span, lf)
    return GaitPlan(
        StepReference((start, steady)), theta0, dtheta0, torso_vertical_outputs(model),
        check.nonnegative("blend", blend),
    )  # fmt: skip


def stair_posture(model, rise, tread, lean):
    """Swing hip and knee (q_h, q_k) at touchdown on a stair, by the swing leg's inverse kinematics.

    With the stance leg straight and leaning forward by ``lean`` (rad, the phi of
    :func:`touchdown_posture`) and the torso vertical, the swing foot must be at
    (tread - (l1 + l2) sin(lean), rise - (l1 + l2) cos(lean)) from the hip: the two-link
    leg (l4, l5) reaches it with the knee forward. Inverse of :func:`touchdown_posture`.
    """
    l1, l2, l4, l5 = _lengths(model)
    phi = check.finite("lean", lean)
    dx = tread - (l1 + l2) * math.sin(phi)
    dy = (l1 + l2) * math.cos(phi) - rise  # depth of the foot below the hip
    r = math.hypot(dx, dy)
    if dy <= 0.0 or not abs(l4 - l5) < r < l4 + l5:
        raise ValueError(
            f"no touchdown posture for rise = {rise} m, tread = {tread} m, lean = {lean} rad: the swing "
            f"foot would be {r:.3f} m from the hip (reach {abs(l4 - l5):.3f} to {l4 + l5:.3f} m)"
        )
    alpha = math.atan2(dx, dy)  # hip-to-foot line from the downward vertical
    beta = math.acos((l4 * l4 + r * r - l5 * l5) / (2.0 * l4 * r))  # thigh from that line
    theta4 = alpha + beta
    theta5 = alpha - math.asin(l4 * math.sin(beta) / l5)
    return theta4, theta4 - theta5


def plot_reference(plan, *, duration=None, ax=None, labels=OUTPUT_NAMES):
    """Plot the starting and the steady step's references z_d(t) (matplotlib imported here).

    Returns the matplotlib Figure.
    """
    import matplotlib.pyplot as plt

    tables = plan.reference.tables
    if ax is None:
        fig, axes = plt.subplots(1, len(tables), figsize=(4.2 * len(tables), 3.2), sharey=True, squeeze=False)
        axes = axes[0]
    else:
        axes = np.atleast_1d(ax)
        fig = axes[0].figure
    for k, (table, a) in enumerate(zip(tables, axes, strict=False)):
        span = duration if duration is not None else 1.2 * table.duration
        ts = np.linspace(0.0, span, 300)
        z = np.array([table(t)[0] for t in ts])
        for j in range(z.shape[1]):
            a.plot(ts, z[:, j], label=labels[j])
        a.axvline(table.duration, color="0.6", lw=0.8, ls="--")
        a.set_xlabel("time in step (s)")
        a.set_title("starting step (Fig. 8)" if k == 0 and len(tables) > 1 else "steady step (Fig. 6)")
        a.grid(alpha=0.3)
    axes[0].set_ylabel("reference (rad)")
    axes[-1].legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
