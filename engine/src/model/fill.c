/* model/fill.c: the initial state.  Grains with diameters uniform in [d_min, 1]
 * (GSL mt19937 seeded with the job's seed) on a hexagonal close-packed
 * lattice of spacing a (1 when that holds the requested volume: diameter-1
 * grains would touch; smaller for dense fills, the grains then grow to
 * their diameters during the first 30% of the settling, see model/state.h
 * gp_sim_radius_cap_at), in whichever of two
 * orientations holds more sites in the cell: close-packed layers parallel
 * to the plates (best for a gap of one or two diameters), or close-packed
 * planes upright, parallel to x-z and stacked across the width (best for
 * wider gaps).  Sites are filled level by level from the bottom until the
 * grains' volume reaches phi0 * nu_ref * W D X; the last level is thinned
 * evenly along x (spread_along_x)
 * (docs/physics.md "Fill").  The lattice itself is model/lattice.c. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "model/fill.h"
#include "model/lattice.h"
#include "model/state.h"

typedef struct site {
  double x[3];
  size_t order;
  double key; /* thinning order within a level */
} site;

static int by_level(const void *pa, const void *pb) {
  const site *a = pa, *b = pb;
  if (a->x[2] < b->x[2] - 1e-9) return -1;
  if (a->x[2] > b->x[2] + 1e-9) return 1;
  return a->order < b->order ? -1 : (a->order > b->order);
}

static int by_x(const void *pa, const void *pb) {
  const site *a = pa, *b = pb;
  if (a->x[0] != b->x[0]) return a->x[0] < b->x[0] ? -1 : 1;
  if (a->x[1] != b->x[1]) return a->x[1] < b->x[1] ? -1 : 1;
  return 0;
}

static int by_key(const void *pa, const void *pb) {
  const site *a = pa, *b = pb;
  if (a->key != b->key) return a->key < b->key ? -1 : 1;
  return a->order < b->order ? -1 : (a->order > b->order);
}

/* Order the sites of one level so that any leading part of them is spread
 * evenly along x: rank them by x, then take ranks in the order of the
 * golden-ratio sequence frac(u0 + k / phi) (a low-discrepancy sequence).  A
 * thinned level then has the same density everywhere along the cell, which a
 * random shuffle does not give in a narrow cell. */
static void spread_along_x(site *lv, size_t m, double u0) {
  qsort(lv, m, sizeof *lv, by_x);
  const double ig = 0.6180339887498949;
  for (size_t k = 0; k < m; k++) {
    double f = u0 + (double)k * ig;
    lv[k].key = f - floor(f);
    lv[k].order = k;
  }
  qsort(lv, m, sizeof *lv, by_key);
}

gp_rc gp_fill(gp_sim *s, gp_error *err) {
  const gp_params *p = &s->p;
  const double X = s->box[0], W = s->box[1], D = s->box[2];
  const double la = s->fill_a;
  int upright = gp_lattice_upright(X, W, D, la);
  size_t ns = gp_lattice_sites(X, W, D, la, upright, NULL);
  site *sites = gp_malloc((ns ? ns : 1) * sizeof *sites, "fill sites");
  {
    double (*pos)[3] = gp_malloc((ns ? ns : 1) * sizeof *pos, "fill lattice");
    gp_lattice_sites(X, W, D, la, upright, pos);
    for (size_t k = 0; k < ns; k++) {
      memcpy(sites[k].x, pos[k], sizeof sites[k].x);
      sites[k].order = k;
      sites[k].key = 0;
    }
    gp_free(pos);
  }
  qsort(sites, ns, sizeof *sites, by_level);
  double *diam = gp_malloc((ns ? ns : 1) * sizeof *diam, "fill diameters");
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, (unsigned long)p->seed);

  double v_target = p->phi0 * p->nu_ref * W * D * X, v_sum = 0;
  size_t n = 0;
  int full = 0;
  for (size_t a = 0; a < ns && !full;) {
    size_t b = a;
    while (b < ns && fabs(sites[b].x[2] - sites[a].x[2]) < 1e-9) b++;
    spread_along_x(sites + a, b - a, gsl_rng_uniform(rng)); /* thin the level evenly */
    for (size_t k = a; k < b; k++) {
      double d = p->d_min + (1.0 - p->d_min) * gsl_rng_uniform(rng);
      double v = GP_PI / 6.0 * d * d * d;
      /* stop at the grain that brings the volume closest to the target */
      if (v_sum + v > v_target && (v_sum + v - v_target) > (v_target - v_sum)) {
        full = 1;
        break;
      }
      if (n != k) sites[n] = sites[k];
      diam[n++] = d;
      v_sum += v;
      if (v_sum >= v_target) {
        full = 1;
        break;
      }
    }
    a = b;
  }
  gsl_rng_free(rng);
  gp_rc rc = GP_OK;
  if (n == 0) {
    rc = gp_error_set(err, GP_ERR_INVALID, "phi0 = %g gives no grain in the cell", p->phi0);
    goto end;
  }
  gp_sim_alloc_grains(s, n);
  for (size_t i = 0; i < n; i++) {
    double r = 0.5 * diam[i];
    s->id[i] = (uint32_t)i;
    memcpy(s->x[i], sites[i].x, sizeof s->x[i]);
    s->r[i] = r;
    s->m[i] = diam[i] * diam[i] * diam[i]; /* rho_p = 6/pi: m = d^3 */
    s->inv_m[i] = 1.0 / s->m[i];
    s->inv_I[i] = 1.0 / (0.4 * s->m[i] * r * r); /* I = m d^2 / 10 */
  }
end:
  gp_free(sites);
  gp_free(diam);
  return rc;
}
