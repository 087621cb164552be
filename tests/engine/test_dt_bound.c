/* The time-step bound of the over-damped contact (docs/physics.md "Time
 * step"): velocity Verlet with the dashpot on the half-step velocity is
 * stable iff b = gamma dt / m < 2 and k dt^2 / m < 4 - 2 b; for the lightest
 * pair (d_min = 0.5, m_eff = 0.0625) the second one binds: 1.2423e-4.
 * - params refuse a dt above the bound with a message that gives it, and
 *   the default dt is 0.8 of it;
 * - two of the lightest grains released from an overlap separate at no more
 *   than their release speed at 0.95 of the bound, and gain energy without
 *   limit (stopped by the health check, or thrown apart at many times the
 *   release speed) at 1.1 of it. */
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "testsim.h"

static gp_rc squeeze(double dt, double *max_v, double *end_v) {
  gp_params p;
  ts_params(&p, 5, 10, 60);
  p.dt = 1e-5; /* valid for create; the step below is then overridden */
  double x[2][3] = {{30 - 0.245, 5, 2.5}, {30 + 0.245, 5, 2.5}}, d[2] = {0.5, 0.5};
  double v[2][3] = {{0.01, 0, 0}, {-0.01, 0, 0}};
  gp_sim *s = ts_make(&p, 2, (const double (*)[3])x, d, (const double (*)[3])v, 0);
  s->dt = dt;
  gp_error e;
  gp_rc rc = GP_OK;
  *max_v = 0;
  for (int k = 0; k < 400 && !rc; k++) {
    rc = gp_sim_step(s, 1, &e);
    *max_v = fmax(*max_v, fabs(s->v[0][0]));
  }
  *end_v = fabs(s->v[0][0]);
  gp_sim_destroy(s);
  return rc;
}

int main(void) {
  gp_params p;
  gp_params_defaults(&p);
  double bound = gp_params_dt_bound(&p);
  double m = 0.125 / 2, c = 1e3 / m, a = 1e5 / m;
  CHECK_REL(bound, (-c + sqrt(c * c + 4 * a)) / a, 1e-12); /* a dt^2 + 2 c dt = 4 */
  CHECK_REL(bound, 1.2423e-4, 1e-4);
  CHECK(bound < 2 * m / 1e3); /* the dashpot alone would allow 1.25e-4 */
  gp_params q = p;
  gp_error e;
  CHECK_OK(gp_params_resolve(&q, &e), &e);
  CHECK_REL(q.dt, 0.8 * bound, 1e-12);
  q = p;
  q.dt = 2 * bound;
  CHECK(gp_params_resolve(&q, &e) == GP_ERR_INVALID);
  char want[64];
  snprintf(want, sizeof want, "dt = %g", 2 * bound);
  CHECK(strstr(e.msg, want) != NULL);
  snprintf(want, sizeof want, "dt <= %.4g", bound);
  CHECK(strstr(e.msg, want) != NULL);
  double vmax, vend;
  /* released from overlap 0.01: k delta / gamma = 1 relative, 0.5 each */
  CHECK(squeeze(0.95 * bound, &vmax, &vend) == GP_OK);
  CHECK(vmax < 0.6);
  gp_rc rc = squeeze(1.1 * bound, &vmax, &vend);
  CHECK(rc == GP_ERR_UNSTABLE || vend > 10);
  TEST_END();
}
