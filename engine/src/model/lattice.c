/* model/lattice.c: the pure geometry of the fill's hexagonal close-packed
 * lattice: its sites in either orientation, how many fit a cell, the spacing
 * a fill of a given phi0 needs and the length of the growth phase that
 * spacing implies (docs/physics.md "Fill").  No grains, no RNG, no sim:
 * model/fill.c places the grains on these sites, model/params.c validates
 * phi0 against them. */
#include "model/lattice.h"

#include <math.h>

/* Even count of lattice lines across a periodic width W with spacing >= a. */
static int periodic_count(double W, double a) {
  int n = (int)floor(W / a + 1e-9);
  if (n % 2) n--;
  return n;
}

/* Sites x0, x0 + 1, ... <= X - 0.5 of one lattice row: the count the row
 * loops below reach by stepping, in closed form (x0 is 0.5 or 1 and every
 * x0 + k is exact, so this is the same number).  Counting by stepping made
 * validating one job of a wide cell cost seconds (the fill spacing tries up
 * to 51 lattices; found by fuzz_set: W = 415, D = 22). */
static size_t row_sites(double x0, double X) {
  double room = X - 0.5;
  return room >= x0 ? (size_t)floor(room - x0) + 1 : 0;
}

/* Sites of one orientation; returns the count, and the sites when out != NULL. */
static size_t lattice(double X, double W, double D, int upright, double (*out)[3]) {
  const double s3 = sqrt(3.0), s23 = sqrt(2.0 / 3.0);
  size_t n = 0;
  if (!upright) {
    int nr = periodic_count(W, s3 / 2);
    if (nr < 2) return 0;
    double dy = W / nr;
    for (int L = 0; 0.5 + L * s23 <= D - 0.5 + 1e-9; L++)
      for (int r = 0; r < nr; r++) {
        if (!out) {
          n += row_sites(0.5 + fmod(0.5 * (r % 2) + 0.5 * (L % 2), 1.0), X);
          continue;
        }
        for (double x = 0.5 + fmod(0.5 * (r % 2) + 0.5 * (L % 2), 1.0); x <= X - 0.5; x += 1) {
          out[n][0] = x;
          out[n][1] = (r + (L % 2) / 3.0) * dy;
          out[n][2] = 0.5 + L * s23;
          n++;
        }
      }
  } else {
    int nq = periodic_count(W, s23);
    if (nq < 2) return 0;
    double ey = W / nq;
    for (int q = 0; q < nq; q++)
      for (int k = 0; 0.5 + (q % 2) * s3 / 6 + k * s3 / 2 <= D - 0.5 + 1e-9; k++) {
        if (!out) {
          n += row_sites(0.5 + fmod(0.5 * (k % 2) + 0.5 * (q % 2), 1.0), X);
          continue;
        }
        for (double x = 0.5 + fmod(0.5 * (k % 2) + 0.5 * (q % 2), 1.0); x <= X - 0.5; x += 1) {
          out[n][0] = x;
          out[n][1] = q * ey;
          out[n][2] = 0.5 + (q % 2) * s3 / 6 + k * s3 / 2;
          n++;
        }
      }
  }
  return n;
}

/* Sites of spacing a: the unit lattice of the cell scaled by 1/a. */
size_t gp_lattice_sites(double X, double W, double D, double a, int upright,
                        double (*out)[3]) {
  size_t n = lattice(X / a, W / a, D / a, upright, out);
  if (out)
    for (size_t k = 0; k < n; k++)
      for (int c = 0; c < 3; c++) out[k][c] *= a;
  return n;
}

int gp_lattice_upright(double X, double W, double D, double a) {
  return gp_lattice_sites(X, W, D, a, 1, NULL) > gp_lattice_sites(X, W, D, a, 0, NULL);
}

size_t gp_fill_capacity(double X, double W, double D, double a) {
  size_t p = gp_lattice_sites(X, W, D, a, 0, NULL), q = gp_lattice_sites(X, W, D, a, 1, NULL);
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

