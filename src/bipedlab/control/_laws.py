"""Compiled control laws of the built-in controllers, dispatched by kind.

The simulator's compiled loop calls :func:`control_law` every sample, and
:func:`control_on_impact` after every support exchange. A built-in controller's Python class
(:mod:`.pd`, :mod:`.computed_torque`) packs its parameters into ``cp`` and its internal state
into ``cs``; its ``compute`` method calls the same compiled law, so the fast and the readable
path are one code.

Measurement layout (written by the simulator, see ``Measurement``):
``[t, t_step, step, stance, terrain_ahead, foot_x, foot_y, theta(n), dtheta(n), q(n), dq(n),
ddtheta(n)]``.
"""

from __future__ import annotations

from numba import njit

from ..dynamics import kernels as K
from ..gaits.reference import reference_eval

PASSIVE, PD, COMPUTED_TORQUE, EXTERNAL = 0, 1, 2, 3
M_T, M_TSTEP, M_STEP, M_STANCE, M_AHEAD, M_FOOTX, M_FOOTY, M_THETA = range(8)

_JIT = dict(cache=True, nogil=True, error_model="numpy")
#: The laws allocate nothing (scratch comes from the caller): no reference counting.
_LEAF = dict(_JIT, _nrt=False)
#: Bodies inlined into a leaf that fixes the model size (see :func:`computed_torque`).
_INLINE = dict(_JIT, inline="always")


def workspace_size(n: int, n_in: int) -> int:
    """Scratch floats :func:`control_law` needs."""
    return 2 * n_in + 6 * n + n * n


@njit(**_LEAF)
def tracking_errors(cp, rp, meas, n, qd, dqd, ddqd, e, de):
    """Reference of the tracked joints and the errors e = q - q_d, de = dq - dq_d.

    ``cp[1:1+n_in]`` holds the indices (into q) of the tracked joints.
    """
    n_in = int(cp[0])
    reference_eval(rp, meas[M_TSTEP], int(meas[M_STEP]), qd, dqd, ddqd)
    q0 = M_THETA + 2 * n
    for j in range(n_in):
        idx = int(cp[1 + j])
        e[j] = meas[q0 + idx] - qd[j]
        de[j] = meas[q0 + n + idx] - dqd[j]


@njit(**_LEAF)
def control_law(kind, cp, cs, rp, meas, n, tau, qd, dqd, e, wk):
    """tau for one sample; also writes the reference q_d, dq_d and the error e.

    cp layout: [n_in, joint indices (n_in), Kp (n_in), Kd (n_in), ...kind-specific].
    ``wk`` is caller-owned scratch of at least :func:`workspace_size` floats, so that the
    law allocates nothing at 500 Hz.
    """
    n_in = int(cp[0])
    if kind == PASSIVE:
        for j in range(n_in):
            tau[j] = 0.0
            qd[j] = 0.0
            dqd[j] = 0.0
            e[j] = 0.0
        return
    ddqd = wk[:n_in]
    de = wk[n_in : 2 * n_in]
    tracking_errors(cp, rp, meas, n, qd, dqd, ddqd, e, de)
    kp = 1 + n_in
    kd = kp + n_in
    if kind == PD:
        # Local decoupled PD (Tzafestas §4.2): each joint its own PD loop.
        for j in range(n_in):
            tau[j] = -cp[kp + j] * e[j] - cp[kd + j] * de[j]
        return
    if kind == COMPUTED_TORQUE:
        computed_torque(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk[2 * n_in :])


@njit(**_LEAF)
def computed_torque(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk):
    """:func:`_computed_torque`, with constant sizes for the catalogue's 5-link models.

    As the dynamics kernels do (see :mod:`bipedlab.dynamics.kernels`): LLVM then unrolls the
    loops over the links and keeps the mass matrix in registers.
    """
    if n == 5 and int(cp[0]) == 4:
        _computed_torque(cp, cs, meas, 5, 4, qd, dqd, ddqd, e, de, tau, wk)
    else:
        _computed_torque(cp, cs, meas, n, int(cp[0]), qd, dqd, ddqd, e, de, tau, wk)


@njit(**_INLINE)
def _computed_torque(cp, cs, meas, n, n_in, qd, dqd, ddqd, e, de, tau, wk):
    """Computed torque with the estimated model (Tzafestas eq. (22), (24), (60a)-(60b)).

    The tracked outputs are z_j = (R_out theta)_j for the actuated joints' rows j (by default
    R_out = R, the joint coordinates; Tzafestas's eq. (59), q_r2 = theta2, is R_out with the
    torso angle theta3 in the stance hip's row). u_j = ddz_d - K_D de - K_P e (eq. (60b)); with
    an unactuated ground joint, the free output's acceleration is chosen so that the ground
    joint's generalized force vanishes, T_q0 = S_0^T T = 0 (eq. (60a)), S = R^-1; then
    T = D_hat theta_ddot + h_hat + G_hat with theta_ddot = S_out z_ddot, and tau = S_act^T T.
    With a blend time T_b > 0, the errors of the step's first sample, e0 and de0 (right after
    the impact), are faded out by a quintic correction p(t) = e0 h0(t/T_b) + de0 T_b h1(t/T_b)
    added to the reference (h0, h1 and their first two derivatives vanish at t = T_b), so that
    the law starts each step without an error step (no torque spike at the exchange).
    cp after the gains: [size, S (n*n), S_out (n*n), R_out (n*n), T_b, P_hat 0, P_hat 1].
    cs: [commanded acceleration of the free output, step of the captured errors, e0, de0].
    """
    kp = 1 + n_in
    kd = kp + n_in
    base = kd + n_in
    size = int(cp[base])
    oS = base + 1
    oSo = oS + n * n
    oRo = oSo + n * n
    oTb = oRo + n * n
    oP = oTb + 1
    stance = int(meas[M_STANCE])
    P = cp[oP + stance * size : oP + (stance + 1) * size]
    th = meas[M_THETA : M_THETA + n]
    dth = meas[M_THETA + n : M_THETA + 2 * n]
    s = wk[:n]
    c = wk[n : 2 * n]
    b = wk[2 * n : 3 * n]
    qdd = wk[3 * n : 4 * n]
    acc = wk[4 * n : 5 * n]
    T = wk[5 * n : 6 * n]
    D = wk[6 * n : 6 * n + n * n].reshape((n, n))
    # Errors of the tracked outputs z = R_out theta (the same as q when R_out = R).
    for j in range(n_in):
        idx = int(cp[1 + j])
        z = 0.0
        dz = 0.0
        for k in range(n):
            z += cp[oRo + idx * n + k] * th[k]
            dz += cp[oRo + idx * n + k] * dth[k]
        e[j] = z - qd[j]
        de[j] = dz - dqd[j]
    K._trig(th, s, c, n)
    K._mass_lower(P, s, c, D, n)
    for i in range(n):
        for j in range(i):
            D[j, i] = D[i, j]
        b[i] = K._bias_row(P, s, c, dth, 0, n, i)
    tb = cp[oTb]
    t = meas[M_TSTEP]
    if tb > 0.0 and cs[1] != meas[M_STEP]:
        cs[1] = meas[M_STEP]
        for j in range(n_in):
            cs[2 + j] = e[j]
            cs[2 + n_in + j] = de[j]
    blend = tb > 0.0 and t < tb
    h0 = h0d = h0dd = h1 = h1d = h1dd = 0.0
    if blend:
        x = t / tb
        x2 = x * x
        x3 = x2 * x
        h0 = 1.0 - 10.0 * x3 + 15.0 * x3 * x - 6.0 * x3 * x2
        h0d = (-30.0 * x2 + 60.0 * x3 - 30.0 * x3 * x) / tb
        h0dd = (-60.0 * x + 180.0 * x2 - 120.0 * x3) / (tb * tb)
        h1 = tb * (x - 6.0 * x3 + 8.0 * x3 * x - 3.0 * x3 * x2)
        h1d = 1.0 - 18.0 * x2 + 32.0 * x3 - 15.0 * x3 * x
        h1dd = (-36.0 * x + 96.0 * x2 - 60.0 * x3) / tb
    # Desired output accelerations (eq. (60b)); the free output (index 0) filled in below.
    for i in range(n):
        qdd[i] = 0.0
    for j in range(n_in):
        ej, dej, ddj = e[j], de[j], ddqd[j]
        if blend:
            e0, de0 = cs[2 + j], cs[2 + n_in + j]
            ej -= e0 * h0 + de0 * h1
            dej -= e0 * h0d + de0 * h1d
            ddj += e0 * h0dd + de0 * h1dd
        qdd[int(cp[1 + j])] = ddj - cp[kd + j] * dej - cp[kp + j] * ej
    if n_in < n:
        # theta_ddot = So0 zdd0 + So_rest u;  S0^T (D theta_ddot + b) = 0  (eq. (60a)).
        for i in range(n):
            v = 0.0
            for j in range(1, n):
                v += cp[oSo + i * n + j] * qdd[j]
            acc[i] = v
        num = 0.0
        den = 0.0
        for i in range(n):
            w = b[i]
            w0 = 0.0
            for k in range(n):
                w += D[i, k] * acc[k]
                w0 += D[i, k] * cp[oSo + k * n]
            num += cp[oS + i * n] * w
            den += cp[oS + i * n] * w0
        qdd[0] = -num / den
        cs[0] = qdd[0]
    for i in range(n):
        v = 0.0
        for j in range(n):
            v += cp[oSo + i * n + j] * qdd[j]
        acc[i] = v
    for i in range(n):
        v = b[i]
        for k in range(n):
            v += D[i, k] * acc[k]
        T[i] = v
    # T_q = S^T T in the joint coordinates; the actuated joints' entries are the torques.
    for j in range(n_in):
        idx = int(cp[1 + j])
        v = 0.0
        for i in range(n):
            v += cp[oS + i * n + idx] * T[i]
        tau[j] = v


@njit(**_LEAF)
def control_on_impact(kind, cp, cs):
    """Told of every support exchange; the built-in laws keep no state across it."""
    return
