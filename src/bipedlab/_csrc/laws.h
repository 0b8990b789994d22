/* bipedlab C core, leaf: the built-in control laws (a line-by-line port of control/_laws.py).
 *
 * Conventions as in kernels.h (bl_NAME mirrors _laws.NAME; a private _NAME becomes bl_NAME;
 * where numba reads an array's .shape[0] its length follows it: `const double *cp, int n_cp`).
 * Measurement layout (the simulator's): [t, t_step, step, stance, terrain_ahead, foot_x,
 * foot_y, theta(n), dtheta(n), q(n), dq(n), ddtheta(n)].
 */
#ifndef BIPEDLAB_LAWS_H
#define BIPEDLAB_LAWS_H

/* Law kinds (_laws.PASSIVE ... SLIDING_MODE) and measurement offsets (_laws.M_T ... M_THETA):
   generated into schema.h from control/_laws.py (sim/_gen_c.py), not written here again. */
#include "schema.h"

/* _laws.workspace_size: scratch floats bl_control_law needs. */
static inline int bl_workspace_size(int n, int n_in) { return 2 * n_in + 6 * n + n * n; }

/* _laws._output_errors: e = z - z_d, de = dz - dz_d of the tracked outputs z = R_out theta. */
void bl_output_errors(const double *cp, int oRo, const double *th, const double *dth, int n, int n_in,
                      const double *qd, const double *dqd, double *e, double *de);

/* _laws._blend_weights: h0, h1 and two derivatives each of the step-start quintic blend at t
 * in [0, T_b]; numba returns the 6-tuple (h0, h0d, h0dd, h1, h1d, h1dd), here via out[6]. */
void bl_blend_weights(double t, double tb, double *out);

/* _laws._output_torques: torques for output accelerations qdd with D, b (Tzafestas eq. (60a)-(60b));
 * D is n x n (d_cols columns). */
void bl_output_torques(const double *cp, int oS, int oSo, int n, int n_in, const double *D, int d_cols,
                       const double *b, double *qdd, double *acc, double *T, double *cs, double *tau);

/* _laws.tracking_errors: reference of the tracked joints and e = q - q_d, de = dq - dq_d. */
void bl_tracking_errors(const double *cp, const double *rp, const double *meas, int n, double *qd, double *dqd,
                        double *ddqd, double *e, double *de);

/* _laws.control_law: tau for one sample (dispatch on kind); writes q_d, dq_d, e;
 * wk: at least bl_workspace_size(n, n_in) floats. */
void bl_control_law(int kind, const double *cp, int n_cp, double *cs, const double *rp, const double *meas, int n,
                    double *tau, double *qd, double *dqd, double *e, double *wk);

/* _laws.joint_pd: local decoupled PD (Tzafestas §4.2), tau_j = -(K_P e_j + K_D de_j) / g_j. */
/* bl_control_law with s, c the sines and cosines of the measured angles meas[BL_M_THETA:][:n]
 * (NULL, NULL: computed by the law). The loop passes its own when the measurement equals its
 * state bit for bit (no noise), so that they are computed once per sample (D41). */
void bl_control_law_trig(int kind, const double *cp, int n_cp, double *cs, const double *rp, const double *meas,
                         int n, double *tau, double *qd, double *dqd, double *e, double *wk, const double *s,
                         const double *c);

void bl_joint_pd(const double *cp, int n_cp, const double *meas, int n, const double *qd, const double *dqd,
                 double *e, double *de, double *tau);

/* _laws.computed_torque (and _computed_torque): computed torque with the estimated model
 * (Tzafestas eq. (22), (24), (60a)-(60b)); wk: 6n + n*n floats. */
void bl_computed_torque(const double *cp, double *cs, const double *meas, int n, const double *qd,
                        const double *dqd, const double *ddqd, double *e, double *de, double *tau, double *wk);

/* _laws.control_on_impact: the built-in laws keep no state across an exchange. */
/* bl_computed_torque with the sines and cosines of the measured angles given (or NULL). */
void bl_computed_torque_trig(const double *cp, double *cs, const double *meas, int n, const double *qd,
                             const double *dqd, const double *ddqd, double *e, double *de, double *tau, double *wk,
                             const double *s, const double *c);

void bl_control_on_impact(int kind, const double *cp, double *cs);

/* _laws._trig_factor: g_ab of D_ab = M_ab g_ab (1 on the diagonal). */
double bl_trig_factor(const double *P, const double *s, const double *c, int n, int a, int b);

/* _laws.smc_diagonal_interval: (D_hat_z[i,i], lower, upper) over the parameter box, via out-pointers. */
void bl_smc_diagonal_interval(const double *P, const double *B, const double *So, int n, const double *s,
                              const double *c, int i, double *hat, double *lo, double *hi);

/* _laws._dm: largest |M_ab - M_hat_ab| over the box. */
double bl_dm(const double *P, const double *B, int n, int a, int b);

/* _laws.smc_coupling_bound: upper bound of |Delta D_z[i,j]| over the box. */
double bl_smc_coupling_bound(const double *P, const double *B, const double *So, int n, const double *s,
                             const double *c, int i, int j);

/* _laws.smc_bias_bound: upper bound of |Delta H_z[i]| over the box (Tzafestas §4.4). */
double bl_smc_bias_bound(const double *P, const double *B, const double *So, int n, const double *s,
                         const double *c, const double *dth, int i);

/* _laws.smc_amplitudes: beta_i (57), L_i (56), k_i (63) (Tzafestas et al. 1996). */
void bl_smc_amplitudes(const double *P, const double *B, const double *So, int n, const double *s, const double *c,
                       const double *dth, const double *rows, int n_rows, const double *uhat, const double *ddr,
                       double eta, double *beta, double *gain, double *hat, double *k);

/* Sliding mode's readings of the integral, cp's optional last two entries
 * (_laws.SMC_RESET_STEP ... SMC_OUTSIDE_DROP, issue 20 item 2). */
#define BL_SMC_RESET_STEP 0
#define BL_SMC_RESET_NEVER 1
#define BL_SMC_OUTSIDE_FREEZE 0
#define BL_SMC_OUTSIDE_RESET 1
#define BL_SMC_OUTSIDE_DROP 2

/* _laws.sliding_mode: sliding-mode control with the estimated model (Tzafestas eq. (49)-(51),
 * (61a)-(63)); n_cp: cp's length (its optional last two entries are the integral's readings);
 * ddqd is modified (the blend's acceleration correction), as in numba. */
void bl_sliding_mode(const double *cp, int n_cp, double *cs, const double *meas, int n, const double *qd, const double *dqd,
                     double *ddqd, double *e, double *de, double *tau, double *wk);

#endif
