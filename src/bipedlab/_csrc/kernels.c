/* STUBS: bodies follow (see kernels.h). */
#include "kernels.h"

void bl_trig(const double *theta, double *s, double *c, int n) {}
void bl_shifted(double si, double ci, double d, double *s_out, double *c_out) {}
void bl_shift_trig(const double *s0, const double *c0, const double *theta, const double *k, double a, double *s, double *c, int n) {}
double bl_mass_entry(const double *P, const double *s, const double *c, int n, int i, int j) { return 0;}
void bl_mass_lower(const double *P, const double *s, const double *c, double *D, int d_cols, int n) {}
double bl_bias_row(const double *P, const double *s, const double *c, const double *v, int off, int n, int i) { return 0;}
double bl_force_row(const double *P, const double *tau, int n, int k, int i) { return 0;}
void bl_force_rows(const double *P, const double *tau, double *F, int n, int k) {}
int bl_ldl_solve(double *A, int a_cols, double *b, int n) { return 0;}
void bl_ldl_resolve(const double *L, int l_cols, double *b, int n) {}
int bl_schur5_solve(double *A, int a_cols, double *b) { return 0;}
int bl_solve5(double *A, int a_cols, double *b) { return 0;}
void bl_point(const double *P, int row_offset, const double *s, const double *c, const double *dtheta, double *pos, double *vel, int n) {}
void bl_ground_reaction(const double *P, const double *s, const double *c, const double *dtheta, const double *ddtheta, double *out, int n) {}
void bl_flight_mass_matrix(const double *P, const double *s, const double *c, double *Da, int da_cols, int n) {}
void bl_trig_into(const double *theta, int n_theta, double *s, double *c) {}
void bl_shift_trig_into(const double *s0, const double *c0, const double *theta, int n_theta, const double *k, double a, double *s, double *c) {}
void bl_mass_matrix_into(const double *P, const double *s, const double *c, double *D, int d_cols) {}
void bl_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out) {}
void bl_gravity_into(const double *P, const double *s, double *out) {}
void bl_coriolis_into(const double *P, const double *s, const double *c, const double *dtheta, double *C, int c_cols) {}
int bl_state_derivative_trig_into(const double *P, const double *x, const double *s, const double *c, const double *tau, double *dx, double *D, int d_cols, double *acc) { return 0;}
int bl_state_derivative_forced_into(const double *P, const double *x, const double *s, const double *c, const double *F, double *dx, double *D, int d_cols, double *acc) { return 0;}
int bl_state_derivative_fused_into(const double *P, const double *x, const double *s, const double *c, const double *tau, double *dx, double *D, int d_cols, double *acc) { return 0;}
void bl_force_rows_into(const double *P, const double *tau, double *F) {}
int bl_state_derivative_into(const double *P, const double *x, const double *tau, double *dx, double *s, double *c, double *D, int d_cols, double *acc) { return 0;}
int bl_ldl_solve_into(double *A, int a_cols, double *b, int n) { return 0;}
int bl_schur5_solve_into(double *A, int a_cols, double *b) { return 0;}
int bl_forward_dynamics_into(const double *P, const double *theta, const double *dtheta, const double *tau, double *out, double *s, double *c, double *D, int d_cols) { return 0;}
int bl_forward_dynamics_generalized_into(const double *P, const double *theta, const double *dtheta, const double *force, double *out, double *s, double *c, double *D, int d_cols) { return 0;}
void bl_forward_dynamics(const double *P, const double *theta, const double *dtheta, const double *tau, double *out) {}
void bl_point_into(const double *P, int row_offset, const double *s, const double *c, const double *dtheta, double *pos, double *vel) {}
void bl_swing_foot(const double *P, const double *theta, const double *dtheta, double *pos, double *vel) {}
void bl_flight_mass_matrix_into(const double *P, const double *s, const double *c, double *Da, int da_cols) {}
void bl_flight_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out) {}
int bl_impact_into(const double *P, const double *theta, const double *dtheta, double *dtheta_plus, double *impulse, double *base_velocity, double *s, double *c, double *Da, int da_cols, double *X, int x_cols) { return 0;}
int bl_impact(const double *P, const double *theta, const double *dtheta, double *dtheta_plus, double *impulse, double *base_velocity) { return 0;}
void bl_ground_reaction_into(const double *P, const double *s, const double *c, const double *dtheta, const double *ddtheta, double *out) {}
void bl_regressor_into(const double *P, const int64_t *cols, int cols_cols, int n_cols, const double *s, const double *c, const double *dtheta, const double *ddtheta, double *Y, int y_cols) {}
void bl_relative_into(const double *P, const double *theta, double *q) {}
void bl_forward_dynamics_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta, int dtheta_cols, const double *tau, int tau_cols, double *out, int out_cols) {}
void bl_mass_matrix_batch(const double *P, const double *theta, int theta_cols, int n_rows, double *out) {}
void bl_bias_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta, int dtheta_cols, double *out, int out_cols) {}
void bl_impact_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta, int dtheta_cols, double *dtheta_plus, int dtheta_plus_cols, double *impulse, int impulse_cols, double *base_velocity, int base_velocity_cols) {}
