/* The dynamics kernels: a line-by-line port of dynamics/kernels.py (numba).
 *
 * Every function takes the packed coefficient array P of dynamics/layout.py and plain
 * float64 arrays, and allocates nothing on the heap (scratch comes from the caller, or lives
 * on the stack where the numba function allocates its own). The formulas are those of
 * dynamics/layout.py: Tzafestas et al. 1996, eq. (5)-(9) for the stance dynamics, (13)-(20)
 * for flight and impact; Chevallereau et al. 2004, eq. (11)-(12) for the ground reaction.
 *
 * Same arithmetic as the numba code, in the same order: where kernels.py groups a product or
 * a sum one way (for speed, see its "Performance notes"), the C groups it the same way, so
 * the two agree to rounding (bit for bit where neither compiler contracts multiply-adds into
 * FMAs). The size-specialised copies of numba (5 links / 4 inputs, 3 / 3) are one generic
 * function here, inlined with constant sizes by the C compiler; what the specialisation
 * changes in numba's results is kept: the 5-link block solve, and the stack-held mass matrix
 * and accelerations (the caller's D and acc are left untouched on those paths).
 */
#include "kernels.h"

#include <math.h>

#include "kernels_blocks.h"

/* Scratch on the stack for the wrappers that allocate in numba: a C99 variable-length array,
 * or _alloca where the compiler has none (MSVC). */
#if defined(_MSC_VER)
#include <malloc.h>
#define STACK(name, count) double *name = (double *)_alloca(sizeof(double) * (size_t)(count))
#else
#define STACK(name, count) double name[count]
#endif

/* ---- entry points ------------------------------------------------------------------------ */

void bl_trig_into(const double *theta, int n_theta, double *s, double *c) { trig_(theta, s, c, n_theta); }

void bl_shift_trig_into(const double *s0, const double *c0, const double *theta, int n_theta, const double *k,
                        double a, double *s, double *c) {
    shift_trig_(s0, c0, theta, k, a, s, c, n_theta);
}

void bl_mass_matrix_into(const double *P, const double *s, const double *c, double *D, int d_cols) {
    int n = (int)P[0];
    mass_lower_(P, s, c, D, d_cols, n);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < i; j++) AT(D, d_cols, j, i) = AT(D, d_cols, i, j);
}

void bl_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out) {
    int n = (int)P[0];
    for (int i = 0; i < n; i++) out[i] = bias_row_(P, s, c, dtheta, 0, n, i);
}

int bl_state_derivative_trig_into(const double *P, const double *x, const double *s, const double *c,
                                  const double *tau, double *dx, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    if (n == 5 && k == 4) return state_derivative_local(P, x, s, c, tau, dx, 5, 4);
    if (n == 3 && k == 3) return state_derivative_local(P, x, s, c, tau, dx, 3, 3);
    return state_derivative(P, x, s, c, tau, dx, D, d_cols, acc, n, k);
}

/* The integrator's derivative: the torques are held over a control sample, so E tau and
 * -g mu come in as F (bl_force_rows). F may be dx itself: every F is read before dx is
 * written. Constant sizes for the catalogue's models (5 / 4 and 3 / 3), as numba's copies. */
int bl_state_derivative_forced_into(const double *P, const double *x, const double *s, const double *c,
                                    const double *F, double *dx, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    if (n == 5 && k == 4)
        return tree5(P) ? state_derivative_forced_tree5_(P, x, s, c, F, dx)
                        : state_derivative_forced_local(P, x, s, c, F, dx, 5);
    if (n == 3 && k == 3) return state_derivative_forced_local(P, x, s, c, F, dx, 3);
    int ok = accelerations_forced(P, s, c, x, n, F, D, d_cols, acc, n);
    for (int i = 0; i < n; i++) {
        dx[i] = x[n + i];
        dx[n + i] = acc[i];
    }
    return ok;
}

int bl_state_derivative_fused_into(const double *P, const double *x, const double *s, const double *c,
                                   const double *tau, double *dx, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    force_rows_(P, tau, dx, n, k);
    return bl_state_derivative_forced_into(P, x, s, c, dx, dx, D, d_cols, acc);
}

void bl_force_rows_into(const double *P, const double *tau, double *F) {
    int n, k;
    bl_dims(P, &n, &k);
    force_rows_(P, tau, F, n, k);
}

int bl_state_derivative_into(const double *P, const double *x, const double *tau, double *dx, double *s,
                             double *c, double *D, int d_cols, double *acc) {
    int n, k;
    bl_dims(P, &n, &k);
    trig_(x, s, c, n);
    if (n == 5 && k == 4) return state_derivative_local(P, x, s, c, tau, dx, 5, 4);
    if (n == 3 && k == 3) return state_derivative_local(P, x, s, c, tau, dx, 3, 3);
    return state_derivative(P, x, s, c, tau, dx, D, d_cols, acc, n, k);
}

void bl_gravity_into(const double *P, const double *s, double *out) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    for (int i = 0; i < n; i++) out[i] = -P[1] * P[o.mu + i] * P[o.sy + i] * s[i];
}

/* C_ij = Gamma_ijj dtheta_j, so that C dtheta = h and D_dot - 2C is skew. */
void bl_coriolis_into(const double *P, const double *s, const double *c, const double *dtheta, double *C,
                      int c_cols) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    for (int i = 0; i < n; i++) {
        AT(C, c_cols, i, i) = 0.0;
        for (int j = i + 1; j < n; j++) {
            double m = P[o.M + i * n + j];
            double py = P[o.sy + i] * P[o.sy + j];
            double r = P[o.sx + i] * P[o.sx + j] * py;
            AT(C, c_cols, i, j) = m * py * (s[i] * c[j] - r * c[i] * s[j]) * dtheta[j];
            AT(C, c_cols, j, i) = m * py * (s[j] * c[i] - r * c[j] * s[i]) * dtheta[i];
        }
    }
}

int bl_ldl_solve_into(double *A, int a_cols, double *b, int n) { return ldl_solve_(A, a_cols, b, n); }

int bl_schur5_solve_into(double *A, int a_cols, double *b) { return solve5_(A, a_cols, b); }

int bl_forward_dynamics_into(const double *P, const double *theta, const double *dtheta, const double *tau,
                             double *out, double *s, double *c, double *D, int d_cols) {
    int n, k;
    bl_dims(P, &n, &k);
    if (n == 5 && k == 4) {
        trig_(theta, s, c, 5);
        return accelerations_local(P, s, c, dtheta, 0, tau, D, d_cols, out, 5, 4);
    }
    if (n == 3 && k == 3) {
        trig_(theta, s, c, 3);
        return accelerations_local(P, s, c, dtheta, 0, tau, D, d_cols, out, 3, 3);
    }
    trig_(theta, s, c, n);
    return accelerations(P, s, c, dtheta, 0, tau, D, d_cols, out, n, k);
}

/* theta_ddot = D^-1 (T_theta - h - G) for generalized forces T_theta (LDL^T for every size). */
int bl_forward_dynamics_generalized_into(const double *P, const double *theta, const double *dtheta,
                                         const double *force, double *out, double *s, double *c, double *D,
                                         int d_cols) {
    int n = (int)P[0];
    trig_(theta, s, c, n);
    mass_lower_(P, s, c, D, d_cols, n);
    for (int i = 0; i < n; i++) out[i] = force[i] - bias_row_(P, s, c, dtheta, 0, n, i);
    return ldl_solve_(D, d_cols, out, n);
}

void bl_forward_dynamics(const double *P, const double *theta, const double *dtheta, const double *tau,
                         double *out) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(D, n * n);
    if (!bl_forward_dynamics_into(P, theta, dtheta, tau, out, s, c, D, n))
        for (int i = 0; i < n; i++) out[i] = NAN;
}

void bl_point_into(const double *P, int row_offset, const double *s, const double *c, const double *dtheta,
                   double *pos, double *vel) {
    point_(P, row_offset, s, c, dtheta, pos, vel, (int)P[0]);
}

void bl_swing_foot(const double *P, const double *theta, const double *dtheta, double *pos, double *vel) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    trig_(theta, s, c, n);
    bl_point_into(P, bl_off(n).foot, s, c, dtheta, pos, vel);
}

void bl_flight_mass_matrix_into(const double *P, const double *s, const double *c, double *Da, int da_cols) {
    flight_mass_matrix_(P, s, c, Da, da_cols, (int)P[0]);
}

void bl_flight_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    double hx = 0.0, hy = 0.0;
    for (int i = 0; i < n; i++) {
        out[i] = bias_row_(P, s, c, dtheta, 0, n, i);
        double w = P[o.mu + i] * dtheta[i] * dtheta[i];
        hx -= w * P[o.sx + i] * s[i];
        hy -= w * P[o.sy + i] * c[i];
    }
    out[n] = hx;
    out[n + 1] = hy + P[2] * P[1];
}

/* Rigid, inelastic impact of the swing foot (Tzafestas et al. 1996, eq. (18)-(20), App. 4).
 *
 * Solves D_a (dq+ - dq-) = J_a^T F, J_a dq+ = 0 with dq- = (dtheta, 0, 0): F is the ground
 * impulse on the impacting foot, base_velocity the old stance foot's velocity just after
 * (Chevallereau et al. 2004, eq. (15)-(20)). Rows 0, 1 of X hold the columns of J_a^T
 * (eq. (19)), rows 2, 3 D_a^-1 J_a^T. Returns 0 when D_a or J_a D_a^-1 J_a^T is singular.
 */
int bl_impact_into(const double *P, const double *theta, const double *dtheta, double *dtheta_plus,
                   double *impulse, double *base_velocity, double *s, double *c, double *Da, int da_cols,
                   double *X, int x_cols) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    int NA = n + 2;
    trig_(theta, s, c, n);
    flight_mass_matrix_(P, s, c, Da, da_cols, n);
    double ve0 = 0.0, ve1 = 0.0;
    for (int j = 0; j < n; j++) {
        double a = P[o.foot + j];
        AT(X, x_cols, 0, j) = a * P[o.sx + j] * c[j];
        AT(X, x_cols, 1, j) = -a * P[o.sy + j] * s[j];
        ve0 += AT(X, x_cols, 0, j) * dtheta[j];
        ve1 += AT(X, x_cols, 1, j) * dtheta[j];
    }
    AT(X, x_cols, 0, n) = 1.0;
    AT(X, x_cols, 0, n + 1) = 0.0;
    AT(X, x_cols, 1, n) = 0.0;
    AT(X, x_cols, 1, n + 1) = 1.0;
    for (int i = 0; i < NA; i++) {
        AT(X, x_cols, 2, i) = AT(X, x_cols, 0, i);
        AT(X, x_cols, 3, i) = AT(X, x_cols, 1, i);
    }
    if (!ldl_solve_(Da, da_cols, &X[2 * x_cols], NA)) return 0;
    /* Da now holds its LDL^T factor: solve again for the second column. */
    ldl_resolve_(Da, da_cols, &X[3 * x_cols], NA);
    /* Lambda = J_a D_a^-1 J_a^T (2 x 2, symmetric), F = -Lambda^-1 v_e. */
    double l00 = 0.0, l01 = 0.0, l11 = 0.0;
    for (int i = 0; i < NA; i++) {
        l00 += AT(X, x_cols, 0, i) * AT(X, x_cols, 2, i);
        l01 += AT(X, x_cols, 0, i) * AT(X, x_cols, 3, i);
        l11 += AT(X, x_cols, 1, i) * AT(X, x_cols, 3, i);
    }
    double det = l00 * l11 - l01 * l01;
    if (!(fabs(det) > 0.0)) return 0;
    double f0 = -(l11 * ve0 - l01 * ve1) / det;
    double f1 = -(-l01 * ve0 + l00 * ve1) / det;
    impulse[0] = f0;
    impulse[1] = f1;
    for (int i = 0; i < n; i++)
        dtheta_plus[i] = dtheta[i] + AT(X, x_cols, 2, i) * f0 + AT(X, x_cols, 3, i) * f1;
    base_velocity[0] = AT(X, x_cols, 2, n) * f0 + AT(X, x_cols, 3, n) * f1;
    base_velocity[1] = AT(X, x_cols, 2, n + 1) * f0 + AT(X, x_cols, 3, n + 1) * f1;
    return 1;
}

int bl_impact(const double *P, const double *theta, const double *dtheta, double *dtheta_plus, double *impulse,
              double *base_velocity) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(Da, (n + 2) * (n + 2));
    STACK(X, 4 * (n + 2));
    return bl_impact_into(P, theta, dtheta, dtheta_plus, impulse, base_velocity, s, c, Da, n + 2, X, n + 2);
}

void bl_ground_reaction_into(const double *P, const double *s, const double *c, const double *dtheta,
                             const double *ddtheta, double *out) {
    ground_reaction_(P, s, c, dtheta, ddtheta, out, (int)P[0]);
}

/* Y(theta, dtheta, ddtheta) with Y p = D ddtheta + h + G (Yang, eq. (2), (9)).
 * cols[k] = (i, j, kind): 0, the symmetric pair M_ij (i < j) on rows i and j; 1, M_ii;
 * 2, M_ij on row i only (Yang's row-wise parameters); 3, the gravity moment mu_i. */
void bl_regressor_into(const double *P, const int64_t *cols, int cols_cols, int n_cols, const double *s,
                       const double *c, const double *dtheta, const double *ddtheta, double *Y, int y_cols) {
    int n = (int)P[0];
    bl_offsets o = bl_off(n);
    for (int a = 0; a < n; a++)
        for (int k = 0; k < n_cols; k++) AT(Y, y_cols, a, k) = 0.0;
    for (int k = 0; k < n_cols; k++) {
        int64_t i = AT(cols, cols_cols, k, 0);
        int64_t j = AT(cols, cols_cols, k, 1);
        int64_t kind = AT(cols, cols_cols, k, 2);
        if (kind == 1) {
            AT(Y, y_cols, i, k) = ddtheta[i];
        } else if (kind == 3) {
            AT(Y, y_cols, i, k) = -P[1] * P[o.sy + i] * s[i];
        } else {
            double px = P[o.sx + i] * P[o.sx + j];
            double py = P[o.sy + i] * P[o.sy + j];
            double r = px * py;
            AT(Y, y_cols, i, k) = px * (c[i] * c[j] + r * s[i] * s[j]) * ddtheta[j] +
                                  py * (s[i] * c[j] - r * c[i] * s[j]) * dtheta[j] * dtheta[j];
            if (kind == 0)
                AT(Y, y_cols, j, k) = px * (c[j] * c[i] + r * s[j] * s[i]) * ddtheta[i] +
                                      py * (s[j] * c[i] - r * c[j] * s[i]) * dtheta[i] * dtheta[i];
        }
    }
}

/* q = R theta: the joint coordinates, ground joint first (Tzafestas eq. (A7)). */
void bl_relative_into(const double *P, const double *theta, double *q) {
    int n = (int)P[0];
    int o = bl_relative_map_offset(P);
    for (int i = 0; i < n; i++) {
        double acc = 0.0;
        for (int j = 0; j < n; j++) acc += P[o + i * n + j] * theta[j];
        q[i] = acc;
    }
}

/* ---- batched evaluation ------------------------------------------------------------------- */

void bl_forward_dynamics_batch(const double *P, const double *theta, int theta_cols, int n_rows,
                               const double *dtheta, int dtheta_cols, const double *tau, int tau_cols,
                               double *out, int out_cols) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(D, n * n);
    for (int r = 0; r < n_rows; r++) {
        double *o = &out[r * out_cols];
        if (!bl_forward_dynamics_into(P, &theta[r * theta_cols], &dtheta[r * dtheta_cols], &tau[r * tau_cols], o,
                                      s, c, D, n))
            for (int i = 0; i < out_cols; i++) o[i] = NAN;
    }
}

void bl_mass_matrix_batch(const double *P, const double *theta, int theta_cols, int n_rows, double *out) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    for (int r = 0; r < n_rows; r++) {
        bl_trig_into(&theta[r * theta_cols], theta_cols, s, c);
        bl_mass_matrix_into(P, s, c, &out[r * n * n], n);
    }
}

void bl_bias_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta,
                   int dtheta_cols, double *out, int out_cols) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    for (int r = 0; r < n_rows; r++) {
        bl_trig_into(&theta[r * theta_cols], theta_cols, s, c);
        bl_bias_into(P, s, c, &dtheta[r * dtheta_cols], &out[r * out_cols]);
    }
}

void bl_impact_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta,
                     int dtheta_cols, double *dtheta_plus, int dtheta_plus_cols, double *impulse, int impulse_cols,
                     double *base_velocity, int base_velocity_cols) {
    int n = (int)P[0];
    STACK(s, n);
    STACK(c, n);
    STACK(Da, (n + 2) * (n + 2));
    STACK(X, 4 * (n + 2));
    for (int r = 0; r < n_rows; r++) {
        double *dtp = &dtheta_plus[r * dtheta_plus_cols];
        double *imp = &impulse[r * impulse_cols];
        double *vb = &base_velocity[r * base_velocity_cols];
        if (!bl_impact_into(P, &theta[r * theta_cols], &dtheta[r * dtheta_cols], dtp, imp, vb, s, c, Da, n + 2, X,
                            n + 2)) {
            for (int i = 0; i < dtheta_plus_cols; i++) dtp[i] = NAN;
            for (int i = 0; i < impulse_cols; i++) imp[i] = NAN;
            for (int i = 0; i < base_velocity_cols; i++) vb[i] = NAN;
        }
    }
}

/* ---- the building blocks, exported (see HOT above) ---------------------------------------- */

void bl_trig(const double *theta, double *s, double *c, int n) { trig_(theta, s, c, n); }
void bl_shifted(double si, double ci, double d, double *s_out, double *c_out) { shifted_(si, ci, d, s_out, c_out); }
void bl_shift_trig(const double *s0, const double *c0, const double *theta, const double *k, double a, double *s, double *c, int n) { shift_trig_(s0, c0, theta, k, a, s, c, n); }
double bl_mass_entry(const double *P, const double *s, const double *c, int n, int i, int j) { return mass_entry_(P, s, c, n, i, j); }
void bl_mass_lower(const double *P, const double *s, const double *c, double *D, int d_cols, int n) { mass_lower_(P, s, c, D, d_cols, n); }
double bl_bias_row(const double *P, const double *s, const double *c, const double *v, int off, int n, int i) { return bias_row_(P, s, c, v, off, n, i); }
double bl_force_row(const double *P, const double *tau, int n, int k, int i) { return force_row_(P, tau, n, k, i); }
void bl_force_rows(const double *P, const double *tau, double *F, int n, int k) { force_rows_(P, tau, F, n, k); }
int bl_ldl_solve(double *A, int a_cols, double *b, int n) { return ldl_solve_(A, a_cols, b, n); }
void bl_ldl_resolve(const double *L, int l_cols, double *b, int n) { ldl_resolve_(L, l_cols, b, n); }
int bl_schur5_solve(double *A, int a_cols, double *b) { return schur5_solve_(A, a_cols, b); }
void bl_point(const double *P, int row_offset, const double *s, const double *c, const double *dtheta, double *pos, double *vel, int n) { point_(P, row_offset, s, c, dtheta, pos, vel, n); }
void bl_ground_reaction(const double *P, const double *s, const double *c, const double *dtheta, const double *ddtheta, double *out, int n) { ground_reaction_(P, s, c, dtheta, ddtheta, out, n); }
void bl_flight_mass_matrix(const double *P, const double *s, const double *c, double *Da, int da_cols, int n) { flight_mass_matrix_(P, s, c, Da, da_cols, n); }
int bl_solve5(double *A, int a_cols, double *b) { return solve5_(A, a_cols, b); }
