/* The compiled hybrid-simulation loop: a line-by-line C port of bipedlab/sim/_core.py.
 *
 * The numba module is the reference: the same functions, in the same order, with the same
 * arithmetic in the same order (no reassociation, FMA contraction allowed as numba's
 * fastmath={"contract"} allows it), so that the two agree to rounding. The docstrings of
 * _core.py say why each piece is as it is; the comments here say only where C differs.
 *
 * Per sample (zero-order hold, Tzafestas et al. 1996, section 4.2): measure, control, limit,
 * log, then advance the plant to the next sample time in substeps, watching the touchdown
 * guard, a timed exchange and the monitors (Chevallereau et al. 2004, eq. (11)-(13)). */
#include <math.h>
#include <stddef.h>

#include "core.h"
#include "kernels.h"
#include "kernels_blocks.h"
#include "laws.h"
#include "terrain.h"

/* Inlined into its caller whatever the compiler's heuristics say: the 5-link copy of the
 * substep is advance_n with constant sizes (numba's inline="always"). */
#if defined(_MSC_VER)
#define BL_ALWAYS_INLINE static __forceinline
#else
#define BL_ALWAYS_INLINE static inline __attribute__((always_inline))
#endif

/* math.pi (M_PI is not ISO C; MSVC hides it) */
#define BL_PI 3.141592653589793

/* Python's max(a, b) and min(a, b) as numba evaluates them (b if b > a else a): NaN
 * handling as in the reference, not fmax's. */
static inline double py_max(double a, double b) { return b > a ? b : a; }
static inline double py_min(double a, double b) { return b < a ? b : a; }

/* Python's float a % b (floored: the sign of b), as numba's real_mod_impl computes it. */
static inline double py_mod(double a, double b) {
    double mod = fmod(a, b);
    if (mod != 0.0) {
        if ((b < 0.0) != (mod < 0.0)) mod += b;
    } else {
        mod = copysign(0.0, b);
    }
    return mod;
}

/* -- integrators ------------------------------------------------------------------------ */

/* The substep's derivative: the leaf's call (kernels.c), its block solve inside it. Inlined here
 * (numba's _rk4_5 of D19, which compile time ruled out there) the substep ran 8-13 % slower in
 * C, measured (D41): the leaf stays a call, as numba's. */
BL_ALWAYS_INLINE int derivative(const double *P, const double *x, const double *s, const double *c,
                                const double *F, double *dx, double *D, int d_cols, double *acc) {
    return bl_state_derivative_forced_into(P, x, s, c, F, dx, D, d_cols, acc);
}

/* _core._rk4. W holds 5 rows of scratch (w_cols >= 2n); F may be xout. The stages' angle
 * addition is inlined (it was a call: W1's loop 3 % faster, D41). */
BL_ALWAYS_INLINE int rk4(const double *P, const double *x, const double *F, double h,
                                                     int n, double *xout, double *W, int w_cols, double *s,
                                                     double *c, double *D, int d_cols, double *acc,
                                                     const double *s0, const double *c0) {
    double *k1 = W, *k2 = W + w_cols, *k3 = W + 2 * w_cols, *k4 = W + 3 * w_cols, *tmp = W + 4 * w_cols;
    int m = 2 * n;
    double a = 0.5 * h;
    int ok = derivative(P, x, s0, c0, F, k1, D, d_cols, acc);
    for (int i = 0; i < m; i++) tmp[i] = x[i] + a * k1[i];
    shift_trig_(s0, c0, tmp, k1, a, s, c, n);
    ok &= derivative(P, tmp, s, c, F, k2, D, d_cols, acc);
    for (int i = 0; i < m; i++) tmp[i] = x[i] + a * k2[i];
    shift_trig_(s0, c0, tmp, k2, a, s, c, n);
    ok &= derivative(P, tmp, s, c, F, k3, D, d_cols, acc);
    for (int i = 0; i < m; i++) tmp[i] = x[i] + h * k3[i];
    shift_trig_(s0, c0, tmp, k3, h, s, c, n);
    ok &= derivative(P, tmp, s, c, F, k4, D, d_cols, acc);
    for (int i = 0; i < m; i++) xout[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    return ok;
}

int bl_rk4_step(const double *P, const double *x, const double *tau, double h, int n, double *xout, double *W,
                int w_cols, double *s, double *c, double *D, int d_cols, double *acc, double *s0, double *c0) {
    int k = (int)P[3];
    if (n == 5 && k == 4) {
        bl_force_rows(P, tau, xout, 5, 4);
        return rk4(P, x, xout, h, 5, xout, W, w_cols, s, c, D, d_cols, acc, s0, c0);
    }
    bl_force_rows(P, tau, xout, n, k);
    return rk4(P, x, xout, h, n, xout, W, w_cols, s, c, D, d_cols, acc, s0, c0);
}

static int rk4_forced_step(const double *P, const double *x, const double *F, double h, int n, double *xout,
                           double *W, int w_cols, double *s, double *c, double *D, int d_cols, double *acc,
                           const double *s0, const double *c0) {
    if (n == 5) return rk4(P, x, F, h, 5, xout, W, w_cols, s, c, D, d_cols, acc, s0, c0);
    return rk4(P, x, F, h, n, xout, W, w_cols, s, c, D, d_cols, acc, s0, c0);
}

int bl_dopri_step(const double *P, const double *x, const double *tau, double h, int n, double rtol, double atol,
                  double *xout, double *W, int w_cols, double *s, double *c, double *D, int d_cols, double *acc,
                  double *err_out) {
    int m = 2 * n;
    double *tmp = W + 7 * w_cols;
    int ok = bl_state_derivative_into(P, x, tau, W, s, c, D, d_cols, acc);
    for (int st = 1; st < 7; st++) {
        for (int i = 0; i < m; i++) {
            double v = x[i];
            for (int j = 0; j < st; j++) v += h * BL_DOPRI_A[st][j] * W[j * w_cols + i];
            tmp[i] = v;
        }
        ok &= bl_state_derivative_into(P, tmp, tau, W + st * w_cols, s, c, D, d_cols, acc);
    }
    double err = 0.0;
    for (int i = 0; i < m; i++) {
        double v = x[i];
        double e = 0.0;
        for (int j = 0; j < 7; j++) {
            v += h * BL_DOPRI_B[j] * W[j * w_cols + i];
            e += h * BL_DOPRI_E[j] * W[j * w_cols + i];
        }
        xout[i] = v;
        double sc = atol + rtol * py_max(fabs(x[i]), fabs(v));
        double q = e / sc;
        err += q * q;
    }
    *err_out = sqrt(err / m);
    return ok;
}

/* _core._step: one substep of the configured method, to locate events. */
static int step(const double *P, const double *O, const double *x, const double *tau, const double *F, double h,
                int n, double *xout, double *W, int w_cols, double *s, double *c, double *D, int d_cols,
                double *acc, const double *s0, const double *c0) {
    if ((int)O[BL_O_METHOD] == BL_RK4) return rk4_forced_step(P, x, F, h, n, xout, W, w_cols, s, c, D, d_cols, acc, s0, c0);
    double err;
    return bl_dopri_step(P, x, tau, h, n, O[BL_O_RTOL], O[BL_O_ATOL], xout, W, w_cols, s, c, D, d_cols, acc, &err);
}

/* -- geometry --------------------------------------------------------------------------- */

static inline void trig(const double *x, int n, double *s, double *c) {
    for (int i = 0; i < n; i++) {
        double v = x[i];
        s[i] = sin(v);
        c[i] = cos(v);
    }
}

static inline void swing_foot(const double *P, const double *x, int n, double *pos, double *vel, const double *s,
                              const double *c) {
    bl_point(P, bl_off(n).foot, s, c, x + n, pos, vel, n);
}

static inline double guard(const double *P, const double *T, const double *X, const double *x, int n, double *pos,
                           double *vel, const double *s, const double *c) {
    swing_foot(P, x, n, pos, vel, s, c);
    return X[BL_X_FY] + pos[1] - bl_terrain_height_at(T, X[BL_X_FX] + pos[0]);
}

/* guard() without the swing foot's velocity, which only the trip test after a crossing reads
 * (D62): the position's sums are point_'s, term for term, so g is the same number. */
static inline double guard_at(const double *P, const double *T, const double *X, int n, double *pos,
                              const double *s, const double *c) {
    int row = bl_off(n).foot, sx = bl_off(n).sx, sy = bl_off(n).sy;
    double px = 0.0, py = 0.0;
    for (int j = 0; j < n; j++) {
        double a = P[row + j];
        px += a * P[sx + j] * s[j];
        py += a * P[sy + j] * c[j];
    }
    pos[0] = px;
    pos[1] = py;
    return X[BL_X_FY] + py - bl_terrain_height_at(T, X[BL_X_FX] + px);
}

/* _core._local_frame: (tangential, normal) parts of (fx, fy) on ground of slope dH/dx. */
static inline void local_frame(double slope, double fx, double fy, double *ft, double *fn) {
    if (slope == 0.0) {
        *ft = fx;
        *fn = fy;
        return;
    }
    double k = 1.0 / sqrt(1.0 + slope * slope);
    *ft = (fx + slope * fy) * k;
    *fn = (fy - slope * fx) * k;
}

/* -- event log -------------------------------------------------------------------------- */

typedef struct {
    double *p;
    int cols, rows;
} rows_t;

static int event(double *X, rows_t Ev, int kind, double t, double value) {
    int i = (int)X[BL_X_NEV];
    if (i < Ev.rows) {
        double *r = Ev.p + (ptrdiff_t)i * Ev.cols;
        r[0] = t;
        r[1] = kind;
        r[2] = X[BL_X_STEP];
        r[3] = value;
        r[4] = t;
        X[BL_X_NEV] = i + 1;
    }
    return i;
}

static void episode(double *X, rows_t Ev, int slot, int kind, int violated, double t, double value) {
    if (violated) {
        int i = (int)X[slot];
        if (i < 0) {
            X[slot] = event(X, Ev, kind, t, value);
        } else if (i < Ev.rows) {
            double *r = Ev.p + (ptrdiff_t)i * Ev.cols;
            r[3] = py_min(r[3], value);
            r[4] = t;
        }
    } else {
        X[slot] = -1.0;
    }
}

static void terminate(double *X, rows_t Ev, int status, int kind, double value) {
    X[BL_X_STATUS] = status;
    event(X, Ev, kind, X[BL_X_T], value);
}

static int all_finite(const double *x, int m) {
    for (int i = 0; i < m; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* -- the workspaces (_core._matrices, _workspaces) --------------------------------------- */

typedef struct {
    double *s, *c, *D, *acc, *s0, *c0, *xnew, *xtry, *pos, *vel, *Da, *Xw, *W, *s1, *c1, *buf, *dtp, *imp, *vb,
        *rr;
    int d_cols, da_cols, xw_cols, w_cols;
} ws_t;

/* -- support exchange ------------------------------------------------------------------- */

static void exchange(const double *Ps, int ps_cols, const double *T, const double *RL, const double *O, double *X,
                     rows_t Ev, rows_t Im, int n, int timed, const ws_t *w) {
    double *s = w->s, *c = w->c, *pos = w->pos, *vel = w->vel, *buf = w->buf, *dtp = w->dtp, *imp = w->imp,
           *vb = w->vb;
    int stance = (int)X[BL_X_STANCE];
    const double *P = Ps + (ptrdiff_t)stance * ps_cols;
    double *x = X + BL_X_STATE;
    for (int k = 0; k < 2 * n; k++) buf[k] = x[k];
    double *th = buf;
    double *dth = buf + n;
    if (!bl_impact_into(P, th, dth, dtp, imp, vb, s, c, w->Da, w->da_cols, w->Xw, w->xw_cols)) {
        terminate(X, Ev, BL_SINGULAR, BL_EV_SINGULAR, 0.0);
        return;
    }
    double mu = O[BL_O_MU];
    trig(x, n, s, c);
    swing_foot(P, x, n, pos, vel, s, c);
    double it, inn, unused, vn;
    local_frame(bl_terrain_slope_at(T, X[BL_X_FX] + pos[0]), imp[0], imp[1], &it, &inn);
    local_frame(bl_terrain_slope_at(T, X[BL_X_FX]), vb[0], vb[1], &unused, &vn);
    double m1, m2;
    if (mu < 0.0) {
        m1 = inn;
        m2 = inn;
    } else {
        m1 = it + mu * inn;
        m2 = -it + mu * inn;
    }
    double m3 = vn;
    int admissible = m1 > 0.0 && m2 > 0.0 && m3 > 0.0;
    double t = X[BL_X_T];
    int i = (int)X[BL_X_NIMP];
    if (i < Im.rows) {
        double *row = Im.p + (ptrdiff_t)i * Im.cols;
        row[BL_IMP_TIME] = t;
        row[BL_IMP_STEP] = X[BL_X_STEP];
        row[BL_IMP_STANCE_BEFORE] = stance;
        row[BL_IMP_FOOT] = X[BL_X_FX] + pos[0];
        row[BL_IMP_FOOT + 1] = X[BL_X_FY] + pos[1];
        row[BL_IMP_STEP_LENGTH] = pos[0];
        row[BL_IMP_STEP_HEIGHT] = pos[1];
        row[BL_IMP_STEP_DURATION] = t - X[BL_X_TSTEP];
        row[BL_IMP_TIMED] = timed ? 1.0 : 0.0;
        row[BL_IMP_ADMISSIBLE] = admissible ? 1.0 : 0.0;
        row[BL_IMP_MARGINS] = m1;
        row[BL_IMP_MARGINS + 1] = m2;
        row[BL_IMP_MARGINS + 2] = m3;
        row[BL_IMP_IMPULSE] = imp[0];
        row[BL_IMP_IMPULSE + 1] = imp[1];
        row[BL_IMP_TRAILING_FOOT_VELOCITY] = vb[0];
        row[BL_IMP_TRAILING_FOOT_VELOCITY + 1] = vb[1];
        for (int k = 0; k < n; k++) {
            row[BL_IMP_THETA + k] = th[k];
            row[BL_IMP_DTHETA_MINUS_AT(n, 0, 0) + k] = dth[k];
            row[BL_IMP_DTHETA_PLUS_AT(n, 0, 0) + k] = dtp[k];
        }
        X[BL_X_NIMP] = i + 1;
    }
    event(X, Ev, timed ? BL_EV_EXCHANGE : BL_EV_TOUCHDOWN, t, pos[0]);
    double duration = t - X[BL_X_TSTEP];
    /* Relabel (Engine.relabel): new link i <- old link perm[i]. */
    for (int k = 0; k < n; k++) {
        int src = (int)RL[k];
        double v = RL[n + k] * th[src] + RL[2 * n + k];
        if (RL[2 * n + k] != 0.0) v = py_mod(v + BL_PI, 2.0 * BL_PI) - BL_PI;
        x[k] = v;
        x[n + k] = RL[n + k] * dtp[src];
    }
    X[BL_X_FX] += pos[0];
    X[BL_X_FY] += pos[1];
    if (timed) {
        /* A timed exchange puts the new support point on the terrain below the swing foot
         * (Yang's constraints (17)-(18)). */
        X[BL_X_FY] = bl_terrain_height_at(T, X[BL_X_FX]);
        if (i < Im.rows) Im.p[(ptrdiff_t)i * Im.cols + BL_IMP_FOOT + 1] = X[BL_X_FY];
    }
    X[BL_X_STANCE] = 1 - stance;
    X[BL_X_STEP] += 1.0;
    X[BL_X_TSTEP] = t;
    X[BL_X_ARMED] = 0.0;
    X[BL_X_ACT_SCUFF] = -1.0;
    for (int k = 0; k < n; k++) X[BL_X_STATE + 2 * n + k] = NAN;
    if (!admissible) {
        event(X, Ev, BL_EV_INADMISSIBLE, t, py_min(m1, py_min(m2, m3)));
        if (O[BL_O_CONTACT_STOP] > 0.0) {
            X[BL_X_STATUS] = BL_INADMISSIBLE;
            return;
        }
    }
    if (duration < O[BL_O_MINSTEP]) {
        X[BL_X_ZENO] += 1.0;
        if (X[BL_X_ZENO] >= O[BL_O_MAXZENO]) {
            terminate(X, Ev, BL_ZENO, BL_EV_ZENO, duration);
            return;
        }
    } else {
        X[BL_X_ZENO] = 0.0;
    }
    if (O[BL_O_STEPS] >= 0.0 && X[BL_X_STEP] >= O[BL_O_STEPS]) X[BL_X_STATUS] = BL_DONE_STEPS;
}

/* -- monitors --------------------------------------------------------------------------- */

static inline void contact_checks(const double *O, double *X, rows_t Ev, double ft, double fn) {
    double t = X[BL_X_T];
    episode(X, Ev, BL_X_ACT_LIFT, BL_EV_LIFTOFF, fn <= 0.0, t, fn);
    double mu = O[BL_O_MU];
    int slip = 0;
    double margin = 0.0;
    if (mu >= 0.0) {
        margin = py_min(ft + mu * fn, -ft + mu * fn);
        slip = margin < 0.0;
    }
    episode(X, Ev, BL_X_ACT_SLIP, BL_EV_SLIP, slip, t, margin);
    if (O[BL_O_CONTACT_STOP] > 0.0) {
        if (fn <= 0.0)
            X[BL_X_STATUS] = BL_LIFTOFF;
        else if (slip)
            X[BL_X_STATUS] = BL_SLIPPED;
    }
}

static inline void monitor_contact_on(const double *P, const double *T, const double *O, double *X, rows_t Ev,
                                      const double *x, const double *acc0, int n, const double *s, const double *c,
                                      double *R) {
    bl_ground_reaction(P, s, c, x + n, acc0, R, n);
    double ft, fn;
    local_frame(bl_terrain_slope_at(T, X[BL_X_FX]), R[0], R[1], &ft, &fn);
    contact_checks(O, X, Ev, ft, fn);
}

/* The watched points' and the hip's clearance on flat ground at the last state they were formed
 * at, while the stance, its foot and the ground stay (within a step: bl_drive forgets it after an
 * exchange): theta there, and the largest change of any angle, `drift`, that cannot bring a
 * watched point below the penetration threshold nor the hip below the fall threshold (D57). On
 * flat ground a point's height above the ground is FY + sum_j a_kj sy_j cos(theta_j) - level and
 * |cos a - cos b| <= |a - b|, so with every |theta_j - th_j| < drift it has fallen by less than
 * reach * drift, reach = sum_j |a_kj sy_j|; drift = (clearance - 2e-10) / reach, the least over
 * the points (clearance: the depth) and the hip (its height above the threshold), leaves 1e-10 m
 * for the depths' rounding (~1e-15 m): every computed depth stays above -1e-9 and the hip above
 * its threshold, both checks' outcomes known, "not violated". */
typedef struct {
    int valid;
    double drift;
    double th[LOCAL_MAX];
} clearance_t;

/* Whether the angles x are within the clearance's drift of its th (a NaN fails the test). */
static inline int clear_of_ground(const clearance_t *cl, const double *x, int n) {
    if (!cl || !cl->valid) return 0;
    int in = 1;
    for (int j = 0; j < n; j++) in &= fabs(x[j] - cl->th[j]) < cl->drift;
    return in;
}

/* The drift allowed by d so far and by one more point (or the hip) of this clearance and reach:
 * the lesser; none (0.0) where the quotient is NaN (0 / 0). */
static inline double least_drift(double d, double clearance, double reach) {
    double a = (clearance - 2e-10) / reach;
    return a != a ? 0.0 : (a < d ? a : d);
}

static inline void monitor_state(const double *P, const double *T, const double *O, double *X, rows_t Ev,
                                 const double *x, int n, const double *s, const double *c, double *pos,
                                 double *vel, clearance_t *cl) {
    double t = X[BL_X_T];
    /* Watched non-foot points (knees, hip, torso top) must stay above the terrain, and the hip
     * above its fall height: formed on every substep, unless on flat ground the clearance they
     * had at an earlier substep of this step proves both still met (clear_of_ground; then
     * deepest stays 0.0, as the sums would leave it, the episode is told "not violated" and
     * the hip passes, as they would). */
    double deepest = 0.0;
    int known = clear_of_ground(cl, x, n);
    double drift = INFINITY;
    if (!known) {
        int ow = bl_watched_offset(P);
        int count = (int)P[ow];
        for (int k = 0; k < count; k++) {
            double px = 0.0;
            double py = 0.0;
            double r = 0.0;
            int row = ow + 1 + k * n;
            for (int j = 0; j < n; j++) {
                px += P[row + j] * P[4 + j] * s[j];
                py += P[row + j] * P[4 + n + j] * c[j];
                r += fabs(P[row + j] * P[4 + n + j]);
            }
            double depth = X[BL_X_FY] + py - bl_terrain_height_at(T, X[BL_X_FX] + px);
            deepest = py_min(deepest, depth);
            drift = least_drift(drift, depth, r);
        }
    }
    int pen = deepest < -1e-9;
    episode(X, Ev, BL_X_ACT_PEN, BL_EV_PENETRATION, pen, t, deepest);
    if (pen && O[BL_O_CONTACT_STOP] > 0.0) {
        X[BL_X_STATUS] = BL_COLLISION;
        return;
    }
    /* Hip height and torso angle: a fall ends the run. */
    if (!known) {
        double hx = 0.0;
        double hy = 0.0;
        double r = 0.0;
        int oh = bl_off(n).hip;
        for (int j = 0; j < n; j++) {
            hx += P[oh + j] * P[4 + j] * s[j];
            hy += P[oh + j] * P[4 + n + j] * c[j];
            r += fabs(P[oh + j] * P[4 + n + j]);
        }
        double hip = X[BL_X_FY] + hy - bl_terrain_height_at(T, X[BL_X_FX] + hx);
        if (hip < O[BL_O_HIPMIN]) {
            terminate(X, Ev, BL_FELL, BL_EV_FALL, hip);
            return;
        }
        if (cl && (int)T[0] == BL_FLAT && n <= LOCAL_MAX) {
            cl->valid = 1;
            cl->drift = least_drift(drift, hip - O[BL_O_HIPMIN], r);
            for (int j = 0; j < n; j++) cl->th[j] = x[j];
        }
    }
    double torso = x[(int)O[BL_O_TORSO]];
    if (fabs(torso) > O[BL_O_TORSOMAX]) {
        terminate(X, Ev, BL_FELL, BL_EV_FALL, torso);
        return;
    }
    if ((int)O[BL_O_EXCHANGE] == BL_EX_TOUCHDOWN) {
        if (X[BL_X_ARMED] == 0.0) {
            double g = guard(P, T, X, x, n, pos, vel, s, c);
            if (pos[0] * O[BL_O_DIRECTION] > O[BL_O_ARMD]) X[BL_X_ARMED] = 1.0;
            episode(X, Ev, BL_X_ACT_SCUFF, BL_EV_SCUFF, g < -1e-9, t, g);
        }
        if (t - X[BL_X_TSTEP] > O[BL_O_MAXSTEP]) terminate(X, Ev, BL_STALLED, BL_EV_STALL, t - X[BL_X_TSTEP]);
    }
}

/* -- advancing one control period (_core.advance, _advance) ------------------------------ */

BL_ALWAYS_INLINE int advance_n(const double *Ps, int ps_cols, const double *T,
                                                           const double *RL, const double *O, double *X, rows_t Ev,
                                                           rows_t Im, const double *tau, double t_target, int n,
                                                           int k, const ws_t *w, clearance_t *cl) {
    double *s = w->s, *c = w->c, *D = w->D, *acc = w->acc, *s0 = w->s0, *c0 = w->c0, *xnew = w->xnew,
           *xtry = w->xtry, *pos = w->pos, *vel = w->vel, *W = w->W, *s1 = w->s1, *c1 = w->c1, *rr = w->rr;
    int d_cols = w->d_cols, w_cols = w->w_cols;
    double *x = X + BL_X_STATE;
    int mode = (int)O[BL_O_EXCHANGE];
    int method = (int)O[BL_O_METHOD];
    /* invariant: s0, c0 hold sin, cos of x's angles (the driver computed them at the sample's
     * start, for the law and for this advance: once per sample, D41) */
    /* The force rows (E tau, -g mu) of the held torques, once per call, into W[5]. */
    double *F = W + 5 * w_cols;
    if (method == BL_RK4) bl_force_rows(Ps + (ptrdiff_t)((int)X[BL_X_STANCE]) * ps_cols, tau, F, n, k);
    int chained = 0;
    int g_known = 0;
    double g_x = 0.0;
    int first = 1;
    for (;;) {
        double t = X[BL_X_T];
        if (t >= t_target - 1e-13) return BL_REACHED;
        int stance = (int)X[BL_X_STANCE];
        const double *P = Ps + (ptrdiff_t)stance * ps_cols;
        double h_max = t_target - t;
        int timed_hit = 0;
        if (mode == BL_EX_TIMED) {
            double t_ex = X[BL_X_TSTEP] + O[BL_O_PERIOD];
            if (t_ex - t <= h_max + 1e-13) {
                h_max = t_ex - t;
                timed_hit = 1;
            }
        }
        int ok;
        double h;
        if (method == BL_RK4) {
            h = py_min(O[BL_O_H], h_max);
            if (h_max - h < 1e-12) h = h_max; /* do not leave a sliver before the target */
            ok = rk4(P, x, F, h, n, xnew, W, w_cols, s, c, D, d_cols, acc, s0, c0);
            X[BL_X_NFEV] += 4;
        } else {
            h = py_min(X[BL_X_HLAST], h_max);
            for (;;) {
                double err;
                ok = bl_dopri_step(P, x, tau, h, n, O[BL_O_RTOL], O[BL_O_ATOL], xnew, W, w_cols, s, c, D, d_cols,
                                   acc, &err);
                X[BL_X_NFEV] += 7;
                if (!ok || !(err <= 1.0)) {
                    if (h < 1e-14) break;
                    double fac = !(err == err) ? 0.2 : py_max(0.2, 0.9 * pow(err, -0.2));
                    h *= py_min(fac, 0.5);
                    continue;
                }
                double grow = err == 0.0 ? 5.0 : py_min(5.0, py_max(0.2, 0.9 * pow(err, -0.2)));
                X[BL_X_HLAST] = h >= h_max - 1e-15 ? py_max(X[BL_X_HLAST], h * grow) : h * grow;
                break;
            }
            if (h < h_max - 1e-13) timed_hit = 0;
        }
        if (!ok) {
            if (all_finite(x, 2 * n) && !bl_state_derivative_into(P, x, tau, W, s, c, D, d_cols, acc))
                terminate(X, Ev, BL_SINGULAR, BL_EV_SINGULAR, 0.0);
            else
                terminate(X, Ev, BL_NONFINITE, BL_EV_NONFINITE, 0.0);
            return BL_TERMINATED;
        }
        if (!all_finite(xnew, 2 * n)) {
            terminate(X, Ev, BL_NONFINITE, BL_EV_NONFINITE, 0.0);
            return BL_TERMINATED;
        }
        /* Contact monitors at the substep start, with the stage-1 accelerations W[0, n:]. */
        monitor_contact_on(P, T, O, X, Ev, x, W + n, n, s0, c0, vel);
        if (first) {
            rr[0] = vel[0];
            rr[1] = vel[1];
            first = 0;
        }
        if (X[BL_X_STATUS] != BL_RUNNING) return BL_TERMINATED;
        if (chained < BL_MAX_CHAIN) {
            double *dlt = W + 4 * w_cols; /* free: the integrator's stage scratch */
            for (int i = 0; i < n; i++) dlt[i] = xnew[i] - x[i];
            shift_trig_(s0, c0, xnew, dlt, 1.0, s1, c1, n);
            chained += 1;
        } else {
            trig(xnew, n, s1, c1);
            chained = 0;
        }
        /* Touchdown guard: armed, strictly above before, at or below after. */
        int g_known_next = 0;
        double g1 = 0.0;
        if (mode == BL_EX_TOUCHDOWN && X[BL_X_ARMED] > 0.0) {
            double g0 = g_known ? g_x : guard_at(P, T, X, n, pos, s0, c0);
            g1 = guard_at(P, T, X, n, pos, s1, c1);
            g_known_next = 1;
            if (g0 > 0.0 && g1 <= 0.0) {
                /* Illinois false position on tau in (0, h]: the integrator's own trajectory. */
                double a = 0.0, b = h, ga = g0, gb = g1;
                int side = 0;
                for (int it = 0; it < 200; it++) {
                    if (b - a <= O[BL_O_TTOL]) break;
                    double m = (a * gb - b * ga) / (gb - ga);
                    if (!(a < m && m < b) || (b - a) < 1e3 * O[BL_O_TTOL]) m = 0.5 * (a + b);
                    step(P, O, x, tau, F, m, n, xtry, W, w_cols, s, c, D, d_cols, acc, s0, c0);
                    X[BL_X_NFEV] += method == BL_RK4 ? 4 : 7;
                    trig(xtry, n, s1, c1);
                    double gm = guard_at(P, T, X, n, pos, s1, c1);
                    if (gm > 0.0) {
                        a = m;
                        ga = gm;
                        if (side == -1) gb *= 0.5;
                        side = -1;
                    } else {
                        b = m;
                        gb = gm;
                        if (side == 1) ga *= 0.5;
                        side = 1;
                    }
                }
                step(P, O, x, tau, F, b, n, xtry, W, w_cols, s, c, D, d_cols, acc, s0, c0);
                trig(xtry, n, s1, c1);
                gb = guard(P, T, X, xtry, n, pos, vel, s1, c1);
                for (int i = 0; i < 2 * n; i++) x[i] = xtry[i];
                X[BL_X_T] = t + b;
                if (gb < -1e-6 || (bl_riser_near(T, X[BL_X_FX] + pos[0], 1e-6) && vel[1] >= 0.0)) {
                    /* The height jumped: the foot ran into a stair riser, not onto a tread. */
                    terminate(X, Ev, BL_TRIPPED, BL_EV_TRIP, gb);
                    return BL_TERMINATED;
                }
                exchange(Ps, ps_cols, T, RL, O, X, Ev, Im, n, 0, w);
                return X[BL_X_STATUS] == BL_RUNNING ? BL_IMPACT : BL_TERMINATED;
            }
        }
        for (int i = 0; i < 2 * n; i++) x[i] = xnew[i];
        for (int i = 0; i < n; i++) {
            s0[i] = s1[i];
            c0[i] = c1[i];
        }
        g_known = g_known_next;
        if (g_known) g_x = g1;
        X[BL_X_T] = t + h;
        if (timed_hit) {
            X[BL_X_T] = X[BL_X_TSTEP] + O[BL_O_PERIOD];
            exchange(Ps, ps_cols, T, RL, O, X, Ev, Im, n, 1, w);
            return X[BL_X_STATUS] == BL_RUNNING ? BL_IMPACT : BL_TERMINATED;
        }
        monitor_state(P, T, O, X, Ev, x, n, s0, c0, pos, vel, cl);
        if (X[BL_X_STATUS] != BL_RUNNING) return BL_TERMINATED;
    }
}

/* _core.advance: the body twice, with the catalogue's 5-link sizes as constants (and the
 * substep's own workspaces on the stack, as _local_workspace5 does: stores into them cannot
 * alias the parameters, the options or the state), and with the sizes read at run time. */
static int advance(const double *Ps, int ps_cols, const double *T, const double *RL, const double *O, double *X,
                   rows_t Ev, rows_t Im, const double *tau, double t_target, int n, const ws_t *w, clearance_t *cl) {
    int k = (int)Ps[3];
    if (n == 5 && k == 4) {
        double s[5], c[5], D[25], acc[5], s0[5], c0[5], xnew[10], xtry[10], pos[2], vel[2], W[80], s1[5], c1[5];
        ws_t l = *w;
        l.s = s, l.c = c, l.D = D, l.acc = acc, l.s0 = s0, l.c0 = c0, l.xnew = xnew, l.xtry = xtry;
        l.pos = pos, l.vel = vel, l.W = W, l.s1 = s1, l.c1 = c1;
        for (int i = 0; i < 5; i++) {
            s0[i] = w->s0[i];
            c0[i] = w->c0[i];
        }
        l.d_cols = 5, l.w_cols = 10;
        return advance_n(Ps, ps_cols, T, RL, O, X, Ev, Im, tau, t_target, 5, 4, &l, cl);
    }
    return advance_n(Ps, ps_cols, T, RL, O, X, Ev, Im, tau, t_target, n, k, w, cl);
}

/* -- the driver ------------------------------------------------------------------------- */

/* bl_relative_into with n given (a constant in drive_n's 5-link copy): q = R theta, the same sums. */
static inline void relative_(const double *P, const double *theta, double *q, int n) {
    int o = bl_relative_map_offset(P);
    for (int i = 0; i < n; i++) {
        double acc = 0.0;
        for (int j = 0; j < n; j++) acc += P[o + i * n + j] * theta[j];
        q[i] = acc;
    }
}

static inline void measure(const double *Ps, int ps_cols, const double *T, const double *O, const double *X, double *meas,
                    const double *noise, int n) {
    const double *P = Ps + (ptrdiff_t)((int)X[BL_X_STANCE]) * ps_cols;
    meas[BL_M_T] = X[BL_X_T];
    meas[BL_M_TSTEP] = X[BL_X_T] - X[BL_X_TSTEP];
    meas[BL_M_STEP] = X[BL_X_STEP];
    meas[BL_M_STANCE] = X[BL_X_STANCE];
    double fx = X[BL_X_FX];
    meas[BL_M_AHEAD] = bl_terrain_height_at(T, fx + O[BL_O_SENSOR] * O[BL_O_DIRECTION]) - bl_terrain_height_at(T, fx);
    meas[BL_M_FOOTX] = fx;
    meas[BL_M_FOOTY] = X[BL_X_FY];
    for (int i = 0; i < 2 * n; i++) meas[BL_M_THETA + i] = X[BL_X_STATE + i] + noise[i];
    relative_(P, meas + BL_M_THETA, meas + BL_M_THETA + 2 * n, n);
    relative_(P, meas + BL_M_THETA + n, meas + BL_M_THETA + 3 * n, n);
    for (int i = 0; i < n; i++) meas[BL_M_THETA + 4 * n + i] = X[BL_X_STATE + 2 * n + i];
}

static inline void log_row(double *X, rows_t Lg, const double *tau, const double *qd, const double *dqd, const double *e,
                    const double *cs, int n, int n_in, int n_cs) {
    int i = (int)X[BL_X_NLOG];
    double *row = Lg.p + (ptrdiff_t)i * Lg.cols;
    row[BL_C_T] = X[BL_X_T];
    row[BL_C_STANCE] = X[BL_X_STANCE];
    row[BL_C_STEP] = X[BL_X_STEP];
    row[BL_C_FX] = X[BL_X_FX];
    row[BL_C_FY] = X[BL_X_FY];
    int o = BL_C_THETA;
    for (int k = 0; k < 2 * n; k++) row[o + k] = X[BL_X_STATE + k];
    o += 2 * n;
    for (int k = 0; k < n_in; k++) {
        row[o + k] = tau[k];
        row[o + n_in + k] = qd[k];
        row[o + 2 * n_in + k] = dqd[k];
        row[o + 3 * n_in + k] = e[k];
    }
    o += 4 * n_in;
    for (int k = 0; k < n_cs; k++) row[o + k] = cs[k];
    X[BL_X_NLOG] = i + 1;
}

static void log_reaction(const double *Ps, int ps_cols, rows_t Lg, int row, int stance, double *rr,
                         const double *tau, int n, double *s, double *c, double *D, int d_cols, double *acc) {
    double *r = Lg.p + (ptrdiff_t)row * Lg.cols;
    if (!isnan(rr[1])) {
        r[BL_C_RX] = rr[0];
        r[BL_C_RY] = rr[1];
        return;
    }
    const double *P = Ps + (ptrdiff_t)stance * ps_cols;
    const double *th = r + BL_C_THETA;
    const double *dth = r + BL_C_THETA + n;
    if (bl_forward_dynamics_into(P, th, dth, tau, acc, s, c, D, d_cols)) {
        bl_ground_reaction_into(P, s, c, dth, acc, rr); /* s, c hold th's */
        r[BL_C_RX] = rr[0];
        r[BL_C_RY] = rr[1];
    } else {
        r[BL_C_RX] = NAN;
        r[BL_C_RY] = NAN;
    }
}

/* bl_split_log's body, n links and n_in inputs (constants in the 5-link / 4-input copy below: the
 * per-row copies unroll into straight stores, as drive_n's log row does, D57). */
BL_ALWAYS_INLINE void split_n(const double *rows, int rows_cols, int n_rows, int n, int n_in, double *t,
                              long long *stance, long long *step_, double *foot, double *reaction, double *theta,
                              double *dtheta, double *tau, double *qd, double *dqd, double *e, double *internal,
                              int n_cs) {
    for (int i = 0; i < n_rows; i++) {
        const double *r = rows + (ptrdiff_t)i * rows_cols;
        t[i] = r[BL_C_T];
        stance[i] = (long long)r[BL_C_STANCE];
        step_[i] = (long long)r[BL_C_STEP];
        foot[2 * i] = r[BL_C_FX];
        foot[2 * i + 1] = r[BL_C_FY];
        reaction[2 * i] = r[BL_C_RX];
        reaction[2 * i + 1] = r[BL_C_RY];
        int o = BL_C_THETA;
        for (int k = 0; k < n; k++) {
            theta[(ptrdiff_t)i * n + k] = r[o + k];
            dtheta[(ptrdiff_t)i * n + k] = r[o + n + k];
        }
        o += 2 * n;
        for (int k = 0; k < n_in; k++) {
            ptrdiff_t j = (ptrdiff_t)i * n_in + k;
            tau[j] = r[o + k];
            qd[j] = r[o + n_in + k];
            dqd[j] = r[o + 2 * n_in + k];
            e[j] = r[o + 3 * n_in + k];
        }
        o += 4 * n_in;
        for (int k = 0; k < n_cs; k++) internal[(ptrdiff_t)i * n_cs + k] = r[o + k];
    }
}

void bl_split_log(const double *rows, int rows_cols, int n_rows, int n, int n_in, double *t, long long *stance,
                  long long *step_, double *foot, double *reaction, double *theta, double *dtheta, double *tau,
                  double *qd, double *dqd, double *e, double *internal, int n_cs) {
    if (n == 5 && n_in == 4)
        split_n(rows, rows_cols, n_rows, 5, 4, t, stance, step_, foot, reaction, theta, dtheta, tau, qd, dqd, e,
                internal, n_cs);
    else
        split_n(rows, rows_cols, n_rows, n, n_in, t, stance, step_, foot, reaction, theta, dtheta, tau, qd, dqd, e,
                internal, n_cs);
}

/* One block of the log's columns, [first, first + count), into out (m x count, C order): a column
 * of the Result read alone (its lazy fields, D62), the same doubles as bl_split_log's. */
void bl_log_block(const double *rows, int rows_cols, int n_rows, int first, int count, double *out) {
    for (int i = 0; i < n_rows; i++) {
        const double *r = rows + (ptrdiff_t)i * rows_cols + first;
        double *o = out + (ptrdiff_t)i * count;
        for (int k = 0; k < count; k++) o[k] = r[k];
    }
}

static void accelerometer(const double *Ps, int ps_cols, double *X, const double *tau, int n, double *s, double *c,
                          double *D, int d_cols, double *acc) {
    const double *P = Ps + (ptrdiff_t)((int)X[BL_X_STANCE]) * ps_cols;
    const double *x = X + BL_X_STATE;
    int o = BL_X_STATE + 2 * n;
    if (bl_forward_dynamics_into(P, x, x + n, tau, acc, s, c, D, d_cols)) {
        for (int i = 0; i < n; i++) X[o + i] = acc[i];
    } else {
        for (int i = 0; i < n; i++) X[o + i] = NAN;
    }
}

int bl_scratch_size(int n, int n_in) {
    return 36 * n + 2 * n * n + (n + 2) * (n + 2) + 4 * (n + 2) + 10 + 6 * n_in;
}

/* _matrices, then _workspaces: the same carving of scratch as the numba loop (bl_drive's and
 * the lanes' advance share it). Returns the first float after the workspaces. */
static double *carve_workspaces(ws_t *wp, double *p, int n) {
    ws_t w;
    w.D = p, p += n * n;
    w.Da = p, p += (n + 2) * (n + 2);
    w.Xw = p, p += 4 * (n + 2);
    w.W = p, p += 16 * n;
    w.d_cols = n, w.da_cols = n + 2, w.xw_cols = n + 2, w.w_cols = 2 * n;
    w.s = p, p += n;
    w.c = p, p += n;
    w.acc = p, p += n;
    w.s0 = p, p += n;
    w.c0 = p, p += n;
    w.xnew = p, p += 2 * n;
    w.xtry = p, p += 2 * n;
    w.pos = p, p += 2;
    w.vel = p, p += 2;
    w.s1 = p, p += n;
    w.c1 = p, p += n;
    w.buf = p, p += 2 * n;
    w.dtp = p, p += n;
    w.imp = p, p += 2;
    w.vb = p, p += 2;
    w.rr = p, p += 2;
    *wp = w;
    return p;
}

/* _core._begin_sample: measure, control, limit, log (Tzafestas et al. 1996, section 4.2); the one
 * copy that bl_drive and the lane loop (bl_lane_begin_sample) run. BL_GO: advance the plant;
 * BL_DONE, BL_BUFFER_FULL or BL_NEED_TAU: hand that back. s0, c0 (or NULL): set to the sines and
 * cosines of the state's angles, which the advance starts from and the law takes when it measures
 * these very angles (D41); with NULL the law computes its own, the same numbers. s, c, D, acc:
 * the accelerometer's scratch. */
BL_ALWAYS_INLINE int begin_sample(const double *Ps, int ps_cols, const double *T, const double *O, const double *LIM,
                                  double *X, rows_t Lg, rows_t Ev, int im_rows, int kind, const double *cp, int n_cp,
                                  double *cs, int n_cs, double *rp, const double *noise_meas, int nm_cols,
                                  int nm_rows, const double *noise_tau, int nt_cols, const double *ext, double *meas,
                                  double *wk, double *tau, double *qd, double *dqd, double *e, double *rr,
                                  double *s0, double *c0, double *s, double *c, double *D, int d_cols, double *acc,
                                  int n, int n_in) {
    if (X[BL_X_STATUS] != BL_RUNNING) return BL_DONE;
    int k = (int)X[BL_X_K];
    if (X[BL_X_NLOG] + 2 > Lg.rows || X[BL_X_NEV] + 8 > Ev.rows || X[BL_X_NIMP] + 2 > im_rows || k >= nm_rows)
        return BL_BUFFER_FULL;
    measure(Ps, ps_cols, T, O, X, meas, noise_meas + (ptrdiff_t)k * nm_cols, n);
    /* The sines and cosines of the state's angles, once per sample: the advance starts from
     * them, and the law takes them when it measures these very angles (no noise: equal bit
     * for bit, so the law computes what it would compute itself; D41). */
    int exact = 0;
    if (s0) {
        trig(X + BL_X_STATE, n, s0, c0);
        exact = 1;
        for (int i = 0; i < n; i++) {
            double a = meas[BL_M_THETA + i], b = X[BL_X_STATE + i];
            exact &= a == b && signbit(a) == signbit(b); /* -0.0 + 0.0 is +0.0: its sine differs */
        }
    }
    if (kind == BL_EXTERNAL) {
        if (X[BL_X_HAVE_TAU] == 0.0) return BL_NEED_TAU;
        X[BL_X_HAVE_TAU] = 0.0;
        for (int j = 0; j < n_in; j++) {
            tau[j] = ext[j];
            qd[j] = ext[n_in + j];
            dqd[j] = ext[2 * n_in + j];
            e[j] = ext[3 * n_in + j];
        }
    } else {
        bl_control_law_trig(kind, cp, n_cp, cs, rp, meas, n, tau, qd, dqd, e, wk, exact ? s0 : NULL,
                            exact ? c0 : NULL);
    }
    for (int j = 0; j < n_in; j++) {
        double v = tau[j] + noise_tau[(ptrdiff_t)k * nt_cols + j];
        tau[j] = py_min(py_max(v, -LIM[j]), LIM[j]);
    }
    X[BL_X_K] = k + 1;
    if (!all_finite(tau, n_in)) {
        log_row(X, Lg, tau, qd, dqd, e, cs, n, n_in, n_cs);
        double *last = Lg.p + (ptrdiff_t)((int)X[BL_X_NLOG] - 1) * Lg.cols;
        last[BL_C_RX] = NAN;
        last[BL_C_RY] = NAN;
        terminate(X, Ev, BL_NONFINITE, BL_EV_NONFINITE, 0.0);
        return BL_DONE;
    }
    log_row(X, Lg, tau, qd, dqd, e, cs, n, n_in, n_cs);
    rr[0] = NAN;
    rr[1] = NAN;
    if (O[BL_O_ACCEL] > 0.0) accelerometer(Ps, ps_cols, X, tau, n, s, c, D, d_cols, acc);
    return BL_GO;
}

/* _core._end_sample: the log row's reaction, the grid, the law told of an impact, the final row;
 * the one copy (bl_drive, bl_lane_end_sample). BL_DONE: the run ended; else BL_GO. */
BL_ALWAYS_INLINE int end_sample(int code, const double *Ps, int ps_cols, const double *O, double *X, rows_t Lg,
                                int row, int stance, int kind, const double *cp, double *cs, int n_cs, double *rr,
                                double *tau, double *qd, double *dqd, double *e, double *s, double *c, double *D,
                                int d_cols, double *acc, int n, int n_in) {
    log_reaction(Ps, ps_cols, Lg, row, stance, rr, tau, n, s, c, D, d_cols, acc);
    if (code == BL_REACHED) {
        if (X[BL_X_T] >= (X[BL_X_GRID] + 1.0) * O[BL_O_DT] - 1e-12) X[BL_X_GRID] += 1.0;
        if (X[BL_X_T] >= O[BL_O_TEND] - 1e-12) X[BL_X_STATUS] = BL_DONE_DURATION;
    } else if (code == BL_IMPACT) {
        X[BL_X_HADIMPACT] = 1.0;
        if (kind != BL_EXTERNAL) bl_control_on_impact(kind, cp, cs);
    }
    if (X[BL_X_STATUS] != BL_RUNNING) {
        /* Keep the final state: one last row, its torque, reference and error NaN. */
        for (int j = 0; j < n_in; j++) {
            tau[j] = NAN;
            qd[j] = NAN;
            dqd[j] = NAN;
            e[j] = NAN;
        }
        log_row(X, Lg, tau, qd, dqd, e, cs, n, n_in, n_cs);
        double *last = Lg.p + (ptrdiff_t)((int)X[BL_X_NLOG] - 1) * Lg.cols;
        last[BL_C_RX] = NAN;
        last[BL_C_RY] = NAN;
        return BL_DONE;
    }
    return BL_GO;
}

/* bl_drive's body, n links and n_in inputs (constants in the 5-link / 4-input copy: the sample's
 * measurement, sines and cosines, checks and log row unrolled, D52). */
BL_ALWAYS_INLINE int drive_n(const double *Ps, int ps_cols, const double *T, const double *RL, const double *O,
                             const double *LIM, double *X, double *Lgp, int lg_cols, int lg_rows, double *Evp,
                             int ev_cols, int ev_rows, double *Imp, int im_cols, int im_rows, int kind,
                             const double *cp, int n_cp, double *cs, int n_cs, double *rp, const double *noise_meas,
                             int nm_cols, int nm_rows, const double *noise_tau, int nt_cols, const double *ext,
                             double *meas, double *scratch, int n_scratch, int n, int n_in) {
    if (n_scratch < bl_scratch_size(n, n_in)) return BL_BAD_SCRATCH; /* refuse rather than overrun */
    rows_t Lg = {Lgp, lg_cols, lg_rows}, Ev = {Evp, ev_cols, ev_rows}, Im = {Imp, im_cols, im_rows};
    ws_t w;
    double *p = carve_workspaces(&w, scratch, n);
    double *wk = p;
    p += 2 * n_in + 6 * n + n * n; /* control-law scratch */
    double *tau = p;
    p += n_in;
    double *qd = p;
    p += n_in;
    double *dqd = p;
    p += n_in;
    double *e = p;
    double *rr = w.rr;
    clearance_t cl; /* the monitors' clearance, kept over the samples of a step (D57) */
    cl.valid = 0;
    for (;;) {
        int code = begin_sample(Ps, ps_cols, T, O, LIM, X, Lg, Ev, im_rows, kind, cp, n_cp, cs, n_cs, rp,
                                noise_meas, nm_cols, nm_rows, noise_tau, nt_cols, ext, meas, wk, tau, qd, dqd, e, rr,
                                w.s0, w.c0, w.s, w.c, w.D, w.d_cols, w.acc, n, n_in);
        if (code != BL_GO) return code;
        /* the plant's advance to _next_sample_time */
        int row = (int)X[BL_X_NLOG] - 1;
        int stance = (int)X[BL_X_STANCE];
        double t_next = (X[BL_X_GRID] + 1.0) * O[BL_O_DT];
        if (t_next > O[BL_O_TEND]) t_next = O[BL_O_TEND];
        code = advance(Ps, ps_cols, T, RL, O, X, Ev, Im, tau, t_next, n, &w, &cl);
        if (code != BL_REACHED) cl.valid = 0; /* an exchange: a new stance, foot and P */
        if (end_sample(code, Ps, ps_cols, O, X, Lg, row, stance, kind, cp, cs, n_cs, rr, tau, qd, dqd, e, w.s, w.c,
                       w.D, w.d_cols, w.acc, n, n_in) == BL_DONE)
            return BL_DONE;
    }
}

int bl_drive(const double *Ps, int ps_cols, const double *T, const double *RL, const double *O, const double *LIM,
             double *X, double *Lgp, int lg_cols, int lg_rows, double *Evp, int ev_cols, int ev_rows, double *Imp,
             int im_cols, int im_rows, int kind, const double *cp, int n_cp, double *cs, int n_cs, double *rp,
             const double *noise_meas, int nm_cols, int nm_rows, const double *noise_tau, int nt_cols,
             const double *ext, double *meas, double *scratch, int n_scratch) {
    int n = (int)Ps[0];
    int n_in = (int)Ps[3];
    if (n == 5 && n_in == 4)
        return drive_n(Ps, ps_cols, T, RL, O, LIM, X, Lgp, lg_cols, lg_rows, Evp, ev_cols, ev_rows, Imp, im_cols,
                       im_rows, kind, cp, n_cp, cs, n_cs, rp, noise_meas, nm_cols, nm_rows, noise_tau, nt_cols, ext,
                       meas, scratch, n_scratch, 5, 4);
    return drive_n(Ps, ps_cols, T, RL, O, LIM, X, Lgp, lg_cols, lg_rows, Evp, ev_cols, ev_rows, Imp, im_cols, im_rows,
                   kind, cp, n_cp, cs, n_cs, rp, noise_meas, nm_cols, nm_rows, noise_tau, nt_cols, ext, meas, scratch,
                   n_scratch, n, n_in);
}

/* The plant alone, for the benchmarks (walk.py's "bipedlab plant only" row in C, D41): the torques
 * taus (n_samples rows) replayed from x0 with the loop's own 5-link substep (the force rows once per
 * sample, libm sines and cosines at the sample's start chained by angle addition over its substeps,
 * rk4 with the same derivative), the stance foot pinned, workspaces on the stack as advance's; X
 * (n_samples + 1 rows of 10) gets the state at each sample. No law, guard, monitors or log. 0 for a
 * model that is not 5 links / 4 inputs. */
int bl_plant_replay(const double *P, const double *taus, int n_samples, const double *x0, double h, int sub,
                    double *X) {
    if ((int)P[0] != 5 || (int)P[3] != 4) return 0;
    const int n = 5;
    double W[60], s[5], c[5], s0[5], c0[5], D[25], acc[5], x[10], xo[10], dl[5];
    double *F = W + 50;
    for (int i = 0; i < 2 * n; i++) x[i] = x0[i];
    for (int k = 0; k < n_samples; k++) {
        for (int i = 0; i < 2 * n; i++) X[(ptrdiff_t)k * 2 * n + i] = x[i];
        bl_force_rows(P, taus + (ptrdiff_t)k * 4, F, 5, 4);
        trig(x, n, s0, c0);
        for (int j = 0; j < sub; j++) {
            rk4(P, x, F, h, n, xo, W, 10, s, c, D, 5, acc, s0, c0);
            for (int i = 0; i < n; i++) dl[i] = xo[i] - x[i];
            shift_trig_(s0, c0, xo, dl, 1.0, s, c, n);
            for (int i = 0; i < n; i++) {
                s0[i] = s[i];
                c0[i] = c[i];
            }
            for (int i = 0; i < 2 * n; i++) x[i] = xo[i];
        }
    }
    for (int i = 0; i < 2 * n; i++) X[(ptrdiff_t)n_samples * 2 * n + i] = x[i];
    return 1;
}

/* dynamics/engine.py's _checked_forward_dynamics: forward_dynamics_into behind a finiteness
 * check; 0 ok, 1 non-finite input, 2 singular. ws holds 2n + n*n floats (s, c, D). */
int bl_checked_forward_dynamics(const double *P, const double *theta, const double *dtheta, const double *tau,
                                double *out, double *ws, int n, int n_in) {
    for (int i = 0; i < n; i++)
        if (!(isfinite(theta[i]) && isfinite(dtheta[i]))) return 1;
    for (int j = 0; j < n_in; j++)
        if (!isfinite(tau[j])) return 1;
    return bl_forward_dynamics_into(P, theta, dtheta, tau, out, ws, ws + n, ws + 2 * n, n) ? 0 : 2;
}

/* ==== for the C lane loop (lanes.c, D40 (clanes)): the scalar loop's pieces, exported ====
 * Thin wrappers and nothing new, so that the lane loop (a port of sim/_lanes_loop.py) runs
 * each robot's samples, replays and hand-overs through the very functions bl_drive runs
 * (declared in core_lanes.h; LTO inlines them into lanes.c). Ev, Im and Lg come as
 * (pointer, cols, rows). */
#include "core_lanes.h"

void bl_lane_measure(const double *Ps, int ps_cols, const double *T, const double *O, const double *X,
                     double *meas, const double *noise, int n) {
    measure(Ps, ps_cols, T, O, X, meas, noise, n);
}

void bl_lane_log_row(double *X, double *Lgp, int lg_cols, int lg_rows, const double *tau, const double *qd,
                     const double *dqd, const double *e, const double *cs, int n, int n_in, int n_cs) {
    rows_t Lg = {Lgp, lg_cols, lg_rows};
    log_row(X, Lg, tau, qd, dqd, e, cs, n, n_in, n_cs);
}

void bl_lane_log_reaction(const double *Ps, int ps_cols, double *Lgp, int lg_cols, int lg_rows, int row,
                          int stance, double *rr, const double *tau, int n, double *s, double *c, double *D,
                          int d_cols, double *acc) {
    rows_t Lg = {Lgp, lg_cols, lg_rows};
    log_reaction(Ps, ps_cols, Lg, row, stance, rr, tau, n, s, c, D, d_cols, acc);
}

void bl_lane_accelerometer(const double *Ps, int ps_cols, double *X, const double *tau, int n, double *s,
                           double *c, double *D, int d_cols, double *acc) {
    accelerometer(Ps, ps_cols, X, tau, n, s, c, D, d_cols, acc);
}

void bl_lane_terminate(double *X, double *Evp, int ev_cols, int ev_rows, int status, int kind, double value) {
    rows_t Ev = {Evp, ev_cols, ev_rows};
    terminate(X, Ev, status, kind, value);
}

double bl_lane_guard(const double *P, const double *T, const double *X, const double *x, int n, double *pos,
                     double *vel, const double *s, const double *c) {
    return guard(P, T, X, x, n, pos, vel, s, c);
}

void bl_lane_monitor_contact(const double *P, const double *T, const double *O, double *X, double *Evp,
                             int ev_cols, int ev_rows, const double *x, const double *acc0, int n, const double *s,
                             const double *c, double *R) {
    rows_t Ev = {Evp, ev_cols, ev_rows};
    monitor_contact_on(P, T, O, X, Ev, x, acc0, n, s, c, R);
}

void bl_lane_monitor_state(const double *P, const double *T, const double *O, double *X, double *Evp, int ev_cols,
                           int ev_rows, const double *x, int n, const double *s, const double *c, double *pos,
                           double *vel) {
    rows_t Ev = {Evp, ev_cols, ev_rows};
    monitor_state(P, T, O, X, Ev, x, n, s, c, pos, vel, NULL);
}

/* advance on workspaces carved from the robot's scratch (bl_scratch_size floats) by
 * carve_workspaces, as bl_drive carves them, s0 and c0 set as bl_drive sets them; rr (2) in and out:
 * the sample's logged reaction. */
int bl_lane_advance(const double *Ps, int ps_cols, const double *T, const double *RL, const double *O, double *X,
                    double *Evp, int ev_cols, int ev_rows, double *Imp, int im_cols, int im_rows, const double *tau,
                    double t_target, int n, double *scratch, double *rr) {
    rows_t Ev = {Evp, ev_cols, ev_rows}, Im = {Imp, im_cols, im_rows};
    ws_t w;
    carve_workspaces(&w, scratch, n);
    w.rr[0] = rr[0];
    w.rr[1] = rr[1];
    trig(X + BL_X_STATE, n, w.s0, w.c0); /* advance's invariant, which bl_drive sets at each sample (D41) */
    clearance_t cl; /* per call: the lane loop keeps none between its calls */
    cl.valid = 0;
    int code = advance(Ps, ps_cols, T, RL, O, X, Ev, Im, tau, t_target, n, &w, &cl);
    rr[0] = w.rr[0];
    rr[1] = w.rr[1];
    return code;
}

/* _core._begin_sample for the lane loop: begin_sample without the shared sines and cosines (the
 * lane's advance sets its own), the law computing its own (the same numbers). */
int bl_lane_begin_sample(const double *Ps, int ps_cols, const double *T, const double *O, const double *LIM,
                         double *X, double *Lgp, int lg_cols, int lg_rows, double *Evp, int ev_cols, int ev_rows,
                         int im_rows, int kind, const double *cp, int n_cp, double *cs, int n_cs, double *rp,
                         const double *noise_meas, int nm_cols, int nm_rows, const double *noise_tau, int nt_cols,
                         const double *ext, double *meas, double *wk, double *tau, double *qd, double *dqd,
                         double *e, double *rr, double *s, double *c, double *D, double *acc, int n, int n_in) {
    rows_t Lg = {Lgp, lg_cols, lg_rows}, Ev = {Evp, ev_cols, ev_rows};
    return begin_sample(Ps, ps_cols, T, O, LIM, X, Lg, Ev, im_rows, kind, cp, n_cp, cs, n_cs, rp, noise_meas,
                        nm_cols, nm_rows, noise_tau, nt_cols, ext, meas, wk, tau, qd, dqd, e, rr, NULL, NULL, s, c,
                        D, n, acc, n, n_in);
}

/* _core._end_sample for the lane loop. */
int bl_lane_end_sample(int code, const double *Ps, int ps_cols, const double *O, double *X, double *Lgp, int lg_cols,
                       int lg_rows, int row, int stance, int kind, const double *cp, double *cs, int n_cs, double *rr,
                       double *tau, double *qd, double *dqd, double *e, double *s, double *c, double *D, double *acc,
                       int n, int n_in) {
    rows_t Lg = {Lgp, lg_cols, lg_rows};
    return end_sample(code, Ps, ps_cols, O, X, Lg, row, stance, kind, cp, cs, n_cs, rr, tau, qd, dqd, e, s, c, D, n,
                      acc, n, n_in);
}
