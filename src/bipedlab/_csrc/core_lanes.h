/* The scalar loop's pieces the C lane loop calls (defined at the end of core.c): thin
 * wrappers of core.c's own static functions, so that the hybrid logic exists once. Arguments
 * as in core.h; an event, impact or log array is (pointer, cols, rows). See lanes.h. */
#ifndef BIPEDLAB_CORE_LANES_H
#define BIPEDLAB_CORE_LANES_H

/* _core._measure */
void bl_lane_measure(const double *Ps, int ps_cols, const double *T, const double *O, const double *X,
                     double *meas, const double *noise, int n);
/* _core._log */
void bl_lane_log_row(double *X, double *Lgp, int lg_cols, int lg_rows, const double *tau, const double *qd,
                     const double *dqd, const double *e, const double *cs, int n, int n_in, int n_cs);
/* _core._log_reaction */
void bl_lane_log_reaction(const double *Ps, int ps_cols, double *Lgp, int lg_cols, int lg_rows, int row,
                          int stance, double *rr, const double *tau, int n, double *s, double *c, double *D,
                          int d_cols, double *acc);
/* _core._accelerometer */
void bl_lane_accelerometer(const double *Ps, int ps_cols, double *X, const double *tau, int n, double *s,
                           double *c, double *D, int d_cols, double *acc);
/* _core._terminate */
void bl_lane_terminate(double *X, double *Evp, int ev_cols, int ev_rows, int status, int kind, double value);
/* _core._guard */
double bl_lane_guard(const double *P, const double *T, const double *X, const double *x, int n, double *pos,
                     double *vel, const double *s, const double *c);
/* _core._monitor_contact_on (the scalar advance's contact monitor) */
void bl_lane_monitor_contact(const double *P, const double *T, const double *O, double *X, double *Evp,
                             int ev_cols, int ev_rows, const double *x, const double *acc0, int n, const double *s,
                             const double *c, double *R);
/* _core._monitor_state */
void bl_lane_monitor_state(const double *P, const double *T, const double *O, double *X, double *Evp, int ev_cols,
                           int ev_rows, const double *x, int n, const double *s, const double *c, double *pos,
                           double *vel);
/* _core.advance on workspaces carved from the robot's scratch; rr (2): the logged reaction, in and out. */
int bl_lane_advance(const double *Ps, int ps_cols, const double *T, const double *RL, const double *O, double *X,
                    double *Evp, int ev_cols, int ev_rows, double *Imp, int im_cols, int im_rows, const double *tau,
                    double t_target, int n, double *scratch, double *rr);
/* _core._begin_sample (bl_drive's own): BL_GO, or BL_DONE, BL_BUFFER_FULL, BL_NEED_TAU to hand back. */
int bl_lane_begin_sample(const double *Ps, int ps_cols, const double *T, const double *O, const double *LIM,
                         double *X, double *Lgp, int lg_cols, int lg_rows, double *Evp, int ev_cols, int ev_rows,
                         int im_rows, int kind, const double *cp, int n_cp, double *cs, int n_cs, double *rp,
                         const double *noise_meas, int nm_cols, int nm_rows, const double *noise_tau, int nt_cols,
                         const double *ext, double *meas, double *wk, double *tau, double *qd, double *dqd,
                         double *e, double *rr, double *s, double *c, double *D, double *acc, int n, int n_in);
/* _core._end_sample (bl_drive's own): BL_DONE when the run ended, else BL_GO. */
int bl_lane_end_sample(int code, const double *Ps, int ps_cols, const double *O, double *X, double *Lgp, int lg_cols,
                       int lg_rows, int row, int stance, int kind, const double *cp, double *cs, int n_cs, double *rr,
                       double *tau, double *qd, double *dqd, double *e, double *s, double *c, double *D, double *acc,
                       int n, int n_in);

#endif
