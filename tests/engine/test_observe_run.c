/* A short real run through the observer: fill, settle and push a
 * D = 3 bed until the plug is a few diameters long, sampling every 0.5 of
 * piston travel.  The piston stress is positive and grows with the travel
 * once the plug has formed; phi0 measured as docs/physics.md defines it (nu / nu_m over
 * 5D..10D at t = 0) comes within 0.02 of the request when the fill's nu_ref
 * is the plug's fraction; K_y and K_z in the plug are finite and positive. */
#include <math.h>
#include <stdio.h>

#include "gp_test.h"
#include "grainpress/observe.h"
#include "grainpress/run.h"

int main(void) {
  gp_params p;
  gp_params_defaults(&p);
  p.D = 3;
  p.W = 6;
  p.phi0 = 0.45;
  /* phi0 is relative to the plug's nu_m, which the fill cannot know: aim it
   * at the plug fraction this D = 3 run makes (0.54, measured), the way a
   * user reproduces a phi0 of the paper (docs/physics.md "Fill") */
  p.nu_ref = 0.54;
  p.I = 0.2; /* fast, still below the fluidised regime's I ~ 1 */
  p.t_settle = 3;
  p.s_max = 22; /* the fitted L passes 2D at s ~ 18 (the late start docs/physics.md "Front" describes) */
  p.sample_ds = 0.25; /* enough samples in the window 2D <= L */
  gp_error e;
  gp_run *r = NULL;
  CHECK_OK(gp_run_create(&p, 1, &r, &e), &e);
  if (!r) TEST_END();
  int done = 0;
  CHECK_OK(gp_run_advance(r, INT64_MAX, NULL, NULL, &done, &e), &e);
  CHECK(done);
  gp_observer *o = gp_run_observer(r);
  gp_summary sm;
  CHECK_OK(gp_observer_analyse(o, &sm, &e), &e);
  size_t n = gp_observer_count(o);
  for (size_t i = 0; i < n; i++) {
    const gp_sample *q = gp_observer_get(o, i);
    fprintf(stderr, "s = %6.2f  L = %7.3f (ok %d, %d points)  sigma_p = %9.3f  overlap %.4f\n", q->s,
            q->front.L, q->front.ok, q->front.npoints, q->sigma_p, q->max_overlap);
  }
  /* the piston stress: positive at every sample with the piston moving, and
   * growing: the last three samples average > 3 times the first three */
  double first = 0, last = 0;
  size_t k0 = 0, npos = 0, nmov = 0;
  while (k0 < n && gp_observer_get(o, k0)->s < 1.0) k0++;
  for (size_t i = k0; i < n; i++) {
    nmov++;
    npos += gp_observer_get(o, i)->sigma_p > 0;
  }
  CHECK(n >= k0 + 6);
  CHECK(npos == nmov);
  if (n >= k0 + 6) {
    for (size_t i = 0; i < 3; i++) {
      first += gp_observer_get(o, k0 + i)->sigma_p / 3;
      last += gp_observer_get(o, n - 1 - i)->sigma_p / 3;
    }
    CHECK(last > 3 * first);
  }
  CHECK_NEAR(sm.phi0, p.phi0, 0.02);
  CHECK(sm.n_K >= 3);
  CHECK(isfinite(sm.Ky) && sm.Ky > 0);
  CHECK(isfinite(sm.Kz) && sm.Kz > 0);
  fprintf(stderr,
          "nu_m %.4f (fallback %d, %d samples) phi0 %.4f theta %.2f Ky %.3f +- %.3f Kz %.3f "
          "+- %.3f (%d) Kz_fit %.3f +- %.3f (%d) sigmaT %.3f pred %.3f alpha %.3f Z %.2f\n",
          sm.nu_m, sm.nu_m_fallback, sm.n_nu_m, sm.phi0, sm.theta_deg, sm.Ky, sm.Ky_std, sm.Kz,
          sm.Kz_std, sm.n_K, sm.Kz_fit, sm.Kz_fit_err, sm.n_fit, sm.sigmaT, sm.sigmaT_pred,
          sm.alpha, sm.Z);
  gp_run_destroy(r);
  TEST_END();
}
