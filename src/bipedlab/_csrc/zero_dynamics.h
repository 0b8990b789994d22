/* bipedlab C core, leaf: the zero dynamics of an exactly tracked step (a port of
 * gaits/tzafestas._stance_fall's Python RK4, the walking cycle's search, D61). */
#ifndef BIPEDLAB_ZERO_DYNAMICS_H
#define BIPEDLAB_ZERO_DYNAMICS_H

/* Outcomes of bl_stance_fall. */
#define BL_FALL_TOUCHDOWN 0 /* out = (touchdown time, theta1' there) */
#define BL_FALL_FOOT_LOW 1  /* strict: the swing foot, ahead, went below floor; out[0] = its time */
#define BL_FALL_STOPPED 2   /* theta1' <= 0 after the hold; out[0] = theta1 there */
#define BL_FALL_NO_TOUCHDOWN 3
#define BL_FALL_TOO_LARGE 4 /* more links than the stack arrays hold */

/* tzafestas._stance_fall: integrate x = theta1 under w' (D theta'' + h + G) = 0, theta'' =
 * Rinv [x''; z_d''(t)] (Chevallereau et al. 2004, §III: the 1-DOF reduction) by RK4 of step h
 * from (x0, dx0) until x reaches x_td at or after t_hold, the touchdown refined by a secant on
 * the last step's length. Rinv (n x n), w (n); rp a packed StepReference (its table 0). */
int bl_stance_fall(const double *P, const double *rp, const double *Rinv, const double *w, double x0,
                   double dx0, double x_td, double t_hold, double t_max, double h, int strict, double floor,
                   double *out);

#endif
