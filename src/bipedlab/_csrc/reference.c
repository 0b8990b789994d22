/* Reference evaluator: a line-by-line port of gaits/reference.py `reference_eval` and
 * `reference_eval_at`.
 *
 * Packed layout (StepReference.packed): [n_tables, n_joints, degree, max_pieces, then per
 * table: n_pieces, knots (max_pieces + 1, padded with the last), coefficients (max_pieces x
 * n_joints x (degree + 1), ascending powers of the local time)]. With landing feedback
 * (LandingFeedback) n_tables is negated and [first, n_grid, u_lo, du, edge, tread, u_nominal]
 * follows the tables.
 */
#include <math.h>

#include "reference.h"

/* The piece i and local time tau of the table at base at time t (bisection); returns whether
 * t is outside [knots[0], knots[m]], where the end values are held with zero rates. */
static int piece(const double *rp, int base, double t, int *i_out, double *tau_out) {
    int m = (int)rp[base];
    int kn = base + 1; /* knots at rp[kn : kn + m + 1] */
    int hold_end = t > rp[kn + m];
    int hold_start = t < rp[kn];
    if (hold_end) {
        *i_out = m - 1;
        *tau_out = rp[kn + m] - rp[kn + m - 1];
    } else if (hold_start) {
        *i_out = 0;
        *tau_out = 0.0;
    } else {
        /* Bisection for the largest i with knots[i] <= t (a NaN t lands here too, as in numba,
         * and ends at i = 0: every comparison with NaN is false). */
        int lo = 0, hi = m - 1;
        while (lo < hi) {
            int mid = (lo + hi + 1) / 2;
            if (rp[kn + mid] <= t)
                lo = mid;
            else
                hi = mid - 1;
        }
        *i_out = lo;
        *tau_out = t - rp[kn + lo];
    }
    return hold_end || hold_start;
}

/* Horner for the value and both derivatives of sum_p rp[off + p] tau^p. */
static void horner(const double *rp, int off, int deg, double tau, double *v_out, double *d1_out,
                   double *d2_out) {
    double v = 0.0, d1 = 0.0, d2 = 0.0;
    for (int p = deg; p >= 0; p--) {
        d2 = d2 * tau + 2.0 * d1;
        d1 = d1 * tau + v;
        v = v * tau + rp[off + p];
    }
    *v_out = v;
    *d1_out = d1;
    *d2_out = d2;
}

/* q_d, dq_d, ddq_d at time t since the step began, the stance foot at x (Tzafestas et al.
 * 1996, §4.1 (ii)-(iii), §4.3).
 *
 * Parameters
 * ----------
 * rp : packed StepReference.
 * t : time since the step began (s).
 * step : step index; the last table serves every later step.
 * x : the stance foot's horizontal position (m); read only with landing feedback, where the
 *     steps from `first` on blend the two grid tables bracketing u = (x - edge) mod tread
 *     linearly (the end table outside the grid; u_nominal for a NaN x).
 * q, dq, ddq : out, n_joints each.
 *
 * Before the first knot and after the last the end value is held with zero rates; on the
 * closed interval the polynomial's own derivatives apply, so a step starts with its rates.
 */
void bl_reference_eval_at(const double *rp, double t, int step, double x, double *q, double *dq, double *ddq) {
    int n_tables = (int)rp[0];
    int feedback = n_tables < 0;
    if (feedback) n_tables = -n_tables;
    int nj = (int)rp[1];
    int deg = (int)rp[2];
    int mp = (int)rp[3];
    int stride = 1 + (mp + 1) + mp * nj * (deg + 1);
    int k = step < n_tables ? step : n_tables - 1;
    int k2 = k;
    double a = 0.0;
    if (feedback) {
        int fb = 4 + n_tables * stride;
        int first = (int)rp[fb];
        if (step >= first) {
            int n_grid = (int)rp[fb + 1];
            double u = rp[fb + 6];
            if (x == x) { /* not NaN */
                u = x - rp[fb + 4];
                u -= floor(u / rp[fb + 5]) * rp[fb + 5];
            }
            double s = (u - rp[fb + 2]) / rp[fb + 3];
            if (s <= 0.0) {
                k = k2 = first;
            } else if (s >= n_grid - 1) {
                k = k2 = first + n_grid - 1;
            } else {
                int i = (int)floor(s);
                a = s - i;
                k = first + i;
                k2 = k + 1;
            }
        }
    }
    int base = 4 + k * stride;
    int i;
    double tau;
    int held = piece(rp, base, t, &i, &tau);
    int coef = base + 2 + mp;
    if (k2 == k) {
        for (int j = 0; j < nj; j++) {
            double v, d1, d2;
            horner(rp, coef + (i * nj + j) * (deg + 1), deg, tau, &v, &d1, &d2);
            q[j] = v;
            dq[j] = held ? 0.0 : d1;
            ddq[j] = held ? 0.0 : d2;
        }
        return;
    }
    int base2 = 4 + k2 * stride;
    int i2;
    double tau2;
    int held2 = piece(rp, base2, t, &i2, &tau2);
    int coef2 = base2 + 2 + mp;
    for (int j = 0; j < nj; j++) {
        double v, d1, d2, w, e1, e2;
        horner(rp, coef + (i * nj + j) * (deg + 1), deg, tau, &v, &d1, &d2);
        horner(rp, coef2 + (i2 * nj + j) * (deg + 1), deg, tau2, &w, &e1, &e2);
        if (held) d1 = d2 = 0.0;
        if (held2) e1 = e2 = 0.0;
        q[j] = (1.0 - a) * v + a * w;
        dq[j] = (1.0 - a) * d1 + a * e1;
        ddq[j] = (1.0 - a) * d2 + a * e2;
    }
}

/* The same without a foot position (a reference with landing feedback at its nominal offset). */
void bl_reference_eval(const double *rp, double t, int step, double *q, double *dq, double *ddq) {
    bl_reference_eval_at(rp, t, step, NAN, q, dq, ddq);
}
