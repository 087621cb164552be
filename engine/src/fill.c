/* fill.c: the initial state.  Grains with diameters uniform in [d_min, 1]
 * (GSL mt19937 seeded with the job's seed) on a hexagonal close-packed
 * lattice of spacing a (1 when that holds the requested volume: diameter-1
 * grains would touch; smaller for dense fills, the grains then grow to
 * their diameters during the first 30% of the settling, see sim_impl.h
 * gp_sim_radius_cap_at), in whichever of two
 * orientations holds more sites in the cell: close-packed layers parallel
 * to the plates (best for a gap of one or two diameters), or close-packed
 * planes upright, parallel to x-z and stacked across the width (best for
 * wider gaps).  Sites are filled level by level from the bottom until the
 * grains' volume reaches phi0 * nu_ref * W D X; the last level is thinned
 * evenly along x (spread_along_x)
 * (docs/physics.md "Fill"). */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "sim_impl.h"

typedef struct site {
  double x[3];
  size_t order;
  double key; /* thinning order within a level */
} site;

/* Even count of lattice lines across a periodic width W with spacing >= a. */
static int periodic_count(double W, double a) {
  int n = (int)floor(W / a + 1e-9);
  if (n % 2) n--;
  return n;
}

/* Sites of one orientation; returns the count, and the sites when out != NULL. */
static size_t lattice(double X, double W, double D, int upright, site *out) {
  const double s3 = sqrt(3.0), s23 = sqrt(2.0 / 3.0);
  size_t n = 0;
  if (!upright) {
    int nr = periodic_count(W, s3 / 2);
    if (nr < 2) return 0;
    double dy = W / nr;
    for (int L = 0; 0.5 + L * s23 <= D - 0.5 + 1e-9; L++)
      for (int r = 0; r < nr; r++)
        for (double x = 0.5 + fmod(0.5 * (r % 2) + 0.5 * (L % 2), 1.0); x <= X - 0.5; x += 1) {
          if (out) {
            out[n].x[0] = x;
            out[n].x[1] = (r + (L % 2) / 3.0) * dy;
            out[n].x[2] = 0.5 + L * s23;
            out[n].order = n;
          }
          n++;
        }
  } else {
    int nq = periodic_count(W, s23);
    if (nq < 2) return 0;
    double ey = W / nq;
    for (int q = 0; q < nq; q++)
      for (int k = 0; 0.5 + (q % 2) * s3 / 6 + k * s3 / 2 <= D - 0.5 + 1e-9; k++)
        for (double x = 0.5 + fmod(0.5 * (k % 2) + 0.5 * (q % 2), 1.0); x <= X - 0.5; x += 1) {
          if (out) {
            out[n].x[0] = x;
            out[n].x[1] = q * ey;
            out[n].x[2] = 0.5 + (q % 2) * s3 / 6 + k * s3 / 2;
            out[n].order = n;
          }
          n++;
        }
  }
  return n;
}

/* Sites of spacing a: the unit lattice of the cell scaled by 1/a. */
static size_t lattice_a(double X, double W, double D, double a, int upright, site *out) {
  size_t n = lattice(X / a, W / a, D / a, upright, out);
  if (out)
    for (size_t k = 0; k < n; k++)
      for (int c = 0; c < 3; c++) out[k].x[c] *= a;
  return n;
}

size_t gp_fill_capacity(double X, double W, double D, double a) {
  size_t p = lattice_a(X, W, D, a, 0, NULL), q = lattice_a(X, W, D, a, 1, NULL);
  return p > q ? p : q;
}

double gp_fill_mean_volume(double d_min) {
  /* E[d^3] for d uniform in [d_min, 1] */
  double e3 = d_min >= 1.0 ? 1.0 : (1.0 - pow(d_min, 4)) / (4.0 * (1.0 - d_min));
  return GP_PI / 6.0 * e3;
}

int64_t gp_fill_grow_steps(const gp_params *q, double a) {
  if (a >= 1.0) return 0;
  double t = fmax(0.3 * q->t_settle, 0.5 * (1.0 - a) / GP_GROW_RATE);
  int64_t k = (int64_t)llround(t / q->dt);
  return k < 1 ? 1 : k;
}

double gp_fill_spacing(const gp_params *q) {
  double need = GP_FILL_MARGIN * q->phi0 * q->nu_ref * q->W * q->D * q->X / gp_fill_mean_volume(q->d_min);
  for (int k = 100; k >= (int)lround(100 * GP_FILL_A_MIN); k--) {
    double a = k / 100.0;
    if ((double)gp_fill_capacity(q->X, q->W, q->D, a) >= need) return a;
  }
  return GP_FILL_A_MIN;
}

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
  int upright = lattice_a(X, W, D, la, 1, NULL) > lattice_a(X, W, D, la, 0, NULL);
  size_t ns = lattice_a(X, W, D, la, upright, NULL);
  site *sites = gp_malloc((ns ? ns : 1) * sizeof *sites, "fill sites");
  lattice_a(X, W, D, la, upright, sites);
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
