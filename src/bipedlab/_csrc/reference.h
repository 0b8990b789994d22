/* bipedlab C core, leaf: the reference evaluator (a port of gaits/reference.py). */
#ifndef BIPEDLAB_REFERENCE_H
#define BIPEDLAB_REFERENCE_H

/* reference.reference_eval: q_d, dq_d, ddq_d of a packed StepReference at time t since the
 * step began (Tzafestas et al. 1996, §4.1: one table per step index, end values held). */
void bl_reference_eval(const double *rp, double t, int step, double *q, double *dq, double *ddq);

/* reference.reference_eval_at: the same with the stance foot at x (m), read by a reference with
 * landing feedback (the step's table blended at the foot's place on its tread). */
void bl_reference_eval_at(const double *rp, double t, int step, double x, double *q, double *dq, double *ddq);

#endif
