/* Conservation in pair contacts:
 * - the contact law's torques balance: (x_P - x_I) x F + tau_P + tau_I = 0
 *   for random pair kinematics and histories, sliding and rolling included;
 * - a compressed cluster of grains away from every wall, shaken with random
 *   velocities and spins, keeps its x and y momentum (gravity acts along z
 *   only) and its total angular momentum about z. */
#include <gsl/gsl_rng.h>
#include <math.h>

#include "contact.h"
#include "gp_test.h"
#include "testsim.h"

static double urand(gsl_rng *r, double a, double b) { return a + (b - a) * gsl_rng_uniform(r); }

static void torque_balance(gsl_rng *rng) {
  gp_law law = {1e5, 1e3, 8e4, 0, 0.4, 8e4, 0};
  for (int trial = 0; trial < 200; trial++) {
    double rP = urand(rng, 0.25, 0.5), rI = urand(rng, 0.25, 0.5);
    double n[3] = {urand(rng, -1, 1), urand(rng, -1, 1), urand(rng, -1, 1)};
    double nn = sqrt(gp_dot(n, n));
    for (int a = 0; a < 3; a++) n[a] /= nn;
    double delta = urand(rng, 1e-4, 1e-2), dist = rP + rI - delta;
    double vP[3], vI[3], wP[3], wI[3];
    for (int a = 0; a < 3; a++) {
      vP[a] = urand(rng, -1, 1);
      vI[a] = urand(rng, -1, 1);
      wP[a] = urand(rng, -5, 5);
      wI[a] = urand(rng, -5, 5);
    }
    gp_hist h;
    for (int a = 0; a < 3; a++) {
      h.t[a] = urand(rng, -1e-3, 1e-3);
      h.r[a] = urand(rng, -1e-3, 1e-3);
    }
    double F[3], tP[3], tI[3], branch[3], bxF[3];
    gp_contact_force(&law, n, delta, dist, rP - delta / 2, rI - delta / 2, vP, wP, vI, wI,
                     rP * rI / (rP + rI), 1e-3, 1e-4, &h, F, tP, tI);
    for (int a = 0; a < 3; a++) branch[a] = dist * n[a];
    gp_cross(branch, F, bxF);
    double scale = sqrt(gp_dot(F, F)) * dist + 1e-300;
    for (int a = 0; a < 3; a++) CHECK_NEAR(bxF[a] + tP[a] + tI[a], 0, 1e-12 * scale);
  }
}

int main(void) {
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 7);
  torque_balance(rng);

  enum { N = 40 };
  gp_params p;
  ts_params(&p, 5, 10, 60);
  p.dt = 5e-5;
  p.overlap_max = 0.5; /* compressed on purpose: the block starts with deep overlaps */
  double x[N][3], d[N], v[N][3];
  for (int i = 0; i < N; i++) { /* a 4 x 2 x 5 block, spacing 0.62 < every diameter */
    x[i][0] = 30 + 0.62 * (i % 4) + urand(rng, -0.03, 0.03);
    x[i][1] = 4.5 + 0.62 * ((i / 4) % 2) + urand(rng, -0.03, 0.03);
    x[i][2] = 1.2 + 0.62 * (i / 8) + urand(rng, -0.03, 0.03);
    d[i] = urand(rng, 0.6, 0.75);
    for (int a = 0; a < 3; a++) v[i][a] = urand(rng, -0.05, 0.05);
  }
  gp_sim *s = ts_make(&p, N, (const double (*)[3])x, d, (const double (*)[3])v, 0);
  for (int i = 0; i < N; i++)
    for (int a = 0; a < 3; a++) s->w[i][a] = urand(rng, -1, 1);
  double p0[2] = {0, 0}, Lz0 = 0;
  for (size_t i = 0; i < s->n; i++) {
    p0[0] += s->m[i] * s->v[i][0];
    p0[1] += s->m[i] * s->v[i][1];
    Lz0 += s->m[i] * (s->x[i][0] * s->v[i][1] - s->x[i][1] * s->v[i][0]) + s->w[i][2] / s->inv_I[i];
  }
  gp_error e;
  CHECK_OK(gp_sim_step(s, 1, &e), &e);
  CHECK(gp_sim_n_contacts(s) > 20); /* the cluster really interacts */
  CHECK_OK(gp_sim_step(s, 1999, &e), &e);
  double p1[2] = {0, 0}, Lz1 = 0, zmin = 1e9, zmax = 0;
  for (size_t i = 0; i < s->n; i++) {
    p1[0] += s->m[i] * s->v[i][0];
    p1[1] += s->m[i] * s->v[i][1];
    Lz1 += s->m[i] * (s->x[i][0] * s->v[i][1] - s->x[i][1] * s->v[i][0]) + s->w[i][2] / s->inv_I[i];
    zmin = fmin(zmin, s->x[i][2] - s->r[i]);
    zmax = fmax(zmax, s->x[i][2] + s->r[i]);
  }
  CHECK(zmin > 0 && zmax < 5); /* no wall was touched */
  CHECK_NEAR(p1[0], p0[0], 1e-10);
  CHECK_NEAR(p1[1], p0[1], 1e-10);
  CHECK_NEAR(Lz1, Lz0, 1e-9);
  gp_sim_destroy(s);
  gsl_rng_free(rng);
  TEST_END();
}
