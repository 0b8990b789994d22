/* Reference evaluator: a line-by-line port of gaits/reference.py `reference_eval`.
 *
 * Packed layout (StepReference.packed): [n_tables, n_joints, degree, max_pieces, then per
 * table: n_pieces, knots (max_pieces + 1, padded with the last), coefficients (max_pieces x
 * n_joints x (degree + 1), ascending powers of the local time)].
 */
#include "reference.h"

/* q_d, dq_d, ddq_d at time t since the step began (Tzafestas et al. 1996, §4.1 (ii)-(iii)).
 *
 * Parameters
 * ----------
 * rp : packed StepReference.
 * t : time since the step began (s).
 * step : step index; the last table serves every later step.
 * q, dq, ddq : out, n_joints each.
 *
 * Before the first knot and after the last the end value is held with zero rates; on the
 * closed interval the polynomial's own derivatives apply, so a step starts with its rates.
 */
void bl_reference_eval(const double *rp, double t, int step, double *q, double *dq, double *ddq) {
    int n_tables = (int)rp[0];
    int nj = (int)rp[1];
    int deg = (int)rp[2];
    int mp = (int)rp[3];
    int stride = 1 + (mp + 1) + mp * nj * (deg + 1);
    int k = step < n_tables ? step : n_tables - 1;
    int base = 4 + k * stride;
    int m = (int)rp[base];
    int kn = base + 1; /* knots at rp[kn : kn + m + 1] */
    int coef = base + 2 + mp;
    int hold_end = t > rp[kn + m];
    int hold_start = t < rp[kn];
    int i;
    double tau;
    if (hold_end) {
        i = m - 1;
        tau = rp[kn + m] - rp[kn + m - 1];
    } else if (hold_start) {
        i = 0;
        tau = 0.0;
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
        i = lo;
        tau = t - rp[kn + i];
    }
    int held = hold_end || hold_start;
    for (int j = 0; j < nj; j++) {
        int off = coef + (i * nj + j) * (deg + 1);
        double v = 0.0, d1 = 0.0, d2 = 0.0;
        for (int p = deg; p >= 0; p--) { /* Horner for the value and both derivatives */
            d2 = d2 * tau + 2.0 * d1;
            d1 = d1 * tau + v;
            v = v * tau + rp[off + p];
        }
        q[j] = v;
        dq[j] = held ? 0.0 : d1;
        ddq[j] = held ? 0.0 : d2;
    }
}
