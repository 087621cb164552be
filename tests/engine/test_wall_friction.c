/* The walls' own sliding friction (docs/physics.md "Contact laws"): the
 * plates slide with mu_t_wall, the piston and the far wall with
 * mu_t_piston, grain pairs with mu_t.
 * - a grain sliding on the bottom plate with mu_t_wall = 0.1 (mu_t 0.4):
 *   its contact force saturates at 0.1 f_n, it decelerates at 0.1 g and
 *   stops after v0^2 / (2 0.1 g), four times as far as on a rough plate;
 * - two grains sliding past each other in that cell keep mu_t;
 * - mu_t_piston acts on the piston and far wall alone: a grain sliding on
 *   the piston face saturates at mu_t_piston, one on the plate at mu_t;
 * - the fast loop against the O(N^2) reference with three frictions, for
 *   the block kernel's law and the per-contact one (gamma_t > 0);
 * - gp_mobilised_friction on hand-made contacts, and on a settled bed at 1
 *   and 2 threads (the same bits). */
#include <math.h>

#include "gp_test.h"
#include "grainpress/observe.h"
#include "testsim.h"

/* |F_t| / |F_n| of the recorded contact of `kind` of grain i, normal n. */
static double cap_ratio(const gp_sim *s, size_t i, int kind, const double n[3]) {
  size_t nc = 0;
  const gp_contact *c = gp_sim_contacts(s, &nc);
  for (size_t k = 0; k < nc; k++) {
    if (c[k].kind != kind || c[k].i != i) continue;
    double fn = gp_dot(c[k].f, n), t2 = 0;
    for (int a = 0; a < 3; a++) t2 += (c[k].f[a] - fn * n[a]) * (c[k].f[a] - fn * n[a]);
    return sqrt(t2) / fabs(fn);
  }
  return NAN;
}

/* The params of the one-grain cells below, walls set as given (NaN: unset). */
static void wall_params(gp_params *p, double mu_wall, double mu_piston) {
  ts_params(p, 5, 10, 60);
  p->mu_t_wall = mu_wall;
  p->mu_t_piston = mu_piston;
}

static gp_sim *grains(const gp_params *p, size_t n, const double (*x)[3], const double (*v)[3],
                      int64_t step) {
  const double d[2] = {1, 1};
  gp_sim *s = ts_make(p, n, x, d, v, step);
  gp_sim_record_contacts(s, 1);
  return s;
}

static void plate_slides_at_mu_t_wall(void) {
  gp_params p;
  gp_error e;
  wall_params(&p, 0.1, GP_PARAM_UNSET);
  const double x[1][3] = {{20, 5, 0.5 - 1e-5}}, v[1][3] = {{0.2, 0, 0}};
  const double up[3] = {0, 0, 1};
  gp_sim *s = grains(&p, 1, x, v, gp_sim_settle_steps_for(&p));
  CHECK_OK(gp_sim_step(s, 100, &e), &e);
  CHECK_REL(cap_ratio(s, 0, GP_CONTACT_BOTTOM, up), 0.1, 1e-9);
  double v_rough = 0.2 - 0.4 * 0.25, v_smooth = 0.2 - 0.1 * 0.25;
  CHECK_OK(gp_sim_step(s, 2400, &e), &e); /* t = 0.25: sliding at 0.1 g */
  CHECK_REL(s->v[0][0], v_smooth, 0.02);
  CHECK(fabs(s->v[0][0] - v_rough) > 0.05);
  CHECK_OK(gp_sim_step(s, 30000, &e), &e);
  CHECK_REL(s->x[0][0] - 20, 0.2 * 0.2 / (2 * 0.1), 0.02);
  CHECK(fabs(s->v[0][0]) < 1e-3);
  gp_sim_destroy(s);
}

static void pairs_keep_mu_t(void) {
  gp_params p;
  gp_error e;
  wall_params(&p, 0.1, 0.1);
  /* two grains mid-gap, overlapping by 1e-3, sliding past each other in y
   * (gravity pulls both alike) */
  const double x[2][3] = {{20, 5, 2.5}, {20.999, 5, 2.5}}, v[2][3] = {{0, 0.5, 0}, {0, -0.5, 0}};
  gp_sim *s = grains(&p, 2, x, v, gp_sim_settle_steps_for(&p));
  CHECK_OK(gp_sim_step(s, 20, &e), &e);
  size_t nc = 0;
  const gp_contact *c = gp_sim_contacts(s, &nc);
  CHECK(nc == 1 && c[0].kind == GP_CONTACT_PAIR);
  if (nc == 1) {
    double b = sqrt(gp_dot(c[0].branch, c[0].branch));
    const double n[3] = {c[0].branch[0] / b, c[0].branch[1] / b, c[0].branch[2] / b};
    CHECK_REL(cap_ratio(s, c[0].i, GP_CONTACT_PAIR, n), 0.4, 1e-9);
  }
  gp_sim_destroy(s);
}

static void piston_alone(void) {
  gp_params p;
  gp_error e;
  wall_params(&p, GP_PARAM_UNSET, 0.1);
  int64_t s0 = gp_sim_settle_steps_for(&p);
  /* on the piston face (x = 0 at t = 0) sliding down z, and on the bottom
   * plate sliding in x, far apart */
  const double x[2][3] = {{0.499, 5, 2.5}, {30, 5, 0.5 - 1e-5}};
  const double v[2][3] = {{0, 0, -0.5}, {0.2, 0, 0}};
  const double along_x[3] = {1, 0, 0}, up[3] = {0, 0, 1};
  gp_sim *s = grains(&p, 2, x, v, s0);
  CHECK_OK(gp_sim_step(s, 10, &e), &e);
  size_t pi = s->x[0][0] < 10 ? 0 : 1, pl = 1 - pi; /* array order is by cell */
  CHECK_REL(cap_ratio(s, pi, GP_CONTACT_PISTON, along_x), 0.1, 1e-9);
  CHECK_REL(cap_ratio(s, pl, GP_CONTACT_BOTTOM, up), 0.4, 1e-9);
  gp_sim_destroy(s);
  /* the far wall, x = X = 60, slides with mu_t_piston too */
  const double xf[1][3] = {{59.501, 5, 2.5}}, vf[1][3] = {{0, 0, -0.5}};
  const double minus_x[3] = {-1, 0, 0};
  s = grains(&p, 1, xf, vf, s0);
  CHECK_OK(gp_sim_step(s, 10, &e), &e);
  CHECK_REL(cap_ratio(s, 0, GP_CONTACT_FAR, minus_x), 0.1, 1e-9);
  gp_sim_destroy(s);
}

/* Fast against reference forces, 1e-9 of the largest. */
static void compare(gp_sim *s, const char *what) {
  const ts_force_diff d = ts_fast_vs_reference(s, what);
  CHECK(d.df <= 1e-9 * d.fmx && d.fmx > 0);
  CHECK(d.dtq <= 1e-9 * d.tmx && d.tmx > 0);
}

/* A block pressed on both plates, the piston and the far wall, random
 * velocities, every wall spring loaded far past its cap (so each wall's
 * own friction decides its force), frictions 0.1, 0.25 and 0.4 apart. */
static void against_reference(double gamma_t) {
  enum { NX = 8, NY = 4, NZ = 3, N = NX * NY * NZ };
  gp_params p;
  ts_params(&p, 2.2, 3.2, 6.4);
  p.overlap_max = 0.5;
  p.dt = 5e-5;
  p.gamma_t = gamma_t;
  p.mu_t_wall = 0.1;
  p.mu_t_piston = 0.25; /* mu_t 0.4 between grains */
  double x[N][3], d[N];
  gp_sim *probe = NULL;
  gp_error e;
  CHECK_OK(gp_sim_create_empty(&p, &probe, &e), &e); /* the far wall: X as resolved */
  const double X = probe ? probe->box[0] : 25;
  gp_sim_destroy(probe);
  unsigned seed = 12345;
  for (int i = 0; i < N; i++) {
    int ix = i % NX, iy = (i / NX) % NY, iz = i / (NX * NY);
    seed = seed * 1103515245u + 12345u;
    double u = (double)(seed >> 8) / 16777216.0;
    x[i][0] = ix < NX - 1 ? 0.45 + 0.785 * ix : X - 0.45; /* the last column on the far wall */
    x[i][1] = 0.2 + 0.8 * iy;
    x[i][2] = 0.45 + 0.65 * iz;
    d[i] = 0.85 + 0.15 * u;
  }
  gp_sim *s = ts_make(&p, N, (const double (*)[3])x, d, NULL, gp_sim_settle_steps_for(&p));
  for (size_t i = 0; i < s->n; i++)
    for (int a = 0; a < 3; a++) {
      seed = seed * 1103515245u + 12345u;
      s->v[i][a] = 0.4 * ((double)(seed >> 8) / 16777216.0 - 0.5);
      s->w[i][a] = 0.0;
    }
  int touched[GP_NWALLS] = {0};
  for (size_t i = 0; i < s->n; i++)
    for (int k = 0; k < GP_NWALLS; k++) {
      if (!s->wall_touch[i][k]) continue;
      touched[k]++;
      double *t = s->wall[i][k].t; /* 0.01 in the wall's plane: k_t 0.01 >> mu f_n */
      t[0] = k < 2 ? 0.007 : 0.0;
      t[1] = 0.007;
      t[2] = k < 2 ? 0.0 : -0.007;
    }
  for (int k = 0; k < GP_NWALLS; k++) {
    if (!touched[k]) fprintf(stderr, "no grain touches wall %d\n", k + 1);
    CHECK(touched[k] > 0);
  }
  char what[64];
  snprintf(what, sizeof what, "gamma_t %g, loaded springs", gamma_t);
  compare(s, what);
  CHECK_OK(gp_sim_step(s, 20, &e), &e);
  snprintf(what, sizeof what, "gamma_t %g, 20 steps on", gamma_t);
  compare(s, what);
  gp_sim_destroy(s);
}

static void mobilised_by_hand(void) {
  /* grains at x = 1, 2, 9 (piston face at 0.5); plates: (3, 4, 10) and
   * (0, 1, -5) inside L = 5, (7, 0, 1) outside; piston (8, 3, 4); a pair
   * and a far-wall contact, which never count */
  const double x[3][3] = {{1, 0, 0.5}, {2, 0, 1.5}, {9, 0, 0.5}};
  gp_contact c[6];
  memset(c, 0, sizeof c);
  const struct { uint32_t i; int kind; double f[3]; } k[6] = {
      {0, GP_CONTACT_BOTTOM, {3, 4, 10}}, {1, GP_CONTACT_TOP, {0, 1, -5}},
      {2, GP_CONTACT_BOTTOM, {7, 0, 1}},  {0, GP_CONTACT_PISTON, {8, 3, 4}},
      {1, GP_CONTACT_PAIR, {9, 9, 9}},    {2, GP_CONTACT_FAR, {-9, 9, 9}}};
  for (int q = 0; q < 6; q++) {
    c[q].i = c[q].j = k[q].i;
    c[q].kind = k[q].kind;
    memcpy(c[q].f, k[q].f, sizeof c[q].f);
  }
  double pl, pi;
  gp_mobilised_friction(c, 6, x, 3, 0.5, 5.0, &pl, &pi);
  CHECK_REL(pl, (5.0 + 1.0) / (10.0 + 5.0), 1e-15);
  CHECK_REL(pi, 5.0 / 8.0, 1e-15);
  gp_mobilised_friction(c, 6, x, 3, 0.5, 10.0, &pl, &pi); /* the third plate contact counts */
  CHECK_REL(pl, (5.0 + 1.0 + 7.0) / (10.0 + 5.0 + 1.0), 1e-15);
  gp_mobilised_friction(c, 6, x, 3, 0.5, NAN, &pl, &pi); /* no plug zone */
  CHECK(isnan(pl));
  CHECK_REL(pi, 5.0 / 8.0, 1e-15);
  gp_mobilised_friction(c, 3, x, 3, 0.5, 5.0, &pl, &pi); /* no piston contact */
  CHECK(isnan(pi));
}

/* A compacting bed at 1 and 2 threads: the same contacts, the same bits. */
static void mobilised_threads(void) {
  double res[2][2];
  for (int t = 1; t <= 2; t++) {
    gp_sim *s = ts_compaction_sim(t);
    gp_error e;
    gp_sim_record_contacts(s, 1);
    CHECK_OK(gp_sim_step(s, 4000, &e), &e);
    size_t nc = 0;
    const gp_contact *c = gp_sim_contacts(s, &nc);
    gp_particles pa;
    gp_sim_particles(s, &pa);
    gp_mobilised_friction(c, nc, pa.x, pa.n, gp_sim_piston_x(s), 1e9, &res[t - 1][0],
                          &res[t - 1][1]);
    CHECK(isfinite(res[t - 1][0]) && res[t - 1][0] > 0 && res[t - 1][0] <= 0.4 + 1e-12);
    gp_sim_destroy(s);
  }
  CHECK(memcmp(res[0], res[1], sizeof res[0]) == 0);
}

int main(void) {
  plate_slides_at_mu_t_wall();
  pairs_keep_mu_t();
  piston_alone();
  against_reference(0.0);  /* the block kernel's law */
  against_reference(50.0); /* gamma_t > 0: contact by contact */
  mobilised_by_hand();
  mobilised_threads();
  TEST_END();
}
