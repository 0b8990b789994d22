"""Tzafestas's walking and stair-climbing references (Tzafestas, Raibert & Tzafestas 1996 §4.1, §4.3).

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
stride equal to the tread; the swing hip raised past q_h for clearance, then falling through
the touchdown (§4.3 (iii)), so that the foot arrives moving down and back — without that, no
impact on a 10 cm stair is admissible (Chevallereau eq. (20), :func:`stair_touchdown`) — a
forward torso lean, and each step's reference starting at the designed post-impact state,
rates included. The rise is built into the reference from the known stair geometry (see
:func:`stair_gait`).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import _validation as check
from . import _mixed_budget
from .plan import GaitPlan
from .reference import PiecewisePolynomial, StepReference

__all__ = [
    "touchdown_posture", "stair_posture", "walking_gait", "walking_cycle", "WalkingCycle", "stair_gait",
    "descent_gait", "descent_lean", "descent_posture", "descent_step", "transit_step", "climb_transit_step",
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


def touchdown_posture(model, q_h=0.52, q_k=0.52, rise=0.0, stance_knee=0.0):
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

    With the stance knee bent by ``stance_knee`` = k (the descents that lower the hip over the
    step, :func:`descent_gait`), the stance shank is at phi and the thigh at phi - k:
    l1 cos(phi) + l2 cos(phi - k) replaces (l1 + l2) cos(phi), i.e. L_k cos(phi - psi) with
    L_k = |l1 + l2 e^{ik}| and psi = arg(l1 + l2 e^{ik}), the forward root taken.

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
    k = check.nonnegative("stance_knee", stance_knee)
    a, b = l1 + l2 * math.cos(k), l2 * math.sin(k)
    Lk, psi = math.hypot(a, b), math.atan2(b, a)
    c = (l4 * math.cos(qh) + l5 * math.cos(qh - qk) + h) / Lk
    if not 0.0 < c < 1.0:
        leg = "a straight stance leg" if k == 0.0 else f"the stance knee at {k} rad"
        raise ValueError(
            f"no touchdown posture for q_h = {qh}, q_k = {qk}, rise = {h}: the swing foot cannot "
            f"reach the stance foot's level + rise with {leg} (cos phi = {c:.4g})"
        )
    phi = psi + math.acos(c)
    stride = l1 * math.sin(phi) + l2 * math.sin(phi - k) + l4 * math.sin(qh) + l5 * math.sin(qh - qk)
    return np.array([phi, phi - k, 0.0, qh, qh - qk]), stride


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
        # The same IEEE operations in the same order as the arrays' form it replaces (out = [z0, 0, 0];
        # out += r(t) - (r.z0, 0, 0) per ramp), on floats: a quarter of a stair step's build went to
        # the small arrays (D107 (refusespeed)); x - 0.0 is x exactly, so only the value's is kept.
        v, dv, ddv = float(self.z0), 0.0, 0.0
        for r in self.ramps:
            a, b, c = r(t)
            v += a - r.z0
            dv += b
            ddv += c
        return v, dv, ddv


def _table(signals, extra_breaks=()) -> PiecewisePolynomial:
    """The signals as one quintic Hermite table, knots at every break of every signal.

    Each signal is a quintic between consecutive knots of the union, so the Hermite fit
    through its (value, rate, acceleration) at the knots reproduces it exactly.
    """
    knots = sorted({0.0, *extra_breaks, *(t for s in signals for t in s.breaks())})
    data = np.array([[s(t) for t in knots] for s in signals], dtype=float)  # (outputs, knots, 3)
    return PiecewisePolynomial.hermite(knots, data[:, :, 0].T, data[:, :, 1].T, data[:, :, 2].T)


def _step_table(start, touchdown, t_swing, t_knee, knee_lift, lift_at=0.5, t_yield=0.0):
    """One walking step's reference of z = [q1, theta3, q3, q4].

    ``start``: (q1, q3, q4) the step begins from; ``touchdown``: (0, q_h, q_k). The stance
    knee straightens over [0, t_knee]; the swing hip goes forward over [0, t_swing]; the
    swing knee flexes to ``knee_lift`` by ``lift_at * t_swing`` and extends to q_k by
    t_swing; all are then held (§4.1 (iii)). (Stair steps: :func:`_stair_table`.) ``t_yield``
    (s, a descent's bent stance knee): the stance knee moves over [t_yield, t_knee] instead.
    """
    q1a, q3a, q4a = start
    q1b, q3b, q4b = touchdown
    tm = lift_at * t_swing
    q1 = _Ramp(q1a, q1b, 0.0, t_knee) if t_yield <= 0.0 else _knee_yield(q1a, q1b, t_yield, t_knee)
    torso = _Ramp(0.0, 0.0, 0.0, t_swing)
    q3 = _Ramp(q3a, q3b, 0.0, t_swing)
    q4 = _Chain(q4a, _Ramp(q4a, knee_lift, 0.0, tm), _Ramp(knee_lift, q4b, tm, t_swing))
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


def _launched_step_table(start, rates, touchdown, t_swing, t_knee, knee_lift, lift_at, accels=(0.0,) * 4,
                         t_yield=0.0):
    """The steady walking step of z = [q1, theta3, q3, q4] leaving ``start`` at ``rates``.

    As the flat-ground ``_step_table``, but each output's first quintic starts at the
    post-impact rate (``rates`` = dz(0+)) instead of at rest: the stance knee straightens from
    q_k over [0, t_knee], the torso returns to 0 over [0, t_swing] (the impact makes it
    rotate), the swing hip goes from -phi to q_h over [0, t_swing], the swing knee flexes to
    ``knee_lift`` by ``lift_at * t_swing`` and extends to q_k by t_swing; then all are held.
    ``t_yield`` (s): the stance knee's move to its touchdown bend waits until then (:func:`_knee_yield`).
    """
    (q1a, q3a, q4a), (v1, v2, v3, v4), (a1, a2, a3, a4) = start, rates, accels
    q1b, q3b, q4b = touchdown
    tm = lift_at * t_swing
    q1 = _knee_yield(q1a, q1b, t_yield, t_knee, v1, a1)
    torso = _Launch(0.0, 0.0, 0.0, t_swing, v2, a2)
    q3 = _Launch(q3a, q3b, 0.0, t_swing, v3, a3)
    q4 = _Chain(q4a, _Launch(q4a, knee_lift, 0.0, tm, v4, a4), _Launch(knee_lift, q4b, tm, t_swing))
    return _table([q1, torso, q3, q4])


def _knee_yield(q1a, q1b, t_yield, t_knee, v1=0.0, a1=0.0):
    """The stance knee from its post-impact bend ``q1a`` (rate ``v1``, acceleration ``a1``) to ``q1b``.

    ``t_yield`` = 0: one quintic over [0, t_knee] (the walking gait's, Tzafestas §4.1). ``t_yield``
    > 0 (a descent's delayed yield, docs/decisions.md D47): the knee absorbs the impact's rate and
    comes back to rest at ``q1a`` by ``t_yield``, then yields to ``q1b`` over [t_yield, t_knee]: the hip
    stays up while the swing foot is still behind the upper tread's nose.
    """
    if t_yield <= 0.0:
        return _Launch(q1a, q1b, 0.0, t_knee, v1, a1)
    if not t_yield < t_knee:
        raise ValueError(f"yield_fraction must be below knee_fraction (the yield ends at the knee's "
                         f"time, {t_knee:.4g} s), got a yield starting at {t_yield:.4g} s")  # fmt: skip
    return _Chain(q1a, _Launch(q1a, q1a, 0.0, t_yield, v1, a1), _Ramp(q1a, q1b, t_yield, t_knee))


def _stance_fall_compiled(model, P, rp, Rinv, w, x0, dx0, x_td, t_hold, t_max, h, strict, floor):
    """:func:`_stance_fall` by the compiled zero dynamics of the step planner (same RK4, same step)."""
    from ..planning import _zero as Z

    rec = np.empty((int(t_max / h) + 3, Z.REC_WIDTH))
    outcome, t, dx, rows = Z.zero_dynamics(P, rp, Rinv, w, float(x0), float(dx0), float(x_td), float(t_hold),
                                           float(t_max), h, rec)  # fmt: skip
    if outcome == Z.STOPPED:
        raise ValueError(f"the stance leg stops at t = {t:.3f} s before the touchdown angle {x_td:.4f}")
    if outcome == Z.EARLY and not strict:
        return None
    if outcome == Z.EARLY:
        raise ValueError(f"the stance leg reaches the touchdown angle at t = {t:.3f} s, before the reference "
                         f"holds the touchdown posture (t = {t_hold:.3f} s)")  # fmt: skip
    if outcome != Z.TOUCHDOWN:
        raise ValueError(f"no touchdown within {t_max} s")
    if strict:
        r = rec[:rows]
        pre = r[:, Z.REC_T] < t_hold
        low = pre & (r[:, Z.REC_FOOT] > 0.0) & (r[:, Z.REC_FOOT + 1] < floor)
        if np.any(low):
            raise ValueError(
                f"the swing foot reaches the ground at t = {r[low, Z.REC_T][0]:.3f} s, before the reference "
                f"holds "
                f"the touchdown posture (t = {t_hold:.3f} s)"
            )
    return t, dx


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


#: (model, R, theta, dtheta) -> (f0, J) of :func:`_static_reaction_accels` (at most ~256 states).
_STATIC_SYSTEMS: dict = {}


def _kept_system(cache, compute, model, R, theta, dtheta, key=None):
    """``compute(model, R, theta, dtheta)`` (an affine map of the output accelerations at a state), kept in
    ``cache`` by the model (a frozen dataclass: hashed and compared by value, and kept alive by the key) and
    the bytes of R and the state, at most ~256 states (then the cache starts afresh). The value found or
    made is returned as it is, not read back from ``cache`` (another thread may clear it meanwhile).
    ``key``: the state's :func:`_state_key` where the caller has it already (:func:`_solved`)."""
    if key is None:
        key = _state_key(model, R, theta, dtheta)
    got = cache.get(key)
    if got is None:
        got = compute(model, R, theta, dtheta)
        if len(cache) > 256:
            cache.clear()
        cache[key] = got
    return got


def _state_key(model, R, theta, dtheta):
    """(model, R, theta, dtheta) exactly, as a key: the model by value (its hash kept, D107 (refusespeed):
    a frozen dataclass hashes its fields at every call), the arrays by their bytes."""
    r, th, dth = (np.asarray(x, float) for x in (R, theta, dtheta))  # for the key only: compute gets them
    return (_mixed_budget._hashed(model), r.shape, r.tobytes(), th.tobytes(), dth.tobytes())


#: (the map's name, :func:`_state_key`, the target's last entry's hex) -> the least-norm output accelerations
#: solved for it (read-only; at most ~1024): D107 (refusespeed). A mixed plan's descents build dozens of
#: steps (shapes, paces, drawn steps) from each post-impact state at one load, and the least-squares solve
#: was a tenth of their build; the same system and target give the same solution, bit for bit.
_ACCELS: dict = {}


def _solved(name, system, model, R, theta, dtheta, target):
    """The least-norm z'' with ``f0 + J z'' = target`` for the kept ``system`` (``_static_system`` or
    ``_lifting_system``) at the state, kept in :data:`_ACCELS` by the state and the target's last entry
    (its others are fixed by the model and ``name``); a copy, the caller's own."""
    state = _state_key(model, R, theta, dtheta)  # once: a miss keeps the system by the same key
    key = (name, state, float(target[-1]).hex())
    got = _ACCELS.get(key)
    if got is None:
        f0, J = _kept_system(*system, model, R, theta, dtheta, key=state)
        got = np.linalg.lstsq(J, target - f0, rcond=None)[0]
        got.flags.writeable = False
        if len(_ACCELS) > 1024:
            _ACCELS.clear()
        _ACCELS[key] = got
    return got.copy()


def _static_reaction_accels(model, R, theta, dtheta, load=1.0):
    """The least-norm output accelerations at (theta, dtheta) that make the ground reaction
    (0, M g), its static value (zero centre-of-mass acceleration); ``load`` != 1: (0, load M g), the
    centre of mass accelerating upward at (load - 1) g (a descent's loaded start, docs/decisions.md D71).

    The reaction is affine in the outputs' accelerations (Chevallereau eq. (11)-(14), with the
    free coordinate's acceleration from the unactuated row), so two linear conditions on four
    accelerations: right after the impact the post-impact rates alone would need a negative
    normal force (the shank's centripetal term exceeds g), which the reference must not ask.
    """
    # D97 (refusefast): the affine map kept per state (the same numbers): a mixed plan builds dozens of
    # re-anchored descents (paces, shapes, drawn steps) from each post-impact state
    target = np.array([0.0, load * model.total_mass * model.gravity])
    return _solved("static", (_STATIC_SYSTEMS, _static_system), model, R, theta, dtheta, target)


def _static_system(model, R, theta, dtheta):
    """(f0, J): the ground reaction (fx, fy) at the state, affine in the output accelerations z'' (f0 at
    z'' = 0, J its columns per output; Chevallereau eq. (11)-(14))."""
    eng = model.engine
    n = R.shape[0] - 1
    f0 = eng.ground_reaction(theta, dtheta, ddtheta=_free_accel(model, R, theta, dtheta, np.zeros(n)))
    J = np.empty((2, n))
    for k in range(n):
        ddth = _free_accel(model, R, theta, dtheta, np.eye(n)[k])
        J[:, k] = eng.ground_reaction(theta, dtheta, ddtheta=ddth) - f0
    return f0, J


def _lifting_static_accels(model, R, theta, dtheta, lift=2.0):
    """The least-norm output accelerations that make the ground reaction static, (0, M g), and
    accelerate the swing foot upward at ``lift`` (m/s^2): the start of a re-anchored step.

    As :func:`_static_reaction_accels`, with one more linear condition: right after an impact whose
    trailing foot leaves the ground slowly (a change of rise), the static reaction alone may pull
    that foot back into the tread it has just left.
    """
    f0, J = _lifting_system(model, R, theta, dtheta)
    target = np.array([0.0, model.total_mass * model.gravity, lift])
    return np.linalg.lstsq(J, target - f0, rcond=None)[0]


def _lifting_system(model, R, theta, dtheta):
    """(f0, J): the ground reaction (fx, fy) and the swing foot's vertical acceleration at the
    state, affine in the output accelerations z'' (f0 at z'' = 0, J its columns per output)."""
    eng = model.engine
    n = R.shape[0] - 1

    def rows(ddz):
        ddth = _free_accel(model, R, theta, dtheta, ddz)
        f = eng.ground_reaction(theta, dtheta, ddtheta=ddth)
        a = eng.point_jacobian("swing_foot", theta) @ ddth
        a = a + eng.point_bias_acceleration("swing_foot", theta, dtheta)
        return np.array([f[0], f[1], a[1]])

    f0 = rows(np.zeros(n))
    return f0, np.column_stack([rows(np.eye(n)[k]) - f0 for k in range(n)])


#: (model, R, theta, dtheta) -> the reaction's and the swing foot's affine map of the output accelerations
#: (:func:`_lifting_accels`): a transition step's candidates all start at one state.
_LIFTING_SYSTEMS: dict = {}


def _lifting_accels(model, R, theta, dtheta, lift=2.0):
    """:func:`_lifting_static_accels`, its linear system kept per start state (the same numbers): a mixed
    staircase tries a dozen transition steps from each post-impact state, which differ in ``lift``."""
    target = np.array([0.0, model.total_mass * model.gravity, lift])
    return _solved("lifting", (_LIFTING_SYSTEMS, _lifting_system), model, R, theta, dtheta, target)

def _stance_fall_c(lib, P, rp, Rinv, w, x0, dx0, x_td, t_hold, t_max, h, strict, floor):
    """The loop of :func:`_stance_fall` in one call of the compiled core (``bl_stance_fall``,
    ``_csrc/zero_dynamics.c``: the same RK4, secant and checks, to rounding; D61)."""
    from .. import _ccore as CC

    out = np.zeros(2)
    Rinv, w = np.ascontiguousarray(Rinv, dtype=float), np.ascontiguousarray(w, dtype=float)
    code = lib.bl_stance_fall(
        CC._ptr(P, "P"), CC._ptr(rp, "rp"), CC._ptr(Rinv, "Rinv"), CC._ptr(w, "w"), float(x0),
        float(dx0), float(x_td), float(t_hold), float(t_max), float(h), int(bool(strict)), float(floor),
        CC._ptr(out, "out"),
    )  # fmt: skip
    if code == 0:
        return float(out[0]), float(out[1])
    if code == 1:
        raise ValueError(f"the swing foot reaches the ground at t = {out[0]:.3f} s, before the reference "
                         f"holds the touchdown posture (t = {t_hold:.3f} s)")  # fmt: skip
    if code == 2:
        raise ValueError(f"the stance leg stops at theta1 = {out[0]:.4f} rad before the touchdown angle "
                         f"{x_td:.4f}")  # fmt: skip
    if code == 3:
        raise ValueError(f"no touchdown within {t_max} s")
    raise ValueError(f"the compiled zero dynamics take at most 16 links, got {int(P[0])}")


def _stance_fall(model, table, R, x0, dx0, x_td, t_hold, t_max, h=1e-3, strict=True, floor=0.0,
                 compiled=False, in_c=None):
    """Integrate the zero dynamics of an exactly tracked table until theta1 reaches ``x_td``.

    With z = z_d(t) imposed, the free coordinate x = theta1 (R's row 0) obeys the unactuated
    row of D theta'' + h + G = E tau: w' (D theta'' + h + G) = 0 with
    theta'' = R^-1 [x''; z_d''] (Chevallereau's 1-DOF reduction, §3.3). RK4 with step ``h``;
    the touchdown instant is refined by a secant on the last step's length.

    Returns (time, dx) at touchdown. Raises ValueError when the stance leg stops before
    reaching x_td, or (``strict``) the swing foot, ahead of the stance foot, goes below ``floor``
    (m, relative to the stance foot: 0, or the lower tread going down) before every output is held.
    ``compiled``: the same RK4 in :func:`bipedlab.planning._zero.zero_dynamics` (compiled, ~100x
    faster; the descents' searches build thousands of cycles), which also refuses a stance leg
    reaching ``x_td`` before the hold. ``in_c``: run the loop below in the compiled core
    (:func:`_stance_fall_c`, one call for the whole step; the walking cycle's search made ~27000
    Python calls through ctypes, ~1.4 s in each fresh process); None (default): when it is built.
    """
    from .. import _ccore
    from ..gaits.reference import StepReference

    reference_eval = _ccore.reference_eval()  # C when the compiled core is built: no numba compile
    eng = model.engine
    K, P = eng.K, eng.packed(0)
    Rinv = np.linalg.inv(R)
    w = _unactuated_row(model)
    rp = StepReference((table,)).packed()
    if compiled:
        out = _stance_fall_compiled(model, P, rp, Rinv, w, x0, dx0, x_td, t_hold, t_max, h, strict, floor)
        if out is not None:
            return out
        # x passed x_td before the hold and strict is off: the loop below (which ignores x_td
        # until the hold) gives the value a secant iteration needs.
    if in_c is None:
        in_c = _ccore.use_c()
    if in_c:
        return _stance_fall_c(_ccore.load(), P, rp, Rinv, w, x0, dx0, x_td, t_hold, t_max, h, strict, floor)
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
            if strict and foot[0] > 0.0 and foot[1] < floor:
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
                  knee_lift=None, lift_fraction=0.5, omega_guess=None, tol=1e-12, rise=0.0, stance_knee=0.0,
                  yield_fraction=0.0, start_load=1.0):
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

    Parameters are those of :func:`walking_gait`; ``omega_guess`` starts the iteration; ``rise``
    (m): the next foothold's height above the stance foot (a uniform staircase; 0 on flat ground),
    the touchdown posture being :func:`touchdown_posture` at that rise; ``stance_knee`` (rad): the
    stance knee's bend in the held touchdown posture (0: straight, the paper's q_rs1 = 0);
    ``yield_fraction``: of T, when the stance knee starts yielding to it (0: at the impact);
    ``start_load``: the ground reaction the start accelerations ask, (0, ``start_load`` M g) (1: static).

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
    h = check.finite("rise", rise)
    ks = check.nonnegative("stance_knee", stance_knee)
    t_yield = check.nonnegative("yield_fraction", yield_fraction) * T
    load = check.positive("start_load", start_load)
    theta_td, _ = touchdown_posture(model, qh, qk, h, ks)
    x_td = float((R @ theta_td)[0])
    u_minus = Rinv[:, 0]  # dtheta_minus per unit omega
    th_plus, u_plus = model.relabel(theta_td, model.impact(theta_td, u_minus).dtheta)
    z_plus = (R @ th_plus)[1:]
    x_plus = float((R @ th_plus)[0])
    touch = (ks, qh, qk)
    start = (z_plus[0], z_plus[2], z_plus[3])

    def table(omega):
        dth = omega * u_plus
        acc = _static_reaction_accels(model, R, th_plus, dth, load)
        return _launched_step_table(start, omega * (R @ u_plus)[1:], touch, tsw, tkn, lift, lf, acc, t_yield)

    def g(omega, strict=False):
        return _stance_fall(model, table(omega), R, x_plus, omega * (R @ u_plus)[0], x_td,
                            max(tsw, tkn), 10.0 * T, strict=strict, floor=min(h, 0.0), compiled=h != 0.0)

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
    acc = _static_reaction_accels(model, R, th_plus, b * u_plus, load)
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
    rise=0.0,
    stance_knee=0.0,
    yield_fraction=0.0,
    start_load=1.0,
    start_crouch=0.0,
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
    rise : float
        Height of every next foothold above the stance foot (m; 0, the default, on flat ground;
        negative: a uniform descending staircase, :func:`descent_gait`). The held touchdown posture
        is :func:`touchdown_posture` at that rise, and the cycle is the fixed point on that staircase.
    stance_knee : float
        The stance knee's bend in the held touchdown posture (rad, >= 0; 0, the default, is the
        paper's q_rs1 = 0): the stance knee goes from the post-impact q_k to it over
        ``knee_fraction`` of T (a descent lowers the hip over the step so, :func:`descent_gait`).
    yield_fraction : float
        Fraction of T at which the stance knee starts moving to ``stance_knee`` (0, the default:
        at the impact); it then moves until ``knee_fraction`` of T (:func:`descent_gait`).
    start_load : float
        The ground reaction the steady step's start accelerations ask, as a multiple of the weight
        (1, the default: static, :func:`_static_reaction_accels`; above 1 a loaded start,
        :func:`descent_gait`).
    start_crouch : float
        The stance knee's bend in the starting posture (rad; 0, the default: Fig. 8's upright posture).
        Above 0 the biped starts crouched (:func:`crouched_posture`: the centre of mass over the stance
        foot), so that a starting step whose held posture bends the stance knee need not yield it from
        straight (docs/decisions.md D92 (crouch)).

    Returns
    -------
    GaitPlan
        reference: StepReference (starting step, steady step); theta0 upright (or crouched); outputs:
        torso-vertical R_out.

    Examples
    --------
    >>> from bipedlab import models
    >>> plan = walking_gait(models.get("tzafestas-small"))
    >>> len(plan.reference.tables), plan.theta0.tolist()
    (2, [0.0, 0.0, 0.0, 0.0, -0.2])
    """
    from ..control.computed_torque import torso_vertical_outputs

    T = check.positive("step_time", step_time)
    frac = check.positive("swing_fraction", swing_fraction)
    if frac > 1.0:
        raise ValueError(f"swing_fraction must be in (0, 1], got {swing_fraction!r}")
    qh = check.positive("q_h", q_h)
    qk = check.nonnegative("q_k", q_k)
    lift = qk + 0.4 if knee_lift is None else check.nonnegative("knee_lift", knee_lift)
    h = check.finite("rise", rise)
    ks = check.nonnegative("stance_knee", stance_knee)
    yf = check.nonnegative("yield_fraction", yield_fraction)
    theta_td, _ = touchdown_posture(model, qh, qk, h, ks)
    phi = theta_td[0]
    tsw = frac * T
    touch = (ks, qh, qk)
    # After the impact the old swing leg stands with its knee at q_k and the old stance leg
    # (straight, at phi) swings from q3 = theta4 = -phi (relabelling, Tzafestas §2.4).
    tkn = check.positive("knee_fraction", knee_fraction) * T
    lf = _fraction("lift_fraction", lift_fraction)
    if not isinstance(post_impact_rates, bool):
        raise ValueError(f"post_impact_rates must be True or False, got {post_impact_rates!r}")
    if post_impact_rates:
        load = check.positive("start_load", start_load)
        cycle = _cycle(model, T, qh, qk, frac, tkn / T, lift, lf, h, ks, yf, load)
        R = torso_vertical_outputs(model)
        z_plus = (R @ cycle.theta_plus)[1:]
        start_z = (z_plus[0], z_plus[2], z_plus[3])
        acc = cycle.start_accels
        steady = _launched_step_table(start_z, cycle.start_rates, touch, tsw, tkn, lift, lf, acc, yf * T)
    else:
        steady = _step_table((qk, -phi, 0.0), touch, tsw, tkn, lift, lf)
    if post_impact_rates and start_rate is None:
        try:
            start_rate = _matched_start_rate(model, cycle, start_knee, touch, tsw, tkn, lift, lf, min(h, 0.0),
                                             yf * T, start_crouch)
        except ValueError:
            start_rate = None  # no such starting step: the default push (first impact off-cycle)
    theta0, dtheta0, start = _start(model, start_knee, start_rate, touch, tsw, tkn, lift, lf, yf * T,
                                    start_crouch)
    return GaitPlan(
        StepReference((start, steady)), theta0, dtheta0, torso_vertical_outputs(model),
        check.nonnegative("blend", blend),
    )  # fmt: skip


def _matched_start_rate(model, cycle, start_knee, touch, tsw, tkn, lift, lf, floor=0.0, t_yield=0.0,
                        crouch=0.0):
    """The upright start rate whose starting step touches down at the cycle's omega.

    The starting step (Fig. 8) then ends in the cycle's pre-impact state, so the first impact
    too leaves the biped at the steady reference's start. Secant on the zero dynamics.
    """
    from ..control.computed_torque import torso_vertical_outputs

    R = torso_vertical_outputs(model)
    x_td = float(cycle.theta_minus[0])
    # the posture and the starting step's reference do not depend on the rate: made once, not per secant step
    th0, _, table = _start(model, start_knee, None, touch, tsw, tkn, lift, lf, t_yield, crouch)

    def end_rate(w):
        w = check.finite("start_rate", w)  # as _start checked it
        return _stance_fall(model, table, R, float(th0[0]), w, x_td, max(tsw, tkn), 20.0, strict=False,
                            floor=floor, compiled=floor != 0.0)[1] - cycle.omega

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
    _stance_fall(model, table, R, float(th0[0]), b, x_td, max(tsw, tkn), 20.0, strict=True, floor=floor,
                 compiled=floor != 0.0)
    return b


def _cycle(*key):
    """:func:`walking_cycle` at ``key`` (the arguments of :func:`_cycle_found`), cached both ways: a cycle
    found (an lru_cache) and one searched and not found (:data:`_NO_CYCLE`)."""
    if key in _NO_CYCLE:  # searched before and none found: the lru_cache keeps only the cycles found
        raise ValueError(_NO_CYCLE[key])
    try:
        return _cycle_found(*key)
    except ValueError as e:
        if len(_NO_CYCLE) > 1024:
            _NO_CYCLE.clear()
        _NO_CYCLE[key] = str(e)
        raise


#: The cycles that were searched and do not exist (their key -> the search's message), D67: the lru_cache
#: keeps no failures, and a mixed plan's neighbouring shapes asked the same missing cycle of ~1 s of search
#: over and over (a 4-stair plan at tread 0.42 m: 40 s of CPU). Here, not in one caller, since every
#: caller (the gaits, the paced steps, the design cycles) asks the same.
_NO_CYCLE: dict = {}


@lru_cache(maxsize=1024)
def _cycle_found(model, step_time, q_h, q_k, swing_fraction, knee_fraction, knee_lift, lift_fraction,
                 rise=0.0, stance_knee=0.0, yield_fraction=0.0, start_load=1.0):
    """:func:`walking_cycle`, cached: studies build the same gait for every run, and a mixed plan's descents
    ask the cycles of their designs, neighbours, drawn shapes and paces over and over. 1024 (64 before D107
    (refusespeed)): a refused 100-stair plan (descents to -0.05 m, seed 2) asks 245 distinct cycles 2627
    times, and at 64 found 482 of them (237 again, evicted meanwhile: a fifth of its CPU)."""
    return walking_cycle(
        model, step_time=step_time, q_h=q_h, q_k=q_k, swing_fraction=swing_fraction,
        knee_fraction=knee_fraction, knee_lift=knee_lift, lift_fraction=lift_fraction, rise=rise,
        stance_knee=stance_knee, yield_fraction=yield_fraction, start_load=start_load,
    )  # fmt: skip


def _start(model, start_knee, start_rate, touch, tsw, tkn, lift, lf, t_yield=0.0, crouch=0.0):
    """Fig. 8: the starting posture, its rates and the starting step's reference.

    Stance leg, torso and swing thigh vertical, the swing knee flexed by ``start_knee``; the
    stance leg rotating forward at ``start_rate`` with the torso and the swing leg not
    rotating (every output rate zero at t = 0). ``crouch`` > 0: the stance knee bent by it
    (:func:`crouched_posture`), the stance leg rotating forward as one body at ``start_rate``
    (its knee's rate zero); the starting step's stance knee then moves from ``crouch`` to the
    held posture's bend.
    """
    k0 = check.nonnegative("start_knee", start_knee)
    leg = sum(s.length for s in model.legs[0])
    w = 0.75 * math.sqrt(leg / 0.634) if start_rate is None else check.finite("start_rate", start_rate)
    c = check.nonnegative("start_crouch", crouch)
    theta0 = np.array([0.0, 0.0, 0.0, 0.0, -k0]) if c == 0.0 else crouched_posture(model, c, k0)
    dtheta0 = np.array([w, w, 0.0, 0.0, 0.0])
    return theta0, dtheta0, _step_table((c, 0.0, k0), touch, tsw, tkn, lift, lf, t_yield)


#: The most the starting posture's stance knee may be bent (rad, a right angle): beyond it the biped
#: does not stand but squats, and the thigh's torque to hold it grows without bound as the thigh levels.
START_CROUCH_MAX = 0.5 * math.pi
#: How far from over the stance foot the crouched posture's centre of mass may be (m): the point foot
#: has no support polygon, so standing still means the centre of mass above the foot.
START_COM_TOLERANCE = 1e-6
#: The least height of the swing foot above the tread in the starting posture (m): both feet on one tread.
START_FOOT_CLEARANCE = 0.005


def crouched_posture(model, crouch, start_knee):
    """The starting posture with the stance knee bent by ``crouch`` (rad), standing still on the first tread.

    As Fig. 8's upright posture (Tzafestas et al. 1996), torso and swing thigh vertical and the swing knee
    flexed by ``start_knee``, but the stance shank at ``a`` and the thigh at ``a - crouch``, ``a`` chosen so
    that the whole biped's centre of mass is over the stance foot (a point foot: the only posture that stands
    without a push). The posture is checked (:func:`check_start_posture`) before it is returned.

    Returns
    -------
    ndarray (5,)
        Absolute angles [a, a - crouch, 0, 0, -start_knee].

    Raises
    ------
    ValueError
        Naming ``start_crouch`` where the knee is outside [0, :data:`START_CROUCH_MAX`], and the posture
        where the swing foot is not :data:`START_FOOT_CLEARANCE` above the tread.
    """
    from scipy.optimize import brentq

    c = check.nonnegative("start_crouch", crouch)
    if not c <= START_CROUCH_MAX:
        raise ValueError(f"start_crouch must be at most {START_CROUCH_MAX:.4f} rad (the knee at a right "
                         f"angle), got {crouch!r}")  # fmt: skip
    k0 = check.nonnegative("start_knee", start_knee)

    def com_x(a):
        return float(model.engine.points(np.array([a, a - c, 0.0, 0.0, -k0]))["com"][0])

    # the shank upright puts the hip (and the centre of mass) behind the foot, the thigh upright ahead
    a = brentq(com_x, -0.5, c + 0.5, xtol=1e-12)
    theta = np.array([a, a - c, 0.0, 0.0, -k0])
    check_start_posture(model, theta)
    return theta


def check_start_posture(model, theta) -> dict:
    """The starting posture's static check: (stance knee bend, centre of mass's offset, swing foot's height).

    The stance knee bent within [0, :data:`START_CROUCH_MAX`] (no hyperextension), the centre of mass over
    the stance foot within :data:`START_COM_TOLERANCE` (standing still on a point foot; the push then starts
    the walk, Fig. 8), the swing foot at least :data:`START_FOOT_CLEARANCE` above the tread. The positions
    are the model's kinematics (Tzafestas et al. 1996 eq. (1), (3), (4)).

    Raises
    ------
    ValueError
        Naming the check that fails and its value.
    """
    th = np.asarray(theta, float)
    knee = float(th[0] - th[1])
    pts = model.engine.points(th)
    com, foot = float(pts["com"][0]), float(pts["swing_foot"][1])
    if not 0.0 <= knee <= START_CROUCH_MAX:
        raise ValueError(f"starting posture: the stance knee is bent {knee:.4f} rad, outside "
                         f"[0, {START_CROUCH_MAX:.4f}]")  # fmt: skip
    if not abs(com) <= START_COM_TOLERANCE:
        raise ValueError(f"starting posture: the centre of mass is {com * 1000.0:.3f} mm from over the "
                         f"stance foot")  # fmt: skip
    if not foot >= START_FOOT_CLEARANCE:
        raise ValueError(f"starting posture: the swing foot is {foot * 1000.0:.1f} mm above the tread "
                         f"({START_FOOT_CLEARANCE * 1000.0:g} mm asked): bend start_knee more")  # fmt: skip
    return {"stance_knee": knee, "com_offset": com, "swing_foot_height": foot}


#: The stair gait's design, found for ``tzafestas-small`` (rise 0.10 m) by a search in which
#: every candidate had to climb with contact="stop" and mu = 0.66 (docs/reproductions/tzafestas.md).
#: Steady step: touchdown posture (lean, torso_lean, tread), pre-impact rates, step timing;
#: starting step (Fig. 8): from the upright posture with the stance leg pushed forward.
STAIR_DESIGN = dict(
    lean=0.219, torso_lean=0.58, stance_rate=1.8737, hip_rate=-4.6044, knee_rate=-2.6083,
    step_time=0.518, swing_fraction=0.6589, knee_start=0.0162, knee_fraction=0.6832, dip=0.1747,
    lift_fraction=0.5168, descent=(0.6822, 1.017), retract=0.268, knee_retract=0.1212,
    match_fraction=0.1761,
    start_time=0.3, start_torso_fraction=0.8949, start_swing_fraction=0.7596, start_dip=0.1856,
    start_knee_lift=0.1216, start_lift_fraction=0.7542, start_descent=(0.8367, 1.3056),
    start_retract=0.1085, start_knee_retract=0.1312, start_knee=0.3591, start_rate=1.0793,
)  # fmt: skip


class _Match:
    """v0 tau h(t/tau), h(s) = s (1 - s)^3 (1 + 3 s) = s - 6 s^3 + 8 s^4 - 3 s^5, zero outside [0, tau].

    Added to a step's reference, it gives the reference the rate v0 at t = 0 (with zero value
    and acceleration there) and leaves it unchanged, C², from t = tau on: the reference starts
    with the rates the impact leaves, so no error jumps in at the support exchange.
    """

    def __init__(self, v0, tau):
        self.v0, self.tau, self.z0 = v0, tau, 0.0

    def breaks(self):
        return (0.0, self.tau)

    def __call__(self, t):
        s = min(max(t / self.tau, 0.0), 1.0)
        h = s - 6.0 * s**3 + 8.0 * s**4 - 3.0 * s**5
        dh = 1.0 - 18.0 * s**2 + 32.0 * s**3 - 15.0 * s**4
        ddh = -36.0 * s + 96.0 * s**2 - 60.0 * s**3
        return self.v0 * self.tau * h, self.v0 * dh, self.v0 * ddh / self.tau


class _StartAccel:
    """a0 tau^2 A(t/tau), A(s) = s^2 (1 - s)^3 / 2, zero outside [0, tau]: added to a reference, it sets
    the acceleration at t = 0 to a0 more (zero value and rate there) and changes nothing from tau on."""

    def __init__(self, a0, tau):
        self.a0, self.tau, self.z0 = a0, tau, 0.0

    def breaks(self):
        return (0.0, self.tau)

    def __call__(self, t):
        s = min(max(t / self.tau, 0.0), 1.0)
        A = 0.5 * s * s * (1.0 - s) ** 3
        dA = s * (1.0 - s) ** 2 * (1.0 - 2.5 * s)
        ddA = (1.0 - s) * (1.0 - 8.0 * s + 10.0 * s * s)
        if s >= 1.0:
            dA = ddA = 0.0
        return self.a0 * self.tau**2 * A, self.a0 * self.tau * dA, self.a0 * ddA


def _stair_table(z0, dz0, touch, *, torso_time, knee, swing, lift, lift_at, dip, descent, retract, match,
                 accels=None):
    """One stair step's reference of z = [q1, theta3, q3, q4] (Tzafestas §4.3 (i)-(iii)).

    ``z0``, ``dz0``: outputs and rates the step starts from (the post-impact state, or the
    upright start); ``touch`` = (q_h, q_k, torso): the touchdown posture. The stance knee
    straightens over ``knee`` = (t0, t1); the torso goes to its lean over [0, torso_time]; the
    swing hip rises to q_h + dip over [0, swing] while the swing knee flexes to ``lift`` by
    ``lift_at`` (clearance of the stair nose); over ``descent`` = (t0, t1) the hip falls back
    to q_h - retract[0] and the knee extends to q_k - retract[1]: the foot comes down onto the
    tread moving down and back, the touchdown happening in the fall (§4.3 (iii)). ``match``:
    duration of the :class:`_Match` terms that start the reference at the rates ``dz0``;
    ``accels``: start accelerations added over the same time (:class:`_StartAccel`; the ramps and
    the match terms start at zero acceleration).
    """
    qh, qk, lean_t = touch
    d0, d1 = descent
    a = (0.0,) * 4 if accels is None else accels
    q1 = _Chain(z0[0], _Ramp(z0[0], 0.0, *knee), _Match(dz0[0], match), _StartAccel(a[0], match))
    torso = _Chain(z0[1], _Ramp(z0[1], lean_t, 0.0, torso_time), _Match(dz0[1], match),
                   _StartAccel(a[1], match))  # fmt: skip
    top = lean_t + qh + dip
    q3 = _Chain(z0[2], _Ramp(z0[2], top, 0.0, swing), _Ramp(top, lean_t + qh - retract[0], d0, d1),
                _Match(dz0[2], match), _StartAccel(a[2], match))  # fmt: skip
    q4 = _Chain(z0[3], _Ramp(z0[3], lift, 0.0, lift_at), _Ramp(lift, qk - retract[1], d0, d1),
                _Match(dz0[3], match), _StartAccel(a[3], match))  # fmt: skip
    return _table([q1, torso, q3, q4])


#: The starting steps' tables :func:`_start_stair_table` built, by their exact arguments (at most 256).
_START_TABLES: dict = {}


def _start_stair_table(*args, **kwargs):
    """The starting step's :func:`_stair_table` of :func:`stair_gait`, cached by its arguments exactly
    (every float by its hex, so 0.0 is not -0.0), its arrays read-only: it does not depend on
    ``post_impact``, and a mixed plan's re-anchored climbs (D48, D82) build thousands of gaits of one design
    whose starting step is the same (D97 (refusefast): a third of their build)."""
    key = (_mixed_budget._exact(args), _mixed_budget._exact(kwargs))  # exact: each float by its hex, typed
    table = _START_TABLES.get(key)
    if table is None:
        table = _stair_table(*args, **kwargs)
        table.knots.flags.writeable = table.coefficients.flags.writeable = False  # shared by every caller
        if len(_START_TABLES) >= 256:
            _START_TABLES.pop(next(iter(_START_TABLES), None), None)
        _START_TABLES[key] = table
    return copy.copy(table)  # its own object (a candidate may be told apart by identity), the arrays shared


def stair_touchdown(model, rise, tread, lean, torso_lean, rates):
    """The designed stair touchdown and its impact (Tzafestas eq. (18)-(20), Chevallereau (20)).

    Parameters
    ----------
    rise, tread, lean : float
        As :func:`stair_posture`.
    torso_lean : float
        Torso angle theta3 from the vertical at touchdown (rad, forward positive).
    rates : sequence of 4 floats
        Pre-impact rates (dtheta1, dq3, dq4, dq1) of the stance leg, swing hip, swing knee
        and stance knee (rad/s); the torso's rate is zero.

    Returns
    -------
    theta, dtheta : ndarray (5,)
        Pre-impact state; ``theta`` puts the swing foot ``rise`` up and ``tread`` ahead.
    impact : ImpactResult
        The impact map there: ``impact.margins(mu)`` are Chevallereau eq. (20)'s margins.
    theta_plus, dtheta_plus : ndarray (5,)
        Post-impact state relabelled (the new stance leg first): where the next step starts.
    """
    from ..control.computed_torque import torso_vertical_outputs

    qh, qk = stair_posture(model, rise, tread, lean)
    theta, _ = touchdown_posture(model, qh, qk, rise)
    theta[2] = check.finite("torso_lean", torso_lean)
    w, dq3, dq4, dq1 = (check.finite(f"rates[{i}]", v) for i, v in enumerate(rates))
    R_out = torso_vertical_outputs(model)
    dtheta = np.linalg.solve(R_out, [w, dq1, 0.0, dq3, dq4])
    impact = model.impact(theta, dtheta)
    theta_plus, dtheta_plus = model.relabel(theta, impact.dtheta)
    return theta, dtheta, impact, np.asarray(theta_plus), np.asarray(dtheta_plus)


#: The designed touchdowns' post-impact states :func:`_designed_start` found, by their exact arguments
#: (at most 256).
_DESIGNED_STARTS: dict = {}


def _designed_start(model, rise, tread, lean, torso_lean, rates):
    """:func:`stair_touchdown`'s post-impact state (theta_plus, dtheta_plus), read-only, kept by its
    arguments exactly (the model, each float by its hex): :func:`stair_gait` finds it at every call, also
    where a re-anchored step (``post_impact``) then starts elsewhere, and a mixed plan's climbs build
    thousands of gaits of one design (D107 (refusespeed): a tenth of their build). A touchdown that
    raises is not kept: it raises again at every call, as before."""
    key = (_mixed_budget._hashed(model), _mixed_budget._exact((rise, tread, lean, torso_lean, rates)))
    got = _DESIGNED_STARTS.get(key)
    if got is None:
        _, _, _, th_p, dth_p = stair_touchdown(model, rise, tread, lean, torso_lean, rates)
        th_p.flags.writeable = dth_p.flags.writeable = False  # shared by every caller
        got = (th_p, dth_p)
        if len(_DESIGNED_STARTS) >= 256:
            _DESIGNED_STARTS.pop(next(iter(_DESIGNED_STARTS), None), None)
        _DESIGNED_STARTS[key] = got
    return got


@_mixed_budget.kept  # D97 (refusefast): built once per mixed plan
def stair_gait(
    model,
    rise=0.10,
    *,
    tread=0.362,
    lean=STAIR_DESIGN["lean"],
    torso_lean=STAIR_DESIGN["torso_lean"],
    stance_rate=STAIR_DESIGN["stance_rate"],
    hip_rate=STAIR_DESIGN["hip_rate"],
    knee_rate=STAIR_DESIGN["knee_rate"],
    step_time=STAIR_DESIGN["step_time"],
    swing_fraction=STAIR_DESIGN["swing_fraction"],
    knee_start=STAIR_DESIGN["knee_start"],
    knee_fraction=STAIR_DESIGN["knee_fraction"],
    dip=STAIR_DESIGN["dip"],
    lift_fraction=STAIR_DESIGN["lift_fraction"],
    descent=STAIR_DESIGN["descent"],
    retract=STAIR_DESIGN["retract"],
    knee_retract=STAIR_DESIGN["knee_retract"],
    match_fraction=STAIR_DESIGN["match_fraction"],
    start_time=STAIR_DESIGN["start_time"],
    start_torso_fraction=STAIR_DESIGN["start_torso_fraction"],
    start_swing_fraction=STAIR_DESIGN["start_swing_fraction"],
    start_dip=STAIR_DESIGN["start_dip"],
    start_knee_lift=STAIR_DESIGN["start_knee_lift"],
    start_lift_fraction=STAIR_DESIGN["start_lift_fraction"],
    start_descent=STAIR_DESIGN["start_descent"],
    start_retract=STAIR_DESIGN["start_retract"],
    start_knee_retract=STAIR_DESIGN["start_knee_retract"],
    start_knee=STAIR_DESIGN["start_knee"],
    start_rate=STAIR_DESIGN["start_rate"],
    post_impact=None,
):
    """Stair climbing (Tzafestas §4.3, Fig. 20-23): one stair of height ``rise`` per step.

    The touchdown posture puts the swing foot ``rise`` up and ``tread`` ahead with the stance
    leg straight at ``lean`` and the torso leaning forward by ``torso_lean``
    (:func:`stair_posture`). At that posture the impact is admissible (Chevallereau eq. (20):
    impulse in the friction cone, trailing foot lifting off) only if the swing foot arrives
    moving down and back, i.e. with the swing hip falling (``hip_rate`` < 0) — the paper's
    "q_r3 decreasing just before contact" (§4.3 (iii)) — and the forward torso lean widens the
    range of admissible postures (docs/reproductions/tzafestas.md). So:

    * (i) the swing hip rises to q_h + ``dip`` with the knee flexed to q_h + dip (the shank
      hanging back) over ``swing_fraction * step_time``, clearing the stair nose;
    * (ii) the torso is held at ``torso_lean`` (the paper keeps it vertical; with theta3 = 0 no
      admissible touchdown exists on 10 cm stairs at the leans the stance leg reaches);
    * (iii) over ``descent`` (fractions of step_time) the hip falls to q_h - ``retract`` and
      the knee extends to q_k - ``knee_retract``: the touchdown happens during that fall;
    * the stance knee, bent at q_k after the impact, straightens over [``knee_start``,
      ``knee_fraction``] x step_time: this lifts the body up the stair;
    * each step's reference starts at the post-impact state of the designed touchdown
      (:func:`stair_touchdown`, with the pre-impact rates ``stance_rate``, ``hip_rate``,
      ``knee_rate``), outputs and rates, so that a step that lands as designed starts with no
      tracking error; the rates are matched over ``match_fraction * step_time``.

    The rise is built into the reference from the known stair geometry rather than read from
    the Measurement's ``terrain_ahead``: the paper's stairs are "of fixed height h". The
    defaults are a design for ``tzafestas-small`` on 10 cm stairs (:data:`STAIR_DESIGN`); the
    stance-leg rate at touchdown is that of the limit cycle the closed loop converges to.

    Parameters
    ----------
    model : BipedModel
    rise, tread : float
        Stair height and depth (m).
    lean, torso_lean : float
        Stance-leg and torso angles from the vertical at touchdown (rad).
    stance_rate, hip_rate, knee_rate : float
        Designed pre-impact rates dtheta1, dq3, dq4 (rad/s).
    step_time, swing_fraction, knee_start, knee_fraction, lift_fraction : float
        Step time T (s) and fractions of it (see above; lift_fraction is of the swing).
    dip, retract, knee_retract : float
        Hip raise before, hip and knee overshoot after the touchdown posture (rad).
    descent : (float, float)
        Start and end of the fall, fractions of step_time.
    match_fraction : float
        Fraction of step_time over which the post-impact rates are faded into the reference.
    start_* : float
        The starting step (Fig. 8), from every link vertical but the swing shank
        (``start_knee``), the stance leg turning forward at ``start_rate``: its duration,
        torso-ramp, swing, lift and descent fractions, clearances and overshoots.
    post_impact : (theta, dtheta), optional
        Start the steady step there instead of at the designed touchdown's post-impact state
        (relabelled, stance leg first): a step of a mixed staircase, re-anchored at the state the
        previous stair's step leaves (:func:`bipedlab.gaits.mixed_staircase.mixed_staircase_gait`).

    Examples
    --------
    >>> from bipedlab import models
    >>> plan = stair_gait(models.get("tzafestas-small"), 0.10)
    >>> len(plan.reference.tables), plan.theta0.tolist()
    (2, [0.0, 0.0, 0.0, 0.0, -0.3591])
    """
    from ..control.computed_torque import torso_vertical_outputs

    h = check.finite("rise", rise)
    if h == 0.0:
        raise ValueError("rise must be nonzero (up positive, down negative), got 0.0")
    d = check.positive("tread", tread)
    T = check.positive("step_time", step_time)
    sw = _fraction("swing_fraction", swing_fraction)
    k0 = check.nonnegative("knee_start", knee_start)
    k1 = check.positive("knee_fraction", knee_fraction)
    if not k0 < k1:
        raise ValueError(f"knee_fraction ({knee_fraction!r}) must exceed knee_start ({knee_start!r})")
    d0, d1 = _descent("descent", descent, sw)
    lean_t = check.finite("torso_lean", torso_lean)
    qh, qk = stair_posture(model, h, d, check.positive("lean", lean))
    rates = (check.positive("stance_rate", stance_rate), check.finite("hip_rate", hip_rate),
             check.finite("knee_rate", knee_rate), 0.0)  # fmt: skip
    th_p, dth_p = _designed_start(model, h, d, lean, lean_t, rates)
    R_out = torso_vertical_outputs(model)
    accels = None
    if post_impact is not None:
        th_p, dth_p = (np.asarray(v, float) for v in post_impact)
        # Re-anchored at another rise's state, the step starts with the accelerations that make
        # the ground reaction static (as the walking gait's steps): the ramps' zero start
        # accelerations with these rates may ask a negative normal force.
        accels = _lifting_accels(model, R_out, th_p, dth_p)  # D97: its system kept per state (the same)
    touch = (qh, qk, lean_t)
    dip_ = check.nonnegative("dip", dip)
    steady = _stair_table(
        (R_out @ th_p)[1:], (R_out @ dth_p)[1:], touch, torso_time=sw * T, knee=(k0 * T, k1 * T),
        swing=sw * T, lift=qh + dip_, lift_at=_fraction("lift_fraction", lift_fraction) * sw * T, dip=dip_,
        descent=(d0 * T, d1 * T), match=_fraction("match_fraction", match_fraction) * T,
        retract=(check.finite("retract", retract), check.finite("knee_retract", knee_retract)), accels=accels,
    )  # fmt: skip
    Ts = check.positive("start_time", start_time)
    ssw = _fraction("start_swing_fraction", start_swing_fraction)
    sd0, sd1 = _descent("start_descent", start_descent, ssw)
    knee0 = check.nonnegative("start_knee", start_knee)
    sdip = check.nonnegative("start_dip", start_dip)
    start = _start_stair_table(
        (0.0, 0.0, 0.0, knee0), (0.0, 0.0, 0.0, 0.0), touch, knee=(0.0, Ts),
        torso_time=check.positive("start_torso_fraction", start_torso_fraction) * Ts, swing=ssw * Ts,
        lift=qh + sdip + check.nonnegative("start_knee_lift", start_knee_lift), dip=sdip,
        lift_at=_fraction("start_lift_fraction", start_lift_fraction) * ssw * Ts,
        descent=(sd0 * Ts, sd1 * Ts), match=Ts,
        retract=(check.finite("start_retract", start_retract),
                 check.finite("start_knee_retract", start_knee_retract)),
    )  # fmt: skip
    w0 = check.finite("start_rate", start_rate)
    theta0 = np.array([0.0, 0.0, 0.0, 0.0, -knee0])
    dtheta0 = np.array([w0, w0, 0.0, 0.0, 0.0])
    return GaitPlan(StepReference((start, steady)), theta0, dtheta0, R_out, 0.0)


def descent_lean(model, rise, tread, swing_knee):
    """The stance-leg lean at which the swing leg, its knee bent by ``swing_knee``, reaches the foothold.

    With the stance leg straight (length L = l1 + l2) at the angle phi from the vertical, the hip
    is at L (sin phi, cos phi) from the stance foot; the swing leg with its knee bent by q_k spans
    r = sqrt(l4^2 + l5^2 + 2 l4 l5 cos q_k) from the hip to the foot, which must be at (tread, rise):
    tread sin(phi) + rise cos(phi) = (tread^2 + rise^2 + L^2 - r^2) / (2 L). The descents are
    searched over q_k rather than phi, so that a design stays reachable as the rise deepens.
    """
    l1, l2, l4, l5 = _lengths(model)
    h, d = check.finite("rise", rise), check.positive("tread", tread)
    qk = check.nonnegative("swing_knee", swing_knee)
    L = l1 + l2
    r2 = l4 * l4 + l5 * l5 + 2.0 * l4 * l5 * math.cos(qk)
    rho = math.hypot(d, h)
    c = (d * d + h * h + L * L - r2) / (2.0 * L * rho)
    if not -1.0 <= c <= 1.0:
        raise ValueError(f"no touchdown posture for rise = {h} m, tread = {d} m with the swing knee at "
                         f"{qk} rad: the foothold is out of the legs' reach")  # fmt: skip
    return math.asin(c) - math.atan2(h, d)


def descent_gait(model, rise, *, tread=0.362, swing_knee=0.1, step_time=0.4, swing_fraction=0.6,
                 knee_fraction=0.6, knee_lift=0.7, lift_fraction=0.5, start_knee=0.2, start_rate=None,
                 stance_knee=0.0, yield_fraction=0.0, start_load=1.0, start_crouch=0.0):
    """Walking down a uniform staircase: the level walking gait with its held touchdown one stair down.

    Tzafestas et al. 1996 §4.1 (iii) hold the touchdown posture before the swing foot lands; here
    that posture puts the swing foot ``rise`` (< 0) below and ``tread`` ahead of the stance foot,
    with the stance leg straight, the swing knee bent by ``swing_knee`` (the stance leg's lean
    follows, :func:`descent_lean`) and the torso vertical (§4.3 (ii)). The swing knee flexes to
    ``knee_lift`` early in the swing, so that the foot passes over the nose of the stance tread
    before the stance leg's rotation lowers it onto the next tread. Each step starts at the
    post-impact state of the staircase's periodic step (:func:`walking_cycle` at ``rise``: the
    fixed point of the step-to-step map, Chevallereau et al. 2004 eq. (22)), and the starting
    step (Fig. 8) is pushed so that it lands on that cycle. A held touchdown lands where it is
    designed, so the stride is the tread at any speed; its impact (Chevallereau eq. (20), (23))
    depends on the posture alone.

    With ``stance_knee`` = k > 0 the held posture has the stance knee bent by k as well (the hip
    lowered over the step, as people walk down stairs): the new stance leg lands nearly straight
    and yields to k through the step, absorbing the height it descends, so that the swing leg
    reaches the tread below without being extended over the stance tread and its nose; after the
    impact the new swing leg starts with its knee already bent by k (clearance). The hip is where
    the two legs' hip-to-foot spans meet (:func:`descent_posture`). With ``yield_fraction`` > 0
    the yield is delayed (docs/decisions.md D47): the new stance knee stays at its landing bend
    until that fraction of the step, while the swing foot passes over the upper tread's nose, and
    yields to k over the rest of ``knee_fraction``; lowering the hip from the impact on brings the
    swing foot down onto the upper tread before its nose below -0.04 m.

    Parameters
    ----------
    rise : float
        Stair height (m), negative (down).
    tread, swing_knee : float
        Stair depth (m); the swing knee's bend at touchdown (rad, >= 0).
    step_time, swing_fraction, knee_fraction, knee_lift, lift_fraction, start_knee, start_rate
        As :func:`walking_gait`.
    stance_knee : float
        The stance knee's bend at touchdown (rad, >= 0; 0: straight, the paper's q_rs1 = 0).
    yield_fraction : float
        Fraction of the step time at which the stance knee starts yielding to ``stance_knee``
        (>= 0, below ``knee_fraction``; 0, the default: at the impact).
    start_load : float
        The ground reaction each steady step's start accelerations ask, (0, ``start_load`` M g) on the
        nominal model (1, the default: static). Above 1 the step starts loaded, the centre of mass
        decelerating its fall: right after the impact the sliding mode's correction of a plant that
        arrives faster than the nominal one (Table III's torso-light corner) unloads the foot for a
        sample, and the extra load is what keeps it in the cone (docs/decisions.md D71 (robustdown)).
    start_crouch : float
        The starting posture's stance-knee bend (rad; 0, the default: upright, Fig. 8): a crouched start
        (:func:`crouched_posture`) for the deep descents, whose starting step from upright unloads the
        stance foot yielding its knee to ``stance_knee`` (docs/decisions.md D85, D92 (crouch)).

    Returns
    -------
    GaitPlan
    """
    h = check.finite("rise", rise)
    if not h < 0.0:
        raise ValueError(f"descent_gait is for stairs down: rise must be negative, got {rise!r}")
    qh, qk = _descent_posture(model, h, tread, swing_knee, stance_knee)
    return walking_gait(
        model, q_h=qh, q_k=qk, rise=h, step_time=step_time, swing_fraction=swing_fraction,
        knee_fraction=knee_fraction, knee_lift=knee_lift, lift_fraction=lift_fraction, start_knee=start_knee,
        start_rate=start_rate, stance_knee=stance_knee, yield_fraction=yield_fraction, start_load=start_load,
        start_crouch=start_crouch,
    )  # fmt: skip


def descent_posture(model, rise, tread, swing_knee, stance_knee=0.0):
    """The held descent touchdown: (theta, q_h, q_k) with both knees' bends given, torso vertical.

    A leg of segments (a, b) with its knee bent by q spans r(q) = sqrt(a^2 + b^2 + 2 a b cos q)
    from foot to hip. The hip is where the circle of radius r_stance(k) about the stance foot
    (0, 0) meets the circle of radius r_swing(q_k) about the foothold (tread, rise), the upper
    intersection; the stance shank is then at phi = (angle of the foot-to-hip line) + the shank's
    angle from that line (law of cosines), the thigh at phi - k, and the swing leg's angles follow
    by :func:`stair_posture`'s inverse kinematics from the hip. For k = 0 this is
    :func:`descent_lean`'s posture.
    """
    l1, l2, l4, l5 = _lengths(model)
    h, d = check.finite("rise", rise), check.positive("tread", tread)
    qs = check.nonnegative("swing_knee", swing_knee)
    k = check.nonnegative("stance_knee", stance_knee)
    rs = math.sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * math.cos(k))
    rw = math.sqrt(l4 * l4 + l5 * l5 + 2.0 * l4 * l5 * math.cos(qs))
    rho = math.hypot(d, h)
    a = (rs * rs - rw * rw + rho * rho) / (2.0 * rho)  # along the foot-to-foothold line
    if not rho < rs + rw or a * a >= rs * rs:
        raise ValueError(f"no touchdown posture for rise = {h} m, tread = {d} m with the knees at "
                         f"{qs} (swing), {k} (stance) rad: the foothold is out of the legs' "
                         f"reach")  # fmt: skip
    up = math.sqrt(rs * rs - a * a)
    ux, uy = d / rho, h / rho
    px, py = a * ux - up * uy, a * uy + up * ux  # the upper intersection (left normal of the line)
    g1 = math.acos(min(1.0, (l1 * l1 + rs * rs - l2 * l2) / (2.0 * l1 * rs)))
    phi = math.atan2(px, py) + g1
    dx, dy = d - px, py - h
    r = math.hypot(dx, dy)
    alpha = math.atan2(dx, dy)
    beta = math.acos(max(-1.0, min(1.0, (l4 * l4 + r * r - l5 * l5) / (2.0 * l4 * r))))
    th4 = alpha + beta
    th5 = alpha - math.asin(max(-1.0, min(1.0, l4 * math.sin(beta) / l5)))
    return np.array([phi, phi - k, 0.0, th4, th5]), th4, th4 - th5


def _descent_posture(model, rise, tread, swing_knee, stance_knee=0.0):
    if stance_knee == 0.0:  # the tabulated straight-stance designs, computed as they were found
        qh, qk = stair_posture(model, rise, tread, descent_lean(model, rise, tread, swing_knee))
    else:
        _, qh, qk = descent_posture(model, rise, tread, swing_knee, stance_knee)
    if not qh > 0.0:
        raise ValueError(f"no descent posture for rise = {rise} m with the swing knee at {swing_knee} rad: "
                         f"the swing hip would be at {qh:.3f} rad, behind the vertical")  # fmt: skip
    return qh, qk


@_mixed_budget.kept  # D97 (refusefast): built once per mixed plan
def descent_step(model, rise, theta_plus, dtheta_plus, *, tread=0.362, swing_knee=0.1, step_time=0.4,
                 swing_fraction=0.6, knee_fraction=0.6, knee_lift=0.7, lift_fraction=0.5, stance_knee=0.0,
                 torso_fraction=None, yield_fraction=0.0, start_load=1.0, torso_lean=0.0, **_start):
    """One step of :func:`descent_gait` started at a given post-impact state (a mixed staircase's step).

    The reference leaves (theta_plus, dtheta_plus) (relabelled, stance leg first) at its outputs'
    rates, with the start accelerations that make the ground reaction static
    (:func:`_static_reaction_accels`), the torso returning to vertical from wherever the previous
    step left it, and reaches the held touchdown posture one stair of ``rise`` down. Options as
    :func:`descent_gait` (the starting step's are ignored); ``torso_fraction`` (of the step time,
    default ``swing_fraction``): how long the torso takes to return to vertical. After a climb,
    whose torso leans forward at touchdown (:func:`stair_gait`), a slower return is gentler on the
    reaction; longer than the step, the torso lands still leaning and the next step goes on.
    ``torso_lean`` (rad from the vertical, clockwise positive: forward; default 0, §4.3 (ii)'s vertical
    torso): the torso's angle the step reaches instead (a backward lean, < 0, puts the centre of mass
    behind the stance foot and slows the stance leg, docs/decisions.md D150); the swing hip's target
    (relative to the torso) moves with it, so the swing leg's held touchdown, and the foothold, are the
    vertical torso's where the torso has reached its lean by the end of the swing (``torso_fraction`` at
    most ``swing_fraction``, as by default; with a slower torso the swing thigh is off by what the torso
    has yet to turn at the touchdown). The next step returns the torso to vertical from where this one left
    it.

    Returns
    -------
    PiecewisePolynomial
    """
    from ..control.computed_torque import torso_vertical_outputs

    h = check.finite("rise", rise)
    lean = check.finite("torso_lean", torso_lean)
    qh, qk = _descent_posture(model, h, tread, swing_knee, stance_knee)
    ks = check.nonnegative("stance_knee", stance_knee)
    T = check.positive("step_time", step_time)
    tsw = _fraction("swing_fraction", swing_fraction) * T
    tkn = check.positive("knee_fraction", knee_fraction) * T
    lift = check.nonnegative("knee_lift", knee_lift)
    lf = _fraction("lift_fraction", lift_fraction)
    R = torso_vertical_outputs(model)
    th, dth = np.asarray(theta_plus, float), np.asarray(dtheta_plus, float)
    z, dz = (R @ th)[1:], (R @ dth)[1:]
    a = _static_reaction_accels(model, R, th, dth, check.positive("start_load", start_load))
    tm = lf * tsw
    q1 = _knee_yield(z[0], ks, check.nonnegative("yield_fraction", yield_fraction) * T, tkn, dz[0], a[0])
    tto = tsw if torso_fraction is None else check.positive("torso_fraction", torso_fraction) * T
    # the swing hip is measured from the torso (q_h = theta_torso + theta_swing-thigh, the swing frame's
    # sign): leaning the torso by `lean` with the thigh's absolute angle held means q_h + lean
    torso = _Launch(z[1], lean, 0.0, tto, dz[1], a[1])
    q3 = _Launch(z[2], qh + lean, 0.0, tsw, dz[2], a[2])
    q4 = _Chain(z[3], _Launch(z[3], lift, 0.0, tm, dz[3], a[3]), _Launch(lift, qk, tm, tsw))
    return _table([q1, torso, q3, q4])


@_mixed_budget.kept  # D97 (refusefast): built once per mixed plan
def transit_step(model, rise, theta_plus, dtheta_plus, *, tread=0.362, swing_knee=0.1, stance_knee=0.0,
                 step_time=0.55, swing_fraction=0.65, knee_fraction=0.65, knee_lift=1.2, lift_fraction=0.35,
                 torso_fraction=0.9, dip=0.2, lift=2.0):
    """The step from a climb onto a descent: from the climb's in-motion post-impact state on the top
    stair to :func:`descent_step`'s held, torso-vertical touchdown one stair of ``rise`` (< 0) down.

    The swing foot starts one stair below the stance foot (it was the previous stance foot), so it
    must first rise over the stance tread's riser, pass over that tread, and come down over its nose
    onto the tread below: a peak, which neither family's step has (a climb's foot only rises, a
    descent's starts above the stance tread). So the swing knee flexes to ``knee_lift`` (higher than a
    descent's) early, by ``lift_fraction`` of the swing, while the swing hip swings forward past the
    touchdown angle by ``dip``; both then come to the held touchdown posture by ``swing_fraction``
    of ``step_time``. The torso, leaning forward after the climb (Tzafestas et al. 1996 §4.3 (ii)
    asks it vertical), returns to vertical over ``torso_fraction`` of the step, and the stance knee,
    bent by the climb's impact, goes to its held bend ``stance_knee`` over ``knee_fraction``.

    The reference leaves (theta_plus, dtheta_plus) (relabelled, stance leg first) at its outputs'
    rates, with the start accelerations that make the ground reaction static and lift the trailing
    foot at ``lift`` m/s^2 (the climb's impact leaves it slowly). ``swing_knee``, ``stance_knee``: the
    descent design's touchdown posture (:func:`descent_posture`), so that the next step starts as a
    descent's. Chosen and validated per step on the nominal model by the mixed staircase's planner
    (:func:`bipedlab.gaits.mixed_staircase.mixed_staircase_gait`; docs/decisions.md D48).

    Returns
    -------
    PiecewisePolynomial
    """
    from ..control.computed_torque import torso_vertical_outputs

    h = check.finite("rise", rise)
    if not h < 0.0:
        raise ValueError(f"transit_step is for a step down after a climb: rise must be negative, "
                         f"got {rise!r}")  # fmt: skip
    ks = check.nonnegative("stance_knee", stance_knee)
    qh, qk = _descent_posture(model, h, tread, swing_knee, ks)
    T = check.positive("step_time", step_time)
    tsw = _fraction("swing_fraction", swing_fraction) * T
    tkn = check.positive("knee_fraction", knee_fraction) * T
    tto = check.positive("torso_fraction", torso_fraction) * T
    kl = check.nonnegative("knee_lift", knee_lift)
    tm = _fraction("lift_fraction", lift_fraction) * tsw
    over = check.finite("dip", dip)
    R = torso_vertical_outputs(model)
    th, dth = np.asarray(theta_plus, float), np.asarray(dtheta_plus, float)
    z, dz = (R @ th)[1:], (R @ dth)[1:]
    a = _lifting_accels(model, R, th, dth, check.finite("lift", lift))
    q1 = _Launch(z[0], ks, 0.0, tkn, dz[0], a[0])
    torso = _Launch(z[1], 0.0, 0.0, tto, dz[1], a[1])
    q3 = _Chain(z[2], _Launch(z[2], qh + over, 0.0, tm, dz[2], a[2]), _Launch(qh + over, qh, tm, tsw))
    q4 = _Chain(z[3], _Launch(z[3], kl, 0.0, tm, dz[3], a[3]), _Launch(kl, qk, tm, tsw))
    return _table([q1, torso, q3, q4])


@_mixed_budget.kept  # D97 (refusefast): built once per mixed plan
def climb_transit_step(model, rise, theta_plus, dtheta_plus, *, tread=0.362, lean=STAIR_DESIGN["lean"],
                       torso_lean=STAIR_DESIGN["torso_lean"], step_time=0.5, swing_fraction=0.65,
                       knee_fraction=0.6, torso_fraction=0.8, knee_lift=0.2, lift_fraction=0.6, dip=0.2,
                       descent=(0.7, 1.0), retract=0.15, knee_retract=0.12, match_fraction=0.2, lift=2.0):
    """The step from a descent onto a climb: from the descent's held, torso-vertical post-impact state
    on the lower tread to :func:`stair_gait`'s in-motion, torso-leaning touchdown one stair of ``rise``
    (> 0) up: the mirror of :func:`transit_step`.

    After a descent the new stance leg has landed nearly straight, its knee yielding fast, the torso
    upright, and the swing foot starts on the tread behind, above the stance foot; the climb's own step
    starts instead from a bent stance knee that straightens to lift the body and a torso already leaning
    (Tzafestas et al. 1996 §4.3 (i)-(iii)). So the step has the climb's shape (:func:`_stair_table`)
    with its own timing: the stance knee absorbs the impact's rate and straightens by ``knee_fraction``
    of ``step_time``, the torso leans forward to ``torso_lean`` over ``torso_fraction``, the swing hip
    rises to the touchdown angle plus ``dip`` over ``swing_fraction`` while the swing knee flexes to
    the hip's angle plus ``knee_lift`` by ``lift_fraction`` of the swing (clearing the riser ahead),
    and over ``descent`` (fractions of the step time) both fall past the touchdown posture by
    ``retract``, ``knee_retract``: the foot lands in that fall, moving down and back (§4.3 (iii)),
    at the climb design's posture (``lean``, ``torso_lean``: :func:`stair_posture`).

    The reference leaves (theta_plus, dtheta_plus) (relabelled, stance leg first) at its outputs' rates,
    faded in over ``match_fraction`` of the step time, with the start accelerations that make the ground
    reaction static and lift the trailing foot at ``lift`` m/s^2 (:func:`_lifting_static_accels`).
    Chosen and validated per step on the nominal model by the mixed staircase's planner
    (:func:`bipedlab.gaits.mixed_staircase.mixed_staircase_gait`; docs/decisions.md D55).

    Returns
    -------
    PiecewisePolynomial
    """
    from ..control.computed_torque import torso_vertical_outputs

    h = check.finite("rise", rise)
    if not h > 0.0:
        raise ValueError(f"climb_transit_step is for a step up after a descent: rise must be positive, "
                         f"got {rise!r}")  # fmt: skip
    d = check.positive("tread", tread)
    T = check.positive("step_time", step_time)
    sw = _fraction("swing_fraction", swing_fraction)
    d0, d1 = _descent("descent", descent, sw)
    lean_t = check.finite("torso_lean", torso_lean)
    qh, qk = stair_posture(model, h, d, check.positive("lean", lean))
    dip_ = check.nonnegative("dip", dip)
    R = torso_vertical_outputs(model)
    th, dth = np.asarray(theta_plus, float), np.asarray(dtheta_plus, float)
    a = _lifting_accels(model, R, th, dth, check.finite("lift", lift))
    return _stair_table(
        (R @ th)[1:], (R @ dth)[1:], (qh, qk, lean_t), torso_time=check.positive("torso_fraction",
        torso_fraction) * T, knee=(0.0, check.positive("knee_fraction", knee_fraction) * T), swing=sw * T,
        lift=qh + dip_ + check.finite("knee_lift", knee_lift), dip=dip_,
        lift_at=_fraction("lift_fraction", lift_fraction) * sw * T, descent=(d0 * T, d1 * T),
        match=_fraction("match_fraction", match_fraction) * T,
        retract=(check.finite("retract", retract), check.finite("knee_retract", knee_retract)), accels=a,
    )  # fmt: skip


def _descent(field, value, swing):
    try:
        d0, d1 = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{field} must be two fractions of the step time, got {value!r}") from None
    if not (math.isfinite(d0) and math.isfinite(d1) and swing <= d0 < d1):
        raise ValueError(f"{field} must satisfy swing fraction ({swing}) <= start < end, got {value!r}")
    return d0, d1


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
