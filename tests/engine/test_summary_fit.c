/* test_summary_fit.c: the piston-stress model and the K_z fit.  The model
 * at L = 0 is the predicted threshold stress, and it solves the paper's
 * force balance d sigma / dL = (2 mu K_z / D) (sigma + D rho_p nu_m g /
 * (2 K_z)); a synthetic sigma_n^p(L) made with K_z = 0.6 plus 3% noise gives
 * K_z back within its standard error; too few points are refused. */
#include <gsl/gsl_math.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>

#include "gp_test.h"
#include "grainpress/observe.h"

int main(void) {
  gp_params p = {0};
  p.D = 5.0;
  p.W = 20.0;
  p.mu_t = 0.4;
  p.mu_t_wall = p.mu_t_piston = GP_PARAM_UNSET; /* the walls as rough as the grains */
  p.cg_width = 1.0;
  p.cg_dx = 0.5;
  const double nu_m = 0.6, phi0 = 0.5, tt = tan(10.0 * M_PI / 180.0), rho_p = 6.0 / M_PI;

  /* sigma_T by hand: mu D rho_p nu_m g (1 + phi0^2 cos^2) / (2 tan) */
  double c2 = cos(10.0 * M_PI / 180.0) * cos(10.0 * M_PI / 180.0);
  double sT = 0.4 * 5.0 * rho_p * 0.6 * (1.0 + 0.25 * c2) / (2.0 * tt);
  CHECK_REL(gp_sigma_t_pred(&p, nu_m, phi0, tt), sT, 1e-12);
  CHECK_REL(gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, 0.0), sT, 1e-12);
  CHECK(isnan(gp_sigma_t_pred(&p, nu_m, phi0, 0.0)));
  /* the ODE of the model, by central differences */
  for (double L = 5.0; L < 50.0; L += 9.0) {
    double h = 1e-4, kz = 0.6;
    double dsdL = (gp_model_sigma_p(&p, nu_m, phi0, tt, kz, L + h) -
                   gp_model_sigma_p(&p, nu_m, phi0, tt, kz, L - h)) / (2 * h);
    double s = gp_model_sigma_p(&p, nu_m, phi0, tt, kz, L);
    CHECK_REL(dsdL, 2 * 0.4 * kz / 5.0 * (s + 5.0 * rho_p * nu_m / (2 * kz)), 1e-6);
  }

  /* noise-free: exact */
  enum { N = 40 };
  double L[N], sg[N];
  for (int i = 0; i < N; i++) {
    L[i] = 2.0 + 50.0 * i / (N - 1.0); /* from L = 2 (< 2D, must be ignored) to 52 */
    sg[i] = gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, L[i]);
  }
  sg[0] = sg[1] = 1e9; /* L < 2D: a fit that used them would be far off */
  double kz, kerr;
  gp_error err;
  CHECK_OK(gp_fit_kz(L, sg, N, &p, nu_m, phi0, tt, &kz, &kerr, &err), &err);
  CHECK_NEAR(kz, 0.6, 1e-7);
  CHECK(kerr < 1e-6);

  /* 3% multiplicative noise, 20 seeds: within 3 standard errors each time,
   * and the errors are honest (the spread across seeds is comparable) */
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  int within = 0;
  double sum = 0.0, sum2 = 0.0, errsum = 0.0;
  for (int seed = 1; seed <= 20; seed++) {
    gsl_rng_set(rng, (unsigned long)seed);
    for (int i = 0; i < N; i++)
      sg[i] = gp_model_sigma_p(&p, nu_m, phi0, tt, 0.6, L[i]) * (1.0 + 0.03 * gsl_ran_gaussian(rng, 1.0));
    CHECK_OK(gp_fit_kz(L, sg, N, &p, nu_m, phi0, tt, &kz, &kerr, &err), &err);
    CHECK(kerr > 0.0 && kerr < 0.02);
    within += fabs(kz - 0.6) <= 3.0 * kerr;
    sum += kz;
    sum2 += kz * kz;
    errsum += kerr;
  }
  gsl_rng_free(rng);
  CHECK(within >= 19);
  double mean = sum / 20, sd = sqrt((sum2 - 20 * mean * mean) / 19), me = errsum / 20;
  CHECK_NEAR(mean, 0.6, 3.0 * me / sqrt(20.0) + 1e-4);
  CHECK(sd > 0.4 * me && sd < 2.5 * me);

  /* refusals */
  CHECK(gp_fit_kz(L, sg, 2, &p, nu_m, phi0, tt, &kz, &kerr, &err) == GP_ERR_INVALID);
  CHECK(isnan(kz));
  CHECK(gp_fit_kz(L, sg, N, &p, nu_m, phi0, -0.1, &kz, &kerr, &err) == GP_ERR_INVALID);
  TEST_END();
}
