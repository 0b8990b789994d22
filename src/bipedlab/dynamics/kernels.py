"""Compiled kernels of the dynamics engine (numba).

Every function takes the packed coefficient array ``P`` of :mod:`bipedlab.dynamics.layout`
and plain float64 arrays. The ``*_into`` variants write into caller-owned buffers and allocate
nothing, so the simulator's inner loop runs without touching the heap; the other variants
allocate their result and are what the Python layer calls.

The formulas are those derived in :mod:`bipedlab.dynamics.layout` (Tzafestas eq. (5)-(9),
(13)-(20); Chevallereau eq. (11)-(12)). The same code serves the readable and the fast path.

Performance notes
-----------------
The simulator evaluates :func:`state_derivative_into` four times per RK4 substep, so the hot
entry points are written for speed, with the same arithmetic as the layout's formulas:

* The small building blocks (``_dims``, ``_mass_entry``, ``_bias_row``, ...) and the
  constant-size bodies are inlined into their callers at numba-IR level (``inline="always"``).
  The larger ones (``_trig``, ``_mass_lower``, ``_ldl_solve``, ``_solve5``' pieces, the
  accelerations, ...) are compiled once per signature, without reference counting
  (``_BLOCK``), and called: inlined at IR level, every entry point typed and lowered their
  bodies again: most of the numba core's cold compile. The calls cost the numba loop some
  speed (docs/decisions.md D60, with the figures); the C core is the fast path (D38).
* The entry points that allocate nothing are compiled without reference counting
  (``_nrt=False``, ``_LEAF``). numba's pruning of reference-count updates gives up on a body
  whose loops have unknown trip counts, and the atomic updates it leaves in
  :func:`state_derivative_into` cost more than its arithmetic (without them: 2.3x faster).
  A leaf cannot allocate: numba refuses to compile one that does. It may be called from any
  compiled function; it is not inlined into them, which would bring the updates back.
* The entry points of the hot path (:func:`state_derivative_into`,
  :func:`state_derivative_trig_into`, :func:`forward_dynamics_into`) branch once on the model
  size and run a copy of the same code with constant sizes for the catalogue's models
  (5 links / 4 inputs, 3 links / 3 inputs): LLVM then unrolls every loop and keeps the small
  matrices' entries in registers (1.5x faster). Other sizes run the generic copy.
* In those constant-size copies the state derivative's mass matrix and accelerations live in
  arrays on the stack (:func:`_stack_array`), not in the caller's ``D`` and ``acc`` (left
  untouched): numba cannot tell LLVM that argument arrays do not alias, so each store into
  caller-owned scratch made it reload the parameters and sines and redo their products. The
  same arithmetic, bit for bit; the derivative ~10 % faster, W1 ~9 %.
* The bias rows are summed per link (Tzafestas eq. (8), (9)): (h + G)_i = by_i (-g mu_i +
  sum_j M_ij u_j) - ax_i sum_j M_ij v_j with u_j = sy_j c_j w_j^2, v_j = sx_j s_j w_j^2
  (:func:`_bias_sums`), two multiply-adds per pair instead of ~5; in the constant-size copies
  the j-factors live on the stack, formed once for all rows (:func:`_rhs_rows_local`). The
  terms that do not depend on the state, E tau and -g mu (:func:`_force_rows`), are formed
  once per held torque: the integrator passes them to :func:`state_derivative_forced_into`
  (W1: once per control sample, 16 derivatives). The 5-link derivative's body, the solve
  apart, went from 195 to 123 arithmetic instructions (docs/benchmarks.md, fifth round).
* The factorization is LDL^T, not Cholesky: a pivot costs one division instead of a square
  root followed by a division, and the chain of pivots is the critical path of the solve.
* Each angle is read once into a local before ``math.sin`` and ``math.cos``: LLVM then merges
  the two calls into one libm ``sincos`` (the same results, one argument reduction).
* ``sx``, ``sy`` (hence ``px``, ``py``, ``r``) are +-1, so products with them are exact: the
  groupings below give the layout's formulas bit for bit. Only the solve differs from a
  Cholesky solve, by rounding.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import cgutils, intrinsic, make_array, njit, populate_array, types
from .layout import HEADER

#: ``fastmath=False`` stated, not left unset: numba gives a callee whose fastmath is unset its
#: caller's (``inherit_if_not_set("fastmath")``), so a kernel compiled first inside a
#: ``contract`` caller (the fallback loop's) was contracted and cached that way, and the same
#: kernel called from Python then rounded differently by compile order (a clean clone's CI run
#: failed tests/test_c_leaf.py's bit-for-bit check of ``impact``). Only :data:`_FUSED` contracts.
_JIT = dict(cache=True, nogil=True, error_model="numpy", fastmath=False)
#: Small building blocks (a size, the offsets, one matrix entry or row) and the constant-size
#: bodies (which put arrays on the caller's stack): inlined into their callers at numba-IR level.
_INLINE = dict(_JIT, inline="always")
#: Entry points that allocate nothing: no reference counting (see "Performance notes").
_LEAF = dict(_JIT, _nrt=False)
#: A leaf whose multiplies and adds LLVM may fuse into FMAs (no other fast-math liberty).
_FUSED = dict(_LEAF, fastmath={"contract"})
#: The larger building blocks (a matrix, a solve, a set of rows): compiled once per signature
#: and called, not inlined (docs/decisions.md D60): each caller links the one compiled copy
#: instead of typing and lowering the body again; a literal size argument still gives a
#: constant-size copy (numba specialises on it). ``fastmath=False`` stated (see :data:`_JIT`).
_BLOCK = dict(_LEAF)


@njit(**_INLINE)
def _dims(P):
    """(n links, n inputs) read from the packed array's header."""
    return int(P[0]), int(P[3])


@njit(**_INLINE)
def _off(n):
    sx = HEADER
    sy = sx + n
    M = sy + n
    mu = M + n * n
    foot = mu + n
    hip = foot + n
    E = hip + n
    return sx, sy, M, mu, foot, hip, E


# -- building blocks (small ones inlined, larger ones _BLOCK: compiled once and called, D60) -----


@njit(**_BLOCK)
def _trig(theta, s, c, n):
    """s_i = sin(theta_i), c_i = cos(theta_i) for i < n."""
    for i in range(n):
        t = theta[i]  # read once: sin and cos of one value become a single sincos call
        s[i] = math.sin(t)
        c[i] = math.cos(t)


#: Largest |delta| (rad) for which :func:`_shift_trig` uses its series; beyond it, libm.
SHIFT_MAX = 0.05


@njit(**_INLINE)
def _shifted(si, ci, d):
    """(sin, cos) of theta + d from si, ci of theta, for |d| <= SHIFT_MAX (see _shift_trig).

    The series' factorials are multiplied by as reciprocals (folded to constants): ``d2 / 362880``
    would be a division at run time (no fast-math reciprocal), 2 per angle and stage.
    """
    d2 = d * d
    sn = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))))
    vs = d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0))))
    return si + (ci * sn - si * vs), ci - (si * sn + ci * vs)


@njit(**_BLOCK)
def _shift_trig(s0, c0, theta, k, a, s, c, n):
    """s, c of theta_i = theta0_i + a k_i from s0, c0 of theta0, by angle addition.

    The RK4 stages evaluate the dynamics at theta0 + a k with a = h / 2 or h: with
    delta = a k_i, sin(theta0 + delta) = s0 (1 - vers delta) + c0 sin delta and
    cos(theta0 + delta) = c0 (1 - vers delta) - s0 sin delta, where sin delta and the versine
    vers delta = 1 - cos delta come from their Taylor series to delta^9 and delta^8: for
    |delta| <= SHIFT_MAX the truncation is below 3e-20, far under an ulp of 1. The result is
    the sine of the exact sum theta0 + delta, where libm would give the sine of its rounding:
    the two differ by an ulp or so. A larger |delta| (a fast link, or NaN) takes libm on
    ``theta``, which holds theta0 + delta as the integrator rounded it. About 5x cheaper than
    a libm ``sincos`` per angle.
    """
    for i in range(n):
        d = a * k[i]  # the same product the stage state was formed with
        if abs(d) <= SHIFT_MAX:
            s[i], c[i] = _shifted(s0[i], c0[i], d)
        else:
            t = theta[i]
            s[i] = math.sin(t)
            c[i] = math.cos(t)


@njit(**_LEAF)
def shift_trig_into(s0, c0, theta, k, a, s, c):
    """:func:`_shift_trig` as an entry point (for tests and the Python layer)."""
    _shift_trig(s0, c0, theta, k, a, s, c, theta.shape[0])


@njit(**_INLINE)
def _mass_entry(P, s, c, n, i, j):
    """D_ij = M_ij px_ij cos(theta_i - r_ij theta_j) for i < j  (Tzafestas eq. (7)).

    Written M_ij (u_i' . u_j') = M_ij (sx_i c_i sx_j c_j + sy_i s_i sy_j s_j), the same number:
    px (cc + r ss) = px cc + py ss exactly, the factors being +-1.
    """
    osx, osy, oM, _, _, _, _ = _off(n)
    ui_x = P[osx + i] * c[i]
    ui_y = P[osy + i] * s[i]
    return P[oM + i * n + j] * (ui_x * (P[osx + j] * c[j]) + ui_y * (P[osy + j] * s[j]))


@njit(**_BLOCK)
def _mass_lower(P, s, c, D, n):
    """The diagonal and the lower triangle of D, all that the factorization reads.

    M is read from its upper triangle only (the layout's M is symmetric to rounding, not bit
    for bit), so that D is exactly symmetric wherever it is mirrored.
    """
    oM = _off(n)[2]
    for i in range(n):
        for j in range(i):
            D[i, j] = _mass_entry(P, s, c, n, j, i)
        D[i, i] = P[oM + i * n + i]


@njit(**_INLINE)
def _bias_factors(P, s, c, v, off, n, j):
    """(u_j, v_j) = (sy_j c_j w_j^2, sx_j s_j w_j^2), w_j = v[off + j]: link j's factors of
    the bias rows (:func:`_bias_sums`), the same for every row i."""
    osx, osy, _, _, _, _, _ = _off(n)
    w = v[off + j]
    ww = w * w
    return (P[osy + j] * c[j]) * ww, (P[osx + j] * s[j]) * ww


@njit(**_INLINE)
def _bias_sums(P, s, c, v, off, n, i, q):
    """(q + sum_j M_ij u_j, sum_j M_ij v_j) over j != i, u_j, v_j of :func:`_bias_factors`.

    With them (h + G)_i = by_i (q_i + sum_j M_ij u_j) - ax_i sum_j M_ij v_j for q_i = -g mu_i,
    ax_i = sx_i c_i, by_i = sy_i s_i (Tzafestas eq. (8), (9); see :func:`_bias_row`). Two
    multiply-adds per pair (i, j). The j-factors do not depend on i: here (the generic-size
    copies and the callers that want one row) they are formed in every row; the
    constant-size copies form them once for all rows, on the stack (:func:`_rhs_rows_local`,
    the same arithmetic). M is read from its upper triangle only, as in :func:`_mass_lower`.
    """
    oM = _off(n)[2]
    gu = q
    gv = -0.0  # the additive identity (x + -0.0 == x for every x): folded away, not an add
    for j in range(n):
        if j != i:
            uj, vj = _bias_factors(P, s, c, v, off, n, j)
            m = P[oM + min(i, j) * n + max(i, j)]  # upper triangle, as in _mass_lower
            gu += m * uj
            gv += m * vj
    return gu, gv


@njit(**_INLINE)
def _bias_row(P, s, c, v, off, n, i):
    """(h + G)_i with the rates read from v[off : off + n]  (Tzafestas eq. (8), (9)).

    h_i = sum_j Gamma_ijj dtheta_j^2 with Gamma_ijj = M_ij py_ij sin(theta_i - r_ij theta_j)
    = M_ij (sy_i s_i sy_j c_j - sx_i c_i sx_j s_j) (exactly, as for D), and
    G_i = -g mu_i sy_i s_i. Both share the factor by_i = sy_i s_i, and the j-factors
    u_j = sy_j c_j w_j^2, v_j = sx_j s_j w_j^2 do not depend on i:
    (h + G)_i = by_i (-g mu_i + sum_j M_ij u_j) - ax_i sum_j M_ij v_j with ax_i = sx_i c_i
    (:func:`_bias_sums`; the grouping of the lane plant, ``lanes_codegen``). One row at a
    time, so the caller receives a number instead of accumulating into memory.
    """
    osx, osy, _, omu, _, _, _ = _off(n)
    gu, gv = _bias_sums(P, s, c, v, off, n, i, -P[1] * P[omu + i])
    return (P[osy + i] * s[i]) * gu - (P[osx + i] * c[i]) * gv


@njit(**_INLINE)
def _force_row(P, tau, n, k, i):
    """(E tau)_i  (Tzafestas eq. (10))."""
    oE = _off(n)[6]
    acc = 0.0
    for j in range(k):
        acc += P[oE + i * k + j] * tau[j]
    return acc


@njit(**_BLOCK)
def _force_rows(P, tau, F, n, k):
    """F[:n] = E tau, F[n : 2n] = -g mu: the terms of the derivative's right-hand side that
    do not depend on the state (Tzafestas eq. (9), (10)).

    The torques are held over a control sample, so the integrator forms them once per call
    and every derivative of the call reads them (:func:`state_derivative_forced_into`).
    """
    omu = _off(n)[3]
    for i in range(n):
        F[i] = _force_row(P, tau, n, k, i)
        F[n + i] = -P[1] * P[omu + i]


@njit(**_INLINE)
def _rhs_row(P, s, c, v, off, f, q, n, i):
    """(E tau - h - G)_i = f_i + ax_i sum_j M_ij v_j - by_i (q_i + sum_j M_ij u_j) for
    f_i = (E tau)_i, q_i = -g mu_i (:func:`_bias_sums`): two multiply-adds after the sums."""
    osx, osy, _, _, _, _, _ = _off(n)
    gu, gv = _bias_sums(P, s, c, v, off, n, i, q)
    return f + (P[osx + i] * c[i]) * gv - (P[osy + i] * s[i]) * gu


@njit(**_BLOCK)
def _ldl_solve(A, b, n):
    """Factor A = L diag(d) L^T in place and solve A x = b (b becomes x). False if not SPD.

    Reads the diagonal and lower triangle of the n x n block of A. Afterwards the strict
    lower triangle holds L (unit diagonal implied), the diagonal 1 / d_j and the strict upper
    triangle the scratch W = L diag(d) (W_ij at A[j, i]). A symmetric matrix is positive
    definite exactly when every pivot d_j > 0, the test a Cholesky factorization makes.

    The forward substitution runs row by row with the factorization. The pivots are the
    critical path (d_i needs 1 / d_{i-1}): the update is written d -= (W_ij W_ij) / d_j
    rather than d -= W_ij L_ij, so one multiply-subtract separates consecutive divisions.
    """
    for i in range(n):
        y = b[i]
        d = A[i, i]
        for j in range(i):
            w = A[i, j]
            for k in range(j):
                w -= A[k, i] * A[j, k]  # W_ik L_jk
            A[j, i] = w
            lij = w * A[j, j]
            A[i, j] = lij
            y -= lij * b[j]
            d -= (w * w) * A[j, j]
        if not d > 0.0:  # also catches NaN
            return False
        A[i, i] = 1.0 / d
        b[i] = y
    _ldl_back(A, b, n)
    return True


#: Smallest det / (product of the diagonal) of the blocks C and S for which
#: :func:`_schur5_solve` trusts its cofactors; below it, the LDL^T solve.
SCHUR_MIN_RATIO = 1e-2


@njit(**_BLOCK)
def _schur5_solve(A, b):
    """Solve A x = b for a 5 x 5 SPD A by a 2 + 3 block (Schur complement) elimination; b
    becomes x. Returns 1 if solved, -1 if A is not SPD (also for NaN), 0 if a block is too
    badly conditioned for the cofactors (A and b untouched: solve by LDL^T, as
    :func:`_solve5` does). Reads A's diagonal and lower triangle.

    With A = [[A11, B], [B^T, C]] (A11: 2 x 2, C: 3 x 3), K = adj C, delta = det C:
    S' = delta A11 - B K B^T = delta S (S the Schur complement of C), r' = delta b1 - B K b2,
    x1 = adj(S') r' / det S' and x2 = K (b2 - B^T x1) / delta. The adjugates are closed
    forms, so the solve has two divisions, and they are independent: 1 / delta runs beside
    the Schur complement, and only 1 / det S' is on the critical path, against the five
    chained pivots of :func:`_ldl_solve` (the derivative's latency, docs/simulator.md
    "Speed"). A symmetric matrix is positive definite iff C and S are (both by Sylvester's
    leading minors: c00, the 2 x 2 minor of C, delta; S'_00, det S' with delta > 0), the same
    criterion as all LDL^T pivots > 0, evaluated on other (rounded) quantities.

    Closed-form cofactors are not backward stable: when C or S is nearly singular they cancel,
    and the error grows faster than cond(A) eps. Either determinant below
    :data:`SCHUR_MIN_RATIO` times the product of its diagonal (Hadamard's bound, 1 for a
    diagonal block) returns 0 before anything is written. The catalogue's 5-link mass
    matrices have cond(D) <= ~250 and ratios far above it.
    """
    a00 = A[0, 0]
    a10 = A[1, 0]
    a11 = A[1, 1]
    # B[p, q] = A[2 + q, p]
    p0 = A[2, 0]
    p1 = A[3, 0]
    p2 = A[4, 0]
    q0 = A[2, 1]
    q1 = A[3, 1]
    q2 = A[4, 1]
    c00 = A[2, 2]
    c10 = A[3, 2]
    c11 = A[3, 3]
    c20 = A[4, 2]
    c21 = A[4, 3]
    c22 = A[4, 4]
    k00 = c11 * c22 - c21 * c21
    k01 = c20 * c21 - c10 * c22
    k02 = c10 * c21 - c11 * c20
    k11 = c00 * c22 - c20 * c20
    k12 = c10 * c20 - c00 * c21
    k22 = c00 * c11 - c10 * c10
    delta = c00 * k00 + c10 * k01 + c20 * k02
    if not (c00 > 0.0 and k22 > 0.0 and delta > 0.0):  # also catches NaN
        return -1
    if delta < SCHUR_MIN_RATIO * (c00 * c11 * c22):
        return 0  # C nearly singular: the cofactors would cancel (see above)
    inv_delta = 1.0 / delta  # off the critical path: only x2 needs it
    # G = K B^T, columns g (for row p of B) and h (row q).
    g0 = k00 * p0 + k01 * p1 + k02 * p2
    g1 = k01 * p0 + k11 * p1 + k12 * p2
    g2 = k02 * p0 + k12 * p1 + k22 * p2
    h0 = k00 * q0 + k01 * q1 + k02 * q2
    h1 = k01 * q0 + k11 * q1 + k12 * q2
    h2 = k02 * q0 + k12 * q1 + k22 * q2
    y0 = b[2]
    y1 = b[3]
    y2 = b[4]
    u0 = k00 * y0 + k01 * y1 + k02 * y2
    u1 = k01 * y0 + k11 * y1 + k12 * y2
    u2 = k02 * y0 + k12 * y1 + k22 * y2
    s00 = delta * a00 - (p0 * g0 + p1 * g1 + p2 * g2)
    s01 = delta * a10 - (p0 * h0 + p1 * h1 + p2 * h2)
    s11 = delta * a11 - (q0 * h0 + q1 * h1 + q2 * h2)
    r0 = delta * b[0] - (p0 * u0 + p1 * u1 + p2 * u2)
    r1 = delta * b[1] - (q0 * u0 + q1 * u1 + q2 * u2)
    det_s = s00 * s11 - s01 * s01
    if not (s00 > 0.0 and det_s > 0.0):
        return -1
    if det_s < SCHUR_MIN_RATIO * (s00 * s11):
        return 0  # S nearly singular
    inv_s = 1.0 / det_s
    x0 = (s11 * r0 - s01 * r1) * inv_s
    x1 = (s00 * r1 - s01 * r0) * inv_s
    z0 = y0 - (p0 * x0 + q0 * x1)
    z1 = y1 - (p1 * x0 + q1 * x1)
    z2 = y2 - (p2 * x0 + q2 * x1)
    b[0] = x0
    b[1] = x1
    b[2] = (k00 * z0 + k01 * z1 + k02 * z2) * inv_delta
    b[3] = (k01 * z0 + k11 * z1 + k12 * z2) * inv_delta
    b[4] = (k02 * z0 + k12 * z1 + k22 * z2) * inv_delta
    return 1


@njit(**_FUSED)
def _solve5(A, b):
    """A x = b for 5 x 5 SPD A: :func:`_schur5_solve`, or LDL^T where it declines.

    A leaf of its own (one compiled copy, FMA-contracted), not inlined into the derivative.
    """
    r = _schur5_solve(A, b)
    if r == 0:
        return _ldl_solve(A, b, 5)
    return r > 0


@njit(**_BLOCK)
def _ldl_back(L, b, n):
    """Solve diag(d) L^T x = y in place, the second half of an LDL^T solve.

    The terms are subtracted oldest first: x_{i+1}, computed last, enters last, so each row
    adds one multiply-subtract to the critical path.
    """
    for i in range(n - 1, -1, -1):
        v = b[i] * L[i, i]
        for k in range(n - 1, i, -1):
            v -= L[k, i] * b[k]
        b[i] = v


@njit(**_BLOCK)
def _ldl_resolve(L, b, n):
    """Solve with a factor left by :func:`_ldl_solve`."""
    for i in range(n):
        v = b[i]
        for k in range(i):
            v -= L[i, k] * b[k]
        b[i] = v
    _ldl_back(L, b, n)


@njit(**_BLOCK)
def _accelerations(P, s, c, v, off, tau, D, acc, n, k):
    """acc = D^-1 (E tau - h - G), rates v[off : off + n], s, c given. False if D is not SPD."""
    _mass_lower(P, s, c, D, n)
    omu = _off(n)[3]
    for i in range(n):
        acc[i] = _rhs_row(P, s, c, v, off, _force_row(P, tau, n, k, i), -P[1] * P[omu + i], n, i)
    if n == 5:  # a constant in the size-specialised copies: the lower-latency block solve
        return _solve5(D, acc)
    return _ldl_solve(D, acc, n)


@njit(**_BLOCK)
def _accelerations_forced(P, s, c, v, off, F, D, acc, n):
    """:func:`_accelerations` with the force rows F = (E tau, -g mu) given (:func:`_force_rows`)."""
    _mass_lower(P, s, c, D, n)
    for i in range(n):
        acc[i] = _rhs_row(P, s, c, v, off, F[i], F[n + i], n, i)
    if n == 5:
        return _solve5(D, acc)
    return _ldl_solve(D, acc, n)


# -- entry points ---------------------------------------------------------------------------------


@njit(**_LEAF)
def trig_into(theta, s, c):
    """s_i = sin(theta_i), c_i = cos(theta_i)."""
    _trig(theta, s, c, theta.shape[0])


@njit(**_LEAF)
def mass_matrix_into(P, s, c, D):
    """D_ij = M_ij px_ij cos(theta_i - r_ij theta_j)  (Tzafestas eq. (7))."""
    n, _ = _dims(P)
    _mass_lower(P, s, c, D, n)
    for i in range(n):
        for j in range(i):
            D[j, i] = D[i, j]


@njit(**_LEAF)
def bias_into(P, s, c, dtheta, out):
    """out = h(theta, dtheta) + G(theta)  (Tzafestas eq. (6), (8), (9))."""
    n, _ = _dims(P)
    for i in range(n):
        out[i] = _bias_row(P, s, c, dtheta, 0, n, i)


@njit(**_BLOCK)
def _state_derivative(P, x, s, c, tau, dx, D, acc, n, k):
    """dx = (dtheta, theta_ddot) for x = (theta, dtheta), s, c of theta given."""
    ok = _accelerations(P, s, c, x, n, tau, D, acc, n, k)
    for i in range(n):
        dx[i] = x[n + i]
        dx[n + i] = acc[i]
    return ok


@intrinsic
def _stack_array(typingctx, rows, cols):
    """A C-contiguous float64 array of literal shape (rows, cols) on the caller's stack.

    Memory LLVM can see is distinct from every argument: stores into it do not force the
    reloads (and recomputation) of the parameters and trigonometry that stores into a
    caller-owned scratch array do (numba cannot tell LLVM that arguments do not alias).
    """
    if not isinstance(rows, types.IntegerLiteral) or not isinstance(cols, types.IntegerLiteral):
        return None
    r, k = rows.literal_value, cols.literal_value
    aryty = types.Array(types.float64, 2, "C")

    def codegen(context, builder, signature, args):
        ary = make_array(aryty)(context, builder)
        data = cgutils.alloca_once(builder, context.get_value_type(types.float64), size=r * k)
        intp = types.intp
        populate_array(
            ary, data=data,
            shape=[context.get_constant(intp, r), context.get_constant(intp, k)],
            strides=[context.get_constant(intp, 8 * k), context.get_constant(intp, 8)],
            itemsize=context.get_constant(intp, 8), meminfo=None,
        )  # fmt: skip
        return ary._getvalue()

    return aryty(rows, cols), codegen


@intrinsic
def _stack_vector(typingctx, rows, cols):
    """As :func:`_stack_array`, flat: a float64 vector of literal length rows * cols."""
    if not isinstance(rows, types.IntegerLiteral) or not isinstance(cols, types.IntegerLiteral):
        return None
    size = rows.literal_value * cols.literal_value
    aryty = types.Array(types.float64, 1, "C")

    def codegen(context, builder, signature, args):
        ary = make_array(aryty)(context, builder)
        data = cgutils.alloca_once(builder, context.get_value_type(types.float64), size=size)
        intp = types.intp
        populate_array(
            ary, data=data, shape=[context.get_constant(intp, size)], strides=[context.get_constant(intp, 8)],
            itemsize=context.get_constant(intp, 8), meminfo=None,
        )  # fmt: skip
        return ary._getvalue()

    return aryty(rows, cols), codegen


@njit(**_INLINE)
def _accelerations_local(P, s, c, v, off, tau, D, acc, n, k):
    """:func:`_accelerations` for constant sizes n, k: the force rows (:func:`_force_rows`) in
    a vector on the stack, the rows by :func:`_rhs_rows_local` (the j-factors once)."""
    F = _stack_vector(2, n)
    _force_rows(P, tau, F, n, k)
    _mass_lower(P, s, c, D, n)
    _rhs_rows_local(P, s, c, v, off, F, acc, n)
    if n == 5:
        return _solve5(D, acc)
    return _ldl_solve(D, acc, n)


@njit(**_INLINE)
def _state_derivative_local(P, x, s, c, tau, dx, n, k):
    """:func:`_state_derivative` for constant sizes n, k, with the mass matrix and the
    accelerations on the stack (:func:`_stack_array`), not in the caller's D and acc.

    The same arithmetic, bit for bit; stores into caller-owned scratch made LLVM reload the
    parameters and trigonometry, and redo their products, after each entry of D (the
    derivative ~10 % faster: docs/benchmarks.md, third round).
    """
    F = _stack_vector(2, n)
    _force_rows(P, tau, F, n, k)
    return _state_derivative_forced_local(P, x, s, c, F, dx, n)


@njit(**_INLINE)
def _rhs_rows_local(P, s, c, v, off, F, b, n):
    """b_i = :func:`_rhs_row` for every row, n a constant: the j-factors of the bias rows
    (:func:`_bias_factors`) formed once into an array on the stack, then two multiply-adds
    per pair (i, j) (:func:`_bias_sums`' arithmetic, bit for bit).

    Left to :func:`_bias_sums`, which forms them in every row, LLVM merged only part of the
    copies once the accelerations' stack array is handed to the solve: the 5-link
    derivative's body (the solve apart) had 167 arithmetic instructions, against 123 here
    and 195 with the pairwise bias rows and per-derivative force rows it replaces.
    """
    osx, osy, oM, _, _, _, _ = _off(n)
    U = _stack_array(2, n)
    for j in range(n):
        U[0, j], U[1, j] = _bias_factors(P, s, c, v, off, n, j)
    for i in range(n):
        gu = F[n + i]
        gv = -0.0  # as in _bias_sums
        for j in range(n):
            if j != i:
                m = P[oM + min(i, j) * n + max(i, j)]  # upper triangle, as in _mass_lower
                gu += m * U[0, j]
                gv += m * U[1, j]
        b[i] = F[i] + (P[osx + i] * c[i]) * gv - (P[osy + i] * s[i]) * gu


@njit(**_INLINE)
def _state_derivative_forced_local(P, x, s, c, F, dx, n):
    """:func:`_state_derivative_local` with the force rows F given (:func:`_force_rows`)."""
    D = _stack_array(n, n)
    acc = _stack_array(1, n)[0]
    _mass_lower(P, s, c, D, n)
    _rhs_rows_local(P, s, c, x, n, F, acc, n)
    ok = _solve5(D, acc) if n == 5 else _ldl_solve(D, acc, n)
    for i in range(n):
        dx[i] = x[n + i]
        dx[n + i] = acc[i]
    return ok


@njit(**_LEAF)
def state_derivative_trig_into(P, x, s, c, tau, dx, D, acc):
    """dx = (dtheta, theta_ddot) for x = (theta, dtheta), given s, c of theta.

    The simulator's hot path: no slices, no allocation. False if D is not SPD.
    """
    n, k = _dims(P)
    if n == 5 and k == 4:  # constant sizes for the catalogue's models (see the module notes)
        return _state_derivative_local(P, x, s, c, tau, dx, 5, 4)
    if n == 3 and k == 3:
        return _state_derivative_local(P, x, s, c, tau, dx, 3, 3)
    return _state_derivative(P, x, s, c, tau, dx, D, acc, n, k)


@njit(**_FUSED)
def state_derivative_forced_into(P, x, s, c, F, dx, D, acc):
    """dx = (dtheta, theta_ddot) for x = (theta, dtheta), given s, c of theta and the force
    rows F = (E tau, -g mu) of :func:`_force_rows` (2n): the integrator's derivative.

    The torques are held over a whole control sample (16 derivatives of W1's RK4), so the
    integrator forms E tau and -g mu once per sample and passes them in (about 25 operations
    fewer per derivative). Compiled with FMA contraction: ``fastmath={"contract"}`` lets
    LLVM fuse a multiply and an add into one FMA (80 -> 64 ns for the 5-link model when it
    was introduced); rounding differs from the unfused kernel,
    deterministically; no reassociation, and NaN keeps its meaning (a NaN state still fails
    the pivot test). F may be dx itself (every F is read before dx is written). False if D
    is not SPD.
    """
    n, k = _dims(P)
    if n == 5 and k == 4:  # constant sizes for the catalogue's models (see the module notes)
        return _state_derivative_forced_local(P, x, s, c, F, dx, 5)
    if n == 3 and k == 3:
        return _state_derivative_forced_local(P, x, s, c, F, dx, 3)
    ok = _accelerations_forced(P, s, c, x, n, F, D, acc, n)
    for i in range(n):
        dx[i] = x[n + i]
        dx[n + i] = acc[i]
    return ok


@njit(**_FUSED)
def state_derivative_fused_into(P, x, s, c, tau, dx, D, acc):
    """:func:`state_derivative_forced_into` for the torques tau: the force rows formed into dx,
    then the integrator's derivative, bit for bit what ``sim._core.rk4_step`` evaluates.

    The force rows go through memory on purpose: formed in the same function as the rows
    that add them, a product -g mu_i could be fused with the first bias term instead (LLVM
    contracts whichever product comes first), and the rounding would differ from the
    integrator's, whose F is loaded.
    """
    n, k = _dims(P)
    if n == 5 and k == 4:
        _force_rows(P, tau, dx, 5, 4)
    elif n == 3 and k == 3:
        _force_rows(P, tau, dx, 3, 3)
    else:
        _force_rows(P, tau, dx, n, k)
    return state_derivative_forced_into(P, x, s, c, dx, dx, D, acc)


@njit(**_FUSED)
def force_rows_into(P, tau, F):
    """F[:n] = E tau, F[n : 2n] = -g mu (:func:`_force_rows`), as the integrator forms them."""
    n, k = _dims(P)
    _force_rows(P, tau, F, n, k)


@njit(**_LEAF)
def state_derivative_into(P, x, tau, dx, s, c, D, acc):
    """As :func:`state_derivative_trig_into`, computing the sines and cosines into s, c."""
    n, k = _dims(P)
    if n == 5 and k == 4:  # constant sizes for the catalogue's models (see the module notes)
        _trig(x, s, c, 5)
        return _state_derivative_local(P, x, s, c, tau, dx, 5, 4)
    if n == 3 and k == 3:
        _trig(x, s, c, 3)
        return _state_derivative_local(P, x, s, c, tau, dx, 3, 3)
    _trig(x, s, c, n)
    return _state_derivative(P, x, s, c, tau, dx, D, acc, n, k)


@njit(**_LEAF)
def gravity_into(P, s, out):
    """G_j = -g mu_j sy_j sin(theta_j)  (Tzafestas eq. (9))."""
    n, _ = _dims(P)
    _, osy, _, omu, _, _, _ = _off(n)
    for i in range(n):
        out[i] = -P[1] * P[omu + i] * P[osy + i] * s[i]


@njit(**_LEAF)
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


@njit(**_LEAF)
def ldl_solve_into(A, b, n):
    """Solve A x = b in place for SPD A (n x n block); b becomes x. False if not SPD.

    A is overwritten with its LDL^T factor (see :func:`_ldl_solve`: the diagonal holds 1 / d_j,
    one division per pivot). Written out because for n <= 7 the loop is several times faster
    than a LAPACK call and allocates nothing.
    """
    return _ldl_solve(A, b, n)


@njit(**_LEAF)
def schur5_solve_into(A, b):
    """:func:`_solve5` as an entry point (for tests): A x = b for 5 x 5 SPD A; False if not SPD."""
    return _solve5(A, b)


@njit(**_LEAF)
def forward_dynamics_into(P, theta, dtheta, tau, out, s, c, D):
    """theta_ddot = D^-1 (E tau - h - G) (Tzafestas eq. (11)); workspace s, c, D.

    Returns False when D is not positive definite (singular mass matrix or NaN state).
    """
    n, k = _dims(P)
    if n == 5 and k == 4:  # constant sizes for the catalogue's models (see the module notes)
        _trig(theta, s, c, 5)
        return _accelerations_local(P, s, c, dtheta, 0, tau, D, out, 5, 4)
    if n == 3 and k == 3:
        _trig(theta, s, c, 3)
        return _accelerations_local(P, s, c, dtheta, 0, tau, D, out, 3, 3)
    _trig(theta, s, c, n)
    return _accelerations(P, s, c, dtheta, 0, tau, D, out, n, k)


@njit(**_LEAF)
def forward_dynamics_generalized_into(P, theta, dtheta, force, out, s, c, D):
    """theta_ddot = D^-1 (T_theta - h - G) for generalized forces T_theta."""
    n, _ = _dims(P)
    _trig(theta, s, c, n)
    _mass_lower(P, s, c, D, n)
    for i in range(n):
        out[i] = force[i] - _bias_row(P, s, c, dtheta, 0, n, i)
    return _ldl_solve(D, out, n)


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


@njit(**_LEAF)
def point_into(P, row_offset, s, c, dtheta, pos, vel):
    """Position and velocity of the point whose A-row starts at ``P[row_offset]``."""
    n, _ = _dims(P)
    _point(P, row_offset, s, c, dtheta, pos, vel, n)


@njit(**_BLOCK)
def _point(P, row_offset, s, c, dtheta, pos, vel, n):
    """:func:`point_into` for n links (inlined where n is a constant)."""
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
    _trig(theta, s, c, n)
    pos = np.empty(2)
    vel = np.empty(2)
    point_into(P, _off(n)[4], s, c, dtheta, pos, vel)
    return pos, vel


@njit(**_BLOCK)
def _flight_mass_matrix(P, s, c, Da, n):
    """D_a (Tzafestas eq. (15)), written in full."""
    osx, osy, oM, omu, _, _, _ = _off(n)
    for i in range(n):
        for j in range(i):
            v = _mass_entry(P, s, c, n, j, i)
            Da[i, j] = v
            Da[j, i] = v
        Da[i, i] = P[oM + i * n + i]
    for i in range(n):
        Da[i, n] = P[omu + i] * P[osx + i] * c[i]
        Da[i, n + 1] = -P[omu + i] * P[osy + i] * s[i]
        Da[n, i] = Da[i, n]
        Da[n + 1, i] = Da[i, n + 1]
    Da[n, n] = P[2]
    Da[n + 1, n + 1] = P[2]
    Da[n, n + 1] = 0.0
    Da[n + 1, n] = 0.0


@njit(**_LEAF)
def flight_mass_matrix_into(P, s, c, Da):
    """D_a of the biped in the air, coordinates (theta, x_b, y_b) (Tzafestas eq. (15))."""
    n, _ = _dims(P)
    _flight_mass_matrix(P, s, c, Da, n)


@njit(**_LEAF)
def flight_bias_into(P, s, c, dtheta, out):
    """h_a + G_a of the biped in the air (Tzafestas eq. (14), (17))."""
    n, _ = _dims(P)
    osx, osy, _, omu, _, _, _ = _off(n)
    hx = 0.0
    hy = 0.0
    for i in range(n):
        out[i] = _bias_row(P, s, c, dtheta, 0, n, i)
        w = P[omu + i] * dtheta[i] * dtheta[i]
        hx -= w * P[osx + i] * s[i]
        hy -= w * P[osy + i] * c[i]
    out[n] = hx
    out[n + 1] = hy + P[2] * P[1]


@njit(**_LEAF)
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
    _trig(theta, s, c, n)
    _flight_mass_matrix(P, s, c, Da, n)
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
    x2 = X[2]
    if not _ldl_solve(Da, x2, NA):
        return False
    # Da now holds its LDL^T factor: solve again for the second column.
    x3 = X[3]
    _ldl_resolve(Da, x3, NA)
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


@njit(**_BLOCK)
def _ground_reaction(P, s, c, dtheta, ddtheta, out, n):
    """R = m (a_G + g e_y) (Chevallereau eq. (11)-(12))."""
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


@njit(**_LEAF)
def ground_reaction_into(P, s, c, dtheta, ddtheta, out):
    """Stance-foot reaction R = m (a_G + g e_y) (Chevallereau eq. (11)-(12))."""
    n, _ = _dims(P)
    _ground_reaction(P, s, c, dtheta, ddtheta, out, n)


@njit(**_LEAF)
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


@njit(**_LEAF)
def _forward_dynamics_rows(P, theta, dtheta, tau, out, s, c, D):
    for k in range(theta.shape[0]):
        if not forward_dynamics_into(P, theta[k], dtheta[k], tau[k], out[k], s, c, D):
            out[k, :] = np.nan


@njit(**_JIT)
def forward_dynamics_batch(P, theta, dtheta, tau, out):
    """Row-wise forward dynamics for N states; rows with a singular D become NaN."""
    n, _ = _dims(P)
    _forward_dynamics_rows(P, theta, dtheta, tau, out, np.empty(n), np.empty(n), np.empty((n, n)))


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


@njit(**_BLOCK)
def relative_map_offset(P):
    """Offset of R (q = R theta, row-major n x n) in the packed array."""
    n, k = _dims(P)
    return _off(n)[6] + n * k


@njit(**_BLOCK)
def watched_offset(P):
    """Offset of the watched-point block: count, then rows of A."""
    n, _ = _dims(P)
    return relative_map_offset(P) + n * n


@njit(**_LEAF)
def relative_into(P, theta, q):
    """q = R theta: joint coordinates, ground joint first (Tzafestas eq. (A7))."""
    n, _ = _dims(P)
    o = relative_map_offset(P)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += P[o + i * n + j] * theta[j]
        q[i] = acc
