/* test_observer_analyse.c: the observer's bookkeeping and final analysis on
 * a synthetic run restored sample by sample (the checkpoint's path in):
 * profiles with a plug at nu_m = 0.6 growing as L = s (phi0 = 0.5), a
 * straight ramp of known slope, the kernel dip at the piston.  Checks nu_m
 * from the samples whose plug spans 5D..10D, phi0 from the t = 0 sample,
 * the refitted fronts, the summary windows, the fallback when the run stops
 * early, the provisional front, and that restore copies. */
#include <gsl/gsl_math.h>
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "grainpress/observe.h"

static const double D = 3.0, NU_M = 0.6, PHI0 = 0.5, TT = 0.15, X = 120.0;

static gp_params params(void) {
  gp_params p = {0};
  p.D = D;
  p.W = 100.0 / D;
  p.X = X;
  p.cg_width = 1.0;
  p.cg_dx = 0.5;
  p.mu_t = 0.4;
  p.mu_t_wall = p.mu_t_piston = GP_PARAM_UNSET; /* the walls as rough as the grains */
  p.phi0 = 0.45; /* requested; the measured one must win */
  return p;
}

static void make(double s, gp_sample *smp, gp_profile *pr) {
  double L = s * PHI0 / (1.0 - PHI0), len = X - s, b = D + L * TT;
  memset(smp, 0, sizeof *smp);
  smp->s = s;
  smp->t = s / 0.1;
  smp->step = (int64_t)(s * 1000);
  smp->sigma_p = 1.0 + s;
  smp->max_overlap = 1e-3 * s;
  smp->top_contact_x = L > 0 ? L - 1.0 : NAN;
  gp_profile_init(pr, (size_t)(len / 0.5), 0.5);
  for (size_t k = 0; k < pr->nbins; k++) {
    double x = (k + 0.5) * 0.5;
    double phi = fmin(1.0, fmax(PHI0, (b - x * TT) / D));
    if (x < 3.0) phi *= 0.5 + x / 6.0;
    if (x > len - 3.0) phi *= 0.5 + (len - x) / 6.0;
    pr->v[k * GP_NFIELDS + GP_F_NU] = NU_M * phi;
    pr->v[k * GP_NFIELDS + GP_F_KY] = NAN;
    pr->v[k * GP_NFIELDS + GP_F_KZ] = NAN;
  }
}

static void full_run(void) {
  gp_params p = params();
  gp_observer *o = gp_observer_create(&p);
  gp_error err;
  for (int i = 0; i <= 14; i++) {
    gp_sample smp;
    gp_profile pr;
    make(3.0 * i + 0.5, &smp, &pr);
    CHECK_OK(gp_observer_restore(o, &smp, &pr, &err), &err);
    pr.v[0] = 123.0; /* the observer holds its own copy */
    gp_profile_free(&pr);
    CHECK(gp_observer_profile(o, (size_t)i)->v[0] != 123.0);
    /* provisional front of the latest sample: L = s here (up to the fit) */
    gp_front f;
    gp_observer_provisional(o, &f);
    if (i >= 2) {
      CHECK(f.ok);
      CHECK_NEAR(f.L, 3.0 * i + 0.5, 1e-6);
      CHECK_NEAR(f.L_direct, 3.0 * i + 0.5 + 0.1 * D / TT, 1e-6);
    }
  }
  CHECK(gp_observer_count(o) == 15);
  CHECK(gp_observer_get(o, 15) == NULL && gp_observer_profile(o, 15) == NULL);
  CHECK(gp_observer_get(o, 3)->step == 9500);
  gp_summary sm;
  CHECK_OK(gp_observer_analyse(o, &sm, &err), &err);
  /* L = 30.5 .. 42.5 span [5D, 10D] = [15, 30]: 5 samples, nu over it = NU_M
   * (L = 27.5 has L_direct = 29.5 and does not) */
  CHECK(sm.nu_m_fallback == 0);
  CHECK(sm.n_nu_m == 5);
  CHECK_NEAR(sm.nu_m, NU_M, 1e-12);
  CHECK_NEAR(sm.phi0, PHI0, 1e-12);
  CHECK(sm.n_phi0 == 1);
  for (size_t i = 1; i < gp_observer_count(o); i++) {
    const gp_sample *s = gp_observer_get(o, i);
    CHECK(s->front.ok);
    CHECK_NEAR(s->front.L, s->s, 1e-6);
    CHECK_NEAR(s->front.L_undisturbed, s->s + (1.0 - PHI0) * D / TT, 1e-6);
    CHECK_NEAR(s->front.L_top, s->s - 1.0, 1e-12);
  }
  /* window 2D <= L <= 10D: L = 6.5 .. 27.5, 8 samples */
  CHECK(sm.n_theta == 8);
  CHECK_NEAR(sm.theta_deg, atan(TT) * 180.0 / M_PI, 1e-6);
  CHECK_NEAR(sm.Ls_slope, 1.0, 1e-6);
  CHECK_NEAR(sm.Ls_predicted, 1.0, 1e-12);
  CHECK(sm.n_K == 0 && isnan(sm.Ky)); /* no stress in these profiles */
  CHECK_NEAR(sm.max_overlap, 0.0425, 1e-12);
  CHECK(sm.n_samples == 15);
  gp_observer_destroy(o);
}

static void stops_early(void) {
  gp_params p = params();
  gp_observer *o = gp_observer_create(&p);
  gp_error err;
  for (int i = 0; i <= 7; i++) { /* L up to 21.5 < 10D */
    gp_sample smp;
    gp_profile pr;
    make(3.0 * i + 0.5, &smp, &pr);
    CHECK_OK(gp_observer_restore(o, &smp, &pr, &err), &err);
    gp_profile_free(&pr);
  }
  gp_summary sm;
  CHECK_OK(gp_observer_analyse(o, &sm, &err), &err);
  CHECK(sm.nu_m_fallback == 1);
  CHECK(sm.n_nu_m == 1);
  CHECK_NEAR(sm.nu_m, NU_M, 1e-12); /* mean over [3, L_direct - 3] of the last sample */
  CHECK_NEAR(sm.phi0, PHI0, 1e-12);
  gp_observer_destroy(o);

  /* an empty observer: a summary of NaNs and zero counts, not a crash */
  o = gp_observer_create(&p);
  CHECK_OK(gp_observer_analyse(o, &sm, &err), &err);
  CHECK(sm.n_samples == 0 && isnan(sm.nu_m) && sm.n_theta == 0);
  gp_front f;
  gp_observer_provisional(o, &f);
  CHECK(!f.ok && isnan(f.L));
  gp_observer_destroy(o);
  gp_observer_destroy(NULL);
}

/* The provisional front (the L_stop criterion) of a bed compacted near the
 * piston to phi = 0.7 over 3 <= x <= 12 but with no plug yet: not a plug of
 * length 12 while the job's nu_ref says what a plug is; with no nu_ref (0) the
 * profile's own densest part is the reference and it reads as one. */
static void no_plug_yet(void) {
  gp_params p = params();
  p.nu_ref = NU_M;
  gp_profile pr;
  gp_sample smp;
  memset(&smp, 0, sizeof smp);
  smp.top_contact_x = NAN;
  gp_profile_init(&pr, (size_t)(X / 0.5), 0.5);
  for (size_t k = 0; k < pr.nbins; k++) {
    double x = (k + 0.5) * 0.5;
    pr.v[k * GP_NFIELDS + GP_F_NU] = NU_M * (x <= 12.0 ? 0.7 : PHI0);
  }
  gp_error err;
  for (int with_ref = 1; with_ref >= 0; with_ref--) {
    if (!with_ref) p.nu_ref = 0;
    gp_observer *o = gp_observer_create(&p);
    CHECK_OK(gp_observer_restore(o, &smp, &pr, &err), &err);
    gp_front f;
    gp_observer_provisional(o, &f);
    if (with_ref) CHECK(!(f.L_direct >= 9.0));
    else CHECK(f.L_direct >= 9.0); /* the failure the reference prevents */
    gp_observer_destroy(o);
  }
  gp_profile_free(&pr);
}

int main(void) {
  full_run();
  stops_early();
  no_plug_yet();
  TEST_END();
}
