/* bipedlab C core, leaf: the dynamics kernels' smallest building blocks, as static functions
 * that every translation unit using them inlines (kernels.c, laws.c): the trigonometry, the
 * mass-matrix entries and the bias rows (dynamics/kernels.py's inlined helpers _trig,
 * _shifted, _shift_trig, _mass_entry, _mass_lower, _bias_factors, _bias_sums, _bias_row).
 * Private to _csrc (not an interface); the exported bl_ names are in kernels.h.
 */
#ifndef BIPEDLAB_KERNELS_BLOCKS_H
#define BIPEDLAB_KERNELS_BLOCKS_H

#include <math.h>

#include "kernels.h"

/* A[i, j] of a row-major array with `cols` columns. */
#define AT(A, cols, i, j) (A)[(i) * (cols) + (j)]

/* The building blocks are written once as static functions that the entry points inline (as
 * numba inlines them, "inline='always'"), and exported under their bl_ names by thin wrappers
 * at the end of kernels.c: an exported function of a shared library may be interposed, so the
 * compiler does not inline calls to it, and the small blocks' calls would cost more than
 * their arithmetic. */
#if defined(__GNUC__) || defined(__clang__)
#define HOT static inline __attribute__((always_inline))
#define COLD static __attribute__((noinline, unused))
#elif defined(_MSC_VER)
#define HOT static inline
#define COLD static __declspec(noinline)
#else
#define HOT static inline
#define COLD static
#endif

HOT void trig_(const double *theta, double *s, double *c, int n) {
    for (int i = 0; i < n; i++) {
        double t = theta[i]; /* read once: the compiler merges sin and cos into one sincos */
        s[i] = sin(t);
        c[i] = cos(t);
    }
}

/* (sin, cos) of theta + d from si = sin theta, ci = cos theta, for |d| <= BL_SHIFT_MAX.
 *
 * sin d and the versine 1 - cos d from their Taylor series to d^9 and d^8 (truncation below
 * 3e-20 for |d| <= 0.05); the factorials multiply as folded reciprocals, as in numba.
 */
HOT void shifted_(double si, double ci, double d, double *s_out, double *c_out) {
    double d2 = d * d;
    double sn, vs;
    if (fabs(d) <= BL_SHIFT_SHORT) {
        /* |d| <= 0.006 (the RK4 stages of link rates up to 24 rad/s at h = 0.5 ms): the series to
         * d^5 and d^6, their first omitted terms below 6e-20 (d^6 / 5040 < 1e-17 of sin d
         * itself): two multiply-adds fewer on the substep's critical path (D41). */
        sn = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)));
        vs = d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
    } else {
        sn = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))));
        vs = d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0))));
    }
    *s_out = si + (ci * sn - si * vs);
    *c_out = ci - (si * sn + ci * vs);
}

/* s, c of theta_i = theta0_i + a k_i from s0, c0 of theta0, by angle addition.
 *
 * The RK4 stages evaluate the dynamics at theta0 + a k: the series of bl_shifted where
 * |a k_i| <= BL_SHIFT_MAX, libm on theta (the integrator's rounding of the sum) beyond it or
 * for NaN (kernels._shift_trig).
 */
HOT void shift_trig_(const double *s0, const double *c0, const double *theta, const double *k, double a,
                   double *s, double *c, int n) {
    for (int i = 0; i < n; i++) {
        double d = a * k[i]; /* the same product the stage state was formed with */
        if (fabs(d) <= BL_SHIFT_MAX) {
            shifted_(s0[i], c0[i], d, &s[i], &c[i]);
        } else {
            double t = theta[i];
            s[i] = sin(t);
            c[i] = cos(t);
        }
    }
}

/* D_ij for i < j (Tzafestas eq. (7)), written M_ij (u_i' . u_j') = M_ij (sx_i c_i sx_j c_j +
 * sy_i s_i sy_j s_j): the same number as M_ij px_ij cos(theta_i - r_ij theta_j), the frame
 * signs being +-1. */
HOT double mass_entry_(const double *P, const double *s, const double *c, int n, int i, int j) {
    bl_offsets o = bl_off(n);
    double ui_x = P[o.sx + i] * c[i];
    double ui_y = P[o.sy + i] * s[i];
    return P[o.M + i * n + j] * (ui_x * (P[o.sx + j] * c[j]) + ui_y * (P[o.sy + j] * s[j]));
}

/* The diagonal and lower triangle of D, all the factorization reads. M is read from its
 * upper triangle only (symmetric to rounding, not bit for bit in the layout). */
HOT void mass_lower_(const double *P, const double *s, const double *c, double *D, int d_cols, int n) {
    int oM = bl_off(n).M;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < i; j++) AT(D, d_cols, i, j) = mass_entry_(P, s, c, n, j, i);
        AT(D, d_cols, i, i) = P[oM + i * n + i];
    }
}

/* Link j's factors of the bias rows, the same for every row i (kernels._bias_factors):
 * u_j = sy_j c_j w_j^2, v_j = sx_j s_j w_j^2 with w_j = v[off + j]. */
HOT void bias_factors(const double *P, const double *s, const double *c, const double *v, int off,
                                int n, int j, double *uj, double *vj) {
    bl_offsets o = bl_off(n);
    double w = v[off + j];
    double ww = w * w;
    *uj = (P[o.sy + j] * c[j]) * ww;
    *vj = (P[o.sx + j] * s[j]) * ww;
}

/* (q + sum_j M_ij u_j, sum_j M_ij v_j) over j != i (kernels._bias_sums; Tzafestas eq. (8),
 * (9)): with them (h + G)_i = by_i (q_i + ...) - ax_i (...) for q_i = -g mu_i. */
HOT void bias_sums(const double *P, const double *s, const double *c, const double *v, int off,
                             int n, int i, double q, double *gu_out, double *gv_out) {
    int oM = bl_off(n).M;
    double gu = q;
    double gv = -0.0; /* the additive identity, as in numba (x + -0.0 == x) */
    for (int j = 0; j < n; j++) {
        if (j != i) {
            double uj, vj;
            bias_factors(P, s, c, v, off, n, j, &uj, &vj);
            double m = P[oM + (i < j ? i : j) * n + (i < j ? j : i)]; /* upper triangle */
            gu += m * uj;
            gv += m * vj;
        }
    }
    *gu_out = gu;
    *gv_out = gv;
}

/* (h + G)_i with rates v[off : off + n] (Tzafestas eq. (8), (9)):
 * by_i (-g mu_i + sum_j M_ij u_j) - ax_i sum_j M_ij v_j, ax_i = sx_i c_i, by_i = sy_i s_i. */
HOT double bias_row_(const double *P, const double *s, const double *c, const double *v, int off, int n, int i) {
    bl_offsets o = bl_off(n);
    double gu, gv;
    bias_sums(P, s, c, v, off, n, i, -P[1] * P[o.mu + i], &gu, &gv);
    return (P[o.sy + i] * s[i]) * gu - (P[o.sx + i] * c[i]) * gv;
}


/* ---- the derivative's blocks (kernels.c's entry points and core.c's substep inline them) -- */

/* The constant-size copies (5 links / 4 inputs, 3 / 3) keep their matrices in fixed arrays of
 * the larger size, so that no variable-length array is on the hot path. */
#define LOCAL_MAX 5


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

/* LDL^T of a 5 x 5 block where the block solve declines: rare (an ill-conditioned block), so a
 * call, kept out of the inlined derivative. */
COLD int ldl_solve5_(double *A, int a_cols, double *b) {
    return ldl_solve_(A, a_cols, b, 5);
}

/* The block solve, or LDL^T where it declines (kernels._solve5). Inlined into the derivative
 * (numba calls it: there the inlined copy doubled the cold compile, D19; in C it costs
 * nothing, D41). */
HOT int solve5_(double *A, int a_cols, double *b) {
    int r = schur5_solve_(A, a_cols, b);
    if (r == 0) return ldl_solve5_(A, a_cols, b);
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

/* Every bias row (h + G)_i of bias_row_, with link j's factors formed once for all rows
 * instead of once per row: the same arithmetic in the same order, so the same numbers (n <=
 * LOCAL_MAX; computed torque's bias, D52). */
HOT void bias_rows_local_(const double *P, const double *s, const double *c, const double *v, int off, double *b,
                          int n) {
    bl_offsets o = bl_off(n);
    double U0[LOCAL_MAX], U1[LOCAL_MAX];
    for (int j = 0; j < n; j++) bias_factors(P, s, c, v, off, n, j, &U0[j], &U1[j]);
    for (int i = 0; i < n; i++) {
        double gu = -P[1] * P[o.mu + i];
        double gv = -0.0;
        for (int j = 0; j < n; j++) {
            if (j != i) {
                double m = P[o.M + (i < j ? i : j) * n + (i < j ? j : i)];
                gu += m * U0[j];
                gv += m * U1[j];
            }
        }
        b[i] = (P[o.sy + i] * s[i]) * gu - (P[o.sx + i] * c[i]) * gv;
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

/* ---- the planar biped's zero couplings (D41) ------------------------------------------------
 * In the 5-link biped (stance shank 0, stance thigh 1, torso 2, swing thigh 3, swing shank 4)
 * the torso and the swing leg hang from the hip side by side: neither is the other's ancestor,
 * so their inertia couplings vanish, M_23 = M_24 = 0 (Tzafestas eq. (7): D_ij = M_ij g_ij),
 * and so do D_23, D_24 at every state. The copies below leave those products out: each
 * dropped term is an exact zero (+-0 times a finite number), so the sums are the same numbers,
 * up to where the compiler fuses the remaining multiply-adds. tree5(P) tells which models
 * qualify (the catalogue's 5-link ones; any other takes the full copy). The lane plant drops
 * the same zeros ("Lane plant, third round", docs/benchmarks.md). */

/* Whether the 5-link P has the biped's zero couplings M_23 = M_24 = 0 (upper triangle, the
 * entries the kernels read). */
HOT int tree5(const double *P) {
    int oM = bl_off(5).M;
    return P[oM + 2 * 5 + 3] == 0.0 && P[oM + 2 * 5 + 4] == 0.0;
}

/* Whether D_ij (i > j) vanishes with the zero couplings. */
#define TREE_ZERO(i, j) ((j) == 2 && (i) >= 3)

/* mass_lower_ for 5 links with the zero couplings: D_32 = D_42 = 0 written, not computed. */
HOT void mass_lower_tree5_(const double *P, const double *s, const double *c, double *D) {
    int oM = bl_off(5).M;
    for (int i = 0; i < 5; i++) {
        for (int j = 0; j < i; j++) AT(D, 5, i, j) = TREE_ZERO(i, j) ? 0.0 : mass_entry_(P, s, c, 5, j, i);
        AT(D, 5, i, i) = P[oM + i * 5 + i];
    }
}

/* rhs_rows_local for 5 links with the zero couplings: the pairs (2, 3), (2, 4) left out. */
HOT void rhs_rows_tree5_(const double *P, const double *s, const double *c, const double *v, const double *F,
                         double *b) {
    const int n = 5;
    bl_offsets o = bl_off(n);
    double U0[5], U1[5];
    for (int j = 0; j < n; j++) bias_factors(P, s, c, v, n, n, j, &U0[j], &U1[j]);
    for (int i = 0; i < n; i++) {
        double gu = F[n + i];
        double gv = -0.0;
        for (int j = 0; j < n; j++) {
            if (j != i && !TREE_ZERO(i, j) && !TREE_ZERO(j, i)) {
                double m = P[o.M + (i < j ? i : j) * n + (i < j ? j : i)];
                gu += m * U0[j];
                gv += m * U1[j];
            }
        }
        b[i] = F[i] + (P[o.sx + i] * c[i]) * gv - (P[o.sy + i] * s[i]) * gu;
    }
}

/* schur5_solve_ with C = [[c00, 0, 0], [0, c11, c21], [0, c21, c22]] (D_32 = D_42 = 0): its
 * cofactors k01 = k02 = 0, k11 = c00 c22, k12 = -c00 c21, k22 = c00 c11, delta = c00 k00,
 * and the products with the zero cofactors left out. Same returns as schur5_solve_. */
HOT int schur5_tree_solve_(double *A, double *b) {
    const int w = 5;
    double a00 = AT(A, w, 0, 0);
    double a10 = AT(A, w, 1, 0);
    double a11 = AT(A, w, 1, 1);
    double p0 = AT(A, w, 2, 0);
    double p1 = AT(A, w, 3, 0);
    double p2 = AT(A, w, 4, 0);
    double q0 = AT(A, w, 2, 1);
    double q1 = AT(A, w, 3, 1);
    double q2 = AT(A, w, 4, 1);
    double c00 = AT(A, w, 2, 2);
    double c11 = AT(A, w, 3, 3);
    double c21 = AT(A, w, 4, 3);
    double c22 = AT(A, w, 4, 4);
    double k00 = c11 * c22 - c21 * c21;
    double k11 = c00 * c22;
    double k12 = -(c00 * c21);
    double k22 = c00 * c11;
    double delta = c00 * k00;
    if (!(c00 > 0.0 && k22 > 0.0 && delta > 0.0)) return -1; /* also catches NaN */
    if (delta < BL_SCHUR_MIN_RATIO * (c00 * c11 * c22)) return 0; /* C nearly singular */
    double inv_delta = 1.0 / delta;
    double g0 = k00 * p0;
    double g1 = k11 * p1 + k12 * p2;
    double g2 = k12 * p1 + k22 * p2;
    double h0 = k00 * q0;
    double h1 = k11 * q1 + k12 * q2;
    double h2 = k12 * q1 + k22 * q2;
    double y0 = b[2];
    double y1 = b[3];
    double y2 = b[4];
    double u0 = k00 * y0;
    double u1 = k11 * y1 + k12 * y2;
    double u2 = k12 * y1 + k22 * y2;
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
    b[2] = (k00 * z0) * inv_delta;
    b[3] = (k11 * z1 + k12 * z2) * inv_delta;
    b[4] = (k12 * z1 + k22 * z2) * inv_delta;
    return 1;
}

/* state_derivative_forced_local for 5 links with the zero couplings (tree5(P)). */
HOT int state_derivative_forced_tree5_(const double *P, const double *x, const double *s, const double *c,
                                       const double *F, double *dx) {
    double D[25], acc[5];
    mass_lower_tree5_(P, s, c, D);
    rhs_rows_tree5_(P, s, c, x, F, acc);
    int r = schur5_tree_solve_(D, acc);
    int ok = r == 0 ? ldl_solve5_(D, 5, acc) : r > 0;
    for (int i = 0; i < 5; i++) {
        dx[i] = x[5 + i];
        dx[5 + i] = acc[i];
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

#endif
