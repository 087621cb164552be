/* run.c: one job from fill to summary: the sample schedule (t = 0, then
 * every sample_ds of piston travel) and the stop criterion (the provisional
 * plug length reaches L_stop, or the piston reaches s_max).  The schedule
 * is a function of the step counter and the samples taken, so a run loaded
 * from a checkpoint continues on the same schedule. */
#include <math.h>

#include "grainpress/alloc.h"
#include "run_impl.h"

int64_t gp_run_step_at(const gp_run *r, double s) {
  const double per_step = gp_params_piston_speed(gp_sim_params(r->sim)) * gp_sim_dt(r->sim);
  return gp_sim_settle_steps(r->sim) + (int64_t)llround(s / per_step);
}

static void run_derive(gp_run *r) {
  const gp_params *p = gp_sim_params(r->sim);
  double per_step = gp_params_piston_speed(p) * gp_sim_dt(r->sim);
  r->sample_every = (int64_t)llround(p->sample_ds / per_step);
  if (r->sample_every < 1) r->sample_every = 1;
  r->last_step = gp_run_step_at(r, p->s_max);
}

gp_run *gp_run_wrap(gp_sim *s, gp_observer *o, int done) {
  gp_run *r = gp_calloc(1, sizeof *r, "run");
  r->sim = s;
  r->obs = o;
  r->done = done;
  run_derive(r);
  return r;
}

gp_rc gp_run_create(const gp_params *p, int threads, gp_run **out, gp_error *err) {
  *out = NULL;
  gp_sim *s = NULL;
  gp_rc rc = gp_sim_create(p, &s, err);
  if (rc) return rc;
  gp_sim_set_threads(s, threads);
  gp_observer *o = gp_observer_create(gp_sim_params(s));
  *out = gp_run_wrap(s, o, 0);
  return GP_OK;
}

void gp_run_destroy(gp_run *r) {
  if (!r) return;
  gp_sim_destroy(r->sim);
  gp_observer_destroy(r->obs);
  gp_free(r);
}

gp_sim *gp_run_sim(const gp_run *r) { return r->sim; }
gp_observer *gp_run_observer(const gp_run *r) { return r->obs; }
int64_t gp_run_last_step(const gp_run *r) { return r->last_step; }
int gp_run_done(const gp_run *r) { return r->done; }

int64_t gp_run_next_sample_step(const gp_run *r) {
  int64_t s0 = gp_sim_settle_steps(r->sim);
  size_t n = gp_observer_count(r->obs);
  if (n == 0) return s0;
  int64_t last = gp_observer_get(r->obs, n - 1)->step;
  int64_t k = (last - s0) / r->sample_every + 1;
  int64_t next = s0 + k * r->sample_every;
  return next > r->last_step && last < r->last_step ? r->last_step : next;
}

static int stop_reached(const gp_run *r) {
  const gp_params *p = gp_sim_params(r->sim);
  if (gp_sim_step_count(r->sim) >= r->last_step) return 1;
  if (p->L_stop > 0 && gp_observer_count(r->obs) > 1) {
    gp_front f;
    gp_observer_provisional(r->obs, &f);
    if (isfinite(f.L_direct) && f.L_direct >= p->L_stop) return 1;
  }
  return 0;
}

gp_rc gp_run_advance(gp_run *r, int64_t max_steps, gp_sample_cb cb, void *ctx, int *done,
                     gp_error *err) {
  gp_rc rc = GP_OK;
  int64_t budget = max_steps;
  while (!r->done && budget > 0) {
    int64_t step = gp_sim_step_count(r->sim);
    int64_t target = gp_run_next_sample_step(r);
    int64_t to_go = target - step;
    if (to_go > budget) {
      rc = gp_sim_step(r->sim, budget, err);
      break;
    }
    if (to_go > 1) {
      rc = gp_sim_step(r->sim, to_go - 1, err);
      if (rc) break;
    }
    if (to_go < 1) { /* settle_steps >= 1 and samples only move forward */
      rc = gp_error_set(err, GP_ERR_INTERNAL, "sample schedule at step %lld points back to %lld",
                        (long long)step, (long long)target);
      break;
    }
    /* the sample's contacts come from the force evaluation of its own step */
    gp_sim_record_contacts(r->sim, 1);
    rc = gp_sim_step(r->sim, 1, err);
    gp_sim_record_contacts(r->sim, 0);
    if (rc) break;
    budget -= to_go;
    rc = gp_observer_sample(r->obs, r->sim, err);
    if (rc) break;
    if (stop_reached(r)) r->done = 1;
    if (cb && cb(ctx, r, gp_observer_count(r->obs) - 1)) break;
  }
  *done = r->done;
  return rc;
}
