/* The dynamics kernels: a line-by-line port of dynamics/kernels.py (numba).
 *
 * Every function takes the packed coefficient array P of dynamics/layout.py and plain
 * float64 arrays, and allocates nothing on the heap (scratch comes from the caller, or lives
 * on the stack where the numba function allocates its own). The formulas are those of
 * dynamics/layout.py: Tzafestas et al. 1996, eq. (5)-(9) for the stance dynamics, (13)-(20)
 * for flight and impact; Chevallereau et al. 2004, eq. (11)-(12) for the ground reaction.
 *
 * Same arithmetic as the numba code, in the same order: where kernels.py groups a product or
 * a sum one way (for speed, see its "Performance notes"), the C groups it the same way, so
 * the two agree to rounding (bit for bit where neither compiler contracts multiply-adds into
 * FMAs). The size-specialised copies of numba (5 links / 4 inputs, 3 / 3) are one generic
 * function here, inlined with constant sizes by the C compiler; what the specialisation
 * changes in numba's results is kept: the 5-link block solve, and the stack-held mass matrix
 * and accelerations (the caller's D and acc are left untouched on those paths).
 */
#include "kernels.h"

#include <math.h>

#include "kernels_blocks.h"

/* The constant-size copies (5 links / 4 inputs, 3 / 3) keep their matrices in fixed arrays of
 * the larger size, so that no variable-length array is on the hot path. */
#define LOCAL_MAX 5

/* Scratch on the stack for the wrappers that allocate in numba: a C99 variable-length array,
 * or _alloca where the compiler has none (MSVC). */
#if defined(_MSC_VER)
#include <malloc.h>
#define STACK(name, count) double *name = (double *)_alloca(sizeof(double) * (size_t)(count))
#else
#define STACK(name, count) double name[count]
#endif

/* ---- building blocks (continued) ------------------------------------------------------- */

HOT double force_row_(const double *P, const double *tau, int n, int k, int i) {
    int oE = bl_off(n).E;
    double acc = 0.0;
    for (int j = 0; j < k; j++) acc += P[oE + i * k + j] * tau[j];
    return acc;
}

/* F[:n] = E tau, F[n:2n] = -g mu: the right-hand side's terms that do not depend on the
 * state, formed once per held torque (Tzafestas eq. (9), (10)). */
HOT void force_rows_(const double *P, const double *tau, double *F, int n, int k) {
    int omu = bl_off(n).mu;
    for (int i = 0; i < n; i++) {
        F[i] = force_row_(P, tau, n, k, i);
        F[n + i] = -P[1] * P[omu + i];
    }
}

/* (E tau - h - G)_i = f + ax_i sum_j M_ij v_j - by_i (q + sum_j M_ij u_j) (kernels._rhs_row). */
HOT double rhs_row(const double *P, const double *s, const double *c, const double *v, int off,
                             double f, double q, int n, int i) {
    bl_offsets o = bl_off(n);
    double gu, gv;
    bias_sums(P, s, c, v, off, n, i, q, &gu, &gv);
    return f + (P[o.sx + i] * c[i]) * gv - (P[o.sy + i] * s[i]) * gu;
}

/* Solve diag(d) L^T x = y in place, oldest terms first (kernels._ldl_back). */
HOT void ldl_back(const double *L, int l_cols, double *b, int n) {
    for (int i = n - 1; i >= 0; i--) {
        double v = b[i] * AT(L, l_cols, i, i);
        for (int k = n - 1; k > i; k--) v -= AT(L, l_cols, k, i) * b[k];
        b[i] = v;
    }
}

/* Factor A = L diag(d) L^T in place and solve A x = b (b becomes x); 0 if not SPD.
 *
 * Reads the diagonal and lower triangle of the n x n block. Afterwards the strict lower
 * triangle holds L, the diagonal 1 / d_j, the strict upper triangle W = L diag(d). The pivot
 * update d -= (W_ij W_ij) / d_j (written with the stored reciprocal) keeps one
 * multiply-subtract between consecutive divisions, the critical path. A symmetric matrix is
 * positive definite exactly when every pivot is > 0 (the test also catches NaN).
 */
HOT int ldl_solve_(double *A, int a_cols, double *b, int n) {
    for (int i = 0; i < n; i++) {
        double y = b[i];
        double d = AT(A, a_cols, i, i);
        for (int j = 0; j < i; j++) {
            double w = AT(A, a_cols, i, j);
            for (int k = 0; k < j; k++) w -= AT(A, a_cols, k, i) * AT(A, a_cols, j, k); /* W_ik L_jk */
            AT(A, a_cols, j, i) = w;
            double lij = w * AT(A, a_cols, j, j);
            AT(A, a_cols, i, j) = lij;
            y -= lij * b[j];
            d -= (w * w) * AT(A, a_cols, j, j);
        }
        if (!(d > 0.0)) return 0;
        AT(A, a_cols, i, i) = 1.0 / d;
        b[i] = y;
    }
    ldl_back(A, a_cols, b, n);
    return 1;
}

HOT void ldl_resolve_(const double *L, int l_cols, double *b, int n) {
    for (int i = 0; i < n; i++) {
        double v = b[i];
        for (int k = 0; k < i; k++) v -= AT(L, l_cols, i, k) * b[k];
        b[i] = v;
    }
    ldl_back(L, l_cols, b, n);
}

/* Solve A x = b for 5 x 5 SPD A by a 2 + 3 block (Schur complement) elimination.
 *
 * With A = [[A11, B], [B^T, C]], K = adj C, delta = det C: S' = delta A11 - B K B^T,
 * r' = delta b1 - B K b2, x1 = adj(S') r' / det S', x2 = K (b2 - B^T x1) / delta: two
 * independent divisions against five chained pivots of LDL^T. Positive definite iff C and
 * S are (Sylvester). Closed-form cofactors are not backward stable: either determinant
 * below BL_SCHUR_MIN_RATIO times its diagonal's product (Hadamard's bound) returns 0 before
 * anything is written, and the caller solves by LDL^T. Returns 1 solved, -1 not SPD (or NaN).
 */
HOT int schur5_solve_(double *A, int a_cols, double *b) {
    const int w = a_cols;
    double a00 = AT(A, w, 0, 0);
    double a10 = AT(A, w, 1, 0);
    double a11 = AT(A, w, 1, 1);
    /* B[p, q] = A[2 + q, p] */
    double p0 = AT(A, w, 2, 0);
    double p1 = AT(A, w, 3, 0);
    double p2 = AT(A, w, 4, 0);
    double q0 = AT(A, w, 2, 1);
    double q1 = AT(A, w, 3, 1);
    double q2 = AT(A, w, 4, 1);
    double c00 = AT(A, w, 2, 2);
    double c10 = AT(A, w, 3, 2);
    double c11 = AT(A, w, 3, 3);
    double c20 = AT(A, w, 4, 2);
    double c21 = AT(A, w, 4, 3);
    double c22 = AT(A, w, 4, 4);
    double k00 = c11 * c22 - c21 * c21;
    double k01 = c20 * c21 - c10 * c22;
    double k02 = c10 * c21 - c11 * c20;
    double k11 = c00 * c22 - c20 * c20;
    double k12 = c10 * c20 - c00 * c21;
    double k22 = c00 * c11 - c10 * c10;
    double delta = c00 * k00 + c10 * k01 + c20 * k02;
    if (!(c00 > 0.0 && k22 > 0.0 && delta > 0.0)) return -1; /* also catches NaN */
    if (delta < BL_SCHUR_MIN_RATIO * (c00 * c11 * c22)) return 0; /* C nearly singular */
    double inv_delta = 1.0 / delta; /* off the critical path: only x2 needs it */
    /* G = K B^T, columns g (row p of B) and h (row q). */
    double g0 = k00 * p0 + k01 * p1 + k02 * p2;
    double g1 = k01 * p0 + k11 * p1 + k12 * p2;
    double g2 = k02 * p0 + k12 * p1 + k22 * p2;
    double h0 = k00 * q0 + k01 * q1 + k02 * q2;
    double h1 = k01 * q0 + k11 * q1 + k12 * q2;
    double h2 = k02 * q0 + k12 * q1 + k22 * q2;
    double y0 = b[2];
    double y1 = b[3];
    double y2 = b[4];
    double u0 = k00 * y0 + k01 * y1 + k02 * y2;
    double u1 = k01 * y0 + k11 * y1 + k12 * y2;
    double u2 = k02 * y0 + k12 * y1 + k22 * y2;
    double s00 = delta * a00 - (p0 * g0 + p1 * g1 + p2 * g2);
    double s01 = delta * a10 - (p0 * h0 + p1 * h1 + p2 * h2);
    double s11 = delta * a11 - (q0 * h0 + q1 * h1 + q2 * h2);
    double r0 = delta * b[0] - (p0 * u0 + p1 * u1 + p2 * u2);
    double r1 = delta * b[1] - (q0 * u0 + q1 * u1 + q2 * u2);
    double det_s = s00 * s11 - s01 * s01;
    if (!(s00 > 0.0 && det_s > 0.0)) return -1;
    if (det_s < BL_SCHUR_MIN_RATIO * (s00 * s11)) return 0; /* S nearly singular */
    double inv_s = 1.0 / det_s;
    double x0 = (s11 * r0 - s01 * r1) * inv_s;
    double x1 = (s00 * r1 - s01 * r0) * inv_s;
    double z0 = y0 - (p0 * x0 + q0 * x1);
    double z1 = y1 - (p1 * x0 + q1 * x1);
    double z2 = y2 - (p2 * x0 + q2 * x1);
    b[0] = x0;
    b[1] = x1;
    b[2] = (k00 * z0 + k01 * z1 + k02 * z2) * inv_delta;
    b[3] = (k01 * z0 + k11 * z1 + k12 * z2) * inv_delta;
    b[4] = (k02 * z0 + k12 * z1 + k22 * z2) * inv_delta;
    return 1;
}

/* The block solve, or LDL^T where it declines (kernels._solve5): a function of its own, called
 * from the derivatives rather than inlined into them, as numba compiles it. */
static int solve5_(double *A, int a_cols, double *b) {
    int r = schur5_solve_(A, a_cols, b);
    if (r == 0) return ldl_solve_(A, a_cols, b, 5);
    return r > 0;
}

/* The solve the numba accelerations use: the block solve for 5 links, LDL^T otherwise. */
HOT int solve_n(double *A, int a_cols, double *b, int n) {
    if (n == 5) return solve5_(A, a_cols, b);
    return ldl_solve_(A, a_cols, b, n);
}

/* acc = D^-1 (E tau - h - G), rates v[off : off + n] (kernels._accelerations, Tzafestas eq. (11)). */
HOT int accelerations(const double *P, const double *s, const double *c, const double *v, int off,
                                const double *tau, double *D, int d_cols, double *acc, int n, int k) {
    mass_lower_(P, s, c, D, d_cols, n);
    int omu = bl_off(n).mu;
    for (int i = 0; i < n; i++)
        acc[i] = rhs_row(P, s, c, v, off, force_row_(P, tau, n, k, i), -P[1] * P[omu + i], n, i);
    return solve_n(D, d_cols, acc, n);
}

/* kernels._accelerations_forced: with the force rows F = (E tau, -g mu) given. */
HOT int accelerations_forced(const double *P, const double *s, const double *c, const double *v,
                                       int off, const double *F, double *D, int d_cols, double *acc, int n) {
    mass_lower_(P, s, c, D, d_cols, n);
    for (int i = 0; i < n; i++) acc[i] = rhs_row(P, s, c, v, off, F[i], F[n + i], n, i);
    return solve_n(D, d_cols, acc, n);
}

/* kernels._rhs_rows_local: every rhs row with the j-factors formed once (the same
 * arithmetic as rhs_row, bit for bit). */
HOT void rhs_rows_local(const double *P, const double *s, const double *c, const double *v, int off,
                                  const double *F, double *b, int n) {
    bl_offsets o = bl_off(n);
    double U0[LOCAL_MAX], U1[LOCAL_MAX];
    for (int j = 0; j < n; j++) bias_factors(P, s, c, v, off, n, j, &U0[j], &U1[j]);
    for (int i = 0; i < n; i++) {
        double gu = F[n + i];
        double gv = -0.0;
        for (int j = 0; j < n; j++) {
            if (j != i) {
                double m = P[o.M + (i < j ? i : j) * n + (i < j ? j : i)];
                gu += m * U0[j];
                gv += m * U1[j];
            }
        }
        b[i] = F[i] + (P[o.sx + i] * c[i]) * gv - (P[o.sy + i] * s[i]) * gu;
    }
}

/* kernels._state_derivative_forced_local: the constant-size derivative, D and acc on the
 * stack (the caller's untouched, as in numba). Rates are x[n : 2n]. */
HOT int state_derivative_forced_local(const double *P, const double *x, const double *s,
                                                const double *c, const double *F, double *dx, int n) {
    double D[LOCAL_MAX * LOCAL_MAX], acc[LOCAL_MAX];
    mass_lower_(P, s, c, D, n, n);
    rhs_rows_local(P, s, c, x, n, F, acc, n);
    int ok = solve_n(D, n, acc, n);
    for (int i = 0; i < n; i++) {
        dx[i] = x[n + i];
        dx[n + i] = acc[i];
    }
    return ok;
}

/* kernels._state_derivative_local: force rows on the stack, then the forced derivative. */
HOT int state_derivative_local(const double *P, const double *x, const double *s, const double *c,
                                         const double *tau, double *dx, int n, int k) {
    double F[2 * LOCAL_MAX];
    force_rows_(P, tau, F, n, k);
    return state_derivative_forced_local(P, x, s, c, F, dx, n);
}

/* kernels._state_derivative: the generic-size derivative, D and acc the caller's. */
HOT int state_derivative(const double *P, const double *x, const double *s, const double *c,
                                   const double *tau, double *dx, double *D, int d_cols, double *acc, int n,
                                   int k) {
    int ok = accelerations(P, s, c, x, n, tau, D, d_cols, acc, n, k);
    for (int i = 0; i < n; i++) {
        dx[i] = x[n + i];
        dx[n + i] = acc[i];
    }
    return ok;
}

/* kernels._accelerations_local: the constant-size accelerations, force rows on the stack,
 * D the caller's. */
HOT int accelerations_local(const double *P, const double *s, const double *c, const double *v,
                                      int off, const double *tau, double *D, int d_cols, double *acc, int n,
                                      int k) {
    double F[2 * LOCAL_MAX];
    force_rows_(P, tau, F, n, k);
    mass_lower_(P, s, c, D, d_cols, n);
    rhs_rows_local(P, s, c, v, off, F, acc, n);
    return solve_n(D, d_cols, acc, n);
}

HOT void point_(const double *P, int row_offset, const double *s, const double *c, const double *dtheta,
              double *pos, double *vel, int n) {
    bl_offsets o = bl_off(n);
    pos[0] = 0.0;
    pos[1] = 0.0;
    vel[0] = 0.0;
    vel[1] = 0.0;
    for (int j = 0; j < n; j++) {
        double a = P[row_offset + j];
        pos[0] += a * P[o.sx + j] * s[j];
        pos[1] += a * P[o.sy + j] * c[j];
        vel[0] += a * P[o.sx + j] * c[j] * dtheta[j];
        vel[1] -= a * P[o.sy + j] * s[j] * dtheta[j];
    }
}

/* R = m (a_G + g e_y): the stance foot's reaction (Chevallereau et al. 2004, eq. (11)-(12)). */
HOT void ground_reaction_(const double *P, const double *s, const double *c, const double *dtheta,
                        const double *ddtheta, double *out, int n) {
    bl_offsets o = bl_off(n);
    double rx = 0.0, ry = 0.0;
    for (int j = 0; j < n; j++) {
        double w = P[o.mu + j];
        double d2 = dtheta[j] * dtheta[j];
        rx += w * P[o.sx + j] * (c[j] * ddtheta[j] - s[j] * d2);
        ry += w * P[o.sy + j] * (-s[j] * ddtheta[j] - c[j] * d2);
    }
    out[0] = rx;
    out[1] = ry + P[2] * P[1];
}

/* D_a of the biped in the air, coordinates (theta, x_b, y_b), in full (Tzafestas eq. (15)). */
HOT void flight_mass_matrix_(const double *P, const double *s, const double *c, double *Da, int da_cols, int n) {
    bl_offsets o = bl_off(n);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < i; j++) {
            double v = mass_entry_(P, s, c, n, j, i);
            AT(Da, da_cols, i, j) = v;
            AT(Da, da_cols, j, i) = v;
        }
        AT(Da, da_cols, i, i) = P[o.M + i * n + i];
    }
    for (int i = 0; i < n; i++) {
        AT(Da, da_cols, i, n) = P[o.mu + i] * P[o.sx + i] * c[i];
        AT(Da, da_cols, i, n + 1) = -P[o.mu + i] * P[o.sy + i] * s[i];
        AT(Da, da_cols, n, i) = AT(Da, da_cols, i, n);
        AT(Da, da_cols, n + 1, i) = AT(Da, da_cols, i, n + 1);
    }
    AT(Da, da_cols, n, n) = P[2];
    AT(Da, da_cols, n + 1, n + 1) = P[2];
    AT(Da, da_cols, n, n + 1) = 0.0;
    AT(Da, da_cols, n + 1, n) = 0.0;
}

/* ---- entry points ------------------------------------------------------------------------ */

void bl_trig_into(const double *theta, int n_theta, double *s, double *c) { trig_(theta, s, c, n_theta); }

void bl_shift_trig_into(const double *s0, const double *c0, const double *theta, int n_theta, const double *k,
                        double a, double *s, double *c) {
    shift_trig_(s0, c0, theta, k, a, s, c, n_theta);
}

void bl_mass_matrix_into(const double *P, const double *s, const double *c, double *D, int d_cols) {
    int n = (int)P[0];
    mass_lower_(P, s, c, D, d_cols, n);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < i; j++) AT(D, d_cols, j, i) = AT(D, d_cols, i, j);
}

void bl_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out) {
    int n = (int)P[0];
    for (int i = 0; i < n; i++) out[i] = bias_row_(P, s, c, dtheta, 0, n, i);
}

int bl_state_derivative_trig_into(const double *P, const double *x, const double *s, const double *c,
                                  const double *tau, double *dx, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    if (n == 5 && k == 4) return state_derivative_local(P, x, s, c, tau, dx, 5, 4);
    if (n == 3 && k == 3) return state_derivative_local(P, x, s, c, tau, dx, 3, 3);
    return state_derivative(P, x, s, c, tau, dx, D, d_cols, acc, n, k);
}

/* The integrator's derivative: the torques are held over a control sample, so E tau and
 * -g mu come in as F (bl_force_rows). F may be dx itself: every F is read before dx is
 * written. Constant sizes for the catalogue's models (5 / 4 and 3 / 3), as numba's copies. */
int bl_state_derivative_forced_into(const double *P, const double *x, const double *s, const double *c,
                                    const double *F, double *dx, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    if (n == 5 && k == 4) return state_derivative_forced_local(P, x, s, c, F, dx, 5);
    if (n == 3 && k == 3) return state_derivative_forced_local(P, x, s, c, F, dx, 3);
    int ok = accelerations_forced(P, s, c, x, n, F, D, d_cols, acc, n);
    for (int i = 0; i < n; i++) {
        dx[i] = x[n + i];
        dx[n + i] = acc[i];
    }
    return ok;
}

int bl_state_derivative_fused_into(const double *P, const double *x, const double *s, const double *c,
                                   const double *tau, double *dx, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    force_rows_(P, tau, dx, n, k);
    return bl_state_derivative_forced_into(P, x, s, c, dx, dx, D, d_cols, acc);
}

void bl_force_rows_into(const double *P, const double *tau, double *F) {
    int n, k;
    bl_dims(P, &n, &k);
    force_rows_(P, tau, F, n, k);
}

int bl_state_derivative_into(const double *P, const double *x, const double *tau, double *dx, double *s,
                             double *c, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    trig_(x, s, c, n);
    if (n == 5 && k == 4) return state_derivative_local(P, x, s, c, tau, dx, 5, 4);
    if (n == 3 && k == 3) return state_derivative_local(P, x, s, c, tau, dx, 3, 3);
    return state_derivative(P, x, s, c, tau, dx, D, d_cols, acc, n, k);
}

void bl_gravity_into(const double *P, const double *s, double *out) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    for (int i = 0; i < n; i++) out[i] = -P[1] * P[o.mu + i] * P[o.sy + i] * s[i];
}

/* C_ij = Gamma_ijj dtheta_j, so that C dtheta = h and D_dot - 2C is skew. */
void bl_coriolis_into(const double *P, const double *s, const double *c, const double *dtheta, double *C,
                      int c_cols) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    for (int i = 0; i < n; i++) {
        AT(C, c_cols, i, i) = 0.0;
        for (int j = i + 1; j < n; j++) {
            double m = P[o.M + i * n + j];
            double py = P[o.sy + i] * P[o.sy + j];
            double r = P[o.sx + i] * P[o.sx + j] * py;
            AT(C, c_cols, i, j) = m * py * (s[i] * c[j] - r * c[i] * s[j]) * dtheta[j];
            AT(C, c_cols, j, i) = m * py * (s[j] * c[i] - r * c[j] * s[i]) * dtheta[i];
        }
    }
}

int bl_ldl_solve_into(double *A, int a_cols, double *b, int n) { return ldl_solve_(A, a_cols, b, n); }

int bl_schur5_solve_into(double *A, int a_cols, double *b) { return solve5_(A, a_cols, b); }

int bl_forward_dynamics_into(const double *P, const double *theta, const double *dtheta, const double *tau,
                             double *out, double *s, double *c, double *D, int d_cols) {
    int n, k;
    bl_dims(P, &n, &k);
    if (n == 5 && k == 4) {
        trig_(theta, s, c, 5);
        return accelerations_local(P, s, c, dtheta, 0, tau, D, d_cols, out, 5, 4);
    }
    if (n == 3 && k == 3) {
        trig_(theta, s, c, 3);
        return accelerations_local(P, s, c, dtheta, 0, tau, D, d_cols, out, 3, 3);
    }
    trig_(theta, s, c, n);
    return accelerations(P, s, c, dtheta, 0, tau, D, d_cols, out, n, k);
}

/* theta_ddot = D^-1 (T_theta - h - G) for generalized forces T_theta (LDL^T for every size). */
int bl_forward_dynamics_generalized_into(const double *P, const double *theta, const double *dtheta,
                                         const double *force, double *out, double *s, double *c, double *D,
                                         int d_cols) {
    int n = (int)P[0];
    trig_(theta, s, c, n);
    mass_lower_(P, s, c, D, d_cols, n);
    for (int i = 0; i < n; i++) out[i] = force[i] - bias_row_(P, s, c, dtheta, 0, n, i);
    return ldl_solve_(D, d_cols, out, n);
}

void bl_forward_dynamics(const double *P, const double *theta, const double *dtheta, const double *tau,
                         double *out) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(D, n * n);
    if (!bl_forward_dynamics_into(P, theta, dtheta, tau, out, s, c, D, n))
        for (int i = 0; i < n; i++) out[i] = NAN;
}

void bl_point_into(const double *P, int row_offset, const double *s, const double *c, const double *dtheta,
                   double *pos, double *vel) {
    point_(P, row_offset, s, c, dtheta, pos, vel, (int)P[0]);
}

void bl_swing_foot(const double *P, const double *theta, const double *dtheta, double *pos, double *vel) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    trig_(theta, s, c, n);
    bl_point_into(P, bl_off(n).foot, s, c, dtheta, pos, vel);
}

void bl_flight_mass_matrix_into(const double *P, const double *s, const double *c, double *Da, int da_cols) {
    flight_mass_matrix_(P, s, c, Da, da_cols, (int)P[0]);
}

void bl_flight_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    double hx = 0.0, hy = 0.0;
    for (int i = 0; i < n; i++) {
        out[i] = bias_row_(P, s, c, dtheta, 0, n, i);
        double w = P[o.mu + i] * dtheta[i] * dtheta[i];
        hx -= w * P[o.sx + i] * s[i];
        hy -= w * P[o.sy + i] * c[i];
    }
    out[n] = hx;
    out[n + 1] = hy + P[2] * P[1];
}

/* Rigid, inelastic impact of the swing foot (Tzafestas et al. 1996, eq. (18)-(20), App. 4).
 *
 * Solves D_a (dq+ - dq-) = J_a^T F, J_a dq+ = 0 with dq- = (dtheta, 0, 0): F is the ground
 * impulse on the impacting foot, base_velocity the old stance foot's velocity just after
 * (Chevallereau et al. 2004, eq. (15)-(20)). Rows 0, 1 of X hold the columns of J_a^T
 * (eq. (19)), rows 2, 3 D_a^-1 J_a^T. Returns 0 when D_a or J_a D_a^-1 J_a^T is singular.
 */
int bl_impact_into(const double *P, const double *theta, const double *dtheta, double *dtheta_plus,
                   double *impulse, double *base_velocity, double *s, double *c, double *Da, int da_cols,
                   double *X, int x_cols) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    int NA = n + 2;
    trig_(theta, s, c, n);
    flight_mass_matrix_(P, s, c, Da, da_cols, n);
    double ve0 = 0.0, ve1 = 0.0;
    for (int j = 0; j < n; j++) {
        double a = P[o.foot + j];
        AT(X, x_cols, 0, j) = a * P[o.sx + j] * c[j];
        AT(X, x_cols, 1, j) = -a * P[o.sy + j] * s[j];
        ve0 += AT(X, x_cols, 0, j) * dtheta[j];
        ve1 += AT(X, x_cols, 1, j) * dtheta[j];
    }
    AT(X, x_cols, 0, n) = 1.0;
    AT(X, x_cols, 0, n + 1) = 0.0;
    AT(X, x_cols, 1, n) = 0.0;
    AT(X, x_cols, 1, n + 1) = 1.0;
    for (int i = 0; i < NA; i++) {
        AT(X, x_cols, 2, i) = AT(X, x_cols, 0, i);
        AT(X, x_cols, 3, i) = AT(X, x_cols, 1, i);
    }
    if (!ldl_solve_(Da, da_cols, &X[2 * x_cols], NA)) return 0;
    /* Da now holds its LDL^T factor: solve again for the second column. */
    ldl_resolve_(Da, da_cols, &X[3 * x_cols], NA);
    /* Lambda = J_a D_a^-1 J_a^T (2 x 2, symmetric), F = -Lambda^-1 v_e. */
    double l00 = 0.0, l01 = 0.0, l11 = 0.0;
    for (int i = 0; i < NA; i++) {
        l00 += AT(X, x_cols, 0, i) * AT(X, x_cols, 2, i);
        l01 += AT(X, x_cols, 0, i) * AT(X, x_cols, 3, i);
        l11 += AT(X, x_cols, 1, i) * AT(X, x_cols, 3, i);
    }
    double det = l00 * l11 - l01 * l01;
    if (!(fabs(det) > 0.0)) return 0;
    double f0 = -(l11 * ve0 - l01 * ve1) / det;
    double f1 = -(-l01 * ve0 + l00 * ve1) / det;
    impulse[0] = f0;
    impulse[1] = f1;
    for (int i = 0; i < n; i++)
        dtheta_plus[i] = dtheta[i] + AT(X, x_cols, 2, i) * f0 + AT(X, x_cols, 3, i) * f1;
    base_velocity[0] = AT(X, x_cols, 2, n) * f0 + AT(X, x_cols, 3, n) * f1;
    base_velocity[1] = AT(X, x_cols, 2, n + 1) * f0 + AT(X, x_cols, 3, n + 1) * f1;
    return 1;
}

int bl_impact(const double *P, const double *theta, const double *dtheta, double *dtheta_plus, double *impulse,
              double *base_velocity) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(Da, (n + 2) * (n + 2));
    STACK(X, 4 * (n + 2));
    return bl_impact_into(P, theta, dtheta, dtheta_plus, impulse, base_velocity, s, c, Da, n + 2, X, n + 2);
}

void bl_ground_reaction_into(const double *P, const double *s, const double *c, const double *dtheta,
                             const double *ddtheta, double *out) {
    ground_reaction_(P, s, c, dtheta, ddtheta, out, (int)P[0]);
}

/* Y(theta, dtheta, ddtheta) with Y p = D ddtheta + h + G (Yang, eq. (2), (9)).
 * cols[k] = (i, j, kind): 0, the symmetric pair M_ij (i < j) on rows i and j; 1, M_ii;
 * 2, M_ij on row i only (Yang's row-wise parameters); 3, the gravity moment mu_i. */
void bl_regressor_into(const double *P, const int64_t *cols, int cols_cols, int n_cols, const double *s,
                       const double *c, const double *dtheta, const double *ddtheta, double *Y, int y_cols) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    for (int a = 0; a < n; a++)
        for (int k = 0; k < n_cols; k++) AT(Y, y_cols, a, k) = 0.0;
    for (int k = 0; k < n_cols; k++) {
        int64_t i = AT(cols, cols_cols, k, 0);
        int64_t j = AT(cols, cols_cols, k, 1);
        int64_t kind = AT(cols, cols_cols, k, 2);
        if (kind == 1) {
            AT(Y, y_cols, i, k) = ddtheta[i];
        } else if (kind == 3) {
            AT(Y, y_cols, i, k) = -P[1] * P[o.sy + i] * s[i];
        } else {
            double px = P[o.sx + i] * P[o.sx + j];
            double py = P[o.sy + i] * P[o.sy + j];
            double r = px * py;
            AT(Y, y_cols, i, k) = px * (c[i] * c[j] + r * s[i] * s[j]) * ddtheta[j] +
                                  py * (s[i] * c[j] - r * c[i] * s[j]) * dtheta[j] * dtheta[j];
            if (kind == 0)
                AT(Y, y_cols, j, k) = px * (c[j] * c[i] + r * s[j] * s[i]) * ddtheta[i] +
                                      py * (s[j] * c[i] - r * c[j] * s[i]) * dtheta[i] * dtheta[i];
        }
    }
}

/* q = R theta: the joint coordinates, ground joint first (Tzafestas eq. (A7)). */
void bl_relative_into(const double *P, const double *theta, double *q) {
    int n = (int)P[0];
    int o = bl_relative_map_offset(P);
    for (int i = 0; i < n; i++) {
        double acc = 0.0;
        for (int j = 0; j < n; j++) acc += P[o + i * n + j] * theta[j];
        q[i] = acc;
    }
}

/* ---- batched evaluation ------------------------------------------------------------------- */

void bl_forward_dynamics_batch(const double *P, const double *theta, int theta_cols, int n_rows,
                               const double *dtheta, int dtheta_cols, const double *tau, int tau_cols,
                               double *out, int out_cols) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(D, n * n);
    for (int r = 0; r < n_rows; r++) {
        double *o = &out[r * out_cols];
        if (!bl_forward_dynamics_into(P, &theta[r * theta_cols], &dtheta[r * dtheta_cols], &tau[r * tau_cols], o,
                                      s, c, D, n))
            for (int i = 0; i < out_cols; i++) o[i] = NAN;
    }
}

void bl_mass_matrix_batch(const double *P, const double *theta, int theta_cols, int n_rows, double *out) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    for (int r = 0; r < n_rows; r++) {
        bl_trig_into(&theta[r * theta_cols], theta_cols, s, c);
        bl_mass_matrix_into(P, s, c, &out[r * n * n], n);
    }
}

void bl_bias_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta,
                   int dtheta_cols, double *out, int out_cols) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    for (int r = 0; r < n_rows; r++) {
        bl_trig_into(&theta[r * theta_cols], theta_cols, s, c);
        bl_bias_into(P, s, c, &dtheta[r * dtheta_cols], &out[r * out_cols]);
    }
}

void bl_impact_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta,
                     int dtheta_cols, double *dtheta_plus, int dtheta_plus_cols, double *impulse, int impulse_cols,
                     double *base_velocity, int base_velocity_cols) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(Da, (n + 2) * (n + 2));
    STACK(X, 4 * (n + 2));
    for (int r = 0; r < n_rows; r++) {
        double *dtp = &dtheta_plus[r * dtheta_plus_cols];
        double *imp = &impulse[r * impulse_cols];
        double *vb = &base_velocity[r * base_velocity_cols];
        if (!bl_impact_into(P, &theta[r * theta_cols], &dtheta[r * dtheta_cols], dtp, imp, vb, s, c, Da, n + 2, X,
                            n + 2)) {
            for (int i = 0; i < dtheta_plus_cols; i++) dtp[i] = NAN;
            for (int i = 0; i < impulse_cols; i++) imp[i] = NAN;
            for (int i = 0; i < base_velocity_cols; i++) vb[i] = NAN;
        }
    }
}

/* ---- the building blocks, exported (see HOT above) ---------------------------------------- */

void bl_trig(const double *theta, double *s, double *c, int n) { trig_(theta, s, c, n); }
void bl_shifted(double si, double ci, double d, double *s_out, double *c_out) { shifted_(si, ci, d, s_out, c_out); }
void bl_shift_trig(const double *s0, const double *c0, const double *theta, const double *k, double a, double *s, double *c, int n) { shift_trig_(s0, c0, theta, k, a, s, c, n); }
double bl_mass_entry(const double *P, const double *s, const double *c, int n, int i, int j) { return mass_entry_(P, s, c, n, i, j); }
void bl_mass_lower(const double *P, const double *s, const double *c, double *D, int d_cols, int n) { mass_lower_(P, s, c, D, d_cols, n); }
double bl_bias_row(const double *P, const double *s, const double *c, const double *v, int off, int n, int i) { return bias_row_(P, s, c, v, off, n, i); }
double bl_force_row(const double *P, const double *tau, int n, int k, int i) { return force_row_(P, tau, n, k, i); }
void bl_force_rows(const double *P, const double *tau, double *F, int n, int k) { force_rows_(P, tau, F, n, k); }
int bl_ldl_solve(double *A, int a_cols, double *b, int n) { return ldl_solve_(A, a_cols, b, n); }
void bl_ldl_resolve(const double *L, int l_cols, double *b, int n) { ldl_resolve_(L, l_cols, b, n); }
int bl_schur5_solve(double *A, int a_cols, double *b) { return schur5_solve_(A, a_cols, b); }
void bl_point(const double *P, int row_offset, const double *s, const double *c, const double *dtheta, double *pos, double *vel, int n) { point_(P, row_offset, s, c, dtheta, pos, vel, n); }
void bl_ground_reaction(const double *P, const double *s, const double *c, const double *dtheta, const double *ddtheta, double *out, int n) { ground_reaction_(P, s, c, dtheta, ddtheta, out, n); }
void bl_flight_mass_matrix(const double *P, const double *s, const double *c, double *Da, int da_cols, int n) { flight_mass_matrix_(P, s, c, Da, da_cols, n); }
int bl_solve5(double *A, int a_cols, double *b) { return solve5_(A, a_cols, b); }
