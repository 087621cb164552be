/* testsim.h: hand-built states for the engine's physics tests.  A cell of
 * the given size with the grains placed where the test says, no fill. */
#ifndef GP_TESTSIM_H
#define GP_TESTSIM_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grainpress/sim.h"
#include "forces.h"
#include "neighbors.h"
#include "sim_impl.h"
#include "state.h"

/* Params of a cell D x W x X with the piston practically still, s_max 1. */
static inline void ts_params(gp_params *p, double D, double W, double X) {
  gp_params_defaults(p);
  p->D = D;
  p->W = W;
  p->X = X;
  p->I = 1e-9;
  p->s_max = 1;
  p->sample_ds = 1;
  p->phi0 = 0.1;
}

/* The step at which t = 0 (full gravity) for params p. */
static inline int64_t gp_sim_settle_steps_for(const gp_params *p) {
  gp_sim *probe = NULL;
  gp_error e;
  if (gp_sim_create_empty(p, &probe, &e)) {
    fprintf(stderr, "gp_sim_settle_steps_for: %s\n", e.msg);
    exit(2);
  }
  int64_t s0 = gp_sim_settle_steps(probe);
  gp_sim_destroy(probe);
  return s0;
}

/* A sim with n grains of diameters d at positions x (velocities v, may be
 * NULL), at step `step` (step >= settle_steps means full gravity). */
static inline gp_sim *ts_make(const gp_params *p, size_t n, const double (*x)[3],
                              const double *d, const double (*v)[3], int64_t step) {
  gp_sim *s = NULL;
  gp_error e;
  if (gp_sim_create_empty(p, &s, &e)) {
    fprintf(stderr, "ts_make: %s\n", e.msg);
    exit(2);
  }
  gp_sim_alloc_grains(s, n);
  for (size_t i = 0; i < n; i++) {
    s->id[i] = (uint32_t)i;
    memcpy(s->x[i], x[i], sizeof s->x[i]);
    if (v) memcpy(s->v[i], v[i], sizeof s->v[i]);
    s->r[i] = 0.5 * d[i];
    s->m[i] = d[i] * d[i] * d[i];
    s->inv_m[i] = 1.0 / s->m[i];
    s->inv_I[i] = 1.0 / (0.1 * s->m[i] * d[i] * d[i]);
  }
  s->step = step;
  gp_nlist_rebuild(s);
  gp_forces_compute(s);
  return s;
}

/* A small compaction (D 3, W 4, phi0 0.4) whose piston, at I = 0.5,
 * reaches the grains within a few thousand steps: rebuilds and prunes. */
static inline void ts_compaction_params(gp_params *p) {
  gp_params_defaults(p);
  p->D = 3;
  p->W = 4;
  p->phi0 = 0.4;
  p->I = 0.5;
  p->s_max = 2;
  p->t_settle = 0.05; /* the piston starts moving within the run */
}

/* ts_compaction_params' sim on `threads` threads (exits when it fails). */
static inline gp_sim *ts_compaction_sim(int threads) {
  gp_params p;
  ts_compaction_params(&p);
  gp_error e;
  gp_sim *s = NULL;
  if (gp_sim_create(&p, &s, &e)) {
    fprintf(stderr, "ts_compaction_sim: %s\n", e.msg);
    exit(2);
  }
  gp_sim_set_threads(s, threads);
  return s;
}

/* Bitwise the same state: grains, forces, wall and pair histories. */
static inline int ts_same_state(const gp_sim *a, const gp_sim *b) {
  const size_t n = a->n, np = a->nl.npairs;
  return n == b->n && !memcmp(a->id, b->id, n * sizeof *a->id) &&
         !memcmp(a->x, b->x, n * sizeof *a->x) && !memcmp(a->v, b->v, n * sizeof *a->v) &&
         !memcmp(a->w, b->w, n * sizeof *a->w) && !memcmp(a->f, b->f, n * sizeof *a->f) &&
         !memcmp(a->wall, b->wall, n * sizeof *a->wall) && np == b->nl.npairs &&
         !memcmp(a->nl.hist, b->nl.hist, np * sizeof *a->nl.hist) &&
         !memcmp(a->nl.touching, b->nl.touching, np);
}

/* The fast force loop against the O(N^2) reference at s's state: the
 * largest reference force and torque component and the largest
 * differences (printed, named what, when above 1e-9 of the largest). */
typedef struct ts_force_diff {
  double fmx, tmx, df, dtq;
} ts_force_diff;
static inline ts_force_diff ts_fast_vs_reference(gp_sim *s, const char *what) {
  size_t n = s->n;
  double (*fa)[3] = calloc(n, sizeof *fa), (*ta)[3] = calloc(n, sizeof *ta);
  double (*fb)[3] = calloc(n, sizeof *fb), (*tb)[3] = calloc(n, sizeof *tb);
  gp_sim_forces_fast(s, fa, ta);
  gp_sim_forces_reference(s, fb, tb);
  ts_force_diff d = {0, 0, 0, 0};
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 3; a++) {
      d.fmx = fmax(d.fmx, fabs(fb[i][a]));
      d.tmx = fmax(d.tmx, fabs(tb[i][a]));
      d.df = fmax(d.df, fabs(fa[i][a] - fb[i][a]));
      d.dtq = fmax(d.dtq, fabs(ta[i][a] - tb[i][a]));
    }
  if (d.df > 1e-9 * d.fmx || d.dtq > 1e-9 * d.tmx)
    fprintf(stderr, "%s: force diff %g of %g, torque diff %g of %g\n", what, d.df, d.fmx, d.dtq,
            d.tmx);
  free(fa);
  free(ta);
  free(fb);
  free(tb);
  return d;
}

#endif
