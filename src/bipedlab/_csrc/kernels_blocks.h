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
#else
#define HOT static inline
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
    double sn = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))));
    double vs = d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0))));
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

#endif
