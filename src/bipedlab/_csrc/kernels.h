/* bipedlab C core, leaf: the dynamics kernels (a line-by-line port of dynamics/kernels.py).
 *
 * Conventions (docs: the header of each function names the numba function it mirrors):
 *  - bl_NAME mirrors kernels.NAME, with the same arguments in the same order; a private
 *    numba helper _NAME becomes bl_NAME (its leading underscore dropped: no public function
 *    shares the stem). numba entry points that allocate (impact, forward_dynamics,
 *    swing_foot, the *_batch) take no scratch and use arrays on the stack (C99 VLAs).
 *  - Arrays are C-contiguous float64. A 2-D array is its first element plus its column count
 *    right after it (`double *D, int d_cols`); where numba reads `.shape[0]` an explicit
 *    length follows (`const double *theta, int n_theta`). Booleans are returned as int.
 *  - P is the packed coefficient array of dynamics/layout.py:
 *    [n, g, m_total, n_inputs, sx(n), sy(n), M(n*n), mu(n), A_foot(n), A_hip(n), E(n*n_in),
 *     R(n*n), n_watched, watched rows].
 *  - The arithmetic is the numba code's, in the same order (no reassociation): agreement to
 *    rounding. Compile with -O3 -fno-math-errno, never -ffast-math.
 */
#ifndef BIPEDLAB_KERNELS_H
#define BIPEDLAB_KERNELS_H

#include <stdint.h>

/* Offset of sx in P (dynamics/layout.py HEADER). */
#define BL_HEADER 4
/* Largest |delta| for which the angle-addition stages use their series (kernels.SHIFT_MAX). */
#define BL_SHIFT_MAX 0.05
/* Largest |delta| for which the shorter series (to delta^5, delta^6) is used (D41). */
#define BL_SHIFT_SHORT 0.006
/* Smallest det / (product of the diagonal) the 5 x 5 block solve trusts (SCHUR_MIN_RATIO). */
#define BL_SCHUR_MIN_RATIO 1e-2

/* Offsets of P's blocks for n links (kernels._off): sx, sy, M, mu, foot, hip, E. */
typedef struct {
    int sx, sy, M, mu, foot, hip, E;
} bl_offsets;

/* kernels._off: the offsets of the blocks of P for n links. */
static inline bl_offsets bl_off(int n) {
    bl_offsets o;
    o.sx = BL_HEADER;
    o.sy = o.sx + n;
    o.M = o.sy + n;
    o.mu = o.M + n * n;
    o.foot = o.mu + n;
    o.hip = o.foot + n;
    o.E = o.hip + n;
    return o;
}

/* kernels._dims: (n links, n inputs) from P's header, via out-pointers. */
static inline void bl_dims(const double *P, int *n, int *k) {
    *n = (int)P[0];
    *k = (int)P[3];
}

/* kernels.relative_map_offset: offset of R (q = R theta, n x n) in P. */
static inline int bl_relative_map_offset(const double *P) {
    int n = (int)P[0], k = (int)P[3];
    return bl_off(n).E + n * k;
}

/* kernels.watched_offset: offset of the watched-point block (count, then rows of A). */
static inline int bl_watched_offset(const double *P) {
    int n = (int)P[0];
    return bl_relative_map_offset(P) + n * n;
}

/* ---- building blocks the simulator loop calls directly (numba: inlined helpers) ---- */

/* kernels._trig: s_i = sin(theta_i), c_i = cos(theta_i), i < n. */
void bl_trig(const double *theta, double *s, double *c, int n);

/* kernels._shifted: (sin, cos) of theta + d from si, ci of theta, |d| <= BL_SHIFT_MAX. */
void bl_shifted(double si, double ci, double d, double *s_out, double *c_out);

/* kernels._shift_trig: s, c of theta0 + a k by angle addition (series), libm beyond SHIFT_MAX. */
void bl_shift_trig(const double *s0, const double *c0, const double *theta, const double *k, double a,
                   double *s, double *c, int n);

/* kernels._mass_entry: D_ij (i < j) = M_ij px_ij cos(theta_i - r_ij theta_j) (Tzafestas eq. (7)). */
double bl_mass_entry(const double *P, const double *s, const double *c, int n, int i, int j);

/* kernels._mass_lower: the diagonal and lower triangle of D (Tzafestas eq. (7)). */
void bl_mass_lower(const double *P, const double *s, const double *c, double *D, int d_cols, int n);

/* kernels._bias_row: (h + G)_i, rates v[off : off + n] (Tzafestas eq. (8), (9)). */
double bl_bias_row(const double *P, const double *s, const double *c, const double *v, int off, int n, int i);

/* kernels._force_row: (E tau)_i (Tzafestas eq. (10)). */
double bl_force_row(const double *P, const double *tau, int n, int k, int i);

/* kernels._force_rows: F[:n] = E tau, F[n:2n] = -g mu (Tzafestas eq. (9), (10)). */
void bl_force_rows(const double *P, const double *tau, double *F, int n, int k);

/* kernels._ldl_solve: A = L diag(d) L^T in place, b becomes x; 0 if A is not SPD. */
int bl_ldl_solve(double *A, int a_cols, double *b, int n);

/* kernels._ldl_resolve: solve again with the factor _ldl_solve left in A. */
void bl_ldl_resolve(const double *L, int l_cols, double *b, int n);

/* kernels._schur5_solve: 5 x 5 SPD solve by a 2 + 3 Schur block elimination;
 * 1 solved, -1 not SPD, 0 declined (ill-conditioned block, A and b untouched). */
int bl_schur5_solve(double *A, int a_cols, double *b);

/* kernels._solve5: bl_schur5_solve, or LDL^T where it declines; 0 if A is not SPD. */
int bl_solve5(double *A, int a_cols, double *b);

/* kernels._point: position and velocity of the point whose A-row starts at P[row_offset]. */
void bl_point(const double *P, int row_offset, const double *s, const double *c, const double *dtheta,
              double *pos, double *vel, int n);

/* kernels._ground_reaction: R = m (a_G + g e_y) (Chevallereau et al. 2004, eq. (11)-(12)). */
void bl_ground_reaction(const double *P, const double *s, const double *c, const double *dtheta,
                        const double *ddtheta, double *out, int n);

/* kernels._flight_mass_matrix: D_a written in full (Tzafestas eq. (15)). */
void bl_flight_mass_matrix(const double *P, const double *s, const double *c, double *Da, int da_cols, int n);

/* ---- entry points (numba: kernels.<name>) ---- */

/* kernels.trig_into. */
void bl_trig_into(const double *theta, int n_theta, double *s, double *c);

/* kernels.shift_trig_into. */
void bl_shift_trig_into(const double *s0, const double *c0, const double *theta, int n_theta, const double *k,
                        double a, double *s, double *c);

/* kernels.mass_matrix_into: D (full, n x n) (Tzafestas eq. (7)). */
void bl_mass_matrix_into(const double *P, const double *s, const double *c, double *D, int d_cols);

/* kernels.bias_into: out = h + G (Tzafestas eq. (6), (8), (9)). */
void bl_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out);

/* kernels.gravity_into: G_j = -g mu_j sy_j sin theta_j (Tzafestas eq. (9)). */
void bl_gravity_into(const double *P, const double *s, double *out);

/* kernels.coriolis_into: C_ij = Gamma_ijj dtheta_j (C dtheta = h). */
void bl_coriolis_into(const double *P, const double *s, const double *c, const double *dtheta, double *C,
                      int c_cols);

/* kernels.state_derivative_trig_into: dx = (dtheta, theta_ddot), s, c of theta given; 0 if D not SPD. */
int bl_state_derivative_trig_into(const double *P, const double *x, const double *s, const double *c,
                                  const double *tau, double *dx, double *D, int d_cols, double *acc);

/* kernels.state_derivative_forced_into: the integrator's derivative with the force rows F (2n)
 * of bl_force_rows given (F may be dx); 0 if D not SPD (Tzafestas eq. (11)). */
int bl_state_derivative_forced_into(const double *P, const double *x, const double *s, const double *c,
                                    const double *F, double *dx, double *D, int d_cols, double *acc);

/* kernels.state_derivative_fused_into: force rows into dx, then the forced derivative. */
int bl_state_derivative_fused_into(const double *P, const double *x, const double *s, const double *c,
                                   const double *tau, double *dx, double *D, int d_cols, double *acc);

/* kernels.force_rows_into: F = (E tau, -g mu). */
void bl_force_rows_into(const double *P, const double *tau, double *F);

/* kernels.state_derivative_into: as _trig_into, computing s, c of x[:n]. */
int bl_state_derivative_into(const double *P, const double *x, const double *tau, double *dx, double *s,
                             double *c, double *D, int d_cols, double *acc);

/* kernels.ldl_solve_into: A x = b in place for SPD A (n x n block); 0 if not SPD. */
int bl_ldl_solve_into(double *A, int a_cols, double *b, int n);

/* kernels.schur5_solve_into: bl_solve5 as an entry point. */
int bl_schur5_solve_into(double *A, int a_cols, double *b);

/* kernels.forward_dynamics_into: theta_ddot = D^-1 (E tau - h - G) (Tzafestas eq. (11)); 0 if D not SPD. */
int bl_forward_dynamics_into(const double *P, const double *theta, const double *dtheta, const double *tau,
                             double *out, double *s, double *c, double *D, int d_cols);

/* kernels.forward_dynamics_generalized_into: theta_ddot = D^-1 (T - h - G). */
int bl_forward_dynamics_generalized_into(const double *P, const double *theta, const double *dtheta,
                                         const double *force, double *out, double *s, double *c, double *D,
                                         int d_cols);

/* kernels.forward_dynamics: out = theta_ddot, NaN if D is singular (numba allocates out). */
void bl_forward_dynamics(const double *P, const double *theta, const double *dtheta, const double *tau,
                         double *out);

/* kernels.point_into. */
void bl_point_into(const double *P, int row_offset, const double *s, const double *c, const double *dtheta,
                   double *pos, double *vel);

/* kernels.swing_foot: swing-foot position and velocity (Tzafestas eq. (1)-(2)); numba returns (pos, vel). */
void bl_swing_foot(const double *P, const double *theta, const double *dtheta, double *pos, double *vel);

/* kernels.flight_mass_matrix_into: D_a, coordinates (theta, x_b, y_b) (Tzafestas eq. (15)). */
void bl_flight_mass_matrix_into(const double *P, const double *s, const double *c, double *Da, int da_cols);

/* kernels.flight_bias_into: h_a + G_a (Tzafestas eq. (14), (17)). */
void bl_flight_bias_into(const double *P, const double *s, const double *c, const double *dtheta, double *out);

/* kernels.impact_into: rigid inelastic impact (Tzafestas eq. (18)-(20), App. 4; Chevallereau
 * eq. (15)-(20)); workspace s, c (n), Da (n+2 x n+2), X (4 x n+2); 0 if singular. */
int bl_impact_into(const double *P, const double *theta, const double *dtheta, double *dtheta_plus,
                   double *impulse, double *base_velocity, double *s, double *c, double *Da, int da_cols,
                   double *X, int x_cols);

/* kernels.impact: numba returns (dtheta_plus, impulse, base_velocity, ok): the arrays via
 * out-pointers, ok returned. */
int bl_impact(const double *P, const double *theta, const double *dtheta, double *dtheta_plus, double *impulse,
              double *base_velocity);

/* kernels.ground_reaction_into (Chevallereau eq. (11)-(12)). */
void bl_ground_reaction_into(const double *P, const double *s, const double *c, const double *dtheta,
                             const double *ddtheta, double *out);

/* kernels.regressor_into: Y with Y p = D ddtheta + h + G (Yang eq. (2), (9)); cols is the
 * engine's int64 (n_cols x 3) array of (i, j, kind). */
void bl_regressor_into(const double *P, const int64_t *cols, int cols_cols, int n_cols, const double *s,
                       const double *c, const double *dtheta, const double *ddtheta, double *Y, int y_cols);

/* kernels.relative_into: q = R theta (Tzafestas eq. (A7)). */
void bl_relative_into(const double *P, const double *theta, double *q);

/* kernels.forward_dynamics_batch: row-wise; rows with a singular D become NaN. theta, dtheta,
 * tau, out are (n_rows x cols) arrays. */
void bl_forward_dynamics_batch(const double *P, const double *theta, int theta_cols, int n_rows,
                               const double *dtheta, int dtheta_cols, const double *tau, int tau_cols,
                               double *out, int out_cols);

/* kernels.mass_matrix_batch: out (n_rows x n x n, contiguous). */
void bl_mass_matrix_batch(const double *P, const double *theta, int theta_cols, int n_rows, double *out);

/* kernels.bias_batch: out (n_rows x n). */
void bl_bias_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta,
                   int dtheta_cols, double *out, int out_cols);

/* kernels.impact_batch: rows that fail become NaN. */
void bl_impact_batch(const double *P, const double *theta, int theta_cols, int n_rows, const double *dtheta,
                     int dtheta_cols, double *dtheta_plus, int dtheta_plus_cols, double *impulse, int impulse_cols,
                     double *base_velocity, int base_velocity_cols);

#endif
