/* model/forces.h: the fast force loop (model/forces.c): the pairs of the
 * pruned list, the walls and gravity, summed in a fixed order so that a
 * run is bitwise the same on any number of threads.  The contact law
 * itself is model/contact.h; one evaluation outside a parallel region is
 * gp_forces_compute (model/sim_impl.h), the O(N^2) reference
 * gp_sim_forces_reference (forces_ref.c). */
#ifndef GP_MODEL_FORCES_H
#define GP_MODEL_FORCES_H

#include <stdint.h>

#include "model/state.h"

/* The next step's drift done by the per-grain pass (gp_drift_chunk) of an
 * explicit step: both as the step loop's drift would take it, and each
 * thread's largest squared displacements, raised into md (from xref) and
 * mq (from xp), which the caller zeroes. */
typedef struct gp_drift_next {
  int both;
  double md, mq;
} gp_drift_next;

/* Forces and torques at the current state, updating histories, called by
 * every thread inside an enclosing parallel region of s->threads threads,
 * at step `step` (the piston, gravity and growth phase are taken at it;
 * s->step is not read).  Ends with the per-thread results combined;
 * returns, in every thread alike, 1 when the evaluation found an unhealthy
 * grain or an overlap above overlap_max.  There is no barrier at the end:
 * s's scalars and contact list, stored by thread 0, are complete for the
 * other threads only after their next barrier (or after the region).
 * step_end: also the closing half kick of the step and the piston-force
 * running sum (gp_sim_step), saving the step loop a pass.  next (NULL for
 * none; ignored under implicit_damping, which kicks after its solve): also
 * the next step's first half kick and drift, each thread of its own grains
 * once their forces are done, saving the step loop another pass.  The
 * grains then stand at the next step's positions, so after an unhealthy
 * evaluation only the health message's positions, kept at evaluation
 * (ov_x, bad_x), are the step's own. */
int gp_forces_in_region(gp_sim *s, int64_t step, int step_end, gp_drift_next *next);

#endif
