/* test_summary_wall_model.c: the model with the plates' friction mu_w =
 * mu_t_wall apart from the grains' mu = mu_t (docs/physics.md "The model
 * with a wall friction").
 * - gp_sigma_t_pred, gp_model_sigma_p and gp_model_sigma_p_T at mu_w = 0.1,
 *   mu = 0.4 against values computed by hand (Python, double precision);
 * - the model solves d sigma / dL = (2 mu_w K_z / D) (sigma + D rho_p nu_m g
 *   / (2 K_z)); frictionless plates give no growth; mu = 0 leaves the base
 *   traction alone;
 * - at mu_w = mu (unset, or set equal) the paper's sigma_T to the bit;
 * - the K_z fit recovers K_z = 0.6 from a synthetic sigma_n^p(L) made at
 *   mu_w = 0.1, exactly without noise and within 3 standard errors with 3%
 *   noise, while a fit that took the wall as rough would be far off;
 * - the summary's mobilised friction: the mean, deviation and count over
 *   the window samples (2D <= L_direct <= 10D) that have one. */
#include <gsl/gsl_math.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "grainpress/observe.h"

static gp_params params(double mu_wall) {
  gp_params p;
  gp_params_defaults(&p);
  p.D = 5.0;
  p.W = 20.0;
  p.mu_t = 0.4;
  p.mu_t_wall = mu_wall;
  return p;
}

static void hand_values(void) {
  gp_params p = params(0.1);
  const double nu_m = 0.6, phi0 = 0.5, tt = tan(10.0 * M_PI / 180.0);
  /* sigma_T = D rho_p nu_m g (mu_w + mu phi0^2 cos^2 theta) / (2 tan theta) */
  CHECK_REL(gp_sigma_t_pred(&p, nu_m, phi0, tt), 3.2004143501311346, 1e-14);
  /* (D rho_p nu_m g / (2 K)) ((sigma_T 2K / (D rho_p nu_m g) + 1) e^(2 mu_w K L / D) - 1) */
  CHECK_REL(gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, 0.0), 3.2004143501311346, 1e-14);
  CHECK_REL(gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, 20.0), 8.113646300299234, 1e-14);
  CHECK_REL(gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, 40.0), 16.053794687002167, 1e-14);
  /* a measured sigma_T = 7.5 at the front */
  CHECK_REL(gp_model_sigma_p_T(&p, nu_m, 7.5, 0.6, 20.0), 15.062096609088202, 1e-14);
  /* the slice's force balance with the plates' friction in both terms */
  const double rho_p = 6.0 / M_PI, kz = 0.6;
  for (double L = 5.0; L < 50.0; L += 9.0) {
    double h = 1e-4;
    double dsdL = (gp_model_sigma_p(&p, nu_m, phi0, tt, kz, L + h) -
                   gp_model_sigma_p(&p, nu_m, phi0, tt, kz, L - h)) / (2 * h);
    double s = gp_model_sigma_p(&p, nu_m, phi0, tt, kz, L);
    CHECK_REL(dsdL, 2 * 0.1 * kz / 5.0 * (s + 5.0 * rho_p * nu_m / (2 * kz)), 1e-6);
  }
  /* frictionless plates: only the failure plane's traction, and no growth */
  p = params(0.0);
  double c2 = 1.0 / (1.0 + tt * tt);
  double sT0 = 5.0 * rho_p * nu_m * 0.4 * phi0 * phi0 * c2 / (2.0 * tt);
  CHECK_REL(gp_sigma_t_pred(&p, nu_m, phi0, tt), sT0, 1e-14);
  CHECK_REL(gp_model_sigma_p(&p, nu_m, phi0, tt, kz, 30.0), sT0, 1e-14);
  /* frictionless grains on rough plates: the base traction alone */
  p = params(0.2);
  p.mu_t = 0.0;
  CHECK_REL(gp_sigma_t_pred(&p, nu_m, phi0, tt), 3.249405126933685, 1e-14);
}

static void rough_walls_keep_the_bits(void) {
  const double nu_m = 0.5712, phi0 = 0.4873, tt = tan(7.3 * M_PI / 180.0);
  const double rho_p = 6.0 / M_PI, cos2 = 1.0 / (1.0 + tt * tt);
  /* the paper's form, in the order the code wrote it before the walls had
   * their own friction */
  double paper = 0.4 * 5.0 * rho_p * nu_m * 1.0 * (1.0 + phi0 * phi0 * cos2) / (2.0 * tt);
  gp_params p = params(GP_PARAM_UNSET);
  CHECK(gp_sigma_t_pred(&p, nu_m, phi0, tt) == paper);
  p.mu_t_wall = 0.4; /* set equal, without resolving */
  CHECK(gp_sigma_t_pred(&p, nu_m, phi0, tt) == paper);
  double a = 5.0 * rho_p * nu_m * 1.0 / (2.0 * 0.58);
  double model = a * ((0.4 * 0.58 * (1.0 + phi0 * phi0 * cos2) / tt + 1.0) *
                          exp(2.0 * 0.4 * 0.58 * 23.0 / 5.0) -
                      1.0);
  CHECK(gp_model_sigma_p(&p, nu_m, phi0, tt, 0.58, 23.0) == model);
}

static void fit_at_mu_w(void) {
  gp_params p = params(0.1), rough = params(GP_PARAM_UNSET);
  const double nu_m = 0.6, phi0 = 0.5, tt = tan(10.0 * M_PI / 180.0);
  enum { N = 40 };
  double L[N], sg[N], kz, kerr;
  gp_error err;
  for (int i = 0; i < N; i++) {
    L[i] = 10.0 + 45.0 * i / (N - 1.0);
    sg[i] = gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, L[i]);
  }
  CHECK_OK(gp_fit_kz(L, sg, N, &p, nu_m, phi0, tt, &kz, &kerr, &err), &err);
  CHECK_NEAR(kz, 0.6, 1e-7);
  CHECK(kerr < 1e-6);
  /* the same data read with the grains' friction at the walls */
  CHECK_OK(gp_fit_kz(L, sg, N, &rough, nu_m, phi0, tt, &kz, &kerr, &err), &err);
  CHECK(fabs(kz - 0.6) > 0.2);
  /* the measured-sigma_T model too */
  for (int i = 0; i < N; i++) sg[i] = gp_model_sigma_p_T(&p, nu_m, 7.5, 0.6, L[i]);
  CHECK_OK(gp_fit_kz_general(L, sg, N, &p, nu_m, 7.5, 0, &kz, &kerr, &err), &err);
  CHECK_NEAR(kz, 0.6, 1e-7);
  /* 3% noise, 20 seeds */
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  int within = 0;
  for (int seed = 1; seed <= 20; seed++) {
    gsl_rng_set(rng, (unsigned long)seed);
    for (int i = 0; i < N; i++)
      sg[i] = gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, L[i]) *
              (1.0 + 0.03 * gsl_ran_gaussian(rng, 1.0));
    CHECK_OK(gp_fit_kz(L, sg, N, &p, nu_m, phi0, tt, &kz, &kerr, &err), &err);
    CHECK(kerr > 0.0 && kerr < 0.05);
    within += fabs(kz - 0.6) <= 3.0 * kerr;
  }
  gsl_rng_free(rng);
  CHECK(within >= 19);
}

static void summary_mobilised(void) {
  enum { N = 6 };
  gp_params p = params(0.1);
  const double Ls[N] = {5, 10, 20, 30, 50, 60}; /* D = 5: window 10 .. 50 */
  const double pl[N] = {0.5, 0.08, 0.1, NAN, 0.09, 0.5}, pi[N] = {0.9, 0.3, 0.2, 0.25, NAN, 0.9};
  gp_sample smp[N];
  gp_profile pr[N];
  memset(smp, 0, sizeof smp);
  for (int i = 0; i < N; i++) {
    smp[i].s = smp[i].t = Ls[i];
    smp[i].sigma_p = 1.0 + i;
    smp[i].front.L_direct = Ls[i];
    smp[i].front.L = NAN;
    smp[i].mu_mob_plates = pl[i];
    smp[i].mu_mob_piston = pi[i];
    gp_profile_init(&pr[i], 160, 0.5);
  }
  gp_summary sm;
  gp_summary_compute(smp, pr, N, &p, 0.6, 0, 1, 0.5, 1, &sm);
  CHECK(sm.n_mob == 3);
  CHECK_REL(sm.mu_mob_plates, (0.08 + 0.1 + 0.09) / 3, 1e-14);
  CHECK_REL(sm.mu_mob_plates_std, 0.01, 1e-12);
  CHECK(sm.n_mob_piston == 3);
  CHECK_REL(sm.mu_mob_piston, 0.25, 1e-14);
  CHECK_REL(sm.mu_mob_piston_std, 0.05, 1e-12);
  for (int i = 0; i < N; i++) gp_profile_free(&pr[i]);
}

int main(void) {
  hand_values();
  rough_walls_keep_the_bits();
  fit_at_mu_w();
  summary_mobilised();
  TEST_END();
}
