/* STUBS: bodies follow (see laws.h). */
#include "laws.h"

void bl_output_errors(const double *cp, int oRo, const double *th, const double *dth, int n, int n_in, const double *qd, const double *dqd, double *e, double *de) {}
void bl_blend_weights(double t, double tb, double *out) {}
void bl_output_torques(const double *cp, int oS, int oSo, int n, int n_in, const double *D, int d_cols, const double *b, double *qdd, double *acc, double *T, double *cs, double *tau) {}
void bl_tracking_errors(const double *cp, const double *rp, const double *meas, int n, double *qd, double *dqd, double *ddqd, double *e, double *de) {}
void bl_control_law(int kind, const double *cp, int n_cp, double *cs, const double *rp, const double *meas, int n, double *tau, double *qd, double *dqd, double *e, double *wk) {}
void bl_joint_pd(const double *cp, int n_cp, const double *meas, int n, const double *qd, const double *dqd, double *e, double *de, double *tau) {}
void bl_computed_torque(const double *cp, double *cs, const double *meas, int n, const double *qd, const double *dqd, const double *ddqd, double *e, double *de, double *tau, double *wk) {}
void bl_control_on_impact(int kind, const double *cp, double *cs) {}
double bl_trig_factor(const double *P, const double *s, const double *c, int n, int a, int b) { return 0;}
void bl_smc_diagonal_interval(const double *P, const double *B, const double *So, int n, const double *s, const double *c, int i, double *hat, double *lo, double *hi) {}
double bl_dm(const double *P, const double *B, int n, int a, int b) { return 0;}
double bl_smc_coupling_bound(const double *P, const double *B, const double *So, int n, const double *s, const double *c, int i, int j) { return 0;}
double bl_smc_bias_bound(const double *P, const double *B, const double *So, int n, const double *s, const double *c, const double *dth, int i) { return 0;}
void bl_smc_amplitudes(const double *P, const double *B, const double *So, int n, const double *s, const double *c, const double *dth, const double *rows, int n_rows, const double *uhat, const double *ddr, double eta, double *beta, double *gain, double *hat, double *k) {}
void bl_sliding_mode(const double *cp, double *cs, const double *meas, int n, const double *qd, const double *dqd, double *ddqd, double *e, double *de, double *tau, double *wk) {}
