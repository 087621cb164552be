/* model/implicit.h: the implicit_damping integrator's solve
 * (model/implicit.c, docs/physics.md "Implicit damping").  Its scratch,
 * gp_damp, is part of the state (model/state.h); nothing of it is primary
 * state. */
#ifndef GP_MODEL_IMPLICIT_H
#define GP_MODEL_IMPLICIT_H

#include "model/state.h"

/* Solve (M + dt C) dv = dt f for the velocity change dv of a step, C the
 * normal dashpots of the touching pairs (the threads' dp lists) and of the
 * walls (wall_touch), f = s->f the total force with the dashpots at the
 * half-step velocity; then s->f = M dv / dt, the piston correction in s->dm
 * and the contact records corrected.  Serial; called by one thread. */
void gp_implicit_solve(gp_sim *s);
/* Size s->dm for s->n grains (kept when already so sized); free it. */
void gp_implicit_prepare(gp_sim *s);
void gp_implicit_free(gp_sim *s);

#endif
