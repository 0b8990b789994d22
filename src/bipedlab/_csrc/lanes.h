/* The C lane loop: a line-by-line port of sim/_lanes_loop.py and of the lane plant of
 * dynamics/lanes.py (rk4_record and what it calls), D40 (clanes).
 *
 * Up to BL_LANES robots of one structure, control period and substep (a "group") take their
 * samples side by side: each sample begins as bl_drive's (measure, control, limit, log), the
 * plants of the group advance together over the sample, one per SIMD lane, recording every
 * substep, and each robot's substeps are screened (vectorised) or replayed through the scalar
 * loop's own monitors (core_lanes.h); a robot whose substep is not routine hands over to the
 * scalar advance. Conventions as in core.h; the batch's 2-D arrays (log, events, impacts,
 * noise) are stacked row-wise, each robot's rows [off[i], off[i + 1]), as the numba loop's. */
#ifndef BIPEDLAB_LANES_H
#define BIPEDLAB_LANES_H

#include <stdint.h>

#include "core.h"

/* bl_lanes_drive_group's return codes (the robots' own codes go to codes[]). */
#define BL_LANES_OK 0
#define BL_LANES_NO_SIZE 1    /* no generated lane code for the model's (links, inputs) */
#define BL_LANES_NO_MEMORY 2  /* the record buffers could not be allocated */
#define BL_LANES_BAD_SCRATCH 3

/* _lanes_loop.drive_group_<n>_<k>: run robots members[:count] (indices into the batch's
 * arrays) to the end of their runs, their plants in lanes; codes[i] gets robot i's code
 * (BL_DONE, or BL_BUFFER_FULL for a run to be continued alone). steps: substeps per full
 * sample (O_DT / O_H). Ps: (N, 2, ps_cols); O, LIM, X, ext, meas, scratch: one row per robot
 * of the given widths; T, cp, cs, rp: flat with offsets (N + 1); Lg, Ev, Im, nm (measurement
 * noise), nt (torque noise): row-wise, offsets in rows. */
BL_EXPORT int bl_lanes_drive_group(const int64_t *members, int count, const double *Ps, int ps_cols,
                                   const double *T, const int64_t *t_off, const double *RL, const double *O,
                                   int o_cols, const double *LIM, int lim_cols, double *X, int x_cols, double *Lg,
                                   const int64_t *lg_off, int lg_cols, double *Ev, const int64_t *ev_off,
                                   int ev_cols, double *Im, const int64_t *im_off, int im_cols, const int64_t *kinds,
                                   const double *cp, const int64_t *cp_off, double *cs, const int64_t *cs_off,
                                   double *rp, const int64_t *rp_off, const double *nm, const int64_t *nm_off,
                                   int nm_cols, const double *nt, const int64_t *nt_off, int nt_cols,
                                   const double *ext, int ext_cols, double *meas, int meas_cols, double *scratch,
                                   int scratch_cols, int64_t *codes, int steps);

/* lanes.rk4_record for the generated sizes: B (rows x LANES, the lane layout), X (2n x LANES)
 * in place, the record Rx, Ra, Rs, Rc, Rok as there; BL_LANES_NO_SIZE for another size. */
BL_EXPORT int bl_lanes_rk4_record(double *B, double *X, double h, int steps, int n, int k, double *Rx, double *Ra,
                                  double *Rs, double *Rc, double *Rok);

/* _lanes_loop._screen: bad[q] = 0.0 where every recorded substep of lane q is clearly
 * routine for the monitors (M: the screen's buffer, screen_rows(n) x LANES). */
BL_EXPORT int bl_lanes_screen(const double *M, const double *Rx, const double *Ra, const double *Rs,
                              const double *Rc, const double *Rok, int steps, int n, int nw, double *bad);

/* lanes.sincos_into: s, c = sin x, cos x elementwise with the lanes' polynomial (libm beyond
 * SINCOS_MAX or for NaN). */
BL_EXPORT void bl_lanes_sincos_into(const double *x, int count, double *s, double *c);

#endif
