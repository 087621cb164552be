/* The fast neighbour search and force loop against the O(N^2) reference,
 * on small perturbed boxes: a jittered block in a narrow periodic cell
 * (W = 3.2, so many pairs cross the boundary in y) with deep overlaps,
 * random velocities and spins, histories built by a few steps; compared
 * field by field (|f_fast - f_ref| <= 1e-9 max|f|, same for torques), again
 * after a forced re-sort by cell, and with 2 threads. */
#include <gsl/gsl_rng.h>
#include <math.h>

#include "gp_test.h"
#include "testsim.h"

static void compare(gp_sim *s, const char *what) {
  const ts_force_diff d = ts_fast_vs_reference(s, what);
  CHECK(d.fmx > 0 && d.tmx > 0);
  CHECK(d.df <= 1e-9 * d.fmx);
  CHECK(d.dtq <= 1e-9 * d.tmx);
}

int main(void) {
  /* a jittered cubic block, spacing 0.8 < every diameter, 4 sites across the
   * periodic width so every row has pairs across y = 0 */
  enum { NX = 10, NY = 4, NZ = 3, N = NX * NY * NZ };
  gp_params p;
  ts_params(&p, 3, 3.2, 12);
  p.overlap_max = 0.5; /* deep overlaps on purpose */
  p.dt = 5e-5;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 3);
  double (*x)[3] = calloc(N, sizeof *x), *d = calloc(N, sizeof *d);
  for (int i = 0; i < N; i++) {
    int ix = i % NX, iy = (i / NX) % NY, iz = i / (NX * NY);
    x[i][0] = 1.5 + 0.8 * ix + 0.06 * (gsl_rng_uniform(rng) - 0.5);
    x[i][1] = 0.2 + 0.8 * iy + 0.06 * (gsl_rng_uniform(rng) - 0.5);
    x[i][2] = 0.6 + 0.8 * iz + 0.06 * (gsl_rng_uniform(rng) - 0.5);
    d[i] = 0.75 + 0.25 * gsl_rng_uniform(rng);
  }
  gp_sim *s = ts_make(&p, N, (const double (*)[3])x, d, NULL, gp_sim_settle_steps_for(&p));
  gp_error e;
  for (size_t i = 0; i < s->n; i++)
    for (int a = 0; a < 3; a++) {
      s->v[i][a] = 0.2 * (gsl_rng_uniform(rng) - 0.5);
      s->w[i][a] = 2.0 * (gsl_rng_uniform(rng) - 0.5);
    }
  s->nl.valid = 0;
  CHECK_OK(gp_sim_step(s, 20, &e), &e); /* builds histories */
  size_t crossing = 0;
  for (size_t k = 0; k < s->nl.npairs; k++) {
    uint32_t i = s->nl.pair[k][0], j = s->nl.pair[k][1];
    if (s->nl.touching[k] && fabs(s->x[i][1] - s->x[j][1]) > 0.5 * s->box[1]) crossing++;
  }
  CHECK(crossing > 10); /* the periodic boundary is exercised */
  compare(s, "after 20 steps");
  gp_nlist_rebuild(s); /* re-sort by cell, transfer history by ids */
  compare(s, "after re-sort");
  gp_sim_set_threads(s, 2);
  CHECK_OK(gp_sim_step(s, 10, &e), &e);
  compare(s, "2 threads");
  gp_sim_destroy(s);
  gsl_rng_free(rng);
  free(x);
  free(d);
  TEST_END();
}
