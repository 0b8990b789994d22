/* The built-in control laws: a line-by-line port of control/_laws.py (numba).
 *
 * The simulator calls bl_control_law every sample and bl_control_on_impact after every
 * support exchange. A controller's Python class packs its parameters into cp and its
 * internal state into cs (layouts: the docstrings of _laws.py, repeated per function below);
 * the laws allocate nothing: scratch is the caller's wk. Same arithmetic as the numba code,
 * in the same order.
 */
#include "laws.h"

#include <math.h>
#include <stddef.h>

#include "kernels.h"
#include "kernels_blocks.h"
#include "reference.h"

/* Python's (and numba's) max(a, b) of two floats: b only if b > a. */
static inline double py_max(double a, double b) { return b > a ? b : a; }

/* e = z - z_d, de = dz - dz_d of the tracked outputs z = R_out theta (q when R_out = R). */
HOT void output_errors_(const double *cp, int oRo, const double *th, const double *dth, int n, int n_in,
                      const double *qd, const double *dqd, double *e, double *de) {
    for (int j = 0; j < n_in; j++) {
        int idx = (int)cp[1 + j];
        double z = 0.0, dz = 0.0;
        for (int k = 0; k < n; k++) {
            z += cp[oRo + idx * n + k] * th[k];
            dz += cp[oRo + idx * n + k] * dth[k];
        }
        e[j] = z - qd[j];
        de[j] = dz - dqd[j];
    }
}

/* The step-start blend: out = (h0, h0', h0'', h1, h1', h1'') at t in [0, T_b], quintics with
 * h0(0) = 1, h1'(0) = 1, and both with two derivatives vanishing at t = T_b. */
HOT void blend_weights_(double t, double tb, double *out) {
    double x = t / tb;
    double x2 = x * x;
    double x3 = x2 * x;
    out[0] = 1.0 - 10.0 * x3 + 15.0 * x3 * x - 6.0 * x3 * x2;
    out[1] = (-30.0 * x2 + 60.0 * x3 - 30.0 * x3 * x) / tb;
    out[2] = (-60.0 * x + 180.0 * x2 - 120.0 * x3) / (tb * tb);
    out[3] = tb * (x - 6.0 * x3 + 8.0 * x3 * x - 3.0 * x3 * x2);
    out[4] = 1.0 - 18.0 * x2 + 32.0 * x3 - 15.0 * x3 * x;
    out[5] = (-36.0 * x + 96.0 * x2 - 60.0 * x3) / tb;
}

/* Torques for the output accelerations qdd with the estimated D, b (Tzafestas et al. 1996,
 * eq. (60a)-(60b)).
 *
 * With an unactuated ground joint (n_in < n), qdd[0], the free output, is chosen so that
 * T_q0 = S_0^T (D theta_ddot + b) = 0 (eq. (60a)), and logged in cs[0]; then
 * T = D S_out qdd + b and tau = S_act^T T. acc and T: scratch of n floats.
 */
HOT void output_torques_(const double *cp, int oS, int oSo, int n, int n_in, const double *D, int d_cols,
                       const double *b, double *qdd, double *acc, double *T, double *cs, double *tau) {
    if (n_in < n) {
        /* theta_ddot = So0 zdd0 + So_rest u;  S0^T (D theta_ddot + b) = 0. */
        for (int i = 0; i < n; i++) {
            double v = 0.0;
            for (int j = 1; j < n; j++) v += cp[oSo + i * n + j] * qdd[j];
            acc[i] = v;
        }
        double num = 0.0, den = 0.0;
        for (int i = 0; i < n; i++) {
            double w = b[i];
            double w0 = 0.0;
            for (int k = 0; k < n; k++) {
                w += D[i * d_cols + k] * acc[k];
                w0 += D[i * d_cols + k] * cp[oSo + k * n];
            }
            num += cp[oS + i * n] * w;
            den += cp[oS + i * n] * w0;
        }
        qdd[0] = -num / den;
        cs[0] = qdd[0];
    }
    for (int i = 0; i < n; i++) {
        double v = 0.0;
        for (int j = 0; j < n; j++) v += cp[oSo + i * n + j] * qdd[j];
        acc[i] = v;
    }
    for (int i = 0; i < n; i++) {
        double v = b[i];
        for (int k = 0; k < n; k++) v += D[i * d_cols + k] * acc[k];
        T[i] = v;
    }
    /* T_q = S^T T in the joint coordinates; the actuated joints' entries are the torques. */
    for (int j = 0; j < n_in; j++) {
        int idx = (int)cp[1 + j];
        double v = 0.0;
        for (int i = 0; i < n; i++) v += cp[oS + i * n + idx] * T[i];
        tau[j] = v;
    }
}

/* Reference of the tracked joints and the errors e = q - q_d, de = dq - dq_d; cp[1 : 1 + n_in]
 * holds the indices (into q) of the tracked joints. */
void bl_tracking_errors(const double *cp, const double *rp, const double *meas, int n, double *qd, double *dqd,
                        double *ddqd, double *e, double *de) {
    int n_in = (int)cp[0];
    bl_reference_eval_at(rp, meas[BL_M_TSTEP], (int)meas[BL_M_STEP], meas[BL_M_FOOTX], qd, dqd, ddqd);
    int q0 = BL_M_THETA + 2 * n;
    for (int j = 0; j < n_in; j++) {
        int idx = (int)cp[1 + j];
        e[j] = meas[q0 + idx] - qd[j];
        de[j] = meas[q0 + n + idx] - dqd[j];
    }
}

/* tau for one sample; also writes the reference q_d, dq_d and the error e.
 *
 * cp: [n_in, joint indices (n_in), Kp (n_in), Kd (n_in), ...kind-specific]. wk: caller-owned
 * scratch of at least bl_workspace_size(n, n_in) floats. EXTERNAL (and any unknown kind)
 * leaves tau to the caller, as the numba dispatch does.
 */
void bl_control_law(int kind, const double *cp, int n_cp, double *cs, const double *rp, const double *meas, int n,
                    double *tau, double *qd, double *dqd, double *e, double *wk) {
    bl_control_law_trig(kind, cp, n_cp, cs, rp, meas, n, tau, qd, dqd, e, wk, NULL, NULL);
}

/* bl_control_law with the sines and cosines of the measured angles given (s, c; NULL: the law
 * computes them): the loop's own when the measurement is the state, bit for bit (D41). */
void bl_control_law_trig(int kind, const double *cp, int n_cp, double *cs, const double *rp, const double *meas,
                         int n, double *tau, double *qd, double *dqd, double *e, double *wk, const double *s,
                         const double *c) {
    int n_in = (int)cp[0];
    if (kind == BL_PASSIVE) {
        for (int j = 0; j < n_in; j++) {
            tau[j] = 0.0;
            qd[j] = 0.0;
            dqd[j] = 0.0;
            e[j] = 0.0;
        }
        return;
    }
    double *ddqd = wk;
    double *de = wk + n_in;
    bl_tracking_errors(cp, rp, meas, n, qd, dqd, ddqd, e, de);
    if (kind == BL_PD) {
        bl_joint_pd(cp, n_cp, meas, n, qd, dqd, e, de, tau);
        return;
    }
    if (kind == BL_COMPUTED_TORQUE)
        bl_computed_torque_trig(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk + 2 * n_in, s, c);
    else if (kind == BL_SLIDING_MODE)
        bl_sliding_mode(cp, n_cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk + 2 * n_in);
}

/* Local decoupled PD (Tzafestas et al. 1996, §4.2): tau_j = -(K_P,j e_j + K_D,j de_j) / g_j.
 *
 * Without outputs (n_cp == 1 + 3 n_in), e = q - q_d and g = 1. With tracked outputs z =
 * R_out theta (cp after the gains: per actuated joint its row of R_out, then g_j = dz_j/dq_j
 * at fixed other joints), e is the output's error and the torque acts on e_z / g_j.
 */
void bl_joint_pd(const double *cp, int n_cp, const double *meas, int n, const double *qd, const double *dqd,
                 double *e, double *de, double *tau) {
    int n_in = (int)cp[0];
    int kp = 1 + n_in;
    int kd = kp + n_in;
    int base = kd + n_in;
    int outputs = n_cp > base;
    if (outputs) {
        int th = BL_M_THETA;
        for (int j = 0; j < n_in; j++) {
            int row = base + j * (n + 1);
            double z = 0.0, dz = 0.0;
            for (int k = 0; k < n; k++) {
                z += cp[row + k] * meas[th + k];
                dz += cp[row + k] * meas[th + n + k];
            }
            e[j] = z - qd[j];
            de[j] = dz - dqd[j];
        }
    }
    for (int j = 0; j < n_in; j++) {
        double g = outputs ? cp[base + j * (n + 1) + n] : 1.0;
        tau[j] = -(cp[kp + j] * e[j] + cp[kd + j] * de[j]) / g;
    }
}

/* Computed torque with the estimated model (Tzafestas et al. 1996, eq. (22), (24), (60a)-(60b)).
 *
 * Outputs z = R_out theta for the actuated joints' rows; u_j = ddz_d - K_D de - K_P e
 * (eq. (60b)); with an unactuated ground joint the free output's acceleration makes
 * T_q0 = 0 (eq. (60a)); T = D_hat theta_ddot + h_hat + G_hat, tau = S_act^T T. With T_b > 0
 * the errors at a step's first sample are faded out by the quintic blend (no torque spike at
 * the exchange).
 * cp after the gains: [size, S (n*n), S_out (n*n), R_out (n*n), T_b, P_hat 0, P_hat 1].
 * cs: [commanded acceleration of the free output, step of the captured errors, e0, de0].
 * wk: 6 n + n*n floats.
 */
HOT void computed_torque_(const double *cp, double *cs, const double *meas, int n, int n_in, const double *qd,
                          const double *dqd, const double *ddqd, double *e, double *de, double *tau, double *wk,
                          const double *s_th, const double *c_th) {
    int kp = 1 + n_in;
    int kd = kp + n_in;
    int base = kd + n_in;
    int size = (int)cp[base];
    int oS = base + 1;
    int oSo = oS + n * n;
    int oRo = oSo + n * n;
    int oTb = oRo + n * n;
    int oP = oTb + 1;
    int stance = (int)meas[BL_M_STANCE];
    const double *P = cp + oP + stance * size;
    const double *th = meas + BL_M_THETA;
    const double *dth = meas + BL_M_THETA + n;
    double *s = wk;
    double *c = wk + n;
    double *b = wk + 2 * n;
    double *qdd = wk + 3 * n;
    double *acc = wk + 4 * n;
    double *T = wk + 5 * n;
    double *D = wk + 6 * n; /* n x n */
    output_errors_(cp, oRo, th, dth, n, n_in, qd, dqd, e, de);
    if (s_th) { /* the loop's sines and cosines of these very angles (bl_control_law_trig) */
        for (int i = 0; i < n; i++) {
            s[i] = s_th[i];
            c[i] = c_th[i];
        }
    } else {
        trig_(th, s, c, n);
    }
    mass_lower_(P, s, c, D, n, n);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < i; j++) D[j * n + i] = D[i * n + j];
    if (n <= LOCAL_MAX) { /* the constant-size copy: the links' factors once (same numbers, D52) */
        bias_rows_local_(P, s, c, dth, 0, b, n);
    } else {
        for (int i = 0; i < n; i++) b[i] = bias_row_(P, s, c, dth, 0, n, i);
    }
    double tb = cp[oTb];
    double t = meas[BL_M_TSTEP];
    if (tb > 0.0 && cs[1] != meas[BL_M_STEP]) {
        cs[1] = meas[BL_M_STEP];
        for (int j = 0; j < n_in; j++) {
            cs[2 + j] = e[j];
            cs[2 + n_in + j] = de[j];
        }
    }
    int blend = tb > 0.0 && t < tb;
    double h[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}; /* h0, h0d, h0dd, h1, h1d, h1dd */
    if (blend) blend_weights_(t, tb, h);
    /* Desired output accelerations (eq. (60b)); the free output (index 0) filled in below. */
    for (int i = 0; i < n; i++) qdd[i] = 0.0;
    for (int j = 0; j < n_in; j++) {
        double ej = e[j], dej = de[j], ddj = ddqd[j];
        if (blend) {
            double e0 = cs[2 + j], de0 = cs[2 + n_in + j];
            ej -= e0 * h[0] + de0 * h[3];
            dej -= e0 * h[1] + de0 * h[4];
            ddj += e0 * h[2] + de0 * h[5];
        }
        qdd[(int)cp[1 + j]] = ddj - cp[kd + j] * dej - cp[kp + j] * ej;
    }
    output_torques_(cp, oS, oSo, n, n_in, D, n, b, qdd, acc, T, cs, tau);
}

/* _laws.computed_torque: computed_torque_ with constant sizes for the catalogue's 5-link models,
 * as numba's copy (the compiler unrolls the loops over the links). */
void bl_computed_torque_trig(const double *cp, double *cs, const double *meas, int n, const double *qd,
                             const double *dqd, const double *ddqd, double *e, double *de, double *tau, double *wk,
                             const double *s, const double *c) {
    if (n == 5 && (int)cp[0] == 4)
        computed_torque_(cp, cs, meas, 5, 4, qd, dqd, ddqd, e, de, tau, wk, s, c);
    else
        computed_torque_(cp, cs, meas, n, (int)cp[0], qd, dqd, ddqd, e, de, tau, wk, s, c);
}

void bl_computed_torque(const double *cp, double *cs, const double *meas, int n, const double *qd,
                        const double *dqd, const double *ddqd, double *e, double *de, double *tau, double *wk) {
    bl_computed_torque_trig(cp, cs, meas, n, qd, dqd, ddqd, e, de, tau, wk, NULL, NULL);
}

/* Told of every support exchange; the built-in laws keep no state across it. */
void bl_control_on_impact(int kind, const double *cp, double *cs) {
    (void)kind;
    (void)cp;
    (void)cs;
}

/* ---- sliding mode (Tzafestas et al. 1996, §3.2-3.3, §4.4) -------------------------------
 * The bounds read the engine's inertia coefficients: D_ab = M_ab g_ab(theta), (h + G)_a =
 * sum_b M_ab Gamma_ab dtheta_b^2 - g mu_a sy_a s_a. D, h, G are linear in (M, mu), so a box
 * of M and mu bounds D_z and H_z in the outputs exactly. B: [M_lo (n*n), M_hi (n*n),
 * mu_lo (n), mu_hi (n)].
 */

double bl_trig_factor(const double *P, const double *s, const double *c, int n, int a, int b) {
    if (a == b) return 1.0;
    int osx = 4;
    int osy = osx + n;
    return P[osx + a] * c[a] * P[osx + b] * c[b] + P[osy + a] * s[a] * P[osy + b] * s[b];
}

/* D_z[i,i] = sum_{a<=b} w_ab M_ab with w_aa = S_ai^2, w_ab = 2 S_ai S_bi g_ab: linear in the
 * independent upper-triangle entries of M, so the interval over the box is exact. */
void bl_smc_diagonal_interval(const double *P, const double *B, const double *So, int n, const double *s,
                              const double *c, int i, double *hat_out, double *lo_out, double *hi_out) {
    int oM = 4 + 2 * n;
    double hat = 0.0, lo = 0.0, hi = 0.0;
    for (int a = 0; a < n; a++) {
        for (int b = a; b < n; b++) {
            double w = So[a * n + i] * So[b * n + i] * bl_trig_factor(P, s, c, n, a, b);
            if (a != b) w *= 2.0;
            if (w == 0.0) continue;
            hat += w * P[oM + a * n + b];
            double m_lo = B[a * n + b];
            double m_hi = B[n * n + a * n + b];
            if (w > 0.0) {
                lo += w * m_lo;
                hi += w * m_hi;
            } else {
                lo += w * m_hi;
                hi += w * m_lo;
            }
        }
    }
    *hat_out = hat;
    *lo_out = lo;
    *hi_out = hi;
}

double bl_dm(const double *P, const double *B, int n, int a, int b) {
    double m = P[4 + 2 * n + a * n + b];
    return py_max(B[n * n + a * n + b] - m, m - B[a * n + b]);
}

double bl_smc_coupling_bound(const double *P, const double *B, const double *So, int n, const double *s,
                             const double *c, int i, int j) {
    double acc = 0.0;
    for (int a = 0; a < n; a++) {
        for (int b = a; b < n; b++) {
            double g = bl_trig_factor(P, s, c, n, a, b);
            double w = So[a * n + i] * So[b * n + j] * g;
            if (a != b) w += So[b * n + i] * So[a * n + j] * g;
            acc += fabs(w) * bl_dm(P, B, n, a, b);
        }
    }
    return acc;
}

/* |Delta H_z[i]| bound (Tzafestas §4.4, Delta H_q^a): the coefficient of M_ab (a < b)
 * collects S_ai Gamma_ab dtheta_b^2 + S_bi Gamma_ba dtheta_a^2; gravity through mu. */
double bl_smc_bias_bound(const double *P, const double *B, const double *So, int n, const double *s,
                         const double *c, const double *dth, int i) {
    int osx = 4;
    int osy = osx + n;
    int omu = 4 + 2 * n + n * n;
    int n2 = n * n;
    double acc = 0.0;
    for (int a = 0; a < n; a++) {
        for (int b = a + 1; b < n; b++) {
            double gab = P[osy + a] * s[a] * P[osy + b] * c[b] - P[osx + a] * c[a] * P[osx + b] * s[b];
            double gba = P[osy + b] * s[b] * P[osy + a] * c[a] - P[osx + b] * c[b] * P[osx + a] * s[a];
            double w = So[a * n + i] * gab * dth[b] * dth[b] + So[b * n + i] * gba * dth[a] * dth[a];
            acc += fabs(w) * bl_dm(P, B, n, a, b);
        }
        double m = P[omu + a];
        double dmu = py_max(B[2 * n2 + n + a] - m, m - B[2 * n2 + a]);
        acc += P[1] * fabs(So[a * n + i] * P[osy + a] * s[a]) * dmu;
    }
    return acc;
}

/* beta_i (57), L_i (56) and the discontinuity amplitudes k_i (63) at one state (Tzafestas et
 * al. 1996): beta_i = sqrt(D_ii,max / D_ii,min) about the diagonal D_hat of (65), L_i (gain)
 * = sqrt(D_min D_max) / D_hat_ii, and
 * k_i = beta_i [(1 - 1/beta_i)|u_hat_i| + |Delta H_i| / D_hat_ii
 *               + sum_{j != i} L_j |ddz_r,j| |Delta D_ij| / D_hat_ii + eta]. */
void bl_smc_amplitudes(const double *P, const double *B, const double *So, int n, const double *s, const double *c,
                       const double *dth, const double *rows, int n_rows, const double *uhat, const double *ddr,
                       double eta, double *beta, double *gain, double *hat, double *k) {
    int m = n_rows;
    for (int j = 0; j < m; j++) {
        double h0, lo, hi;
        bl_smc_diagonal_interval(P, B, So, n, s, c, (int)rows[j], &h0, &lo, &hi);
        lo = py_max(lo, 1e-9 * h0); /* a box too wide for a positive lower bound: keep beta finite */
        hat[j] = h0;
        beta[j] = sqrt(hi / lo);
        gain[j] = sqrt(lo * hi) / h0;
    }
    for (int i = 0; i < m; i++) {
        int ri = (int)rows[i];
        double acc = bl_smc_bias_bound(P, B, So, n, s, c, dth, ri) / hat[i];
        for (int j = 0; j < m; j++) {
            if (j != i) {
                double cij = bl_smc_coupling_bound(P, B, So, n, s, c, ri, (int)rows[j]);
                acc += gain[j] * fabs(ddr[j]) * cij / hat[i];
            }
        }
        k[i] = beta[i] * ((1.0 - 1.0 / beta[i]) * fabs(uhat[i]) + acc + eta);
    }
}

/* Sliding-mode control with the estimated model (Tzafestas et al. 1996, eq. (49)-(51),
 * (61a)-(63)).
 *
 * For each tracked output u_i = L_i [u_hat_i - kbar_i sat(s_i / Phi_i)] (61a), u_hat_i =
 * ddz_r - 2 lam de - lam^2 e (61b), s_i = de + 2 lam e + lam^2 I_i (61c), I_i's constant set
 * at a step's first sample so that s_i = 0 there (51), integrated only while |s_i| <=
 * fraction Phi_i (fraction < 0: always). The boundary layer follows (45a-b), exactly
 * integrated over each sample with k(x_d), beta_d held; kbar_i = k_i(x) - k_i(x_d) +
 * lam Phi_i / beta_d,i (46). Torques as computed torque's (60a), (27a).
 * cp after the gains: [size, S, S_out, R_out (n*n each), T_b, lam, eta, fraction, P_hat 0,
 * P_hat 1, box 0, box 1]. cs: [free output's acceleration, step, e0 (n_in), de0 (n_in),
 * I, Phi, s, kbar, k, k_d, beta, beta_d, L, active (n_in each), t of the last sample].
 * cp may end with [reset, outside], the reading of the integral (absent: BL_SMC_RESET_STEP,
 * BL_SMC_OUTSIDE_FREEZE, as above). RESET_NEVER sets the constant only at the controller's
 * first sample (eq. (51) states only s(t = 0) = 0). Outside the window OUTSIDE_FREEZE holds
 * the integral, OUTSIDE_RESET sets it to 0, OUTSIDE_DROP holds it but leaves it out of s_i.
 * ddqd is modified (the blend's correction), as in numba.
 */
void bl_sliding_mode(const double *cp, int n_cp, double *cs, const double *meas, int n, const double *qd, const double *dqd,
                     double *ddqd, double *e, double *de, double *tau, double *wk) {
    int n_in = (int)cp[0];
    int kp = 1 + n_in;
    int base = kp + 2 * n_in;
    int size = (int)cp[base];
    int oS = base + 1;
    int oSo = oS + n * n;
    int oRo = oSo + n * n;
    int oTb = oRo + n * n;
    double lam = cp[oTb + 1];
    double eta = cp[oTb + 2];
    double frac = cp[oTb + 3];
    int oP = oTb + 4;
    int nb = 2 * n * n + 2 * n;
    int oB = oP + 2 * size;
    int oR = oB + 2 * nb;
    int mode_reset = n_cp > oR ? (int)cp[oR] : BL_SMC_RESET_STEP;
    int mode_out = n_cp > oR + 1 ? (int)cp[oR + 1] : BL_SMC_OUTSIDE_FREEZE;
    int stance = (int)meas[BL_M_STANCE];
    const double *P = cp + oP + stance * size;
    const double *B = cp + oB + stance * nb;
    const double *So = cp + oSo;
    const double *rows = cp + 1;
    /* internal state */
    int cI = 2 + 2 * n_in;
    int cPhi = cI + n_in;
    int cSf = cPhi + n_in;
    int cKb = cSf + n_in;
    int cK = cKb + n_in;
    int cKd = cK + n_in;
    int cBe = cKd + n_in;
    int cBd = cBe + n_in;
    int cL = cBd + n_in;
    int cAc = cL + n_in;
    int cT = cAc + n_in;
    const double *th = meas + BL_M_THETA;
    const double *dth = meas + BL_M_THETA + n;
    double *s = wk;
    double *c = wk + n;
    double *D = wk + 2 * n;   /* n x n */
    double *tmp = wk + 2 * n; /* D's memory, free until D is computed */
    double *b = wk + 2 * n + n * n;
    double *qdd = wk + 3 * n + n * n;
    double *acc = wk + 4 * n + n * n;
    double *T = wk + 5 * n + n * n;
    double t = meas[BL_M_T];
    double tstep = meas[BL_M_TSTEP];
    int first = cs[cPhi] < 0.0;
    double dt = first ? 0.0 : t - cs[cT];
    cs[cT] = t;
    /* Errors of the outputs z = R_out theta (logged: e = z - z_r, as computed torque). */
    output_errors_(cp, oRo, th, dth, n, n_in, qd, dqd, e, de);
    int new_step = cs[1] != meas[BL_M_STEP];
    double tb = cp[oTb];
    if (new_step) {
        cs[1] = meas[BL_M_STEP];
        for (int j = 0; j < n_in; j++) {
            cs[2 + j] = e[j];
            cs[2 + n_in + j] = de[j];
        }
    }
    /* The errors the law acts on: blended as in computed torque. */
    double *ue = T;  /* effective e (T's memory is free until the torques) */
    double *ude = b; /* effective de */
    if (tb > 0.0 && tstep < tb) {
        double h[6];
        blend_weights_(tstep, tb, h);
        for (int j = 0; j < n_in; j++) {
            double e0 = cs[2 + j], de0 = cs[2 + n_in + j];
            ue[j] = e[j] - (e0 * h[0] + de0 * h[3]);
            ude[j] = de[j] - (e0 * h[1] + de0 * h[4]);
            ddqd[j] += e0 * h[2] + de0 * h[5];
        }
    } else {
        for (int j = 0; j < n_in; j++) {
            ue[j] = e[j];
            ude[j] = de[j];
        }
    }
    /* Eq. (51): the integral's constant makes s_i = 0 at the step's first sample (reading
     * RESET_NEVER: at the walk's first sample only). */
    if (new_step && (first || mode_reset == BL_SMC_RESET_STEP))
        for (int j = 0; j < n_in; j++) cs[cI + j] = -(ude[j] + 2.0 * lam * ue[j]) / (lam * lam);
    /* Boundary layer (45a-b) over the past sample, with k(x_d), beta_d held over it. */
    if (!first) {
        for (int j = 0; j < n_in; j++) {
            double kd_ = cs[cKd + j];
            double bd = cs[cBd + j];
            double phi = cs[cPhi + j];
            double phi_ss = bd * kd_ / lam;
            double rate = kd_ >= lam * phi / bd ? lam : lam / (bd * bd);
            cs[cPhi + j] = phi_ss + (phi - phi_ss) * exp(-rate * dt);
        }
    }
    /* The desired state x_d: tracked outputs at the effective reference, free output measured. */
    double z0 = 0.0, dz0 = 0.0;
    for (int k = 0; k < n; k++) {
        z0 += cp[oRo + k] * th[k];
        dz0 += cp[oRo + k] * dth[k];
    }
    for (int i = 0; i < n; i++) {
        double v = cp[oSo + i * n] * z0;
        double w = cp[oSo + i * n] * dz0;
        for (int j = 0; j < n_in; j++) {
            int idx = (int)cp[1 + j];
            double zr = 0.0, dzr = 0.0;
            for (int k = 0; k < n; k++) {
                zr += cp[oRo + idx * n + k] * th[k];
                dzr += cp[oRo + idx * n + k] * dth[k];
            }
            v += cp[oSo + i * n + idx] * (zr - ue[j]);
            w += cp[oSo + i * n + idx] * (dzr - ude[j]);
        }
        qdd[i] = v; /* theta_d */
        acc[i] = w; /* dtheta_d */
    }
    bl_trig(qdd, s, c, n);
    /* At x_d the errors vanish: u_hat = ddz_r. Gains of x_d in tmp[n_in:2n_in], hat in tmp[2n_in:]. */
    bl_smc_amplitudes(P, B, So, n, s, c, acc, rows, n_in, ddqd, ddqd, eta, cs + cBd, tmp + n_in, tmp + 2 * n_in,
                      cs + cKd);
    if (first)
        for (int j = 0; j < n_in; j++) cs[cPhi + j] = cs[cBd + j] * cs[cKd + j] / lam;
    /* At the measured state. */
    for (int j = 0; j < n_in; j++) tmp[j] = ddqd[j] - 2.0 * lam * ude[j] - lam * lam * ue[j]; /* u_hat (61b) */
    bl_trig(th, s, c, n);
    bl_smc_amplitudes(P, B, So, n, s, c, dth, rows, n_in, tmp, ddqd, eta, cs + cBe, cs + cL, tmp + 2 * n_in,
                      cs + cK);
    for (int i = 0; i < n; i++) qdd[i] = 0.0;
    for (int j = 0; j < n_in; j++) {
        double lam2 = lam * lam;
        double sf = ude[j] + 2.0 * lam * ue[j] + lam2 * cs[cI + j];
        double phi = cs[cPhi + j];
        int active = frac < 0.0 || fabs(sf) <= frac * phi;
        cs[cAc + j] = active ? 1.0 : 0.0;
        /* Eq. (51) fixes s = 0 at a step's first sample: the interval behind it spans the
         * impact (the previous step's errors), so it is not integrated. */
        if (active && !new_step) {
            cs[cI + j] += ue[j] * dt;
            sf = ude[j] + 2.0 * lam * ue[j] + lam2 * cs[cI + j];
        } else if (!active && mode_out != BL_SMC_OUTSIDE_FREEZE) {
            if (mode_out == BL_SMC_OUTSIDE_RESET) cs[cI + j] = 0.0;
            sf = ude[j] + 2.0 * lam * ue[j];
        }
        cs[cSf + j] = sf;
        double kbar = cs[cK + j] - cs[cKd + j] + lam * phi / cs[cBd + j]; /* (46) */
        cs[cKb + j] = kbar;
        double y = sf / phi;
        double sat = fabs(y) <= 1.0 ? y : (y > 0.0 ? 1.0 : -1.0);
        qdd[(int)cp[1 + j]] = cs[cL + j] * (tmp[j] - kbar * sat); /* (61a) */
    }
    /* Torques with the estimated model, the free output's acceleration from T_q0 = 0 (60a). */
    bl_mass_matrix_into(P, s, c, D, n);
    bl_bias_into(P, s, c, dth, b);
    output_torques_(cp, oS, oSo, n, n_in, D, n, b, qdd, acc, T, cs, tau);
}

/* ---- the building blocks, exported ---------------------------------------------------------- */

void bl_output_errors(const double *cp, int oRo, const double *th, const double *dth, int n, int n_in,
                      const double *qd, const double *dqd, double *e, double *de) {
    output_errors_(cp, oRo, th, dth, n, n_in, qd, dqd, e, de);
}

void bl_blend_weights(double t, double tb, double *out) { blend_weights_(t, tb, out); }

void bl_output_torques(const double *cp, int oS, int oSo, int n, int n_in, const double *D, int d_cols,
                       const double *b, double *qdd, double *acc, double *T, double *cs, double *tau) {
    output_torques_(cp, oS, oSo, n, n_in, D, d_cols, b, qdd, acc, T, cs, tau);
}
