/* bipedlab C core, leaf: the zero dynamics of an exactly tracked step (zero_dynamics.h).
 *
 * The same arithmetic as gaits/tzafestas._stance_fall's Python loop (the same RK4 stages, the
 * same secant, the same checks in the same order); its matrix products are written out as loops,
 * so it agrees to rounding, not bit for bit (tests/test_zero_dynamics_c.py). One call integrates
 * a whole step where the Python loop made ~27000 calls through ctypes per walking-cycle search.
 */
#include <math.h>

#include "kernels.h"
#include "reference.h"
#include "zero_dynamics.h"

#define ZD_MAX 16

typedef struct {
    const double *P, *rp, *Rinv, *w;
    int n;
    double q[ZD_MAX], dq[ZD_MAX], ddq[ZD_MAX];
    double th[ZD_MAX], dth[ZD_MAX], s[ZD_MAX], c[ZD_MAX], D[ZD_MAX * ZD_MAX], b[ZD_MAX], a[ZD_MAX];
} zd_work;

/* theta = Rinv [x; q] (and the rates alike). */
static void zd_state(zd_work *W, double x, double dx, int rates) {
    int n = W->n;
    for (int i = 0; i < n; i++) {
        double v = W->Rinv[i * n] * x, r = W->Rinv[i * n] * dx;
        for (int j = 1; j < n; j++) {
            v += W->Rinv[i * n + j] * W->q[j - 1];
            r += W->Rinv[i * n + j] * W->dq[j - 1];
        }
        W->th[i] = v;
        if (rates)
            W->dth[i] = r;
    }
}

/* x'' at (t, x, dx): the unactuated row w' (D theta'' + b) = 0 solved for x''. */
static double zd_accel(zd_work *W, double t, double x, double dx) {
    int n = W->n;
    bl_reference_eval(W->rp, t, 0, W->q, W->dq, W->ddq);
    zd_state(W, x, dx, 1);
    bl_trig_into(W->th, n, W->s, W->c);
    bl_mass_matrix_into(W->P, W->s, W->c, W->D, n);
    bl_bias_into(W->P, W->s, W->c, W->dth, W->b);
    for (int i = 0; i < n; i++) {
        double v = 0.0;
        for (int j = 1; j < n; j++)
            v += W->Rinv[i * n + j] * W->ddq[j - 1];
        W->a[i] = v;
    }
    double num = 0.0, den = 0.0;
    for (int r = 0; r < n; r++) {
        double rest = 0.0, col = 0.0;
        for (int i = 0; i < n; i++) {
            rest += W->D[r * n + i] * W->a[i];
            col += W->D[r * n + i] * W->Rinv[i * n];
        }
        num += W->w[r] * (rest + W->b[r]);
        den += W->w[r] * col;
    }
    return -num / den;
}

/* One RK4 step of length k from (t, x, dx): x_new, dx_new. */
static void zd_rk4(zd_work *W, double t, double x, double dx, double k, double *xn, double *dxn) {
    double a1 = zd_accel(W, t, x, dx);
    double v2 = dx + k / 2 * a1;
    double a2 = zd_accel(W, t + k / 2, x + k / 2 * dx, v2);
    double v3 = dx + k / 2 * a2;
    double a3 = zd_accel(W, t + k / 2, x + k / 2 * v2, v3);
    double v4 = dx + k * a3;
    double a4 = zd_accel(W, t + k, x + k * v3, v4);
    *xn = x + k / 6 * (dx + 2 * v2 + 2 * v3 + v4);
    *dxn = dx + k / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
}

int bl_stance_fall(const double *P, const double *rp, const double *Rinv, const double *w, double x0,
                   double dx0, double x_td, double t_hold, double t_max, double h, int strict, double floor,
                   double *out) {
    zd_work W;
    W.P = P;
    W.rp = rp;
    W.Rinv = Rinv;
    W.w = w;
    W.n = (int)P[0];
    if (W.n > ZD_MAX || W.n < 2)
        return BL_FALL_TOO_LARGE;
    double t = 0.0, x = x0, dx = dx0, xn, dxn;
    while (t < t_max) {
        zd_rk4(&W, t, x, dx, h, &xn, &dxn);
        if (t + h < t_hold) {
            /* Before the hold the swing foot must stay above the ground once ahead of the stance foot. */
            if (strict) {
                double pos[2], vel[2];
                bl_reference_eval(rp, t + h, 0, W.q, W.dq, W.ddq);
                zd_state(&W, xn, 0.0, 0);
                for (int i = 0; i < W.n; i++)
                    W.dth[i] = 0.0;
                bl_trig_into(W.th, W.n, W.s, W.c);
                bl_point_into(P, bl_off(W.n).foot, W.s, W.c, W.dth, pos, vel);
                if (pos[0] > 0.0 && pos[1] < floor) {
                    out[0] = t + h;
                    return BL_FALL_FOOT_LOW;
                }
            }
        } else if (xn >= x_td) {
            double k0 = 0.0, f0 = x - x_td, k1 = h, f1 = xn - x_td, dxk = dxn, xk;
            for (int it = 0; it < 30; it++) {
                double k = k1 - f1 * (k1 - k0) / (f1 - f0);
                zd_rk4(&W, t, x, dx, k, &xk, &dxk);
                k0 = k1;
                f0 = f1;
                k1 = k;
                f1 = xk - x_td;
                if (fabs(f1) < 1e-14)
                    break;
            }
            out[0] = t + k1;
            out[1] = dxk;
            return BL_FALL_TOUCHDOWN;
        } else if (dxn <= 0.0) {
            out[0] = xn;
            return BL_FALL_STOPPED;
        }
        t += h;
        x = xn;
        dx = dxn;
    }
    return BL_FALL_NO_TOUCHDOWN;
}
