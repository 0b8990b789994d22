"""Compiled control laws of the built-in controllers, dispatched by kind.

The simulator's compiled loop calls :func:`control_law` every sample, and
:func:`control_on_impact` after every support exchange. A built-in controller's Python class
(:mod:`.pd`, :mod:`.computed_torque`, :mod:`.sliding_mode`) packs its parameters into ``cp``
and its internal state into ``cs``; its ``compute`` method calls the same compiled law, so the
fast and the readable path are one code.

Measurement layout (written by the simulator, see ``Measurement``):
``[t, t_step, step, stance, terrain_ahead, foot_x, foot_y, theta(n), dtheta(n), q(n), dq(n),
ddtheta(n)]``.
"""

from __future__ import annotations

import math

from .._jit import njit
from ..dynamics import kernels as K
from ..gaits.reference import reference_eval_at

PASSIVE, PD, COMPUTED_TORQUE, EXTERNAL, SLIDING_MODE = 0, 1, 2, 3, 4
#: Sliding mode's readings of the integral (cp's last two entries, see :func:`sliding_mode`):
#: its constant set at every step's first sample or once at t = 0; outside the window the
#: integral frozen, reset to 0, or held but left out of s.
SMC_RESET_STEP, SMC_RESET_NEVER = 0, 1
SMC_OUTSIDE_FREEZE, SMC_OUTSIDE_RESET, SMC_OUTSIDE_DROP = 0, 1, 2
M_T, M_TSTEP, M_STEP, M_STANCE, M_AHEAD, M_FOOTX, M_FOOTY, M_THETA = range(8)

_JIT = dict(cache=True, nogil=True, error_model="numpy")
#: The laws allocate nothing (scratch comes from the caller): no reference counting.
_LEAF = dict(_JIT, _nrt=False)
#: Bodies inlined into a leaf that fixes the model size (see :func:`computed_torque`).
_INLINE = dict(_JIT, inline="always")
#: The laws' shared pieces (output errors, blend weights, output torques): compiled once and
#: called by each law, not inlined (docs/decisions.md D60); no contraction, stated.
_BLOCK = dict(_LEAF, fastmath=False)


def workspace_size(n: int, n_in: int) -> int:
    """Scratch floats :func:`control_law` needs."""
    return 2 * n_in + 6 * n + n * n


@njit(**_BLOCK)
def _output_errors(cp, oRo, th, dth, n, n_in, qd, dqd, e, de):
    """e = z - z_d, de = dz - dz_d of the tracked outputs z = R_out theta (q when R_out = R)."""
    for j in range(n_in):
        idx = int(cp[1 + j])
        z = 0.0
        dz = 0.0
        for k in range(n):
            z += cp[oRo + idx * n + k] * th[k]
            dz += cp[oRo + idx * n + k] * dth[k]
        e[j] = z - qd[j]
        de[j] = dz - dqd[j]


@njit(**_BLOCK)
def _blend_weights(t, tb):
    """h0, h1 and their first two time derivatives at t in [0, T_b] (the step-start blend).

    h0(0) = 1, h1'(0) = 1, and h0, h1 with two derivatives vanish at t = T_b (quintics).
    """
    x = t / tb
    x2 = x * x
    x3 = x2 * x
    h0 = 1.0 - 10.0 * x3 + 15.0 * x3 * x - 6.0 * x3 * x2
    h0d = (-30.0 * x2 + 60.0 * x3 - 30.0 * x3 * x) / tb
    h0dd = (-60.0 * x + 180.0 * x2 - 120.0 * x3) / (tb * tb)
    h1 = tb * (x - 6.0 * x3 + 8.0 * x3 * x - 3.0 * x3 * x2)
    h1d = 1.0 - 18.0 * x2 + 32.0 * x3 - 15.0 * x3 * x
    h1dd = (-36.0 * x + 96.0 * x2 - 60.0 * x3) / tb
    return h0, h0d, h0dd, h1, h1d, h1dd


@njit(**_BLOCK)
def _output_torques(cp, oS, oSo, n, n_in, D, b, qdd, acc, T, cs, tau):
    """Torques for the output accelerations qdd with the estimated D, b (Tzafestas (60a)-(60b)).

    With an unactuated ground joint, qdd[0] (the free output) is chosen so that
    T_q0 = S_0^T (D theta_ddot + b) = 0 and logged in cs[0]; then T = D S_out qdd + b and
    tau = S_act^T T. ``acc`` and ``T`` are scratch of n floats.
    """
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
def tracking_errors(cp, rp, meas, n, qd, dqd, ddqd, e, de):
    """Reference of the tracked joints and the errors e = q - q_d, de = dq - dq_d.

    ``cp[1:1+n_in]`` holds the indices (into q) of the tracked joints.
    """
    n_in = int(cp[0])
    # The stance foot's position: a reference with landing feedback reads the foot's place on its tread.
    reference_eval_at(rp, meas[M_TSTEP], int(meas[M_STEP]), meas[M_FOOTX], qd, dqd, ddqd)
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
    if kind == PD:
        joint_pd(cp, meas, n, qd, dqd, e, de, tau)
        return
    if kind == COMPUTED_TORQUE:
        computed_torque(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk[2 * n_in :])
    elif kind == SLIDING_MODE:
        sliding_mode(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk[2 * n_in :])


@njit(**_LEAF)
def joint_pd(cp, meas, n, qd, dqd, e, de, tau):
    """Local decoupled PD (Tzafestas §4.2): tau_j = -K_P,j e_j - K_D,j de_j, joint by joint.

    Without outputs, e = q - q_d (``tracking_errors``). With tracked outputs z = R_out theta
    (cp after the gains: per actuated joint j its row of R_out, then g_j), the error of
    output j is e_z = z_j - z_d,j, and the joint's own error is e_j = e_z / g_j with
    g_j = dz_j/dq_j at fixed other joints, (R_out R^-1)[j, j]. For the torso output of
    eq. (59) (z = theta3 in the stance hip's row) g = -1, so e_2 = -theta3 + theta3_d:
    exactly q2 - q_r2 with q_r2 = theta2 - theta3_d, the paper's stance-hip error. The
    logged error is e_z, as computed torque logs it.
    """
    n_in = int(cp[0])
    kp = 1 + n_in
    kd = kp + n_in
    base = kd + n_in
    outputs = cp.shape[0] > base
    if outputs:
        th = M_THETA
        for j in range(n_in):
            row = base + j * (n + 1)
            z = 0.0
            dz = 0.0
            for k in range(n):
                z += cp[row + k] * meas[th + k]
                dz += cp[row + k] * meas[th + n + k]
            e[j] = z - qd[j]
            de[j] = dz - dqd[j]
    for j in range(n_in):
        g = cp[base + j * (n + 1) + n] if outputs else 1.0
        tau[j] = -(cp[kp + j] * e[j] + cp[kd + j] * de[j]) / g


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
    _output_errors(cp, oRo, th, dth, n, n_in, qd, dqd, e, de)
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
        h0, h0d, h0dd, h1, h1d, h1dd = _blend_weights(t, tb)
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
    _output_torques(cp, oS, oSo, n, n_in, D, b, qdd, acc, T, cs, tau)


@njit(**_LEAF)
def control_on_impact(kind, cp, cs):
    """Told of every support exchange; the built-in laws keep no state across it."""
    return


# -- sliding mode (Tzafestas §3.2-3.3, §4.4) ------------------------------------------------------
# The bounds below read the inertia coefficients of the engine: D_ab = M_ab g_ab(theta) with
# g_ab = sx_a c_a sx_b c_b + sy_a s_a sy_b s_b (a != b, g_aa = 1), (h + G)_a = sum_b M_ab
# Gamma_ab dtheta_b^2 - g mu_a sy_a s_a with Gamma_ab = sy_a s_a sy_b c_b - sx_a c_a sx_b s_b
# (dynamics/layout.py). D, h and G are linear in (M, mu), so a box of M and mu (from the box of
# masses, inertias, lengths and COM distances, SlidingMode.parameter_box) bounds D_z and H_z in
# the tracked outputs z = R_out theta exactly: D_z = S_out^T D S_out, H_z = S_out^T (h + G).
# ``B`` holds the box: [M_lo (n*n), M_hi (n*n), mu_lo (n), mu_hi (n)].


@njit(**_LEAF)
def _trig_factor(P, s, c, n, a, b):
    """g_ab of D_ab = M_ab g_ab (1 on the diagonal)."""
    if a == b:
        return 1.0
    osx = 4
    osy = osx + n
    return P[osx + a] * c[a] * P[osx + b] * c[b] + P[osy + a] * s[a] * P[osy + b] * s[b]


@njit(**_LEAF)
def smc_diagonal_interval(P, B, So, n, s, c, i):
    """(D_hat_z[i,i], lower, upper bound of the true D_z[i,i]) over the parameter box.

    D_z[i,i] = sum_{a<=b} w_ab M_ab, w_aa = S_ai^2, w_ab = 2 S_ai S_bi g_ab (a < b): linear in
    the (independent) upper-triangle entries of M, so the interval is exact for the box of M.
    """
    oM = 4 + 2 * n
    hat = 0.0
    lo = 0.0
    hi = 0.0
    for a in range(n):
        for b in range(a, n):
            w = So[a * n + i] * So[b * n + i] * _trig_factor(P, s, c, n, a, b)
            if a != b:
                w *= 2.0
            if w == 0.0:
                continue
            hat += w * P[oM + a * n + b]
            m_lo = B[a * n + b]
            m_hi = B[n * n + a * n + b]
            if w > 0.0:
                lo += w * m_lo
                hi += w * m_hi
            else:
                lo += w * m_hi
                hi += w * m_lo
    return hat, lo, hi


@njit(**_LEAF)
def _dm(P, B, n, a, b):
    """Largest |M_ab - M_hat_ab| over the box."""
    m = P[4 + 2 * n + a * n + b]
    return max(B[n * n + a * n + b] - m, m - B[a * n + b])


@njit(**_LEAF)
def smc_coupling_bound(P, B, So, n, s, c, i, j):
    """Upper bound of |Delta D_z[i,j]| = |sum_ab S_ai S_bj g_ab Delta M_ab| over the box."""
    acc = 0.0
    for a in range(n):
        for b in range(a, n):
            g = _trig_factor(P, s, c, n, a, b)
            w = So[a * n + i] * So[b * n + j] * g
            if a != b:
                w += So[b * n + i] * So[a * n + j] * g
            acc += abs(w) * _dm(P, B, n, a, b)
    return acc


@njit(**_LEAF)
def smc_bias_bound(P, B, So, n, s, c, dth, i):
    """Upper bound of |Delta H_z[i]|, H = h + G, over the box (Tzafestas §4.4, Delta H_q^a).

    H_z[i] = sum_a S_ai (sum_{b != a} M_ab Gamma_ab dtheta_b^2 - g mu_a sy_a s_a); the
    coefficient of M_ab (a < b) collects S_ai Gamma_ab dtheta_b^2 + S_bi Gamma_ba dtheta_a^2.
    """
    osx = 4
    osy = osx + n
    omu = 4 + 2 * n + n * n
    n2 = n * n
    acc = 0.0
    for a in range(n):
        for b in range(a + 1, n):
            gab = P[osy + a] * s[a] * P[osy + b] * c[b] - P[osx + a] * c[a] * P[osx + b] * s[b]
            gba = P[osy + b] * s[b] * P[osy + a] * c[a] - P[osx + b] * c[b] * P[osx + a] * s[a]
            w = So[a * n + i] * gab * dth[b] * dth[b] + So[b * n + i] * gba * dth[a] * dth[a]
            acc += abs(w) * _dm(P, B, n, a, b)
        m = P[omu + a]
        dmu = max(B[2 * n2 + n + a] - m, m - B[2 * n2 + a])
        acc += P[1] * abs(So[a * n + i] * P[osy + a] * s[a]) * dmu
    return acc


@njit(**_LEAF)
def smc_amplitudes(P, B, So, n, s, c, dth, rows, uhat, ddr, eta, beta, gain, hat, k):
    """beta_i (57), L_i (56) and the discontinuity amplitudes k_i (63) at one state.

    beta_min = D_hat_ii / D_ii,max and beta_max = D_hat_ii / D_ii,min: the diagonal D_hat of
    (65) (M_hat = diag(1/D_hat_ii)) with the exact quotient rather than its first-order form
    1 + Delta D_ii / D_hat_ii (which is negative past 100 % uncertainty). Then
    k_i = beta_i [(1 - 1/beta_i)|u_hat_i| + |Delta H_i| / D_hat_ii
                  + sum_{j != i} L_j |ddz_r,j| |Delta D_ij| / D_hat_ii + eta]   (63),
    where M_i^T D_hat_j = M_i^T Delta D_j for j != i (64), with M_i ~ M_hat_i.
    ``rows`` are the tracked rows of z; ``uhat``, ``ddr`` per tracked output.
    """
    m = rows.shape[0]
    for j in range(m):
        h0, lo, hi = smc_diagonal_interval(P, B, So, n, s, c, int(rows[j]))
        lo = max(lo, 1e-9 * h0)  # a box too wide for a positive lower bound: keep beta finite
        hat[j] = h0
        beta[j] = math.sqrt(hi / lo)
        gain[j] = math.sqrt(lo * hi) / h0
    for i in range(m):
        ri = int(rows[i])
        acc = smc_bias_bound(P, B, So, n, s, c, dth, ri) / hat[i]
        for j in range(m):
            if j != i:
                cij = smc_coupling_bound(P, B, So, n, s, c, ri, int(rows[j]))
                acc += gain[j] * abs(ddr[j]) * cij / hat[i]
        k[i] = beta[i] * ((1.0 - 1.0 / beta[i]) * abs(uhat[i]) + acc + eta)


@njit(**_LEAF)
def sliding_mode(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk):
    """Sliding-mode control with the estimated model (Tzafestas eq. (49)-(51), (61a)-(63)).

    Outputs z = R_out theta as in :func:`computed_torque` (eq. (59)); for each tracked output
    u_i = L_i [u_hat_i - kbar_i sat(s_i / Phi_i)] (61a), u_hat_i = ddz_r - 2 lam de - lam^2 e
    (61b), s_i = de + 2 lam e + lam^2 I_i, I_i = int e (61c), its constant set at each step's
    first sample so that s_i = 0 there (eq. (51)), and integrated only while
    |s_i| <= fraction Phi_i (§4.5; fraction < 0: always). The boundary layer follows (45a-b)
    with Phi(0) = beta_d k(x_d(0)) / lam, exactly integrated over each sample (zero-order hold
    of k(x_d), beta_d); kbar_i = k_i(x) - k_i(x_d) + lam Phi_i / beta_d,i (46). The free
    output's acceleration makes T_q0 = 0 (60a); T = D_hat theta_ddot + h_hat + G_hat (27a).
    x_d is the state with the tracked outputs at their (blended) reference and the free output
    as measured. Errors e, de (and the logged e) are those of CT; the blend of
    :func:`computed_torque` applies to the errors the law acts on.
    cp after the gains: [size, S, S_out, R_out (n*n each), T_b, lam, eta, fraction, P_hat 0,
    P_hat 1, box 0, box 1] (box: M_lo, M_hi, mu_lo, mu_hi), then optionally [reset, outside]:
    the reading of the integral (absent: SMC_RESET_STEP, SMC_OUTSIDE_FREEZE, the above).
    reset = SMC_RESET_NEVER sets the constant only at the controller's first sample (eq. (51)
    states only s(t = 0) = 0), not at every exchange. Outside the window (|s_i| > fraction Phi_i,
    s_i with the stored integral) SMC_OUTSIDE_FREEZE holds the integral, SMC_OUTSIDE_RESET sets it
    to 0 and SMC_OUTSIDE_DROP holds it but leaves it out of s_i (s_i = de + 2 lam e there).
    cs: see SlidingMode.internal_names.
    """
    n_in = int(cp[0])
    kp = 1 + n_in
    base = kp + 2 * n_in
    size = int(cp[base])
    oS = base + 1
    oSo = oS + n * n
    oRo = oSo + n * n
    oTb = oRo + n * n
    lam = cp[oTb + 1]
    eta = cp[oTb + 2]
    frac = cp[oTb + 3]
    oP = oTb + 4
    nb = 2 * n * n + 2 * n
    oB = oP + 2 * size
    oR = oB + 2 * nb
    mode_reset = int(cp[oR]) if cp.shape[0] > oR else SMC_RESET_STEP
    mode_out = int(cp[oR + 1]) if cp.shape[0] > oR + 1 else SMC_OUTSIDE_FREEZE
    stance = int(meas[M_STANCE])
    P = cp[oP + stance * size : oP + (stance + 1) * size]
    B = cp[oB + stance * nb : oB + (stance + 1) * nb]
    So = cp[oSo : oSo + n * n]
    rows = cp[1 : 1 + n_in]
    # internal state
    cI = 2 + 2 * n_in
    cPhi = cI + n_in
    cSf = cPhi + n_in
    cKb = cSf + n_in
    cK = cKb + n_in
    cKd = cK + n_in
    cBe = cKd + n_in
    cBd = cBe + n_in
    cL = cBd + n_in
    cAc = cL + n_in
    cT = cAc + n_in
    th = meas[M_THETA : M_THETA + n]
    dth = meas[M_THETA + n : M_THETA + 2 * n]
    s = wk[:n]
    c = wk[n : 2 * n]
    D = wk[2 * n : 2 * n + n * n].reshape((n, n))
    tmp = wk[2 * n : 2 * n + n * n]  # D's memory, free until D is computed
    b = wk[2 * n + n * n : 3 * n + n * n]
    qdd = wk[3 * n + n * n : 4 * n + n * n]
    acc = wk[4 * n + n * n : 5 * n + n * n]
    T = wk[5 * n + n * n : 6 * n + n * n]
    t = meas[M_T]
    tstep = meas[M_TSTEP]
    first = cs[cPhi] < 0.0
    dt = 0.0 if first else t - cs[cT]
    cs[cT] = t
    # Errors of the outputs z = R_out theta (logged: e = z - z_r, as computed torque).
    _output_errors(cp, oRo, th, dth, n, n_in, qd, dqd, e, de)
    new_step = cs[1] != meas[M_STEP]
    tb = cp[oTb]
    if new_step:
        cs[1] = meas[M_STEP]
        for j in range(n_in):
            cs[2 + j] = e[j]
            cs[2 + n_in + j] = de[j]
    # The errors the law acts on: blended as in computed_torque (h0, h1 quintic corrections).
    ue = T  # effective e (T's memory is free until the torques)
    ude = b  # effective de
    if tb > 0.0 and tstep < tb:
        h0, h0d, h0dd, h1, h1d, h1dd = _blend_weights(tstep, tb)
        for j in range(n_in):
            e0, de0 = cs[2 + j], cs[2 + n_in + j]
            ue[j] = e[j] - (e0 * h0 + de0 * h1)
            ude[j] = de[j] - (e0 * h0d + de0 * h1d)
            ddqd[j] += e0 * h0dd + de0 * h1dd
    else:
        for j in range(n_in):
            ue[j] = e[j]
            ude[j] = de[j]
    if new_step and (first or mode_reset == SMC_RESET_STEP):
        # Eq. (51): the integral's constant makes s_i = 0 at the step's first sample (reading
        # SMC_RESET_NEVER: at the walk's first sample only).
        for j in range(n_in):
            cs[cI + j] = -(ude[j] + 2.0 * lam * ue[j]) / (lam * lam)
    # Boundary layer (45a-b) over the past sample, with the k(x_d), beta_d held over it.
    if not first:
        for j in range(n_in):
            kd_ = cs[cKd + j]
            bd = cs[cBd + j]
            phi = cs[cPhi + j]
            phi_ss = bd * kd_ / lam
            rate = lam if kd_ >= lam * phi / bd else lam / (bd * bd)
            cs[cPhi + j] = phi_ss + (phi - phi_ss) * math.exp(-rate * dt)
    # The desired state x_d: tracked outputs at the effective reference, free output measured.
    z0 = 0.0
    dz0 = 0.0
    for k in range(n):
        z0 += cp[oRo + k] * th[k]
        dz0 += cp[oRo + k] * dth[k]
    for i in range(n):
        v = cp[oSo + i * n] * z0
        w = cp[oSo + i * n] * dz0
        for j in range(n_in):
            idx = int(cp[1 + j])
            zr = 0.0
            dzr = 0.0
            for k in range(n):
                zr += cp[oRo + idx * n + k] * th[k]
                dzr += cp[oRo + idx * n + k] * dth[k]
            v += cp[oSo + i * n + idx] * (zr - ue[j])
            w += cp[oSo + i * n + idx] * (dzr - ude[j])
        qdd[i] = v  # theta_d
        acc[i] = w  # dtheta_d
    K.trig_into(qdd, s, c)
    # At x_d the errors vanish: u_hat = ddz_r. gains of x_d in tmp[n_in:2 n_in], hat in tmp[2n_in:].
    smc_amplitudes(
        P, B, So, n, s, c, acc, rows, ddqd, ddqd, eta,
        cs[cBd : cBd + n_in], tmp[n_in : 2 * n_in], tmp[2 * n_in : 3 * n_in], cs[cKd : cKd + n_in],
    )  # fmt: skip
    if first:
        for j in range(n_in):
            cs[cPhi + j] = cs[cBd + j] * cs[cKd + j] / lam
    # At the measured state.
    for j in range(n_in):
        tmp[j] = ddqd[j] - 2.0 * lam * ude[j] - lam * lam * ue[j]  # u_hat (61b)
    K.trig_into(th, s, c)
    smc_amplitudes(
        P, B, So, n, s, c, dth, rows, tmp[:n_in], ddqd, eta,
        cs[cBe : cBe + n_in], cs[cL : cL + n_in], tmp[2 * n_in : 3 * n_in], cs[cK : cK + n_in],
    )  # fmt: skip
    for i in range(n):
        qdd[i] = 0.0
    for j in range(n_in):
        lam2 = lam * lam
        sf = ude[j] + 2.0 * lam * ue[j] + lam2 * cs[cI + j]
        phi = cs[cPhi + j]
        active = frac < 0.0 or abs(sf) <= frac * phi
        cs[cAc + j] = 1.0 if active else 0.0
        # Eq. (51) fixes s = 0 at a step's first sample: the interval behind it spans the
        # impact (the previous step's errors), so it is not integrated.
        if active and not new_step:
            cs[cI + j] += ue[j] * dt
            sf = ude[j] + 2.0 * lam * ue[j] + lam2 * cs[cI + j]
        elif not active and mode_out != SMC_OUTSIDE_FREEZE:
            if mode_out == SMC_OUTSIDE_RESET:
                cs[cI + j] = 0.0
            sf = ude[j] + 2.0 * lam * ue[j]
        cs[cSf + j] = sf
        kbar = cs[cK + j] - cs[cKd + j] + lam * phi / cs[cBd + j]  # (46)
        cs[cKb + j] = kbar
        y = sf / phi
        sat = y if abs(y) <= 1.0 else (1.0 if y > 0.0 else -1.0)
        qdd[int(cp[1 + j])] = cs[cL + j] * (tmp[j] - kbar * sat)  # (61a)
    # Torques with the estimated model, the free output's acceleration from T_q0 = 0 (60a).
    K.mass_matrix_into(P, s, c, D)
    K.bias_into(P, s, c, dth, b)
    _output_torques(cp, oS, oSo, n, n_in, D, b, qdd, acc, T, cs, tau)
