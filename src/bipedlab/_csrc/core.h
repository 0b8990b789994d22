/* The compiled hybrid-simulation loop: a line-by-line C port of bipedlab/sim/_core.py.
 *
 * Every function mirrors the numba function of the same name, prefixed bl_, with the same
 * arguments in the same order; 2-D arrays are a pointer to their first element followed by
 * their column count, and where the numba code reads an array's .shape[0] an int length
 * follows (after the column count for a 2-D array). See docs/compiled-core.md. */
#ifndef BIPEDLAB_CORE_H
#define BIPEDLAB_CORE_H

#include "schema.h"

#ifdef _WIN32
#define BL_EXPORT __declspec(dllexport)
#else
#define BL_EXPORT __attribute__((visibility("default")))
/* dynamics/engine.py's checked forward dynamics: 0 ok, 1 non-finite input, 2 singular. */
BL_EXPORT int bl_checked_forward_dynamics(const double *P, const double *theta, const double *dtheta,
                                          const double *tau, double *out, double *ws, int n, int n_in);

#endif

/* Floats of scratch bl_drive carves its workspaces from (_core.scratch_size). */
BL_EXPORT int bl_scratch_size(int n, int n_in);

/* _core.drive: run samples until the run ends (DONE), a Python controller is needed
 * (NEED_TAU) or a buffer is full (BUFFER_FULL). */
BL_EXPORT int bl_drive(const double *Ps, int ps_cols, const double *T, const double *RL, const double *O,
                       const double *LIM, double *X, double *Lg, int lg_cols, int lg_rows, double *Ev,
                       int ev_cols, int ev_rows, double *Im, int im_cols, int im_rows, int kind, const double *cp, int n_cp,
                       double *cs, int n_cs, double *rp, const double *noise_meas, int nm_cols, int nm_rows,
                       const double *noise_tau, int nt_cols, const double *ext, double *meas, double *scratch,
                       int n_scratch);

/* _core.rk4_step: one RK4 substep with the torques tau held (xout must not be x). */
BL_EXPORT int bl_rk4_step(const double *P, const double *x, const double *tau, double h, int n, double *xout,
                          double *W, int w_cols, double *s, double *c, double *D, int d_cols, double *acc,
                          double *s0, double *c0);

/* _core.dopri_step: one Dormand-Prince 5(4) step; the error norm through *err. */
BL_EXPORT int bl_dopri_step(const double *P, const double *x, const double *tau, double h, int n, double rtol,
                            double atol, double *xout, double *W, int w_cols, double *s, double *c, double *D,
                            int d_cols, double *acc, double *err);

/* _core.split_log: the log rows' columns into the Result's arrays (stance, step as int64). */
BL_EXPORT void bl_split_log(const double *rows, int rows_cols, int n_rows, int n, int n_in, double *t,
                            long long *stance, long long *step, double *foot, double *reaction, double *theta,
                            double *dtheta, double *tau, double *qd, double *dqd, double *e, double *internal,
                            int n_cs);

/* The log's columns [first, first + count) into out (n_rows x count): one field of the Result (D62). */
BL_EXPORT void bl_log_block(const double *rows, int rows_cols, int n_rows, int first, int count, double *out);

/* The 5-link plant alone: torques replayed with the loop's substep (benchmarks; D41); 0 if not 5 / 4. */
BL_EXPORT int bl_plant_replay(const double *P, const double *taus, int n_samples, const double *x0, double h, int sub,
                              double *X);

/* dynamics/engine.py's checked forward dynamics: 0 ok, 1 non-finite input, 2 singular. */
BL_EXPORT int bl_checked_forward_dynamics(const double *P, const double *theta, const double *dtheta,
                                          const double *tau, double *out, double *ws, int n, int n_in);

#endif
