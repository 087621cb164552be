/* grainpress/run.h: one job from fill to summary.  A gp_run owns a sim and
 * its observer and advances them on the sample schedule (a sample at t = 0
 * and every sample_ds of piston travel) until the stop criterion.  The
 * checkpoint saves and restores a gp_run whole. */
#ifndef GRAINPRESS_RUN_H
#define GRAINPRESS_RUN_H

#include <stdint.h>

#include "grainpress/error.h"
#include "grainpress/observe.h"
#include "grainpress/params.h"
#include "grainpress/sim.h"

typedef struct gp_run gp_run;

/* Called after each new sample (index i of the observer); non-zero stops the advance. */
typedef int (*gp_sample_cb)(void *ctx, const gp_run *run, size_t i);

gp_rc gp_run_create(const gp_params *p, int threads, gp_run **out, gp_error *err);
void gp_run_destroy(gp_run *r);

/* Advance at most max_steps steps (or until done), calling cb after each
 * sample.  Returns GP_OK; *done is 1 when the stop criterion is met.
 * A stop requested by cb returns GP_OK with *done 0. */
gp_rc gp_run_advance(gp_run *r, int64_t max_steps, gp_sample_cb cb, void *ctx, int *done,
                     gp_error *err);

gp_sim *gp_run_sim(const gp_run *r);
gp_observer *gp_run_observer(const gp_run *r);
/* The step of the next sample. */
int64_t gp_run_next_sample_step(const gp_run *r);
/* The last step this run will take (from s_max) */
int64_t gp_run_last_step(const gp_run *r);
/* The step at which the piston has travelled s: the settling steps, then
 * s over the piston's travel a step, rounded (the clock of the samples and
 * of s_max; gp_run_last_step is gp_run_step_at(r, s_max)). */
int64_t gp_run_step_at(const gp_run *r, double s);
/* 1 once the stop criterion is met. */
int gp_run_done(const gp_run *r);

/* Used by the checkpoint loader: a run around an existing sim and observer
 * (ownership passes to the run). */
gp_run *gp_run_wrap(gp_sim *s, gp_observer *o, int done);

#endif
