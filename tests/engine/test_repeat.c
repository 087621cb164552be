/* Repeatability: the same parameters and seed give a bitwise identical
 * trajectory (1 thread twice, 2 threads twice), and 1 and 2 threads give
 * the same one (forces.c sums each grain's pairs in list order), also when
 * OpenMP gives a 2-thread sim fewer threads than it asked for (a call from
 * inside a parallel region: the seams are then for another split and every
 * pair goes through its ends), and a run of one call the same as one of
 * a step a call.
 * The threads' buffers start on cache lines and fill whole ones. */
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <string.h>

#include "gp_test.h"
#include "testsim.h"

static gp_sim *run(int threads, int64_t steps) {
  gp_sim *s = ts_compaction_sim(threads);
  gp_error e;
  CHECK_OK(gp_sim_step(s, steps, &e), &e);
  return s;
}

#define same ts_same_state

/* run(threads, steps) one step a call: every step ends its call, so no
 * force evaluation does the next step's drift (gp_drift_next). */
static gp_sim *run_stepwise(int threads, int64_t steps) {
  gp_sim *s = ts_compaction_sim(threads);
  gp_error e;
  for (int64_t k = 0; k < steps; k++) CHECK_OK(gp_sim_step(s, 1, &e), &e);
  return s;
}

/* run(2, steps) from one thread of a parallel region, nesting off: the
 * force loop's region gets 1 thread where the sim asks for 2. */
static gp_sim *run_nested(int64_t steps) {
  gp_sim *s = NULL;
  int inner = 0;
  omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    {
      s = run(2, steps);
#pragma omp parallel num_threads(2)
      inner = omp_get_num_threads();
    }
  }
  CHECK(inner == 1);
  return s;
}

int main(void) {
  const int64_t steps = 3000;
  gp_sim *a = run(1, steps), *b = run(1, steps);
  CHECK(gp_sim_rebuilds(a) > 1);
  CHECK(gp_sim_piston_x(a) > 0);
  CHECK(same(a, b));
  gp_sim *c = run(2, steps), *d = run(2, steps);
  CHECK(same(c, d));
  /* the threads' counters share no cache line (false sharing) */
  CHECK(c->ntb == 2 && (uintptr_t)c->tb % GP_CACHE_LINE == 0 &&
        sizeof *c->tb % GP_CACHE_LINE == 0);
  gp_sim_destroy(a);
  gp_sim_destroy(b);
  gp_sim_destroy(c);
  gp_sim_destroy(d);
  gp_sim *s1 = run(1, steps), *s2 = run(2, steps), *s3 = run_nested(steps);
  CHECK(same(s1, s2));
  CHECK(same(s1, s3));
  /* the drift fused into the force pass moves the grains as the step
   * loop's own drift does */
  gp_sim *u1 = run_stepwise(1, steps), *u2 = run_stepwise(2, steps);
  CHECK(same(s1, u1));
  CHECK(same(s2, u2));
  gp_sim_destroy(s1);
  gp_sim_destroy(s2);
  gp_sim_destroy(s3);
  gp_sim_destroy(u1);
  gp_sim_destroy(u2);
  TEST_END();
}
