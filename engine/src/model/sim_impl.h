/* model/sim_impl.h: the life of a gp_sim inside the engine (model/sim.c):
 * a bare sim for the checkpoint loader, the per-thread buffers an
 * evaluation needs, one force evaluation outside the step loop, and the
 * release of everything a sim holds.  The public handle is
 * grainpress/sim.h; the struct is model/state.h. */
#ifndef GP_MODEL_SIM_IMPL_H
#define GP_MODEL_SIM_IMPL_H

#include "grainpress/error.h"
#include "grainpress/params.h"
#include "model/state.h"

/* A bare sim with params resolved and derived fields set, no grains;
 * the checkpoint loader fills grains and history into it.  *out is NULL
 * on error. */
gp_rc gp_sim_create_empty(const gp_params *p, gp_sim **out, gp_error *err);
/* (Re)allocate the per-thread force buffers for s->threads and s->n, and
 * prune the list for that thread count if it is not pruned so already. */
void gp_sim_prepare_threads(gp_sim *s);
/* Forces and torques at the current state, updating histories: one
 * evaluation in a parallel region of its own (gp_forces_in_region). */
void gp_forces_compute(gp_sim *s);
/* Free the grain arrays, the neighbour list, the thread buffers and the
 * implicit solve's scratch; leaves s itself to the caller. */
void gp_sim_free_arrays(gp_sim *s);

#endif
