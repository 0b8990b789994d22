/* The C lane loop and lane plant: a line-by-line port of sim/_lanes_loop.py and of
 * dynamics/lanes.py's rk4_record (D40 (clanes)). The numba modules are the reference; their
 * docstrings say why each piece is as it is, the comments here only where C differs.
 *
 * Vectorisation: every per-lane loop runs over a fixed width (BL_LANES, or n BL_LANES with n
 * a constant after inlining: each size has its own copy, drive_group_n called with
 * constants), on arrays the compiler can see are distinct (the lane buffer, the record and
 * the substeps' workspace are local arrays or restrict pointers), so that GCC vectorises them
 * at -O3 -march=native as LLVM does numba's (check: -fopt-info-vec). The lanes' arithmetic
 * is elementwise: a robot's trajectory depends neither on its lane nor on its group. */
/* Floating-point exceptions are not observed (as in numba's LLVM code): without this GCC keeps
 * floor() and the sine's quadrant selects out of vector code (vroundpd and a compare may
 * raise flags). It changes no value: NaN and infinities keep their IEEE meaning. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "core.h"
#include "core_lanes.h"
#include "kernels.h"
#include "lanes.h"
#include "lanes_generated.h"
#include "laws.h"
#include "terrain.h"

#if defined(_MSC_VER)
#define LN_INLINE static __forceinline
#define restrict __restrict
#else
#define LN_INLINE static inline __attribute__((always_inline))
#endif

#define L BL_LANES
/* The largest generated size (5 links, 4 inputs): the fixed capacity of the local arrays. */
#define NMAX 5

/* Python's min and max as numba evaluates them (NaN as there, not fmin's). */
static inline double py_max(double a, double b) { return b > a ? b : a; }
static inline double py_min(double a, double b) { return b < a ? b : a; }

/* A row of the generated lane layout (lanes_generated.h) for the constant size (n, k). */
#define ROW(name, n, k) ((n) == 5 ? BL_LANE_##name##_5_4 : BL_LANE_##name##_3_3)

/* ==== the lane plant (dynamics/lanes.py) ================================================= */

/* lanes.sincos: (sin x, cos x) without branches (selects), Cody-Waite then Taylor. */
LN_INLINE void lane_sincos(double x, double *s, double *c) {
    double q = floor(x * BL_LANE_TWO_OVER_PI + 0.5); /* numba: an int64, the same value here */
    double r = ((x - q * BL_LANE_PIO2_HI) - q * BL_LANE_PIO2_MID) - q * BL_LANE_PIO2_LO;
    double z = r * r;
    double ps = ((((((BL_LANE_S8 * z + BL_LANE_S7) * z + BL_LANE_S6) * z + BL_LANE_S5) * z + BL_LANE_S4) * z +
                  BL_LANE_S3) * z + BL_LANE_S2) * z + BL_LANE_S1;
    double sn = r + r * z * ps;
    double pc = (((((((BL_LANE_C9 * z + BL_LANE_C8) * z + BL_LANE_C7) * z + BL_LANE_C6) * z + BL_LANE_C5) * z +
                   BL_LANE_C4) * z + BL_LANE_C3) * z + BL_LANE_C2);
    double hz = 0.5 * z;
    double w = 1.0 - hz;
    double cs = w + (((1.0 - w) - hz) + z * z * pc);
    double quad = q - 4.0 * floor(0.25 * q);
    *s = quad == 0.0 ? sn : (quad == 1.0 ? cs : (quad == 2.0 ? -sn : -cs));
    *c = quad == 0.0 ? cs : (quad == 1.0 ? -sn : (quad == 2.0 ? -cs : sn));
}

/* lanes._shifted: (sin, cos) of theta + d from si, ci, multiplying where kernels divides. */
LN_INLINE void lane_shifted(double si, double ci, double d, double *s, double *c) {
    double d2 = d * d;
    double sn = d * (1.0 - d2 * (BL_LANE_R3 - d2 * (BL_LANE_R5 - d2 * (BL_LANE_R7 - d2 * BL_LANE_R9))));
    double vs = d2 * (0.5 - d2 * (BL_LANE_R4 - d2 * (BL_LANE_R6 - d2 * BL_LANE_R8)));
    *s = si + (ci * sn - si * vs);
    *c = ci - (si * sn + ci * vs);
}

/* lanes._sincos_rows */
LN_INLINE void sincos_rows(const double *restrict x, double *restrict s, double *restrict c, int count) {
    for (int j = 0; j < count; j++) lane_sincos(x[j], &s[j], &c[j]);
    for (int j = 0; j < count; j++) {
        if (!(fabs(x[j]) <= BL_LANE_SINCOS_MAX)) {
            s[j] = sin(x[j]);
            c[j] = cos(x[j]);
        }
    }
}

void bl_lanes_sincos_into(const double *x, int count, double *s, double *c) { sincos_rows(x, s, c, count); }

LN_INLINE void forces(double *restrict B, int n, int k) {
    if (n == 5 && k == 4)
        bl_lane_forces_5_4(B);
    else
        bl_lane_forces_3_3(B);
}

LN_INLINE void derivative_held(double *restrict B, int n, int k) {
    if (n == 5 && k == 4)
        bl_lane_derivative_5_4(B);
    else
        bl_lane_derivative_3_3(B);
}

/* The substeps' workspace (lanes._split): stage vectors, the accepted sines and cosines, the
 * ok flags and the substep start's angles. Local to each call: nothing can alias it. */
typedef struct {
    double k1[2 * NMAX * L], k2[2 * NMAX * L], k3[2 * NMAX * L], k4[2 * NMAX * L];
    double S0[NMAX * L], C0[NMAX * L], okf[L], Xo[NMAX * L];
} stages_t;

/* lanes._stage_trig: the series for every lane, then libm for a lane beyond SHIFT_MAX. */
LN_INLINE void stage_trig(double *restrict B, const double *restrict S0, const double *restrict C0,
                          const double *restrict Kd, double a, int n, int k) {
    (void)k;
    const int ox = ROW(X, n, k), os_ = ROW(S, n, k), oc = ROW(C, n, k);
    int big = 0;
    for (int j = 0; j < n * L; j++) {
        double d = a * Kd[j];
        lane_shifted(S0[j], C0[j], d, &B[os_ * L + j], &B[oc * L + j]);
        big += fabs(d) <= BL_LANE_SHIFT_MAX ? 0 : 1;
    }
    if (big) {
        for (int j = 0; j < n * L; j++) {
            double d = a * Kd[j];
            if (!(fabs(d) <= BL_LANE_SHIFT_MAX)) {
                double t = B[ox * L + j];
                B[os_ * L + j] = sin(t);
                B[oc * L + j] = cos(t);
            }
        }
    }
}

/* lanes._stage: Kout = the derivative at B's state; B's state = X + c Kout; ok tracked. */
LN_INLINE void stage(double *restrict B, const double *restrict X, double *restrict Kout, double *restrict okf,
                     double c, int n, int k) {
    const int ox = ROW(X, n, k), odx = ROW(DX, n, k), ook = ROW(OK, n, k);
    derivative_held(B, n, k);
    for (int r = 0; r < L; r++) okf[r] = py_min(okf[r], B[ook * L + r]);
    for (int j = 0; j < 2 * n * L; j++) {
        double v = B[odx * L + j];
        Kout[j] = v;
        B[ox * L + j] = X[j] + c * v;
    }
}

/* lanes._substep: one classical RK4 substep of every lane, X in place. */
LN_INLINE void substep(double *restrict B, double *restrict X, stages_t *restrict w, double h, int n, int k) {
    const int ox = ROW(X, n, k), os_ = ROW(S, n, k), oc = ROW(C, n, k), odx = ROW(DX, n, k), ook = ROW(OK, n, k);
    const int m = 2 * n;
    double a = 0.5 * h;
    for (int j = 0; j < m * L; j++) B[ox * L + j] = X[j];
    for (int j = 0; j < n * L; j++) {
        B[os_ * L + j] = w->S0[j];
        B[oc * L + j] = w->C0[j];
    }
    stage(B, X, w->k1, w->okf, a, n, k);
    stage_trig(B, w->S0, w->C0, w->k1, a, n, k);
    stage(B, X, w->k2, w->okf, a, n, k);
    stage_trig(B, w->S0, w->C0, w->k2, a, n, k);
    stage(B, X, w->k3, w->okf, h, n, k);
    stage_trig(B, w->S0, w->C0, w->k3, h, n, k);
    derivative_held(B, n, k);
    for (int r = 0; r < L; r++) w->okf[r] = py_min(w->okf[r], B[ook * L + r]);
    for (int j = 0; j < m * L; j++) {
        w->k4[j] = B[odx * L + j];
        X[j] = X[j] + h / 6.0 * (w->k1[j] + 2.0 * w->k2[j] + 2.0 * w->k3[j] + w->k4[j]);
    }
}

/* lanes._accept_trig: S0, C0 of X from those of Xo by angle addition, libm beyond SHIFT_MAX. */
LN_INLINE void accept_trig(const double *restrict X, const double *restrict Xo, double *restrict S0,
                           double *restrict C0, int count) {
    int big = 0;
    for (int j = 0; j < count; j++) {
        double d = X[j] - Xo[j];
        lane_shifted(S0[j], C0[j], d, &S0[j], &C0[j]);
        big += fabs(d) <= BL_LANE_SHIFT_MAX ? 0 : 1;
    }
    if (big) {
        for (int j = 0; j < count; j++) {
            double d = X[j] - Xo[j];
            if (!(fabs(d) <= BL_LANE_SHIFT_MAX)) {
                S0[j] = sin(X[j]);
                C0[j] = cos(X[j]);
            }
        }
    }
}

/* lanes._trig_of: chained while chained < MAX_CHAIN, else (and at -1) re-anchored. */
LN_INLINE int trig_of(const double *restrict X, const double *restrict Xo, double *restrict S0,
                      double *restrict C0, int chained, int count) {
    if (0 <= chained && chained < BL_LANE_MAX_CHAIN) {
        accept_trig(X, Xo, S0, C0, count);
        return chained + 1;
    }
    sincos_rows(X, S0, C0, count);
    return 0;
}

/* lanes._record_sized: steps RK4 substeps of every lane with the record of each. */
LN_INLINE void record_sized(double *restrict B, double *restrict X, double h, int steps, double *restrict Rx,
                            double *restrict Ra, double *restrict Rs, double *restrict Rc, double *restrict Rok,
                            int n, int k) {
    stages_t w;
    const int m = 2 * n;
    forces(B, n, k);
    int chained = -1;
    for (int st = 0; st <= steps; st++) {
        chained = trig_of(X, w.Xo, w.S0, w.C0, chained, n * L);
        for (int j = 0; j < n * L; j++) w.Xo[j] = X[j];
        for (int j = 0; j < m * L; j++) Rx[(ptrdiff_t)st * m * L + j] = X[j];
        for (int j = 0; j < n * L; j++) {
            Rs[(ptrdiff_t)st * n * L + j] = w.S0[j];
            Rc[(ptrdiff_t)st * n * L + j] = w.C0[j];
        }
        if (st == steps) break;
        for (int r = 0; r < L; r++) w.okf[r] = 1.0;
        substep(B, X, &w, h, n, k);
        for (int j = 0; j < n * L; j++) Ra[(ptrdiff_t)st * n * L + j] = w.k1[n * L + j];
        for (int r = 0; r < L; r++) Rok[(ptrdiff_t)st * L + r] = w.okf[r];
    }
}

int bl_lanes_rk4_record(double *B, double *X, double h, int steps, int n, int k, double *Rx, double *Ra,
                        double *Rs, double *Rc, double *Rok) {
    if (n == 5 && k == 4)
        record_sized(B, X, h, steps, Rx, Ra, Rs, Rc, Rok, 5, 4);
    else if (n == 3 && k == 3)
        record_sized(B, X, h, steps, Rx, Ra, Rs, Rc, Rok, 3, 3);
    else
        return BL_LANES_NO_SIZE;
    return BL_LANES_OK;
}

/* ==== the screen (_lanes_loop._screen, _load_screen) ======================================= */

/* _lanes_loop._screen_lanes: the lanes innermost, the monitors' tests in order. */
LN_INLINE void screen_lanes(const double *restrict M, const double *restrict Rx, const double *restrict Ra,
                            const double *restrict Rs, const double *restrict Rc, const double *restrict Rok,
                            int steps, int n, int nw, double *restrict bad) {
    const int m = 2 * n;
    const int o = (5 + BL_LANE_NW_MAX) * n;
    double nbad[L];
    for (int q = 0; q < L; q++) nbad[q] = 0.0;
    for (int j = 0; j < steps; j++) {
        for (int q = 0; q < L; q++) {
            double rx = 0.0, ry = 0.0, p0 = 0.0, p1 = 0.0, hy = 0.0, fin = 0.0;
#pragma GCC unroll 16
            for (int kk = 0; kk < n; kk++) {
                double sk = Rs[(j * n + kk) * L + q];
                double ck = Rc[(j * n + kk) * L + q];
                double d = Rx[(j * m + n + kk) * L + q];
                double a = Ra[(j * n + kk) * L + q];
                double d2 = d * d;
                rx += M[kk * L + q] * (ck * a - sk * d2);
                ry += M[(n + kk) * L + q] * (-sk * a - ck * d2);
                double s1 = Rs[((j + 1) * n + kk) * L + q];
                double c1 = Rc[((j + 1) * n + kk) * L + q];
                p0 += M[(2 * n + kk) * L + q] * s1;
                p1 += M[(3 * n + kk) * L + q] * c1;
                hy += M[(4 * n + kk) * L + q] * c1;
            }
#pragma GCC unroll 16
            for (int kk = 0; kk < m; kk++) {
                double v = Rx[((j + 1) * m + kk) * L + q];
                fin += v - v; /* NaN unless finite */
            }
            double fy = M[(o + BL_LANE_S_FY) * L + q];
            double hgt = M[(o + BL_LANE_S_HGT) * L + q];
            double deep = INFINITY;
#pragma GCC unroll 8
            for (int p = 0; p < nw; p++) {
                double py = 0.0;
#pragma GCC unroll 16
                for (int kk = 0; kk < n; kk++) py += M[(5 * n + p * n + kk) * L + q] * Rc[((j + 1) * n + kk) * L + q];
                deep = py_min(deep, fy + py - hgt);
            }
            double r1 = ry + M[(o + BL_LANE_S_MG) * L + q];
            double mu = M[(o + BL_LANE_S_MU) * L + q];
            double cone = py_min(rx + mu * r1, -rx + mu * r1);
            double g = fy + p1 - hgt;
            double hip = fy + hy - hgt;
            int armed = M[(o + BL_LANE_S_ARMED) * L + q] > 0.0;
            int away = p0 * M[(o + BL_LANE_S_DIR) * L + q] < M[(o + BL_LANE_S_ARMD) * L + q] - BL_LANE_SLACK;
            int foot = (armed & (g > BL_LANE_SLACK)) | ((!armed) & away & (g > -1e-9 + BL_LANE_SLACK));
            foot = foot | (M[(o + BL_LANE_S_GUARD) * L + q] == 0.0);
            int ok = (Rok[j * L + q] == 1.0) & (fin == 0.0) & (r1 > BL_LANE_SLACK) & ((mu < 0.0) | (cone > BL_LANE_SLACK));
            ok = ok & (deep > -1e-9 + BL_LANE_SLACK) & (hip > M[(o + BL_LANE_S_HIPMIN) * L + q] + BL_LANE_SLACK) & foot;
            nbad[q] += ok ? 0.0 : 1.0;
        }
    }
    for (int q = 0; q < L; q++) bad[q] = nbad[q];
}

/* _lanes_loop._screen: copies with the size and the catalogue's watched-point counts as constants. */
LN_INLINE void screen(const double *restrict M, const double *restrict Rx, const double *restrict Ra,
                      const double *restrict Rs, const double *restrict Rc, const double *restrict Rok, int steps,
                      int n, int nw, double *restrict bad) {
    if (nw == 4)
        screen_lanes(M, Rx, Ra, Rs, Rc, Rok, steps, n, 4, bad);
    else if (nw == 2)
        screen_lanes(M, Rx, Ra, Rs, Rc, Rok, steps, n, 2, bad);
    else
        screen_lanes(M, Rx, Ra, Rs, Rc, Rok, steps, n, nw, bad);
}

int bl_lanes_screen(const double *M, const double *Rx, const double *Ra, const double *Rs, const double *Rc,
                    const double *Rok, int steps, int n, int nw, double *bad) {
    if (n == 5)
        screen(M, Rx, Ra, Rs, Rc, Rok, steps, 5, nw, bad);
    else if (n == 3)
        screen(M, Rx, Ra, Rs, Rc, Rok, steps, 3, nw, bad);
    else
        return BL_LANES_NO_SIZE;
    return BL_LANES_OK;
}

/* _core._next_sample_time */
static inline double next_sample_time(const double *O, const double *X) {
    double t_next = (X[BL_X_GRID] + 1.0) * O[BL_O_DT];
    if (t_next > O[BL_O_TEND]) t_next = O[BL_O_TEND];
    return t_next;
}

/* _lanes_loop._load_screen: lane q of the screen's buffer; the robot's watched-point count. */
static int load_screen(double *restrict M, int q, const double *P, const double *T, const double *X,
                       const double *O, int n, int fresh) {
    const int o = (5 + BL_LANE_NW_MAX) * n;
    int touchdown = (int)O[BL_O_EXCHANGE] == BL_EX_TOUCHDOWN;
    int ow = bl_watched_offset(P);
    int nw = (int)P[ow];
    if (fresh) {
        bl_offsets f = bl_off(n);
        for (int j = 0; j < n; j++) {
            double sx = P[f.sx + j];
            double sy = P[f.sy + j];
            M[j * L + q] = P[f.mu + j] * sx;
            M[(n + j) * L + q] = P[f.mu + j] * sy;
            M[(2 * n + j) * L + q] = P[f.foot + j] * sx;
            M[(3 * n + j) * L + q] = P[f.foot + j] * sy;
            M[(4 * n + j) * L + q] = P[f.hip + j] * sy;
        }
        int kmax = nw < BL_LANE_NW_MAX ? nw : BL_LANE_NW_MAX;
        for (int kk = 0; kk < kmax; kk++)
            for (int j = 0; j < n; j++) M[(5 * n + kk * n + j) * L + q] = P[ow + 1 + kk * n + j] * P[f.sy + j];
        M[(o + BL_LANE_S_MG) * L + q] = P[2] * P[1];
        M[(o + BL_LANE_S_HGT) * L + q] = T[1];
        M[(o + BL_LANE_S_MU) * L + q] = O[BL_O_MU];
        M[(o + BL_LANE_S_HIPMIN) * L + q] = O[BL_O_HIPMIN];
        M[(o + BL_LANE_S_ARMD) * L + q] = O[BL_O_ARMD];
        M[(o + BL_LANE_S_DIR) * L + q] = O[BL_O_DIRECTION];
        M[(o + BL_LANE_S_GUARD) * L + q] = touchdown ? 1.0 : 0.0;
    }
    M[(o + BL_LANE_S_FY) * L + q] = X[BL_X_FY];
    M[(o + BL_LANE_S_ARMED) * L + q] = X[BL_X_ARMED] > 0.0 ? 1.0 : 0.0;
    int applies = (int)T[0] == BL_FLAT && nw <= BL_LANE_NW_MAX && X[BL_LANE_X_NO_SCREEN] == 0.0;
    for (int slot = BL_X_ACT_SLIP; slot <= BL_X_ACT_SCUFF; slot++) applies = applies && X[slot] == -1.0;
    if (touchdown)
        applies = applies && next_sample_time(O, X) - X[BL_X_TSTEP] <= O[BL_O_MAXSTEP] - BL_LANE_SLACK;
    M[(o + BL_LANE_S_APPLIES) * L + q] = applies ? 1.0 : 0.0;
    return nw;
}

/* ==== one robot's views of the batch's arrays (_lanes_loop._robot) ========================== */

typedef struct {
    const double *Ps, *T, *RL, *O, *LIM, *cp, *nm, *nt, *ext;
    double *X, *Lg, *Ev, *Im, *cs, *rp, *meas, *scratch;
    int ps_cols, lg_cols, lg_rows, ev_cols, ev_rows, im_cols, im_rows, n_cp, n_cs, nm_cols, nm_rows, nt_cols;
    int kind;
} robot_t;

typedef struct {
    const double *Ps, *T, *RL, *O, *LIM, *cp, *nm, *nt, *ext;
    double *X, *Lg, *Ev, *Im, *cs, *rp, *meas, *scratch;
    const int64_t *t_off, *lg_off, *ev_off, *im_off, *kinds, *cp_off, *cs_off, *rp_off, *nm_off, *nt_off;
    int ps_cols, o_cols, lim_cols, x_cols, lg_cols, ev_cols, im_cols, nm_cols, nt_cols, ext_cols, meas_cols,
        scratch_cols;
} batch_t;

static void robot(const batch_t *b, int64_t i, robot_t *r) {
    r->Ps = b->Ps + i * 2 * b->ps_cols;
    r->ps_cols = b->ps_cols;
    r->T = b->T + b->t_off[i];
    r->RL = b->RL;
    r->O = b->O + i * b->o_cols;
    r->LIM = b->LIM + i * b->lim_cols;
    r->X = b->X + i * b->x_cols;
    r->Lg = b->Lg + b->lg_off[i] * b->lg_cols;
    r->lg_cols = b->lg_cols;
    r->lg_rows = (int)(b->lg_off[i + 1] - b->lg_off[i]);
    r->Ev = b->Ev + b->ev_off[i] * b->ev_cols;
    r->ev_cols = b->ev_cols;
    r->ev_rows = (int)(b->ev_off[i + 1] - b->ev_off[i]);
    r->Im = b->Im + b->im_off[i] * b->im_cols;
    r->im_cols = b->im_cols;
    r->im_rows = (int)(b->im_off[i + 1] - b->im_off[i]);
    r->cp = b->cp + b->cp_off[i];
    r->n_cp = (int)(b->cp_off[i + 1] - b->cp_off[i]);
    r->cs = b->cs + b->cs_off[i];
    r->n_cs = (int)(b->cs_off[i + 1] - b->cs_off[i]);
    r->rp = b->rp + b->rp_off[i];
    r->nm = b->nm + b->nm_off[i] * b->nm_cols;
    r->nm_cols = b->nm_cols;
    r->nm_rows = (int)(b->nm_off[i + 1] - b->nm_off[i]);
    r->nt = b->nt + b->nt_off[i] * b->nt_cols;
    r->nt_cols = b->nt_cols;
    r->ext = b->ext + i * b->ext_cols;
    r->meas = b->meas + i * b->meas_cols;
    r->scratch = b->scratch + i * b->scratch_cols;
    r->kind = (int)b->kinds[i];
}

/* A member's sample: its torques, reference and error (kept from the sample's start to its
 * end) and its logged reaction; the group's scratch for the law and the log's dynamics. */
typedef struct {
    double tau[NMAX], qd[NMAX], dqd[NMAX], e[NMAX], rr[2];
} sample_t;

typedef struct {
    double wk[2 * NMAX + 6 * NMAX + NMAX * NMAX];
    double s[NMAX], c[NMAX], D[NMAX * NMAX], acc[NMAX];
} scratch_t;

static int all_finite(const double *x, int m) {
    for (int i = 0; i < m; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* _core._begin_sample: measure, control, limit, log (Tzafestas et al. 1996, section 4.2): the
 * scalar loop's own (core.c's begin_sample, which bl_drive runs: written once). */
static int begin_sample(robot_t *r, int n, int n_in, sample_t *sm, scratch_t *w) {
    return bl_lane_begin_sample(r->Ps, r->ps_cols, r->T, r->O, r->LIM, r->X, r->Lg, r->lg_cols, r->lg_rows, r->Ev,
                                r->ev_cols, r->ev_rows, r->im_rows, r->kind, r->cp, r->n_cp, r->cs, r->n_cs, r->rp,
                                r->nm, r->nm_cols, r->nm_rows, r->nt, r->nt_cols, r->ext, r->meas, w->wk, sm->tau,
                                sm->qd, sm->dqd, sm->e, sm->rr, w->s, w->c, w->D, w->acc, n, n_in);
}

/* _core._end_sample: the log row's reaction, the grid, the law told of an impact, the final row
 * (core.c's end_sample, bl_drive's own). */
static int end_sample(int code, robot_t *r, int n, int n_in, int row, int stance, sample_t *sm, scratch_t *w) {
    return bl_lane_end_sample(code, r->Ps, r->ps_cols, r->O, r->X, r->Lg, r->lg_cols, r->lg_rows, row, stance,
                              r->kind, r->cp, r->cs, r->n_cs, sm->rr, sm->tau, sm->qd, sm->dqd, sm->e, w->s, w->c,
                              w->D, w->acc, n, n_in);
}

/* ==== the replay and the quiet path (_lanes_loop._replay, _quiet) ========================== */

/* _lanes_loop._gather: out[:count] = lane q of record R's block st (width rows of LANES). */
static inline void gather(const double *R, int st, int width, int q, double *out, int count) {
    const double *base = R + (ptrdiff_t)st * width * L + q;
    for (int i = 0; i < count; i++) out[i] = base[i * L];
}

/* _lanes_loop._replay: the robot in lane q, its recorded substeps through the scalar loop's
 * monitors; hands over to the scalar advance at the first substep that is not routine.
 * (The contact monitor is the scalar advance's, against the local ground normal: on the flat
 * ground the screen covers the two are the same numbers.) */
LN_INLINE int replay(int q, robot_t *r, const double *P, sample_t *sm, double t_next, int n, const double *Rx,
                     const double *Ra, const double *Rs, const double *Rc, const double *Rok, int steps, double h) {
    double s0[NMAX], c0[NMAX], s1[NMAX], c1[NMAX], acc[NMAX], xnew[2 * NMAX], pos[2], vel[2];
    double *X = r->X;
    const double *O = r->O, *T = r->T;
    double *x = X + BL_X_STATE;
    const int m = 2 * n;
    int touchdown = (int)O[BL_O_EXCHANGE] == BL_EX_TOUCHDOWN;
    double t0 = X[BL_X_T];
    int g_known = 0;
    double g_x = 0.0;
    gather(Rs, 0, n, q, s0, n);
    gather(Rc, 0, n, q, c0, n);
    for (int j = 0; j < steps; j++) {
        double tj = t0 + j * h;
        gather(Rx, j + 1, m, q, xnew, m);
        gather(Rs, j + 1, n, q, s1, n);
        gather(Rc, j + 1, n, q, c1, n);
        int routine = Rok[j * L + q] == 1.0 && all_finite(xnew, m);
        int armed = touchdown && X[BL_X_ARMED] > 0.0;
        double g1 = 0.0;
        if (routine && armed) {
            double g0 = g_known ? g_x : bl_lane_guard(P, T, X, x, n, pos, vel, s0, c0);
            g1 = bl_lane_guard(P, T, X, xnew, n, pos, vel, s1, c1);
            routine = !(g0 > 0.0 && g1 <= 0.0);
        }
        X[BL_X_T] = tj;
        if (!routine) {
            /* From this substep's start on, the scalar loop; its first substep's reaction
             * would overwrite the sample's (logged) one: keep it. */
            double r0 = sm->rr[0], r1 = sm->rr[1];
            int code = bl_lane_advance(r->Ps, r->ps_cols, T, r->RL, O, X, r->Ev, r->ev_cols, r->ev_rows, r->Im,
                                       r->im_cols, r->im_rows, sm->tau, t_next, n, r->scratch, sm->rr);
            if (j > 0) {
                sm->rr[0] = r0;
                sm->rr[1] = r1;
            }
            return code;
        }
        gather(Ra, j, n, q, acc, n);
        bl_lane_monitor_contact(P, T, O, X, r->Ev, r->ev_cols, r->ev_rows, x, acc, n, s0, c0, vel);
        if (j == 0) {
            sm->rr[0] = vel[0];
            sm->rr[1] = vel[1];
        }
        if (X[BL_X_STATUS] != BL_RUNNING) return BL_TERMINATED;
        for (int i = 0; i < m; i++) x[i] = xnew[i];
        for (int i = 0; i < n; i++) {
            s0[i] = s1[i];
            c0[i] = c1[i];
        }
        g_known = armed;
        g_x = g1;
        X[BL_X_T] = j == steps - 1 ? t_next : t0 + (j + 1) * h;
        bl_lane_monitor_state(P, T, O, X, r->Ev, r->ev_cols, r->ev_rows, x, n, s0, c0, pos, vel);
        if (X[BL_X_STATUS] != BL_RUNNING) return BL_TERMINATED;
    }
    return BL_REACHED;
}

/* _lanes_loop._quiet: the replay's outcome for a lane the screen passed (REACHED), or -1 if
 * the torso leaves its bound at some substep (replay instead). */
LN_INLINE int quiet(int q, const double *P, const double *O, double *X, sample_t *sm, const double *Rx,
                    const double *Ra, const double *Rs, const double *Rc, double t_next, int n, int steps) {
    double s0[NMAX], c0[NMAX], acc[NMAX];
    const int m = 2 * n;
    int torso = (int)O[BL_O_TORSO];
    for (int j = 1; j <= steps; j++)
        if (fabs(Rx[(j * m + torso) * L + q]) > O[BL_O_TORSOMAX]) return -1;
    double *x = X + BL_X_STATE;
    gather(Rs, 0, n, q, s0, n);
    gather(Rc, 0, n, q, c0, n);
    gather(Ra, 0, n, q, acc, n);
    bl_ground_reaction(P, s0, c0, x + n, acc, sm->rr, n);
    gather(Rx, steps, m, q, x, m);
    X[BL_X_T] = t_next;
    return BL_REACHED;
}

/* ==== the group loop (_lanes_loop._drive_group) ============================================ */

/* _lanes_loop._load_lane: lane q of the lane buffer (its parameter rows only if fresh). */
LN_INLINE void load_lane(double *restrict B, double *restrict Xl, int q, const double *P, const double *x,
                         const double *tau, int n, int k, int fresh) {
    const int *prow = n == 5 ? BL_LANE_PROW_5_4 : BL_LANE_PROW_3_3;
    const int npar = ROW(NPAR, n, k), otau = ROW(TAU, n, k);
    if (fresh)
        for (int row = 0; row < npar; row++) B[row * L + q] = P[prow[row]];
    for (int i = 0; i < 2 * n; i++) Xl[i * L + q] = x[i];
    for (int j = 0; j < k; j++) B[(otau + j) * L + q] = tau[j];
}

/* _lanes_loop._copy_lane: lane dst := lane src (an unused lane runs a copy, discarded). */
LN_INLINE void copy_lane(double *restrict B, double *restrict Xl, int src, int dst, int rows, int m) {
    for (int row = 0; row < rows; row++) B[row * L + dst] = B[row * L + src];
    for (int i = 0; i < m; i++) Xl[i * L + dst] = Xl[i * L + src];
}

LN_INLINE int drive_group_n(const batch_t *b, const int64_t *members, int count, int64_t *codes, int steps, int n,
                            int n_in) {
    const int m = 2 * n;
    const int nrows = ROW(ROWS, n, n_in);
    double B[BL_LANE_ROWS_5_4 * L], Xl[2 * NMAX * L], bad[L];
    int lane_of[L], rows[L], stances[L], held[L];
    sample_t sm[L];
    scratch_t w;
    const int mrows = (5 + BL_LANE_NW_MAX) * n + BL_LANE_S_SIZE;
    /* The record (lanes.record_buffers) and the screen's buffer: sized by steps, on the heap. */
    size_t rec = (size_t)(steps + 1) * m * L + (size_t)steps * n * L + 2 * (size_t)(steps + 1) * n * L +
                 (size_t)steps * L + (size_t)mrows * L;
    double *heap = calloc(rec, sizeof(double));
    if (heap == NULL) return BL_LANES_NO_MEMORY;
    double *Rx = heap, *Ra = Rx + (size_t)(steps + 1) * m * L, *Rs = Ra + (size_t)steps * n * L;
    double *Rc = Rs + (size_t)(steps + 1) * n * L, *Rok = Rc + (size_t)(steps + 1) * n * L;
    double *M = Rok + (size_t)steps * L;
    for (int row = 0; row < nrows * L; row++) B[row] = 0.0;
    for (int i = 0; i < m * L; i++) Xl[i] = 0.0;
    robot_t rb;
    double h = b->O[members[0] * b->o_cols + BL_O_H];
    for (int r = 0; r < count; r++) codes[members[r]] = -1;
    for (int q = 0; q < L; q++) held[q] = -1;
    for (;;) {
        int used = 0;
        int nw = 0;
        for (int r = 0; r < count; r++) {
            int64_t i = members[r];
            if (codes[i] != -1) continue;
            robot(b, i, &rb);
            double *Xi = rb.X;
            int code = begin_sample(&rb, n, n_in, &sm[r], &w);
            if (code != BL_GO) {
                codes[i] = code;
                continue;
            }
            int row = (int)Xi[BL_X_NLOG] - 1;
            int stance = (int)Xi[BL_X_STANCE];
            double t_next = next_sample_time(rb.O, Xi);
            int full = fabs((t_next - Xi[BL_X_T]) - steps * h) <= 1e-12 && (int)rb.O[BL_O_EXCHANGE] != BL_EX_TIMED;
            if (full) {
                const double *P = rb.Ps + (ptrdiff_t)stance * rb.ps_cols;
                int fresh = held[used] != 2 * r + stance;
                held[used] = 2 * r + stance;
                load_lane(B, Xl, used, P, Xi + BL_X_STATE, sm[r].tau, n, n_in, fresh);
                int nwr = load_screen(M, used, P, rb.T, Xi, rb.O, n, fresh);
                nw = py_max(nw, nwr < BL_LANE_NW_MAX ? nwr : BL_LANE_NW_MAX);
                lane_of[used] = r;
                rows[used] = row;
                stances[used] = stance;
                used += 1;
                continue;
            }
            code = bl_lane_advance(rb.Ps, rb.ps_cols, rb.T, rb.RL, rb.O, Xi, rb.Ev, rb.ev_cols, rb.ev_rows, rb.Im,
                                   rb.im_cols, rb.im_rows, sm[r].tau, t_next, n, rb.scratch, sm[r].rr);
            if (end_sample(code, &rb, n, n_in, row, stance, &sm[r], &w) == BL_DONE) codes[i] = BL_DONE;
        }
        if (used == 0) {
            int done = 1;
            for (int r = 0; r < count; r++)
                if (codes[members[r]] == -1) done = 0;
            if (done) break;
            continue;
        }
        for (int q = used; q < L; q++) {
            copy_lane(B, Xl, 0, q, nrows, m);
            held[q] = -1;
        }
        record_sized(B, Xl, h, steps, Rx, Ra, Rs, Rc, Rok, n, n_in);
        screen(M, Rx, Ra, Rs, Rc, Rok, steps, n, nw, bad);
        const int o_applies = ((5 + BL_LANE_NW_MAX) * n + BL_LANE_S_APPLIES) * L;
        for (int q = 0; q < used; q++) {
            int r = lane_of[q];
            int64_t i = members[r];
            robot(b, i, &rb);
            double *Xi = rb.X;
            int stance = stances[q];
            const double *P = rb.Ps + (ptrdiff_t)stance * rb.ps_cols;
            double t_next = next_sample_time(rb.O, Xi);
            int code = -1;
            if (bad[q] == 0.0 && M[o_applies + q] == 1.0)
                code = quiet(q, P, rb.O, Xi, &sm[r], Rx, Ra, Rs, Rc, t_next, n, steps);
            if (code == -1) code = replay(q, &rb, P, &sm[r], t_next, n, Rx, Ra, Rs, Rc, Rok, steps, h);
            if (end_sample(code, &rb, n, n_in, rows[q], stance, &sm[r], &w) == BL_DONE) codes[i] = BL_DONE;
        }
    }
    free(heap);
    return BL_LANES_OK;
}

int bl_lanes_drive_group(const int64_t *members, int count, const double *Ps, int ps_cols, const double *T,
                         const int64_t *t_off, const double *RL, const double *O, int o_cols, const double *LIM,
                         int lim_cols, double *X, int x_cols, double *Lg, const int64_t *lg_off, int lg_cols,
                         double *Ev, const int64_t *ev_off, int ev_cols, double *Im, const int64_t *im_off,
                         int im_cols, const int64_t *kinds, const double *cp, const int64_t *cp_off, double *cs,
                         const int64_t *cs_off, double *rp, const int64_t *rp_off, const double *nm,
                         const int64_t *nm_off, int nm_cols, const double *nt, const int64_t *nt_off, int nt_cols,
                         const double *ext, int ext_cols, double *meas, int meas_cols, double *scratch,
                         int scratch_cols, int64_t *codes, int steps) {
    if (count <= 0) return BL_LANES_OK;
    int n = (int)Ps[0], n_in = (int)Ps[3];
    if (scratch_cols < bl_scratch_size(n, n_in)) return BL_LANES_BAD_SCRATCH; /* refuse rather than overrun */
    batch_t b = {
        .Ps = Ps, .T = T, .RL = RL, .O = O, .LIM = LIM, .cp = cp, .nm = nm, .nt = nt, .ext = ext, .X = X,
        .Lg = Lg, .Ev = Ev, .Im = Im, .cs = cs, .rp = rp, .meas = meas, .scratch = scratch, .t_off = t_off,
        .lg_off = lg_off, .ev_off = ev_off, .im_off = im_off, .kinds = kinds, .cp_off = cp_off, .cs_off = cs_off,
        .rp_off = rp_off, .nm_off = nm_off, .nt_off = nt_off, .ps_cols = ps_cols, .o_cols = o_cols,
        .lim_cols = lim_cols, .x_cols = x_cols, .lg_cols = lg_cols, .ev_cols = ev_cols, .im_cols = im_cols,
        .nm_cols = nm_cols, .nt_cols = nt_cols, .ext_cols = ext_cols, .meas_cols = meas_cols,
        .scratch_cols = scratch_cols,
    };
    if (n == 5 && n_in == 4) return drive_group_n(&b, members, count, codes, steps, 5, 4);
    if (n == 3 && n_in == 3) return drive_group_n(&b, members, count, codes, steps, 3, 3);
    return BL_LANES_NO_SIZE;
}
