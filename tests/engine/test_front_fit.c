/* test_front_fit.c: the front of synthetic profiles.  A phi profile with a
 * known ramp (plug at phi = 1, a straight ramp phi D = b - x tan(theta), an
 * undisturbed zone at phi0) gives back b, theta, L and the undisturbed
 * front, the direct plug length, and ignores the kernel-cut dip at the
 * piston; a profile without a front says so (ok = 0, L NaN). */
#include <gsl/gsl_math.h>
#include <math.h>

#include "gp_test.h"
#include "grainpress/observe.h"

static gp_params params(double D) {
  gp_params p = {0};
  p.D = D;
  p.W = 100.0 / D;
  p.cg_width = 1.0;
  p.cg_dx = 0.5;
  p.mu_t = 0.4;
  p.mu_t_wall = p.mu_t_piston = GP_PARAM_UNSET; /* the walls as rough as the grains */
  p.phi0 = 0.5;
  return p;
}

/* nu = nu_m phi(x) with the ramp, and the piston dip over the first 3 w. */
static void ramp_profile(gp_profile *pr, double len, double nu_m, double phi0, double D,
                         double L, double tt) {
  gp_profile_init(pr, (size_t)(len / 0.5), 0.5);
  double b = D + L * tt;
  for (size_t k = 0; k < pr->nbins; k++) {
    double x = (k + 0.5) * 0.5;
    double phi = fmin(1.0, fmax(phi0, (b - x * tt) / D));
    if (x < 3.0) phi *= 0.5 + x / 6.0; /* like the cut kernel near the piston */
    if (x > len - 3.0) phi *= 0.5 + (len - x) / 6.0;
    pr->v[k * GP_NFIELDS + GP_F_NU] = nu_m * phi;
  }
}

static void known_ramp(void) {
  gp_params p = params(5.0);
  const double nu_m = 0.62, phi0 = 0.5, tt = 0.2, L = 20.0, D = 5.0;
  gp_profile pr;
  ramp_profile(&pr, 80.0, nu_m, phi0, D, L, tt);
  gp_front f;
  gp_front_fit(&pr, &p, nu_m, phi0, 17.3, &f);
  CHECK(f.ok);
  /* phi D in [3, 4.5] <=> x in [22.5, 30]: bin centres 22.75 .. 29.75 */
  CHECK(f.npoints == 15);
  CHECK_NEAR(f.b, D + L * tt, 1e-9);
  CHECK_NEAR(f.tan_theta, tt, 1e-11);
  CHECK_NEAR(f.theta_deg, atan(tt) * 180.0 / M_PI, 1e-9);
  CHECK_NEAR(f.L, L, 1e-8);
  CHECK_NEAR(f.L_undisturbed, (D + L * tt - phi0 * D) / tt, 1e-8);
  CHECK_NEAR(f.resid, 0.0, 1e-9);
  CHECK_NEAR(f.L_direct, 22.5, 1e-9); /* phi = 0.9 at x = 22.5 */
  CHECK_NEAR(f.L_top, 17.3, 0.0);

  /* with noise on phi the fit still lands near, and says how good it was */
  for (size_t k = 0; k < pr.nbins; k++)
    pr.v[k * GP_NFIELDS + GP_F_NU] += nu_m * 0.01 * ((k % 2) ? 1.0 : -1.0);
  gp_front_fit(&pr, &p, nu_m, phi0, NAN, &f);
  CHECK(f.ok);
  CHECK_NEAR(f.L, L, 0.5);
  CHECK(f.resid > 0.02 && f.resid < 0.1); /* 0.01 D rms = 0.05 */
  CHECK(isnan(f.L_top));

  /* a wrong nu_m moves L the way phi = nu / nu_m says */
  gp_front_fit(&pr, &p, 0.9 * nu_m, phi0, NAN, &f);
  CHECK(f.ok && f.L > L + 1.0);
  gp_profile_free(&pr);
}

static void no_front(void) {
  gp_params p = params(3.0);
  gp_profile pr;
  /* a uniform loose bed at phi0: no point in [phi0 + 0.1, 0.9] */
  ramp_profile(&pr, 40.0, 0.6, 0.5, 3.0, 0.0, 1e9);
  gp_front f;
  gp_front_fit(&pr, &p, 0.6, 0.5, NAN, &f);
  CHECK(!f.ok);
  CHECK(f.npoints < 3);
  CHECK(isnan(f.L));
  CHECK_NEAR(f.L_direct, 0.0, 0.0); /* phi never reaches 0.9 */
  /* rising phi (slope the wrong way): not a front */
  for (size_t k = 0; k < pr.nbins; k++)
    pr.v[k * GP_NFIELDS + GP_F_NU] = 0.6 * (0.55 + 0.4 * (double)k / (double)pr.nbins);
  gp_front_fit(&pr, &p, 0.6, 0.5, NAN, &f);
  CHECK(f.npoints >= 3);
  CHECK(!f.ok);
  CHECK(isnan(f.L));
  /* nu_m unknown */
  gp_front_fit(&pr, &p, NAN, 0.5, NAN, &f);
  CHECK(!f.ok && f.npoints == 0);
  gp_profile_free(&pr);
}

static void profile_mean(void) {
  gp_profile pr;
  gp_profile_init(&pr, 40, 0.5);
  for (size_t k = 0; k < 40; k++) pr.v[k * GP_NFIELDS + GP_F_SXX] = (k + 0.5) * 0.5; /* = x */
  /* bins with centres in [5, 10]: 5.25 .. 9.75, the mean of x over them */
  CHECK_NEAR(gp_profile_mean(&pr, GP_F_SXX, 5.0, 10.0), 7.5, 1e-12);
  pr.v[12 * GP_NFIELDS + GP_F_SXX] = NAN; /* x = 6.25 */
  CHECK(isfinite(gp_profile_mean(&pr, GP_F_SXX, 5.0, 10.0)));
  CHECK(isnan(gp_profile_mean(&pr, GP_F_SXX, 30.0, 40.0)));
  gp_profile_free(&pr);
}

int main(void) {
  known_ramp();
  no_front();
  profile_mean();
  TEST_END();
}
