/* The implicit_damping integrator (model/implicit.c, docs/physics.md
 * "Implicit damping"):
 * - params: the name is checked, the bound drops the dashpot, the default
 *   dt is a share of it, explicit jobs keep their hashes;
 * - a straight chain of the lightest grains released from overlap at 3x
 *   the explicit bound: the explicit scheme blows up, the implicit one
 *   relaxes it;
 * - the over-damped grain on a plate: the overlap approaches m g / k as
 *   the analytic over-damped oscillator does;
 * - the piston force and the recorded contact forces carry the solve's
 *   part of the dashpots (the piston's records sum to the piston force);
 * - bitwise repeatable (1 and 2 threads), and a checkpointed run resumes
 *   bit for bit. */
#include <math.h>
#include <string.h>
#include <unistd.h>

#include "test_checkpoint_util.h"
#include "testsim.h"

static void params_rules(void) {
  gp_params p, q;
  gp_error e;
  gp_params_defaults(&p);
  const double explicit_bound = gp_params_dt_bound(&p);
  char h0[17], h1[17], h2[17];
  gp_params_hash(&p, h0);
  q = p;
  snprintf(q.integrator, sizeof q.integrator, "explicit");
  gp_params_hash(&q, h1);
  CHECK(strcmp(h0, h1) == 0); /* explicit jobs keep their hashes */
  CHECK_OK(gp_params_resolve(&q, &e), &e);
  CHECK_REL(q.dt, 0.8 * explicit_bound, 1e-12);

  q = p;
  CHECK(gp_params_set(&q, "integrator", "implicit_damping", &e) == GP_OK);
  gp_params_hash(&q, h2);
  CHECK(strcmp(h0, h2) != 0);
  const double bound = gp_params_dt_bound(&q);
  CHECK(bound > 5 * explicit_bound); /* springs only: about 9.4e-4 */
  CHECK_OK(gp_params_resolve(&q, &e), &e);
  CHECK(q.dt > 3 * explicit_bound && q.dt < bound);

  q = p;
  snprintf(q.integrator, sizeof q.integrator, "implicit");
  CHECK(gp_params_resolve(&q, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "integrator = 'implicit'") != NULL);
  CHECK(strstr(e.msg, "explicit or implicit_damping") != NULL);

  q = p;
  snprintf(q.integrator, sizeof q.integrator, "implicit_damping");
  q.dt = 1.5 * bound;
  CHECK(gp_params_resolve(&q, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "implicit damping") != NULL);
}

/* Six grains of d = 0.5 in a row along x, each pair overlapping 0.01,
 * released without gravity; steps at dt.  Returns the step's verdict and
 * the largest speed seen and the speed at the end. */
static gp_rc chain(const char *integrator, double dt, double *vmax, double *vend) {
  enum { N = 6 };
  gp_params p;
  ts_params(&p, 5, 10, 60);
  snprintf(p.integrator, sizeof p.integrator, "%s", integrator);
  p.dt = 1e-5; /* valid for create; the step below is then overridden */
  double x[N][3], d[N];
  for (int i = 0; i < N; i++) {
    x[i][0] = 30 + i * 0.49;
    x[i][1] = 5;
    x[i][2] = 2.5;
    d[i] = 0.5;
  }
  gp_sim *s = ts_make(&p, N, (const double (*)[3])x, d, NULL, 0);
  s->dt = dt;
  gp_error e;
  gp_rc rc = GP_OK;
  *vmax = 0;
  for (int k = 0; k < 2000 && !rc; k++) {
    rc = gp_sim_step(s, 1, &e);
    for (int i = 0; i < N; i++) *vmax = fmax(*vmax, fabs(s->v[i][0]));
  }
  *vend = 0;
  for (int i = 0; i < N; i++) *vend = fmax(*vend, fabs(s->v[i][0]));
  if (!rc) CHECK(gp_sim_max_overlap(s) < 1e-3);
  gp_sim_destroy(s);
  return rc;
}

static void chain_stability(void) {
  gp_params p;
  gp_params_defaults(&p);
  const double dt = 3 * gp_params_dt_bound(&p);
  double vmax, vend;
  gp_rc rc = chain("explicit", dt, &vmax, &vend);
  CHECK(rc == GP_ERR_UNSTABLE || vend > 10 || !isfinite(vend));
  rc = chain("implicit_damping", dt, &vmax, &vend);
  CHECK(rc == GP_OK);
  /* released from overlap 0.01: each contact opens at no more than k delta / gamma = 1
   * relative, so the end grains of the 5 contacts at no more than 2.5 (the over-damped
   * limit, a linear velocity profile; 2.17 measured); at rest at the end */
  CHECK(vmax < 2.5);
  CHECK(vend < 1e-6);
}

/* A grain of d = 0.5 set on the bottom plate under full gravity: its
 * overlap obeys m delta'' = m g - k delta - gamma delta', over-damped
 * (gamma^2 > 4 m k): delta = delta_inf [1 - (l2 e^(l1 t) - l1 e^(l2 t)) / (l2 - l1)]
 * with delta_inf = m g / k. */
static void plate_approach(const char *integrator, double dt, double tol) {
  gp_params p;
  ts_params(&p, 5, 10, 60);
  snprintf(p.integrator, sizeof p.integrator, "%s", integrator);
  p.dt = dt;
  const double d = 0.5, m = d * d * d;
  double x[1][3] = {{30, 5, 0.5 * d}};
  gp_sim *s = ts_make(&p, 1, (const double (*)[3])x, &d, NULL, gp_sim_settle_steps_for(&p));
  const double k = p.k_n, g = p.gamma_n, dinf = m / k;
  const double disc = sqrt(g * g - 4 * m * k), l1 = (-g + disc) / (2 * m),
               l2 = (-g - disc) / (2 * m);
  gp_error e;
  double t = 0, worst = 0;
  const double checks[3] = {0.01, 0.02, 0.05};
  for (int c = 0; c < 3; c++) {
    int64_t n = (int64_t)llround((checks[c] - t) / dt);
    CHECK_OK(gp_sim_step(s, n, &e), &e);
    t += (double)n * dt;
    const double delta = 0.5 * d - s->x[0][2];
    const double want = dinf * (1 - (l2 * exp(l1 * t) - l1 * exp(l2 * t)) / (l2 - l1));
    worst = fmax(worst, fabs(delta - want) / dinf);
  }
  if (!(worst <= tol))
    fprintf(stderr, "plate approach, %s dt %g: worst error %.3g of m g / k\n", integrator, dt,
            worst);
  CHECK(worst <= tol);
  /* at rest at m g / k after 30 slow time constants gamma / k */
  CHECK_OK(gp_sim_step(s, (int64_t)llround(0.3 / dt), &e), &e);
  CHECK_REL(0.5 * d - s->x[0][2], dinf, 1e-6);
  CHECK(fabs(s->v[0][2]) < 1e-9);
  gp_sim_destroy(s);
}

static void implicit_params(gp_params *p) {
  ck_small_params(p);
  snprintf(p->integrator, sizeof p->integrator, "implicit_damping");
  p->dt = 3e-4;
  gp_error e;
  CHECK_OK(gp_params_resolve(p, &e), &e);
}

/* The piston's recorded contact forces sum to the piston force: both carry
 * the solve's part of the dashpots. */
static void piston_records(void) {
  gp_params p;
  implicit_params(&p);
  gp_run *r = NULL;
  gp_error e;
  int done = 0;
  CHECK_OK(gp_run_create(&p, 1, &r, &e), &e);
  if (!r) return;
  gp_sim *s = gp_run_sim(r);
  int seen = 0;
  for (int k = 0; k < 40 && !done; k++) {
    CHECK_OK(gp_run_advance(r, 25, NULL, NULL, &done, &e), &e);
    gp_sim_record_contacts(s, 1);
    CHECK_OK(gp_sim_step(s, 1, &e), &e);
    gp_sim_record_contacts(s, 0);
    size_t nc;
    const gp_contact *c = gp_sim_contacts(s, &nc);
    double sum = 0;
    int npist = 0;
    for (size_t i = 0; i < nc; i++)
      if (c[i].kind == GP_CONTACT_PISTON) {
        sum += c[i].f[0];
        npist++;
      }
    if (npist == 0) continue;
    seen++;
    CHECK_NEAR(sum, gp_sim_piston_force(s), 1e-9 * fmax(1.0, fabs(sum)));
    CHECK(s->dm.piston_corr != 0); /* the solve's part is there */
  }
  CHECK(seen > 5);
  gp_run_destroy(r);
}

/* Twice the same run, and a checkpointed one, for `threads` threads. */
static void repeat_and_resume(int threads) {
  gp_params p;
  implicit_params(&p);
  gp_error e;
  gp_run *a = NULL, *b = NULL, *c = NULL, *c2 = NULL;
  int done = 0;
  CHECK_OK(gp_run_create(&p, threads, &a, &e), &e);
  CHECK_OK(gp_run_create(&p, threads, &b, &e), &e);
  CHECK_OK(gp_run_create(&p, threads, &c, &e), &e);
  if (!a || !b || !c) return;
  CHECK_OK(gp_run_advance(a, 1200, NULL, NULL, &done, &e), &e);
  CHECK_OK(gp_run_advance(b, 1200, NULL, NULL, &done, &e), &e);
  CHECK(gp_sim_piston_x(gp_run_sim(a)) > 0);
  CHECK(ck_runs_equal(a, b));
  char path[64];
  snprintf(path, sizeof path, "implicit_t%d.h5", threads);
  unlink(path);
  CHECK_OK(gp_run_advance(c, 600, NULL, NULL, &done, &e), &e);
  CHECK_OK(gp_checkpoint_save(c, path, NULL, &e), &e);
  CHECK_OK(gp_checkpoint_load(path, threads, &c2, NULL, &e), &e);
  if (c2) {
    CHECK_OK(gp_run_advance(c2, 600, NULL, NULL, &done, &e), &e);
    CHECK(strcmp(gp_sim_params(gp_run_sim(c2))->integrator, "implicit_damping") == 0);
    CHECK(ck_runs_equal(a, c2));
  }
  int64_t solves, iters, unconv;
  gp_sim_solver_stats(gp_run_sim(a), &solves, &iters, &unconv);
  CHECK(solves >= 1200);
  CHECK(iters > 0);
  CHECK(unconv == 0);
  gp_run_destroy(a);
  gp_run_destroy(b);
  gp_run_destroy(c);
  gp_run_destroy(c2);
  unlink(path);
}

/* The solve is serial and its network in list order, so the thread count
 * changes nothing here either. */
static void threads_agree(void) {
  gp_params p;
  implicit_params(&p);
  gp_error e;
  gp_run *a = NULL, *b = NULL;
  int done = 0;
  CHECK_OK(gp_run_create(&p, 1, &a, &e), &e);
  CHECK_OK(gp_run_create(&p, 2, &b, &e), &e);
  if (a && b) {
    CHECK_OK(gp_run_advance(a, 1200, NULL, NULL, &done, &e), &e);
    CHECK_OK(gp_run_advance(b, 1200, NULL, NULL, &done, &e), &e);
    CHECK(ck_runs_equal(a, b));
  }
  gp_run_destroy(a);
  gp_run_destroy(b);
}

int main(void) {
  params_rules();
  chain_stability();
  plate_approach("explicit", 1e-5, 2e-3);
  plate_approach("implicit_damping", 1e-5, 2e-3);
  /* 3x the explicit bound: the slow mode gamma / k = 0.01 spans 27 steps, and
   * the scheme relaxes it to first order in dt k / gamma = 0.037 (2% measured) */
  plate_approach("implicit_damping", 3.7e-4, 0.03);
  piston_records();
  repeat_and_resume(1);
  repeat_and_resume(2);
  threads_agree();
  TEST_END();
}
