"""The compiled hybrid-simulation loop (numba).

One re-entrant driver, :func:`drive`, serves every controller: for a built-in controller it
runs sample after sample without leaving compiled code; for a Python controller it returns
``NEED_TAU`` at each sample, with the measurement written out, and is called again with the
torques. The hybrid logic therefore exists once.

Per sample (zero-order hold, Tzafestas §4.2): measure, control, limit, log, then advance the
plant to the next sample time in substeps (fixed-step RK4 or adaptive Dormand-Prince 5(4)),
watching

* the touchdown guard: swing-foot height above the terrain crossing zero downward while the
  guard is armed (the swing foot ahead of the stance foot); one-sided, so a reset never
  re-triggers it and a scuff at lift-off is no touchdown; located by re-stepping from the
  substep start (the root of the integrator's own trajectory) to ``O_TTOL`` seconds;
* a timed support exchange, when the gait prescribes one (Yang §III);
* the monitors: ground reaction in the friction cone and upward (Chevallereau eq. (13)),
  no non-foot point below the terrain, falls, non-finite state, singular mass matrix.

Every array the loop touches is owned by the caller; the loop allocates only small
workspaces once per call.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit, prange
from ..control import _laws as L
from ..dynamics import kernels as K
from ..terrain import riser_near
from ..terrain import terrain_height as _terrain_height
from ..terrain import terrain_slope as _terrain_slope

_JIT = dict(cache=True, nogil=True, error_model="numpy")
#: Allocation-free functions: compiled without reference counting (see dynamics/kernels.py).
_LEAF = dict(_JIT, _nrt=False)
#: Pieces of the hot path inlined at numba-IR level into their (leaf) callers, so that the
#: model size reaching them is a constant there (see :func:`advance`): the integrator, the
#: substep's body, the driver's per-sample pieces (inlined once each).
_INLINE = dict(_JIT, inline="always")
#: The integrator's leaves: as _LEAF, and LLVM may fuse a multiply and an add into one FMA
#: (``contract`` only: no reassociation, NaN and infinities keep their IEEE meaning). The
#: rounding then differs from an unfused evaluation, deterministically; the substeps taken
#: to locate an event (:func:`rk4_step`) use the same flags as :func:`advance`.
_FUSED = dict(_LEAF, fastmath={"contract"})
#: The substep's geometry and monitors (the guard, the swing foot, the contact and state checks):
#: compiled once per signature and called from each copy of :func:`_advance` (and from the
#: exchange and the lane loop), not inlined (docs/decisions.md D60). Their contraction is stated,
#: as :func:`advance`'s: left unset, a callee takes the flags of whichever caller compiles it
#: first (see dynamics/kernels.py, ``_JIT``).
_BLOCK = dict(_FUSED)

#: The terrain's height, inlined (the same Python function as ``terrain.terrain_height``):
#: the monitors ask for it six times per substep, and on flat ground it is one load.
terrain_height = njit(**_INLINE)(_terrain_height.py_func)
terrain_slope = njit(**_INLINE)(_terrain_slope.py_func)


@njit(**_INLINE)
def _local_frame(slope, fx, fy):
    """(tangential, normal) components of the world vector (fx, fy) on ground of dH/dx = slope:
    the tangent (1, slope) and the normal (-slope, 1), both over sqrt(1 + slope^2)."""
    if slope == 0.0:
        return fx, fy
    k = 1.0 / math.sqrt(1.0 + slope * slope)
    return (fx + slope * fy) * k, (fy - slope * fx) * k

# -- status codes (see result.Status) -----------------------------------------------------
RUNNING, DONE_STEPS, DONE_DURATION, FELL, SLIPPED, LIFTOFF = 0, 1, 2, 3, 4, 5
NONFINITE, SINGULAR, ZENO, STALLED, INADMISSIBLE, TRIPPED, COLLISION, TIMEOUT = 6, 7, 8, 9, 10, 11, 12, 13
#: Set from Python (simulate.PreparedRun.advance) when a user's controller raised or returned
#: a bad output; the compiled loop only reads it as "not RUNNING".
CONTROLLER_ERROR = 14
#: Set from Python (simulate.PreparedRun.advance) when a Ctrl-C (SIGINT) came while the run advanced
#: under :func:`simulate.simulate`'s handler (sim/_interrupt.py); never by the compiled loop.
INTERRUPTED = 15
#: Set from Python (simulate.PreparedRun._make_room) when the impact or event table would grow past
#: the run's memory budget (``max_log_bytes``); never by the compiled loop.
RECORDS_FULL = 16

# -- event kinds (see result.EventKind) ---------------------------------------------------
EV_TOUCHDOWN, EV_EXCHANGE, EV_SLIP, EV_LIFTOFF, EV_PENETRATION, EV_SCUFF = 1, 2, 3, 4, 5, 6
EV_INADMISSIBLE, EV_FALL, EV_TRIP, EV_NONFINITE, EV_SINGULAR, EV_ZENO, EV_STALL = 7, 8, 9, 10, 11, 12, 13

# -- driver return codes ------------------------------------------------------------------
DONE, NEED_TAU, BUFFER_FULL, BAD_SCRATCH = 0, 1, 2, 3
REACHED, IMPACT, TERMINATED = 0, 1, 2

# -- options O ----------------------------------------------------------------------------
(O_DT, O_H, O_METHOD, O_RTOL, O_ATOL, O_MU, O_HIPMIN, O_TORSOMAX, O_EXCHANGE, O_PERIOD, O_STEPS,
 O_TEND, O_ARMD, O_TTOL, O_MINSTEP, O_MAXSTEP, O_SENSOR, O_MAXZENO, O_CONTACT_STOP, O_TORSO,
 O_DIRECTION, O_ACCEL, O_SIZE) = range(23)  # fmt: skip
EX_TOUCHDOWN, EX_TIMED, EX_NONE = 0, 1, 2
RK4, DOPRI5 = 0, 1

# -- state X ------------------------------------------------------------------------------
(X_T, X_TSTEP, X_STEP, X_STANCE, X_FX, X_FY, X_ARMED, X_STATUS, X_NLOG, X_NEV, X_NIMP, X_ZENO,
 X_K, X_HAVE_TAU, X_HADIMPACT, X_HLAST, X_ACT_SLIP, X_ACT_LIFT, X_ACT_PEN, X_ACT_SCUFF, X_GRID,
 X_NFEV, X_TAU_FLAG, X_SPARE) = range(24)  # fmt: skip
X_STATE = 24

# -- log columns ----------------------------------------------------------------------------
C_T, C_STANCE, C_STEP, C_FX, C_FY, C_RX, C_RY, C_THETA = range(8)
EV_WIDTH = 5
IMP_FIXED = 17


def log_width(n, n_in, n_cs):
    return C_THETA + 2 * n + 4 * n_in + n_cs


def impact_width(n):
    return IMP_FIXED + 3 * n


# Dormand-Prince 5(4) tableau.
_A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
        [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
    ]
)
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])  # b - b*


# -- integrators --------------------------------------------------------------------------


@njit(**_INLINE)
def _rk4(P, x, F, h, n, xout, W, s, c, D, acc, s0, c0):
    """Classical RK4 over [t, t+h] with the torques held, for n links.

    F holds the force rows (E tau, -g mu) of the held torques (``kernels._force_rows``, 2n),
    formed once by the caller for all the stages (and, in :func:`advance`, for all the
    substeps of a sample). s0, c0 hold sin, cos of x's angles; the stages' sines and cosines
    come from them by angle addition (:func:`~bipedlab.dynamics.kernels._shift_trig`): one libm
    ``sincos`` per link and substep (for the accepted state) instead of four. W holds 5 rows of
    scratch (2n); W[0] is the stage-1 derivative at x. F may be xout (read by the stages only).
    """
    k1, k2, k3, k4, tmp = W[0], W[1], W[2], W[3], W[4]
    m = 2 * n
    a = 0.5 * h
    ok = K.state_derivative_forced_into(P, x, s0, c0, F, k1, D, acc)
    for i in range(m):
        tmp[i] = x[i] + a * k1[i]
    K._shift_trig(s0, c0, tmp, k1, a, s, c, n)
    ok &= K.state_derivative_forced_into(P, tmp, s, c, F, k2, D, acc)
    for i in range(m):
        tmp[i] = x[i] + a * k2[i]
    K._shift_trig(s0, c0, tmp, k2, a, s, c, n)
    ok &= K.state_derivative_forced_into(P, tmp, s, c, F, k3, D, acc)
    for i in range(m):
        tmp[i] = x[i] + h * k3[i]
    K._shift_trig(s0, c0, tmp, k3, h, s, c, n)
    ok &= K.state_derivative_forced_into(P, tmp, s, c, F, k4, D, acc)
    for i in range(m):
        xout[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return ok


@njit(**_FUSED)
def rk4_step(P, x, tau, h, n, xout, W, s, c, D, acc, s0, c0):
    """:func:`_rk4` for the model of P and the torques tau (xout must not be x).

    The force rows are formed into xout (free until the final combination), with the
    arithmetic of :func:`advance`'s once-per-sample rows: the substep is :func:`advance`'s,
    bit for bit. Constant sizes for the catalogue's 5-link models.
    """
    k = int(P[3])
    if n == 5 and k == 4:
        K._force_rows(P, tau, xout, 5, 4)
        return _rk4(P, x, xout, h, 5, xout, W, s, c, D, acc, s0, c0)
    K._force_rows(P, tau, xout, n, k)
    return _rk4(P, x, xout, h, n, xout, W, s, c, D, acc, s0, c0)


@njit(**_FUSED)
def rk4_forced_step(P, x, F, h, n, xout, W, s, c, D, acc, s0, c0):
    """:func:`_rk4` with the force rows F given (the event location's substep, :func:`_step`)."""
    if n == 5:
        return _rk4(P, x, F, h, 5, xout, W, s, c, D, acc, s0, c0)
    return _rk4(P, x, F, h, n, xout, W, s, c, D, acc, s0, c0)


@njit(**_LEAF)
def dopri_step(P, x, tau, h, n, rtol, atol, xout, W, s, c, D, acc):
    """One Dormand-Prince 5(4) step; returns (ok, error norm). W holds 8 rows of scratch."""
    m = 2 * n
    tmp = W[7]
    ok = K.state_derivative_into(P, x, tau, W[0], s, c, D, acc)
    for st in range(1, 7):
        for i in range(m):
            v = x[i]
            for j in range(st):
                v += h * _A[st, j] * W[j, i]
            tmp[i] = v
        ok &= K.state_derivative_into(P, tmp, tau, W[st], s, c, D, acc)
    err = 0.0
    for i in range(m):
        v = x[i]
        e = 0.0
        for j in range(7):
            v += h * _B[j] * W[j, i]
            e += h * _E[j] * W[j, i]
        xout[i] = v
        sc = atol + rtol * max(abs(x[i]), abs(v))
        err += (e / sc) ** 2
    return ok, math.sqrt(err / m)


@njit(**_LEAF)
def _step(P, O, x, tau, F, h, n, xout, W, s, c, D, acc, s0, c0):
    """One substep of the configured method, to locate events.

    The same arithmetic as the substeps of :func:`advance` (the same :func:`_rk4`, with the
    same constant sizes and the same force rows F), so that the located event is a root of
    the integrator's own trajectory.
    """
    if int(O[O_METHOD]) == RK4:
        return rk4_forced_step(P, x, F, h, n, xout, W, s, c, D, acc, s0, c0)
    ok, _ = dopri_step(P, x, tau, h, n, O[O_RTOL], O[O_ATOL], xout, W, s, c, D, acc)
    return ok


# -- geometry -----------------------------------------------------------------------------


@njit(**_BLOCK)
def _trig(x, n, s, c):
    for i in range(n):
        # Read once: the store to s[i] may alias x (numba cannot tell), and x[i] read twice
        # kept LLVM from merging sin and cos into one libm sincos (two calls instead of one).
        v = x[i]
        s[i] = math.sin(v)
        c[i] = math.cos(v)


@njit(**_BLOCK)
def _swing_foot(P, x, n, pos, vel, s, c):
    """Swing-foot position and velocity relative to the stance foot; s, c of x given."""
    K._point(P, K._off(n)[4], s, c, x[n:], pos, vel, n)


@njit(**_BLOCK)
def _guard(P, T, X, x, n, pos, vel, s, c):
    """Swing-foot height above the terrain below it; s, c of x given."""
    _swing_foot(P, x, n, pos, vel, s, c)
    return X[X_FY] + pos[1] - terrain_height(T, X[X_FX] + pos[0])


# -- event log ----------------------------------------------------------------------------


@njit(**_LEAF)
def _event_at(X, Ev, kind, t, value):
    i = int(X[X_NEV])
    if i < Ev.shape[0]:
        Ev[i, 0] = t
        Ev[i, 1] = kind
        Ev[i, 2] = X[X_STEP]
        Ev[i, 3] = value
        Ev[i, 4] = t
        X[X_NEV] = i + 1
    return i


@njit(**_LEAF)
def _episode_at(X, Ev, slot, kind, violated, t, value):
    """One event per contiguous violation: start time, worst (lowest) value, end time."""
    if violated:
        i = int(X[slot])
        if i < 0:
            X[slot] = _event_at(X, Ev, kind, t, value)
        elif i < Ev.shape[0]:
            Ev[i, 3] = min(Ev[i, 3], value)
            Ev[i, 4] = t
    else:
        X[slot] = -1.0


@njit(**_LEAF)
def _terminate_at(X, Ev, status, kind, value):
    X[X_STATUS] = status
    _event_at(X, Ev, kind, X[X_T], value)


# The log's entry points, inlined: each passes its kind, status and slot on as a plain integer
# (``+ 0``), where the literal constants of the call sites (EV_FALL, FELL, ...) made one compile
# of the called function per constant, 22 in all, each a module the driver links (D68).


@njit(**_INLINE)
def _event(X, Ev, kind, t, value):
    return _event_at(X, Ev, kind + 0, t, value)


@njit(**_INLINE)
def _episode(X, Ev, slot, kind, violated, t, value):
    _episode_at(X, Ev, slot + 0, kind + 0, violated, t, value)


@njit(**_INLINE)
def _terminate(X, Ev, status, kind, value):
    _terminate_at(X, Ev, status + 0, kind + 0, value)


# -- support exchange -----------------------------------------------------------------------


@njit(**_LEAF)
def _exchange(Ps, T, RL, O, X, Ev, Im, n, timed_flag, s, c, Da, Xw, pos, vel, buf, dtp, imp, vb):
    """Impact map, admissibility record, relabelling, new stance foot (Tzafestas §2.4).

    ``timed_flag`` is 1.0 for a timed exchange, 0.0 for a touchdown. ``buf`` (2n), ``dtp`` (n),
    ``imp``, ``vb`` (2) are scratch: nothing is allocated.

    Compiled once (docs/decisions.md D68): its callers pass n as a plain integer and the flag
    as a float, where a literal bool and the literal size 5 made four specialisations of it,
    the largest function of the core each, for a call taken once per step.
    """
    timed = timed_flag != 0.0
    stance = int(X[X_STANCE])
    P = Ps[stance]
    x = X[X_STATE : X_STATE + 2 * n]
    for k in range(2 * n):
        buf[k] = x[k]
    th = buf[:n]
    dth = buf[n:]
    if not K.impact_into(P, th, dth, dtp, imp, vb, s, c, Da, Xw):
        _terminate(X, Ev, SINGULAR, EV_SINGULAR, 0.0)
        return
    mu = O[O_MU]
    _trig(x, n, s, c)
    _swing_foot(P, x, n, pos, vel, s, c)
    # Chevallereau eq. (20) in the local ground frames: the impulse against the normal where
    # the new foot lands, the trailing foot's velocity along the normal where it stood.
    it, inn = _local_frame(terrain_slope(T, X[X_FX] + pos[0]), imp[0], imp[1])
    _, vn = _local_frame(terrain_slope(T, X[X_FX]), vb[0], vb[1])
    if mu < 0.0:
        m1 = inn
        m2 = inn
    else:
        m1 = it + mu * inn
        m2 = -it + mu * inn
    m3 = vn
    admissible = m1 > 0.0 and m2 > 0.0 and m3 > 0.0
    t = X[X_T]
    i = int(X[X_NIMP])
    if i < Im.shape[0]:
        row = Im[i]
        row[0] = t
        row[1] = X[X_STEP]
        row[2] = stance
        row[3] = X[X_FX] + pos[0]
        row[4] = X[X_FY] + pos[1]
        row[5] = pos[0]
        row[6] = pos[1]
        row[7] = t - X[X_TSTEP]
        row[8] = 1.0 if timed else 0.0
        row[9] = 1.0 if admissible else 0.0
        row[10] = m1
        row[11] = m2
        row[12] = m3
        row[13] = imp[0]
        row[14] = imp[1]
        row[15] = vb[0]
        row[16] = vb[1]
        for k in range(n):
            row[IMP_FIXED + k] = th[k]
            row[IMP_FIXED + n + k] = dth[k]
            row[IMP_FIXED + 2 * n + k] = dtp[k]
        X[X_NIMP] = i + 1
    _event(X, Ev, EV_EXCHANGE if timed else EV_TOUCHDOWN, t, pos[0])
    duration = t - X[X_TSTEP]
    # Relabel (see Engine.relabel): new link i <- old link perm[i].
    for k in range(n):
        src = int(RL[k])
        v = RL[n + k] * th[src] + RL[2 * n + k]
        if RL[2 * n + k] != 0.0:
            v = (v + math.pi) % (2.0 * math.pi) - math.pi
        x[k] = v
        x[n + k] = RL[n + k] * dtp[src]
    X[X_FX] += pos[0]
    X[X_FY] += pos[1]
    if timed:
        # A timed exchange puts the new support point on the terrain below the swing foot,
        # as Yang's constraints (17)-(18) do: y_h - l cos(theta) = g_s(s_i).
        X[X_FY] = terrain_height(T, X[X_FX])
        if i < Im.shape[0]:
            Im[i, 4] = X[X_FY]
    X[X_STANCE] = 1 - stance
    X[X_STEP] += 1.0
    X[X_TSTEP] = t
    X[X_ARMED] = 0.0
    X[X_ACT_SCUFF] = -1.0
    for k in range(n):
        X[X_STATE + 2 * n + k] = np.nan
    if not admissible:
        _event(X, Ev, EV_INADMISSIBLE, t, min(m1, min(m2, m3)))
        if O[O_CONTACT_STOP] > 0.0:
            X[X_STATUS] = INADMISSIBLE
            return
    if duration < O[O_MINSTEP]:
        X[X_ZENO] += 1.0
        if X[X_ZENO] >= O[O_MAXZENO]:
            _terminate(X, Ev, ZENO, EV_ZENO, duration)
            return
    else:
        X[X_ZENO] = 0.0
    if O[O_STEPS] >= 0.0 and X[X_STEP] >= O[O_STEPS]:
        X[X_STATUS] = DONE_STEPS


# -- monitors -----------------------------------------------------------------------------


@njit(**_BLOCK)
def _contact_checks(O, X, Ev, ft, fn):
    """Lift-off (fn <= 0) and slip (|ft| > mu fn) of the reaction's tangential and normal parts."""
    t = X[X_T]
    _episode(X, Ev, X_ACT_LIFT, EV_LIFTOFF, fn <= 0.0, t, fn)
    mu = O[O_MU]
    slip = False
    margin = 0.0
    if mu >= 0.0:
        margin = min(ft + mu * fn, -ft + mu * fn)
        slip = margin < 0.0
    _episode(X, Ev, X_ACT_SLIP, EV_SLIP, slip, t, margin)
    if O[O_CONTACT_STOP] > 0.0:
        if fn <= 0.0:
            X[X_STATUS] = LIFTOFF
        elif slip:
            X[X_STATUS] = SLIPPED


@njit(**_BLOCK)
def _monitor_contact_on(P, T, O, X, Ev, x, acc0, n, s, c, R):
    """Ground reaction upward and inside the friction cone (Chevallereau eq. (11)-(13)) against
    the local ground normal under the stance foot (a ramp, a tabulated profile; on horizontal
    ground the world frame): the cone and lift-off tests on the reaction's normal and
    tangential parts. ``R`` keeps the world components (the log's); s, c are the sines and
    cosines of x's angles."""
    K._ground_reaction(P, s, c, x[n:], acc0, R, n)
    ft, fn = _local_frame(terrain_slope(T, X[X_FX]), R[0], R[1])
    _contact_checks(O, X, Ev, ft, fn)


@njit(**_BLOCK)
def _monitor_state(P, T, O, X, Ev, x, n, s, c, pos, vel):
    """After each accepted substep: arming, penetration, scuffing, falls, stalls (s, c of x).

    ``pos``, ``vel`` are scratch (the swing foot's, written only while the guard is not armed).
    """
    t = X[X_T]
    # Watched non-foot points (knees, hip, torso top) must stay above the terrain.
    ow = K.watched_offset(P)
    deepest = 0.0
    for k in range(int(P[ow])):
        px = 0.0
        py = 0.0
        row = ow + 1 + k * n
        for j in range(n):
            px += P[row + j] * P[4 + j] * s[j]
            py += P[row + j] * P[4 + n + j] * c[j]
        depth = X[X_FY] + py - terrain_height(T, X[X_FX] + px)
        deepest = min(deepest, depth)
    pen = deepest < -1e-9
    _episode(X, Ev, X_ACT_PEN, EV_PENETRATION, pen, t, deepest)
    if pen and O[O_CONTACT_STOP] > 0.0:
        X[X_STATUS] = COLLISION
        return
    # Hip height and torso angle: a fall ends the run.
    hx = 0.0
    hy = 0.0
    oh = K._off(n)[5]
    for j in range(n):
        hx += P[oh + j] * P[4 + j] * s[j]
        hy += P[oh + j] * P[4 + n + j] * c[j]
    hip = X[X_FY] + hy - terrain_height(T, X[X_FX] + hx)
    if hip < O[O_HIPMIN]:
        _terminate(X, Ev, FELL, EV_FALL, hip)
        return
    torso = x[int(O[O_TORSO])]
    if abs(torso) > O[O_TORSOMAX]:
        _terminate(X, Ev, FELL, EV_FALL, torso)
        return
    if int(O[O_EXCHANGE]) == EX_TOUCHDOWN:
        # The guard's value serves arming and scuffing only, i.e. only while not armed (armed,
        # the advance has just evaluated it at this state for the touchdown test).
        if X[X_ARMED] == 0.0:
            g = _guard(P, T, X, x, n, pos, vel, s, c)
            if pos[0] * O[O_DIRECTION] > O[O_ARMD]:
                X[X_ARMED] = 1.0
            _episode(X, Ev, X_ACT_SCUFF, EV_SCUFF, g < -1e-9, t, g)
        if t - X[X_TSTEP] > O[O_MAXSTEP]:
            _terminate(X, Ev, STALLED, EV_STALL, t - X[X_TSTEP])


# -- advancing one control period -------------------------------------------------------------


@njit(**_LEAF)
def _finite(x):
    for v in x:
        if not math.isfinite(v):
            return False
    return True


#: Substeps whose accepted-state trigonometry is chained by angle addition before libm
#: re-anchors it (each chained substep adds about an ulp; W1 chains 4, a control period).
MAX_CHAIN = 8


@njit(**_FUSED)
def advance(Ps, T, RL, O, X, Ev, Im, tau, t_target, n, ws):
    """Advance the plant from X[X_T] to t_target with tau held; stop early at an exchange.

    The body, :func:`_advance`, is inlined here twice: with the sizes of the catalogue's
    5-link models as constants (LLVM then unrolls every loop over the links: the integrator,
    the guard and the monitors in one function, calling the size-specialised derivative
    ``kernels.state_derivative_forced_into`` four times per substep), and with the sizes read
    at run time for any other model. See docs/simulator.md, "Speed". Under RK4 the force
    rows (E tau, -g mu) of the held torques are formed once per call, into ``W[5]``, and read
    by every derivative of the call and by the event location's substeps.
    """
    k = int(Ps[0, 3])
    if n == 5 and k == 4:
        return _advance(Ps, T, RL, O, X, Ev, Im, tau, t_target, 5, 4, _local_workspace5(ws))
    return _advance(Ps, T, RL, O, X, Ev, Im, tau, t_target, n, k, ws)


@njit(**_INLINE)
def _local_workspace5(ws):
    """ws with the substep's own workspaces on the stack, for 5 links (literal sizes).

    The integrator's stages, trigonometry and guard scratch are private to :func:`_advance`;
    in caller-owned memory every store into them made LLVM reload the parameters, the options
    and the state, which it cannot prove distinct (see ``kernels._stack_array``). The
    exchange's workspaces and ``rr`` (read by the driver) stay the caller's.
    """
    _, _, _, _, _, _, _, _, _, _, Da, Xw, _, _, _, buf, dtp, imp, vb, rr = ws
    s = K._stack_array(1, 5)[0]
    c = K._stack_array(1, 5)[0]
    D = K._stack_array(5, 5)
    acc = K._stack_array(1, 5)[0]
    s0 = K._stack_array(1, 5)[0]
    c0 = K._stack_array(1, 5)[0]
    xnew = K._stack_array(1, 10)[0]
    xtry = K._stack_array(1, 10)[0]
    pos = K._stack_array(1, 2)[0]
    vel = K._stack_array(1, 2)[0]
    W = K._stack_array(8, 10)
    s1 = K._stack_array(1, 5)[0]
    c1 = K._stack_array(1, 5)[0]
    return (s, c, D, acc, s0, c0, xnew, xtry, pos, vel, Da, Xw, W, s1, c1, buf, dtp, imp, vb, rr)


@njit(**_INLINE)
def _advance(Ps, T, RL, O, X, Ev, Im, tau, t_target, n, k, ws):
    """:func:`advance` for n links and k inputs."""
    s, c, D, acc, s0, c0, xnew, xtry, pos, vel, Da, Xw, W, s1, c1, buf, dtp, imp, vb, rr = ws
    x = X[X_STATE : X_STATE + 2 * n]
    mode = int(O[O_EXCHANGE])
    method = int(O[O_METHOD])
    _trig(x, n, s0, c0)  # invariant: s0, c0 hold sin, cos of x's angles
    # The force rows (E tau, -g mu) of the held torques, once per call: 16 derivatives of W1
    # read them. The stance (hence P) changes only at an exchange, which ends the call. W[5]
    # is free under RK4 (the stages use W[0:5]); DOPRI forms its own per derivative.
    F = W[5]
    if method == RK4:
        K._force_rows(Ps[int(X[X_STANCE])], tau, F, n, k)
    chained = 0  # substeps since s0, c0 came from libm (see MAX_CHAIN)
    # The guard at x, once known: the previous substep's g1 (same state, stance and foot).
    g_known = False
    g_x = 0.0
    first = True  # the first substep starts at the sample: its reaction goes to the log (rr)
    while True:
        t = X[X_T]
        if t >= t_target - 1e-13:
            return REACHED
        stance = int(X[X_STANCE])
        P = Ps[stance]
        h_max = t_target - t
        timed_hit = False
        if mode == EX_TIMED:
            t_ex = X[X_TSTEP] + O[O_PERIOD]
            if t_ex - t <= h_max + 1e-13:
                h_max = t_ex - t
                timed_hit = True
        if method == RK4:
            h = min(O[O_H], h_max)
            if h_max - h < 1e-12:  # do not leave a sliver before the target
                h = h_max
            ok = _rk4(P, x, F, h, n, xnew, W, s, c, D, acc, s0, c0)
            X[X_NFEV] += 4
        else:
            h = min(X[X_HLAST], h_max)
            while True:
                ok, err = dopri_step(P, x, tau, h, n, O[O_RTOL], O[O_ATOL], xnew, W, s, c, D, acc)
                X[X_NFEV] += 7
                if not ok or not (err <= 1.0):
                    if h < 1e-14:
                        break
                    fac = 0.2 if not (err == err) else max(0.2, 0.9 * err**-0.2)
                    h *= min(fac, 0.5)
                    continue
                grow = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err**-0.2))
                # A step cut short by the target says nothing about the next step size.
                X[X_HLAST] = max(X[X_HLAST], h * grow) if h >= h_max - 1e-15 else h * grow
                break
            if h < h_max - 1e-13:
                timed_hit = False
        if not ok:
            # Singular only if the mass matrix itself fails at the accepted (finite) state: a
            # failure at a later stage means the step diverged (a torque of 1e300, say), which
            # is a non-finite state, not a singular model.
            if _finite(x) and not K.state_derivative_into(P, x, tau, W[0], s, c, D, acc):
                _terminate(X, Ev, SINGULAR, EV_SINGULAR, 0.0)
            else:
                _terminate(X, Ev, NONFINITE, EV_NONFINITE, 0.0)
            return TERMINATED
        if not _finite(xnew):
            _terminate(X, Ev, NONFINITE, EV_NONFINITE, 0.0)
            return TERMINATED
        # Contact monitors at the substep start, with the stage-1 accelerations W[0, n:].
        _monitor_contact_on(P, T, O, X, Ev, x, W[0, n:], n, s0, c0, vel)
        if first:
            rr[0] = vel[0]
            rr[1] = vel[1]
            first = False
        if X[X_STATUS] != RUNNING:
            return TERMINATED
        if chained < MAX_CHAIN:
            # The accepted state's sines and cosines by angle addition from the substep
            # start's, as the stages do (kernels._shift_trig with delta = xnew - x, libm for a
            # large delta or NaN): no libm call per link and substep. The chain restarts from
            # libm at each call (each sample) and after MAX_CHAIN substeps.
            dlt = W[4]  # free: the integrator's stage scratch
            for i in range(n):
                dlt[i] = xnew[i] - x[i]
            K._shift_trig(s0, c0, xnew, dlt, 1.0, s1, c1, n)
            chained += 1
        else:
            _trig(xnew, n, s1, c1)
            chained = 0
        # Touchdown guard: armed, strictly above before, at or below after.
        g_known_next = False
        g1 = 0.0
        if mode == EX_TOUCHDOWN and X[X_ARMED] > 0.0:
            g0 = g_x if g_known else _guard(P, T, X, x, n, pos, vel, s0, c0)
            g1 = _guard(P, T, X, xnew, n, pos, vel, s1, c1)
            g_known_next = True
            if g0 > 0.0 and g1 <= 0.0:
                # Illinois false position on tau in (0, h]: the integrator's own trajectory.
                a, b, ga, gb = 0.0, h, g0, g1
                side = 0
                for _ in range(200):
                    if b - a <= O[O_TTOL]:
                        break
                    m = (a * gb - b * ga) / (gb - ga)
                    if not (a < m < b) or (b - a) < 1e3 * O[O_TTOL]:
                        m = 0.5 * (a + b)
                    _step(P, O, x, tau, F, m, n, xtry, W, s, c, D, acc, s0, c0)
                    X[X_NFEV] += 4 if method == RK4 else 7
                    _trig(xtry, n, s1, c1)
                    gm = _guard(P, T, X, xtry, n, pos, vel, s1, c1)
                    if gm > 0.0:
                        a, ga = m, gm
                        if side == -1:
                            gb *= 0.5
                        side = -1
                    else:
                        b, gb = m, gm
                        if side == 1:
                            ga *= 0.5
                        side = 1
                _step(P, O, x, tau, F, b, n, xtry, W, s, c, D, acc, s0, c0)
                _trig(xtry, n, s1, c1)
                gb = _guard(P, T, X, xtry, n, pos, vel, s1, c1)
                for i in range(2 * n):
                    x[i] = xtry[i]
                X[X_T] = t + b
                if gb < -1e-6 or riser_near(T, X[X_FX] + pos[0], 1e-6) and vel[1] >= 0.0:
                    # The height jumped: the foot ran into a stair riser, not onto a tread.
                    _terminate(X, Ev, TRIPPED, EV_TRIP, gb)
                    return TERMINATED
                # n + 0: a plain integer, not the literal 5, so one exchange compiles (D68).
                _exchange(Ps, T, RL, O, X, Ev, Im, n + 0, 0.0, s, c, Da, Xw, pos, vel, buf, dtp, imp, vb)
                return IMPACT if X[X_STATUS] == RUNNING else TERMINATED
        for i in range(2 * n):
            x[i] = xnew[i]
        for i in range(n):
            s0[i] = s1[i]
            c0[i] = c1[i]
        g_known = g_known_next
        if g_known:
            g_x = g1
        X[X_T] = t + h
        if timed_hit:
            X[X_T] = X[X_TSTEP] + O[O_PERIOD]
            _exchange(Ps, T, RL, O, X, Ev, Im, n + 0, 1.0, s, c, Da, Xw, pos, vel, buf, dtp, imp, vb)
            return IMPACT if X[X_STATUS] == RUNNING else TERMINATED
        _monitor_state(P, T, O, X, Ev, x, n, s0, c0, pos, vel)
        if X[X_STATUS] != RUNNING:
            return TERMINATED


# -- the driver ---------------------------------------------------------------------------


@njit(**_LEAF)
def _measure(Ps, T, O, X, meas, noise, n):
    P = Ps[int(X[X_STANCE])]
    meas[L.M_T] = X[X_T]
    meas[L.M_TSTEP] = X[X_T] - X[X_TSTEP]
    meas[L.M_STEP] = X[X_STEP]
    meas[L.M_STANCE] = X[X_STANCE]
    fx = X[X_FX]
    meas[L.M_AHEAD] = terrain_height(T, fx + O[O_SENSOR] * O[O_DIRECTION]) - terrain_height(T, fx)
    meas[L.M_FOOTX] = fx
    meas[L.M_FOOTY] = X[X_FY]
    for i in range(2 * n):
        meas[L.M_THETA + i] = X[X_STATE + i] + noise[i]
    K.relative_into(P, meas[L.M_THETA : L.M_THETA + n], meas[L.M_THETA + 2 * n : L.M_THETA + 3 * n])
    K.relative_into(P, meas[L.M_THETA + n : L.M_THETA + 2 * n], meas[L.M_THETA + 3 * n : L.M_THETA + 4 * n])
    for i in range(n):  # the accelerometer (see _accelerometer)
        meas[L.M_THETA + 4 * n + i] = X[X_STATE + 2 * n + i]


@njit(**_LEAF)
def _log(X, Lg, tau, qd, dqd, e, cs, n, n_in, n_cs):
    """One row per sample; the ground reaction columns are written after the sample's advance
    (:func:`_log_reaction`)."""
    i = int(X[X_NLOG])
    row = Lg[i]
    row[C_T] = X[X_T]
    row[C_STANCE] = X[X_STANCE]
    row[C_STEP] = X[X_STEP]
    row[C_FX] = X[X_FX]
    row[C_FY] = X[X_FY]
    o = C_THETA
    for k in range(2 * n):
        row[o + k] = X[X_STATE + k]
    o += 2 * n
    for k in range(n_in):
        row[o + k] = tau[k]
        row[o + n_in + k] = qd[k]
        row[o + 2 * n_in + k] = dqd[k]
        row[o + 3 * n_in + k] = e[k]
    o += 4 * n_in
    for k in range(n_cs):
        row[o + k] = cs[k]
    X[X_NLOG] = i + 1


@njit(**_LEAF)
def _log_reaction(Ps, Lg, row, stance, rr, tau, n, s, c, D, acc):
    """The ground reaction of log row ``row`` under its torques (Chevallereau eq. (11)-(12)).

    ``rr`` holds the reaction the contact monitor computed at the first substep of the
    sample's advance: the sample's state and torques, with the stage-1 accelerations of that
    substep, so the log costs no dynamics evaluation of its own. If the advance took no
    substep or ended before its monitor (rr[1] still NaN), it is evaluated here.
    """
    r = Lg[row]
    if not math.isnan(rr[1]):
        r[C_RX] = rr[0]
        r[C_RY] = rr[1]
        return
    P = Ps[stance]
    th = r[C_THETA : C_THETA + n]
    dth = r[C_THETA + n : C_THETA + 2 * n]
    if K.forward_dynamics_into(P, th, dth, tau, acc, s, c, D):
        K.ground_reaction_into(P, s, c, dth, acc, rr)  # s, c hold th's
        r[C_RX] = rr[0]
        r[C_RY] = rr[1]
    else:
        r[C_RX] = np.nan
        r[C_RY] = np.nan


@njit(**_LEAF)
def split_log(rows, n, n_in, t, stance, step, foot, reaction, theta, dtheta, tau, qd, dqd, e, internal):
    """The log rows' columns into the Result's arrays (preallocated, C-contiguous), in one
    sweep over the rows: numpy's copy of each column block reads the rows once per block
    (~2x slower for W1's 2484 rows). Internal-state columns: ``internal.shape[1]``."""
    n_cs = internal.shape[1]
    for i in range(rows.shape[0]):
        r = rows[i]
        t[i] = r[C_T]
        stance[i] = int(r[C_STANCE])
        step[i] = int(r[C_STEP])
        foot[i, 0] = r[C_FX]
        foot[i, 1] = r[C_FY]
        reaction[i, 0] = r[C_RX]
        reaction[i, 1] = r[C_RY]
        o = C_THETA
        for k in range(n):
            theta[i, k] = r[o + k]
            dtheta[i, k] = r[o + n + k]
        o += 2 * n
        for k in range(n_in):
            tau[i, k] = r[o + k]
            qd[i, k] = r[o + n_in + k]
            dqd[i, k] = r[o + 2 * n_in + k]
            e[i, k] = r[o + 3 * n_in + k]
        o += 4 * n_in
        for k in range(n_cs):
            internal[i, k] = r[o + k]


@njit(**_LEAF)
def _accelerometer(Ps, X, tau, n, s, c, D, acc):
    """Link accelerations right after this sample's torques are applied.

    Reported with the *next* measurement (an ideal accelerometer read just after
    actuation, the q_ddot that Yang's adaptation law assumes measurable, §II).
    """
    P = Ps[int(X[X_STANCE])]
    x = X[X_STATE : X_STATE + 2 * n]
    o = X_STATE + 2 * n
    if K.forward_dynamics_into(P, x[:n], x[n:], tau, acc, s, c, D):
        for i in range(n):
            X[o + i] = acc[i]
    else:
        for i in range(n):
            X[o + i] = np.nan


def scratch_size(n: int, n_in: int) -> int:
    """Floats of scratch :func:`drive` carves its workspaces from."""
    return 36 * n + 2 * n * n + (n + 2) * (n + 2) + 4 * (n + 2) + 10 + 6 * n_in


@njit(**_LEAF)
def _carve(buf, start, count):
    return buf[start : start + count], start + count


@njit(**_INLINE)
def _matrices(scratch, n):
    """The loop's 2-D workspaces (D, Da, Xw, W), carved from the start of ``scratch``."""
    o = 0
    flatD, o = _carve(scratch, o, n * n)
    flatDa, o = _carve(scratch, o, (n + 2) * (n + 2))
    flatXw, o = _carve(scratch, o, 4 * (n + 2))
    flatW, o = _carve(scratch, o, 16 * n)
    D = flatD.reshape((n, n))
    Da = flatDa.reshape((n + 2, n + 2))
    return D, Da, flatXw.reshape((4, n + 2)), flatW.reshape((8, 2 * n))


@njit(**_INLINE)
def _workspaces(scratch, n, n_in, D, Da, Xw, W):
    """The loop's workspaces, the 2-D ones given (:func:`_matrices`), the others carved from
    ``scratch`` after them: the substep workspaces ``ws`` of :func:`advance`, the law's
    scratch ``wk`` and the sample's torques, reference and error. (Reshaping costs a call:
    a batch that builds the workspaces at every sample passes its own 2-D arrays.)"""
    o = n * n + (n + 2) * (n + 2) + 4 * (n + 2) + 16 * n
    s, o = _carve(scratch, o, n)
    c, o = _carve(scratch, o, n)
    acc, o = _carve(scratch, o, n)
    s0, o = _carve(scratch, o, n)
    c0, o = _carve(scratch, o, n)
    xnew, o = _carve(scratch, o, 2 * n)
    xtry, o = _carve(scratch, o, 2 * n)
    pos, o = _carve(scratch, o, 2)
    vel, o = _carve(scratch, o, 2)
    s1, o = _carve(scratch, o, n)
    c1, o = _carve(scratch, o, n)
    buf, o = _carve(scratch, o, 2 * n)
    dtp, o = _carve(scratch, o, n)
    imp, o = _carve(scratch, o, 2)
    vb, o = _carve(scratch, o, 2)
    rr, o = _carve(scratch, o, 2)
    ws = (s, c, D, acc, s0, c0, xnew, xtry, pos, vel, Da, Xw, W, s1, c1, buf, dtp, imp, vb, rr)
    wk, o = _carve(scratch, o, 2 * n_in + 6 * n + n * n)  # control-law scratch
    tau, o = _carve(scratch, o, n_in)
    qd, o = _carve(scratch, o, n_in)
    dqd, o = _carve(scratch, o, n_in)
    e, o = _carve(scratch, o, n_in)
    return ws, wk, tau, qd, dqd, e


#: :func:`_begin_sample`'s code for "advance the plant to the next sample".
GO = -1


@njit(**_INLINE)
def _begin_sample(Ps, T, O, LIM, X, Lg, Ev, Im, kind, cp, cs, rp, noise_meas, noise_tau, ext, meas, n, n_in,
                  ws, wk, tau, qd, dqd, e):  # fmt: skip
    """One sample up to the plant's advance: measure, control, limit, log (Tzafestas §4.2).

    Returns GO (the torques are in ``tau``, the log row written: advance the plant to
    :func:`_next_sample_time`), or a driver code: DONE (the run ended here), NEED_TAU (a
    Python controller must run), BUFFER_FULL.
    """
    s, c, D, acc, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, rr = ws
    n_cs = cs.shape[0]
    if X[X_STATUS] != RUNNING:
        return DONE
    k = int(X[X_K])
    if (
        X[X_NLOG] + 2 > Lg.shape[0]
        or X[X_NEV] + 8 > Ev.shape[0]
        or X[X_NIMP] + 2 > Im.shape[0]
        or k >= noise_meas.shape[0]
    ):
        return BUFFER_FULL
    _measure(Ps, T, O, X, meas, noise_meas[k], n)
    if kind == L.EXTERNAL:
        if X[X_HAVE_TAU] == 0.0:
            return NEED_TAU
        X[X_HAVE_TAU] = 0.0
        for j in range(n_in):
            tau[j] = ext[j]
            qd[j] = ext[n_in + j]
            dqd[j] = ext[2 * n_in + j]
            e[j] = ext[3 * n_in + j]
    else:
        L.control_law(kind, cp, cs, rp, meas, n, tau, qd, dqd, e, wk)
    for j in range(n_in):
        v = tau[j] + noise_tau[k, j]
        tau[j] = min(max(v, -LIM[j]), LIM[j])
    X[X_K] = k + 1
    if not _finite(tau):
        _log(X, Lg, tau, qd, dqd, e, cs, n, n_in, n_cs)
        Lg[int(X[X_NLOG]) - 1, C_RX] = np.nan
        Lg[int(X[X_NLOG]) - 1, C_RY] = np.nan
        _terminate(X, Ev, NONFINITE, EV_NONFINITE, 0.0)
        return DONE
    _log(X, Lg, tau, qd, dqd, e, cs, n, n_in, n_cs)
    rr[0] = np.nan
    rr[1] = np.nan
    if O[O_ACCEL] > 0.0:  # one more dynamics evaluation: only for controllers that read it
        _accelerometer(Ps, X, tau, n, s, c, D, acc)
    return GO


@njit(**_INLINE)
def _next_sample_time(O, X):
    """The end of the current sample: the next point of the control grid, or the run's end."""
    t_next = (X[X_GRID] + 1.0) * O[O_DT]
    if t_next > O[O_TEND]:
        t_next = O[O_TEND]
    return t_next


@njit(**_INLINE)
def _end_sample(code, Ps, O, X, Lg, kind, cp, cs, n, n_in, row, stance, ws, tau, qd, dqd, e):
    """After the plant's advance (``code`` from :func:`advance`): the log row's ground
    reaction, the control grid, the law told of an impact, the final row of an ended run.
    Returns DONE if the run has ended, else GO."""
    s, c, D, acc, _, _, _, _, _, _, _, _, _, _, _, _, _, _, _, rr = ws
    _log_reaction(Ps, Lg, row, stance, rr, tau, n, s, c, D, acc)
    if code == REACHED:
        if X[X_T] >= (X[X_GRID] + 1.0) * O[O_DT] - 1e-12:
            X[X_GRID] += 1.0
        if X[X_T] >= O[O_TEND] - 1e-12:
            X[X_STATUS] = DONE_DURATION
    elif code == IMPACT:
        X[X_HADIMPACT] = 1.0
        if kind != L.EXTERNAL:
            L.control_on_impact(kind, cp, cs)
    if X[X_STATUS] != RUNNING:
        # Keep the final state: one last row. No sample is taken there, so its torque,
        # reference and error columns are NaN rather than copies of the previous sample.
        for j in range(n_in):
            tau[j] = np.nan
            qd[j] = np.nan
            dqd[j] = np.nan
            e[j] = np.nan
        _log(X, Lg, tau, qd, dqd, e, cs, n, n_in, cs.shape[0])
        Lg[int(X[X_NLOG]) - 1, C_RX] = np.nan
        Lg[int(X[X_NLOG]) - 1, C_RY] = np.nan
        return DONE
    return GO


@njit(**_LEAF)
def drive(Ps, T, RL, O, LIM, X, Lg, Ev, Im, kind, cp, cs, rp, noise_meas, noise_tau, ext, meas, scratch):
    """Run samples until the run ends (DONE), a Python controller is needed (NEED_TAU) or a
    buffer is full (BUFFER_FULL).

    ``ext`` carries a Python controller's output: [tau (n_in), q_d, dq_d, e (n_in each)].
    ``scratch`` (:func:`scratch_size` floats) holds every workspace, so the whole loop runs
    without allocation or reference counting.
    """
    n = int(Ps[0, 0])
    n_in = int(Ps[0, 3])
    if scratch.shape[0] < 36 * n + 2 * n * n + (n + 2) * (n + 2) + 4 * (n + 2) + 10 + 6 * n_in:
        return BAD_SCRATCH  # no bounds checks below: refuse rather than overrun
    D, Da, Xw, W = _matrices(scratch, n)
    ws, wk, tau, qd, dqd, e = _workspaces(scratch, n, n_in, D, Da, Xw, W)
    while True:
        code = _begin_sample(Ps, T, O, LIM, X, Lg, Ev, Im, kind, cp, cs, rp, noise_meas, noise_tau, ext, meas,
                             n, n_in, ws, wk, tau, qd, dqd, e)  # fmt: skip
        if code != GO:
            return code
        row = int(X[X_NLOG]) - 1
        stance = int(X[X_STANCE])
        code = advance(Ps, T, RL, O, X, Ev, Im, tau, _next_sample_time(O, X), n, ws)
        if _end_sample(code, Ps, O, X, Lg, kind, cp, cs, n, n_in, row, stance, ws, tau, qd, dqd, e) == DONE:
            return DONE


@njit(**_INLINE)
def robot_views(i, n, n_in, T, t_off, Lg, lg_off, lg_w, Ev, ev_off, Im, im_off, im_w, cp, cp_off, cs, cs_off,
                rp, rp_off, nm, nm_off, nt, nt_off):  # fmt: skip
    """Robot i's terrain, log, events, impacts, law parameters and state, reference and
    noise: the slices ``[off[i], off[i+1])`` of the flat arrays of a batch, the 2-D ones
    reshaped (``Lg`` to ``lg_w[i]`` columns, ``Ev`` to :data:`EV_WIDTH`, ``Im`` to
    ``im_w[i]``, ``nm`` to 2n, ``nt`` to n_in)."""
    lg = Lg[lg_off[i] : lg_off[i + 1]]
    ev = Ev[ev_off[i] : ev_off[i + 1]]
    im = Im[im_off[i] : im_off[i + 1]]
    a = nm[nm_off[i] : nm_off[i + 1]]
    b = nt[nt_off[i] : nt_off[i + 1]]
    return (
        T[t_off[i] : t_off[i + 1]],
        lg.reshape((lg.shape[0] // lg_w[i], lg_w[i])),
        ev.reshape((ev.shape[0] // EV_WIDTH, EV_WIDTH)),
        im.reshape((im.shape[0] // im_w[i], im_w[i])),
        cp[cp_off[i] : cp_off[i + 1]],
        cs[cs_off[i] : cs_off[i + 1]],
        rp[rp_off[i] : rp_off[i + 1]],
        a.reshape((a.shape[0] // (2 * n), 2 * n)),
        b.reshape((b.shape[0] // n_in, n_in)),
    )


@njit(parallel=True, cache=True, nogil=True, error_model="numpy")
def drive_many(Ps, T, t_off, RL, O, LIM, X, Lg, lg_off, lg_w, Ev, ev_off, Im, im_off, im_w, kinds, cp, cp_off,
               cs, cs_off, rp, rp_off, nm, nm_off, nt, nt_off, ext, meas, scratch, codes):  # fmt: skip
    """:func:`drive` for N robots in one call, ``numba.prange`` over them (threads).

    Robot i's arrays are rows i of the stacked ``Ps, O, LIM, X, ext, meas, scratch`` and the
    slices ``[off[i], off[i+1])`` of the flat ``T, Lg, Ev, Im, cp, cs, rp, nm, nt`` (the 2-D
    ones reshaped to ``w[i]`` columns; ``Ev`` has :data:`EV_WIDTH`, ``nm`` 2n and ``nt``
    n_in). Each robot runs the very function :func:`drive` on its own memory, so its
    arithmetic does not depend on the thread that runs it nor on the other robots: the
    results are those of N separate :func:`drive` calls. ``codes[i]`` gets its return code.
    """
    n = int(Ps[0, 0, 0])
    n_in = int(Ps[0, 0, 3])
    for i in prange(X.shape[0]):
        Ti, lg, ev, im, cpi, csi, rpi, nmi, nti = robot_views(
            i, n, n_in, T, t_off, Lg, lg_off, lg_w, Ev, ev_off, Im, im_off, im_w, cp, cp_off, cs, cs_off,
            rp, rp_off, nm, nm_off, nt, nt_off,
        )  # fmt: skip
        codes[i] = drive(Ps[i], Ti, RL, O[i], LIM[i], X[i], lg, ev, im, kinds[i], cpi, csi, rpi, nmi, nti,
                         ext[i], meas[i], scratch[i])  # fmt: skip
