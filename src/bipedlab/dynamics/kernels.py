"""Compiled kernels of the dynamics engine (numba).

Every function takes the packed coefficient array ``P`` of :mod:`bipedlab.dynamics.layout`
and plain float64 arrays. The ``*_into`` variants write into caller-owned buffers and allocate
nothing, so the simulator's inner loop runs without touching the heap; the other variants
allocate their result and are what the Python layer calls.

The formulas are those derived in :mod:`bipedlab.dynamics.layout` (Tzafestas eq. (5)-(9),
(13)-(20); Chevallereau eq. (11)-(12)). The same code serves the readable and the fast path.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import HEADER

_JIT = dict(cache=True, nogil=True, error_model="numpy")


@njit(inline="always", **_JIT)
def _dims(P):
    """(n links, n inputs) read from the packed array's header."""
    return int(P[0]), int(P[3])


@njit(inline="always", **_JIT)
def _off(n):
    sx = HEADER
    sy = sx + n
    M = sy + n
    mu = M + n * n
    foot = mu + n
    hip = foot + n
    E = hip + n
    return sx, sy, M, mu, foot, hip, E


@njit(**_JIT)
def trig_into(theta, s, c):
    """s_i = sin(theta_i), c_i = cos(theta_i)."""
    for i in range(theta.shape[0]):
        s[i] = math.sin(theta[i])
        c[i] = math.cos(theta[i])


@njit(**_JIT)
def mass_matrix_into(P, s, c, D):
    """D_ij = M_ij px_ij cos(theta_i - r_ij theta_j)  (Tzafestas eq. (7))."""
    n, _ = _dims(P)
    osx, osy, oM, _, _, _, _ = _off(n)
    for i in range(n):
        D[i, i] = P[oM + i * n + i]
        for j in range(i + 1, n):
            px = P[osx + i] * P[osx + j]
            r = px * P[osy + i] * P[osy + j]
            v = P[oM + i * n + j] * px * (c[i] * c[j] + r * s[i] * s[j])
            D[i, j] = v
            D[j, i] = v


@njit(inline="always", **_JIT)
def _bias_at(P, s, c, v, off, out):
    """h + G with the rates read from v[off : off + n] (no slice is made)."""
    n, _ = _dims(P)
    osx, osy, oM, omu, _, _, _ = _off(n)
    g = P[1]
    for i in range(n):
        out[i] = -g * P[omu + i] * P[osy + i] * s[i]
    for i in range(n):
        for j in range(i + 1, n):
            m = P[oM + i * n + j]
            if m == 0.0:
                continue
            py = P[osy + i] * P[osy + j]
            r = P[osx + i] * P[osx + j] * py
            # Gamma_ijj = M_ij py sin(theta_i - r theta_j); Gamma_jii with i, j swapped.
            wi = v[off + i]
            wj = v[off + j]
            out[i] += m * py * (s[i] * c[j] - r * c[i] * s[j]) * wj * wj
            out[j] += m * py * (s[j] * c[i] - r * c[j] * s[i]) * wi * wi


@njit(**_JIT)
def bias_into(P, s, c, dtheta, out):
    """out = h(theta, dtheta) + G(theta)  (Tzafestas eq. (6), (8), (9))."""
    _bias_at(P, s, c, dtheta, 0, out)


@njit(**_JIT)
def state_derivative_trig_into(P, x, s, c, tau, dx, D, acc):
    """dx = (dtheta, theta_ddot) for x = (theta, dtheta), given s, c of theta.

    The simulator's hot path: no slices, no allocation. False if D is not SPD.
    """
    n, k = _dims(P)
    oE = _off(n)[6]
    mass_matrix_into(P, s, c, D)
    _bias_at(P, s, c, x, n, acc)
    for i in range(n):
        v = 0.0
        for j in range(k):
            v += P[oE + i * k + j] * tau[j]
        acc[i] = v - acc[i]
    ok = cholesky_solve_into(D, acc, n)
    for i in range(n):
        dx[i] = x[n + i]
        dx[n + i] = acc[i]
    return ok


@njit(**_JIT)
def state_derivative_into(P, x, tau, dx, s, c, D, acc):
    """As :func:`state_derivative_trig_into`, computing the sines and cosines."""
    n, _ = _dims(P)
    for i in range(n):
        s[i] = math.sin(x[i])
        c[i] = math.cos(x[i])
    return state_derivative_trig_into(P, x, s, c, tau, dx, D, acc)


@njit(**_JIT)
def gravity_into(P, s, out):
    """G_j = -g mu_j sy_j sin(theta_j)  (Tzafestas eq. (9))."""
    n, _ = _dims(P)
    _, osy, _, omu, _, _, _ = _off(n)
    for i in range(n):
        out[i] = -P[1] * P[omu + i] * P[osy + i] * s[i]


@njit(**_JIT)
def coriolis_into(P, s, c, dtheta, C):
    """C_ij = Gamma_ijj dtheta_j, so that C dtheta = h and D_dot - 2C is skew."""
    n, _ = _dims(P)
    osx, osy, oM, _, _, _, _ = _off(n)
    for i in range(n):
        C[i, i] = 0.0
        for j in range(i + 1, n):
            m = P[oM + i * n + j]
            py = P[osy + i] * P[osy + j]
            r = P[osx + i] * P[osx + j] * py
            C[i, j] = m * py * (s[i] * c[j] - r * c[i] * s[j]) * dtheta[j]
            C[j, i] = m * py * (s[j] * c[i] - r * c[j] * s[i]) * dtheta[i]


@njit(**_JIT)
def generalized_force_into(P, tau, out):
    """T_theta = E tau  (Tzafestas eq. (10))."""
    n, k = _dims(P)
    oE = _off(n)[6]
    for i in range(n):
        acc = 0.0
        for j in range(k):
            acc += P[oE + i * k + j] * tau[j]
        out[i] = acc


@njit(**_JIT)
def cholesky_solve_into(A, b, n):
    """Solve A x = b in place for SPD A (n x n block); b becomes x. False if not SPD.

    A is overwritten with its Cholesky factor L, whose diagonal holds 1 / L_jj (one
    division per pivot instead of one per entry). Written out because for n <= 7 the loop
    is several times faster than a LAPACK call and allocates nothing.
    """
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:  # also catches NaN
            return False
        r = 1.0 / math.sqrt(d)
        A[j, j] = r
        for i in range(j + 1, n):
            v = A[i, j]
            for k in range(j):
                v -= A[i, k] * A[j, k]
            A[i, j] = v * r
    cholesky_resolve_into(A, b, n)
    return True


@njit(**_JIT)
def cholesky_resolve_into(L, b, n):
    """Solve with a factor from :func:`cholesky_solve_into` (reciprocal diagonal)."""
    for i in range(n):
        v = b[i]
        for k in range(i):
            v -= L[i, k] * b[k]
        b[i] = v * L[i, i]
    for i in range(n - 1, -1, -1):
        v = b[i]
        for k in range(i + 1, n):
            v -= L[k, i] * b[k]
        b[i] = v * L[i, i]


@njit(**_JIT)
def forward_dynamics_into(P, theta, dtheta, tau, out, s, c, D):
    """theta_ddot = D^-1 (E tau - h - G) (Tzafestas eq. (11)); workspace s, c, D.

    Returns False when D is not positive definite (singular mass matrix or NaN state).
    """
    n, k = _dims(P)
    trig_into(theta, s, c)
    mass_matrix_into(P, s, c, D)
    bias_into(P, s, c, dtheta, out)
    oE = _off(n)[6]
    for i in range(n):
        acc = 0.0
        for j in range(k):
            acc += P[oE + i * k + j] * tau[j]
        out[i] = acc - out[i]
    return cholesky_solve_into(D, out, n)


@njit(**_JIT)
def forward_dynamics_generalized_into(P, theta, dtheta, force, out, s, c, D):
    """theta_ddot = D^-1 (T_theta - h - G) for generalized forces T_theta."""
    n, _ = _dims(P)
    trig_into(theta, s, c)
    mass_matrix_into(P, s, c, D)
    bias_into(P, s, c, dtheta, out)
    for i in range(n):
        out[i] = force[i] - out[i]
    return cholesky_solve_into(D, out, n)


@njit(**_JIT)
def forward_dynamics(P, theta, dtheta, tau):
    """Allocating wrapper of :func:`forward_dynamics_into`; NaN result if D is singular."""
    n, _ = _dims(P)
    out = np.empty(n)
    s = np.empty(n)
    c = np.empty(n)
    D = np.empty((n, n))
    if not forward_dynamics_into(P, theta, dtheta, tau, out, s, c, D):
        out[:] = np.nan
    return out


@njit(**_JIT)
def point_into(P, row_offset, s, c, dtheta, pos, vel):
    """Position and velocity of the point whose A-row starts at ``P[row_offset]``."""
    n, _ = _dims(P)
    osx, osy, _, _, _, _, _ = _off(n)
    pos[0] = 0.0
    pos[1] = 0.0
    vel[0] = 0.0
    vel[1] = 0.0
    for j in range(n):
        a = P[row_offset + j]
        pos[0] += a * P[osx + j] * s[j]
        pos[1] += a * P[osy + j] * c[j]
        vel[0] += a * P[osx + j] * c[j] * dtheta[j]
        vel[1] -= a * P[osy + j] * s[j] * dtheta[j]


@njit(**_JIT)
def swing_foot(P, theta, dtheta):
    """Swing-foot position and velocity relative to the stance foot (Tzafestas eq. (1)-(2))."""
    n, _ = _dims(P)
    s = np.empty(n)
    c = np.empty(n)
    trig_into(theta, s, c)
    pos = np.empty(2)
    vel = np.empty(2)
    point_into(P, _off(n)[4], s, c, dtheta, pos, vel)
    return pos, vel


@njit(**_JIT)
def flight_mass_matrix_into(P, s, c, Da):
    """D_a of the biped in the air, coordinates (theta, x_b, y_b) (Tzafestas eq. (15))."""
    n, _ = _dims(P)
    osx, osy, _, omu, _, _, _ = _off(n)
    mass_matrix_into(P, s, c, Da)
    for i in range(n):
        Da[i, n] = P[omu + i] * P[osx + i] * c[i]
        Da[i, n + 1] = -P[omu + i] * P[osy + i] * s[i]
        Da[n, i] = Da[i, n]
        Da[n + 1, i] = Da[i, n + 1]
    Da[n, n] = P[2]
    Da[n + 1, n + 1] = P[2]
    Da[n, n + 1] = 0.0
    Da[n + 1, n] = 0.0


@njit(**_JIT)
def flight_bias_into(P, s, c, dtheta, out):
    """h_a + G_a of the biped in the air (Tzafestas eq. (14), (17))."""
    n, _ = _dims(P)
    osx, osy, _, omu, _, _, _ = _off(n)
    bias_into(P, s, c, dtheta, out)
    hx = 0.0
    hy = 0.0
    for i in range(n):
        w = P[omu + i] * dtheta[i] * dtheta[i]
        hx -= w * P[osx + i] * s[i]
        hy -= w * P[osy + i] * c[i]
    out[n] = hx
    out[n + 1] = hy + P[2] * P[1]


@njit(**_JIT)
def impact_into(P, theta, dtheta, dtheta_plus, impulse, base_velocity, s, c, Da, X):
    """Rigid, inelastic impact of the swing foot (Tzafestas eq. (18)-(20), App. 4).

    Solves D_a (dq+ - dq-) = J_a^T F, J_a dq+ = 0 with dq- = (dtheta, 0, 0): F is the ground
    impulse on the impacting foot, ``base_velocity`` the velocity of the old stance foot just
    after impact (Chevallereau eq. (15)-(20)). Workspace: s, c (n), Da (n+2, n+2),
    X (4, n+2). Returns False when D_a or J_a D_a^-1 J_a^T is singular.
    """
    n, _ = _dims(P)
    osx, osy, _, _, ofoot, _, _ = _off(n)
    NA = n + 2
    trig_into(theta, s, c)
    flight_mass_matrix_into(P, s, c, Da)
    # Rows 0, 1 of X: the columns of J_a^T (Tzafestas eq. (19)); rows 2, 3: D_a^-1 J_a^T.
    ve0 = 0.0
    ve1 = 0.0
    for j in range(n):
        a = P[ofoot + j]
        X[0, j] = a * P[osx + j] * c[j]
        X[1, j] = -a * P[osy + j] * s[j]
        ve0 += X[0, j] * dtheta[j]
        ve1 += X[1, j] * dtheta[j]
    X[0, n] = 1.0
    X[0, n + 1] = 0.0
    X[1, n] = 0.0
    X[1, n + 1] = 1.0
    for i in range(NA):
        X[2, i] = X[0, i]
        X[3, i] = X[1, i]
    if not cholesky_solve_into(Da, X[2], NA):
        return False
    # Da now holds its Cholesky factor: solve again for the second column.
    cholesky_resolve_into(Da, X[3], NA)
    # Lambda = J_a D_a^-1 J_a^T (2 x 2, symmetric), F = -Lambda^-1 v_e.
    l00 = 0.0
    l01 = 0.0
    l11 = 0.0
    for i in range(NA):
        l00 += X[0, i] * X[2, i]
        l01 += X[0, i] * X[3, i]
        l11 += X[1, i] * X[3, i]
    det = l00 * l11 - l01 * l01
    if not abs(det) > 0.0:
        return False
    f0 = -(l11 * ve0 - l01 * ve1) / det
    f1 = -(-l01 * ve0 + l00 * ve1) / det
    impulse[0] = f0
    impulse[1] = f1
    for i in range(n):
        dtheta_plus[i] = dtheta[i] + X[2, i] * f0 + X[3, i] * f1
    base_velocity[0] = X[2, n] * f0 + X[3, n] * f1
    base_velocity[1] = X[2, n + 1] * f0 + X[3, n + 1] * f1
    return True


@njit(**_JIT)
def impact(P, theta, dtheta):
    """Allocating wrapper of :func:`impact_into`: (dtheta_plus, impulse, base_velocity, ok)."""
    n, _ = _dims(P)
    dtp = np.empty(n)
    imp = np.empty(2)
    vb = np.empty(2)
    ws = np.empty((n + 2, n + 2))
    ok = impact_into(P, theta, dtheta, dtp, imp, vb, np.empty(n), np.empty(n), ws, np.empty((4, n + 2)))
    return dtp, imp, vb, ok


@njit(**_JIT)
def ground_reaction_into(P, s, c, dtheta, ddtheta, out):
    """Stance-foot reaction R = m (a_G + g e_y) (Chevallereau eq. (11)-(12))."""
    n, _ = _dims(P)
    osx, osy, _, omu, _, _, _ = _off(n)
    rx = 0.0
    ry = 0.0
    for j in range(n):
        w = P[omu + j]
        d2 = dtheta[j] * dtheta[j]
        rx += w * P[osx + j] * (c[j] * ddtheta[j] - s[j] * d2)
        ry += w * P[osy + j] * (-s[j] * ddtheta[j] - c[j] * d2)
    out[0] = rx
    out[1] = ry + P[2] * P[1]


@njit(**_JIT)
def regressor_into(P, cols, s, c, dtheta, ddtheta, Y):
    """Y(theta, dtheta, ddtheta) with Y p = D ddtheta + h + G (Yang eq. (2), (9)).

    ``cols[k] = (i, j, kind)``: kind 0, symmetric pair M_ij (i < j) acting on rows i and j;
    kind 1, M_ii; kind 2, M_ij acting on row i only (Yang's row-wise parameters);
    kind 3, gravity moment mu_i.
    """
    n, _ = _dims(P)
    osx, osy, _, _, _, _, _ = _off(n)
    for a in range(n):
        for k in range(cols.shape[0]):
            Y[a, k] = 0.0
    for k in range(cols.shape[0]):
        i = cols[k, 0]
        j = cols[k, 1]
        kind = cols[k, 2]
        if kind == 1:
            Y[i, k] = ddtheta[i]
        elif kind == 3:
            Y[i, k] = -P[1] * P[osy + i] * s[i]
        else:
            px = P[osx + i] * P[osx + j]
            py = P[osy + i] * P[osy + j]
            r = px * py
            Y[i, k] = (
                px * (c[i] * c[j] + r * s[i] * s[j]) * ddtheta[j]
                + py * (s[i] * c[j] - r * c[i] * s[j]) * dtheta[j] * dtheta[j]
            )
            if kind == 0:
                Y[j, k] = (
                    px * (c[j] * c[i] + r * s[j] * s[i]) * ddtheta[i]
                    + py * (s[j] * c[i] - r * c[j] * s[i]) * dtheta[i] * dtheta[i]
                )


# -- batched evaluation -------------------------------------------------------------------


@njit(**_JIT)
def forward_dynamics_batch(P, theta, dtheta, tau, out):
    """Row-wise forward dynamics for N states; rows with a singular D become NaN."""
    N = theta.shape[0]
    n, _ = _dims(P)
    s = np.empty(n)
    c = np.empty(n)
    D = np.empty((n, n))
    for k in range(N):
        if not forward_dynamics_into(P, theta[k], dtheta[k], tau[k], out[k], s, c, D):
            out[k, :] = np.nan


@njit(**_JIT)
def ground_reaction_batch(P, theta, dtheta, tau, out):
    """Stance-foot reaction for N states under joint torques (rows of NaN if singular)."""
    n, _ = _dims(P)
    s = np.empty(n)
    c = np.empty(n)
    D = np.empty((n, n))
    acc = np.empty(n)
    for k in range(theta.shape[0]):
        if forward_dynamics_into(P, theta[k], dtheta[k], tau[k], acc, s, c, D):
            trig_into(theta[k], s, c)
            ground_reaction_into(P, s, c, dtheta[k], acc, out[k])
        else:
            out[k, :] = np.nan


@njit(**_JIT)
def mass_matrix_batch(P, theta, out):
    N = theta.shape[0]
    n, _ = _dims(P)
    s = np.empty(n)
    c = np.empty(n)
    for k in range(N):
        trig_into(theta[k], s, c)
        mass_matrix_into(P, s, c, out[k])


@njit(**_JIT)
def bias_batch(P, theta, dtheta, out):
    N = theta.shape[0]
    n, _ = _dims(P)
    s = np.empty(n)
    c = np.empty(n)
    for k in range(N):
        trig_into(theta[k], s, c)
        bias_into(P, s, c, dtheta[k], out[k])


@njit(**_JIT)
def impact_batch(P, theta, dtheta, dtheta_plus, impulse, base_velocity):
    N = theta.shape[0]
    n, _ = _dims(P)
    s = np.empty(n)
    c = np.empty(n)
    Da = np.empty((n + 2, n + 2))
    X = np.empty((4, n + 2))
    for k in range(N):
        if not impact_into(P, theta[k], dtheta[k], dtheta_plus[k], impulse[k], base_velocity[k], s, c, Da, X):
            dtheta_plus[k, :] = np.nan
            impulse[k, :] = np.nan
            base_velocity[k, :] = np.nan


@njit(inline="always", **_JIT)
def relative_map_offset(P):
    """Offset of R (q = R theta, row-major n x n) in the packed array."""
    n, k = _dims(P)
    return _off(n)[6] + n * k


@njit(inline="always", **_JIT)
def watched_offset(P):
    """Offset of the watched-point block: count, then rows of A."""
    n, _ = _dims(P)
    return relative_map_offset(P) + n * n


@njit(**_JIT)
def relative_into(P, theta, q):
    """q = R theta: joint coordinates, ground joint first (Tzafestas eq. (A7))."""
    n, _ = _dims(P)
    o = relative_map_offset(P)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += P[o + i * n + j] * theta[j]
        q[i] = acc


def kernels_for(n: int, n_in: int):
    """The kernel namespace for models of ``n`` links and ``n_in`` inputs (this module).

    Kept as the single place callers obtain kernels, should per-size specialisation return.
    """
    import sys

    return sys.modules[__name__]
