/* run_impl.h: the inside of gp_run, for run.c and the checkpoint.
 * A run's primary state is its sim, its observer and the done flag; the
 * sample schedule is a function of the step counter. */
#ifndef GP_RUN_IMPL_H
#define GP_RUN_IMPL_H

#include "grainpress/run.h"

struct gp_run {
  gp_sim *sim;
  gp_observer *obs;
  int done;
  int64_t sample_every; /* steps between samples after t = 0 (derived) */
  int64_t last_step;    /* step at s = s_max (derived) */
};

#endif
