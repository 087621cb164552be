/* long_checkpoint_cost.c: what a checkpoint of the paper's base case costs
 * ("writes in well under a second").  Base case: D = 5, W = 20
 * (W D = 100), phi0 = 0.5, I = 0.01, the default fill (about 20,000
 * grains), settled under the whole gravity ramp to t = 0 (the state the
 * piston starts from: a bed with its real contact network); then, as an
 * upper bound, every pair of the neighbour list is given a history.  For both states: the median wall time of 5 saves
 * (gp_checkpoint_save: write, fsync, rename, directory fsync), of a load and
 * of a verify, and the file size.  Label "long" (not in CI):
 *   ctest --test-dir build/default -R long_checkpoint_cost --output-on-failure
 * or run build/default/tests/engine_long_checkpoint_cost [steps] [dir]
 * (steps: of settling, default up to t = 0; about 2 minutes on one core). */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "test_checkpoint_util.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_d(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double median5(double *t) {
  qsort(t, 5, sizeof *t, cmp_d);
  return t[2];
}

static size_t saved_pairs(const gp_sim *s) {
  size_t m = 0;
  for (size_t k = 0; k < s->nl.npairs; k++) {
    int nz = s->nl.touching[k];
    for (int c = 0; c < 3 && !nz; c++) nz = s->nl.hist[k].t[c] != 0 || s->nl.hist[k].r[c] != 0;
    m += nz != 0;
  }
  return m;
}

static void measure(const char *what, const gp_run *r, const char *path) {
  gp_error err = {0};
  double ts[5], tl[5], tv[5];
  struct stat st;
  for (int k = 0; k < 5; k++) {
    double t0 = now();
    CHECK_OK(gp_checkpoint_save(r, path, NULL, &err), &err);
    ts[k] = now() - t0;
  }
  for (int k = 0; k < 5; k++) {
    gp_run *q = NULL;
    double t0 = now();
    CHECK_OK(gp_checkpoint_load(path, 1, &q, NULL, &err), &err);
    tl[k] = now() - t0;
    if (k == 0 && q) CHECK(ck_runs_equal(r, q));
    gp_run_destroy(q);
    t0 = now();
    CHECK_OK(gp_checkpoint_verify(path, &err), &err);
    tv[k] = now() - t0;
  }
  CHECK(stat(path, &st) == 0);
  double save = median5(ts);
  printf("%s: %zu grains, %zu saved pair contacts (%zu open), %zu pairs listed\n", what,
         r->sim->n, saved_pairs(r->sim), ck_open_contacts(r->sim), r->sim->nl.npairs);
  printf("  file %.2f MB; save %.3f s (min %.3f, max %.3f), load %.3f s, verify %.3f s "
         "(medians of 5)\n",
         (double)st.st_size / 1e6, save, ts[0], ts[4], median5(tl), median5(tv));
  CHECK(save < 1.0); /* the bound it must keep */
}

int main(int argc, char **argv) {
  long steps = argc > 1 ? atol(argv[1]) : -1; /* -1: up to t = 0 */
  const char *dir = argc > 2 ? argv[2] : ".";
  char path[1024];
  snprintf(path, sizeof path, "%s/cost_base_case.h5", dir);
  gp_params p;
  gp_error err = {0};
  gp_run *r = NULL;
  int done = 0;
  gp_params_defaults(&p);
  CHECK_OK(gp_params_resolve(&p, &err), &err);
  double t0 = now();
  CHECK_OK(gp_run_create(&p, 1, &r, &err), &err);
  if (!r) TEST_END();
  if (steps < 0) steps = (long)gp_sim_settle_steps(r->sim);
  printf("base case: D = %g, W = %g, X = %g, phi0 = %g, I = %g, dt = %g, %ld steps of settling "
         "(to t = %g)\n",
         p.D, p.W, p.X, p.phi0, p.I, p.dt, steps, steps * p.dt - p.t_settle);
  double t1 = now();
  CHECK_OK(gp_run_advance(r, steps, NULL, NULL, &done, &err), &err);
  printf("fill %.1f s, %ld steps %.1f s\n", t1 - t0, steps, now() - t1);
  CHECK(r->sim->n > 15000);
  measure("settling bed", r, path);

  /* upper bound: every listed pair carries a history */
  gp_sim *s = r->sim;
  for (size_t k = 0; k < s->nl.npairs; k++)
    if (!s->nl.touching[k] && s->nl.hist[k].t[0] == 0) s->nl.hist[k].t[0] = 1e-9;
  measure("every listed pair with history", r, path);

  gp_run_destroy(r);
  char other[1100];
  unlink(path);
  snprintf(other, sizeof other, "%s.prev", path);
  unlink(other);
  snprintf(other, sizeof other, "%s/cost_base_case.xmf", dir);
  unlink(other);
  TEST_END();
}
