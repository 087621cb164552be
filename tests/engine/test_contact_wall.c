/* A grain on the bottom plate (full gravity, the paper's walls):
 * - the contact law alone: the sliding spring follows k_t below the cap and
 *   the force equals mu_t f_n while sliding;
 * - resting: it settles to the overlap m g / k;
 * - pushed along the plate (mu_r = 1 at walls: no rolling): it slides with
 *   deceleration mu_t g and stops after v0^2 / (2 mu_t g);
 * - rolling on the plate with mu_r_wall = 0.01: the rolling torque
 *   2 R mu_r m g decelerates it at 2 mu_r g / 1.4 (no slip, I = 0.4 m R^2);
 * - with mu_r_wall = 1 a spinning grain does not roll away. */
#include <math.h>

#include "contact.h"
#include "gp_test.h"
#include "testsim.h"

static void law_alone(void) {
  gp_law law = {1e5, 1e3, 8e4, 0, 0.4, 8e4, 0};
  gp_hist h = {{0}, {0}};
  double n[3] = {0, 0, 1}, vP[3] = {0.01, 0, 0}, w0[3] = {0, 0, 0}, vw[3] = {0, 0, 0};
  double delta = 1e-3, dt = 1e-4, F[3], tP[3], tI[3];
  double fn = 1e5 * delta, slid = 0;
  int sliding_seen = 0;
  for (int k = 1; k <= 1000; k++) { /* the cap is reached at k = 500 */
    gp_contact_force(&law, n, delta, 0, 0.5 - delta / 2, 0, vP, w0, vw, w0, 0.5, 1.0, dt, &h, F,
                     tP, tI);
    slid += vP[0] * dt;
    double elastic = -8e4 * slid;
    if (fabs(elastic) < 0.4 * fn) {
      CHECK_REL(F[0], elastic, 1e-9); /* below the cap: -k_t xi, xi = accumulated slip */
    } else {
      sliding_seen = 1;
      CHECK_REL(F[0], -0.4 * fn, 1e-12); /* sliding: mu_t f_n against the motion */
      CHECK_REL(h.t[0], 0.4 * fn / 8e4, 1e-12); /* spring reset to the cap */
    }
    CHECK_NEAR(F[2], fn, 1e-9); /* no normal velocity: f_n = k delta */
  }
  CHECK(sliding_seen);
}

static gp_sim *one_grain(double mu_r_wall, double dt, double z, const double v[3],
                         const double w[3]) {
  gp_params p;
  ts_params(&p, 5, 10, 60);
  p.mu_r_wall = mu_r_wall;
  p.dt = dt;
  double x[1][3] = {{20, 5, z}}, d[1] = {1}, vv[1][3] = {{v[0], v[1], v[2]}};
  gp_error e;
  gp_sim *probe;
  gp_sim_create_empty(&p, &probe, &e);
  int64_t s0 = gp_sim_settle_steps(probe);
  gp_sim_destroy(probe);
  gp_sim *s = ts_make(&p, 1, (const double (*)[3])x, d, (const double (*)[3])vv, s0);
  memcpy(s->w[0], w, sizeof s->w[0]);
  return s;
}

int main(void) {
  law_alone();
  gp_error e;
  const double zero[3] = {0, 0, 0};
  { /* resting */
    gp_sim *s = one_grain(1, 1e-4, 0.5, zero, zero);
    CHECK_OK(gp_sim_step(s, 20000, &e), &e);
    CHECK_REL(0.5 - s->x[0][2], 1.0 / 1e5, 1e-6); /* m g / k with m = 1, g = 1 */
    CHECK(fabs(s->v[0][2]) < 1e-9);
    gp_sim_destroy(s);
  }
  { /* sliding: v0 = 0.2, stops after v0^2 / (2 mu g) = 0.05 */
    double v[3] = {0.2, 0, 0};
    gp_sim *s = one_grain(1, 1e-4, 0.5 - 1e-5, v, zero);
    double x0 = s->x[0][0];
    CHECK_OK(gp_sim_step(s, 2500, &e), &e); /* t = 0.25: still sliding */
    CHECK_REL(s->v[0][0], 0.2 - 0.4 * 0.25, 0.02);
    CHECK_OK(gp_sim_step(s, 20000, &e), &e);
    CHECK_REL(s->x[0][0] - x0, 0.2 * 0.2 / (2 * 0.4), 0.02);
    CHECK(fabs(s->v[0][0]) < 1e-3);
    CHECK(fabs(s->w[0][1]) < 1e-2); /* mu_r = 1 at walls: no rolling */
    gp_sim_destroy(s);
  }
  { /* rolling with mu_r_wall = 0.01 from v0 = 0.05, w = v0 / R.  At dt = 1e-5: with
     * a cap this small the rolling spring flips sign from step to step ("chatter")
     * and at dt = 1e-4 that excites the undamped sliding spring up to its own cap
     * (docs/physics.md); at 1e-5 the mean motion follows the law closely. */
    double v[3] = {0.05, 0, 0}, w[3] = {0, 0.1, 0};
    gp_sim *s = one_grain(0.01, 1e-5, 0.5 - 1e-5, v, w);
    double x0 = s->x[0][0], decel = 2 * 0.01 / 1.4;
    CHECK_OK(gp_sim_step(s, 100000, &e), &e); /* t = 1: rolling */
    CHECK_REL(s->v[0][0], 0.05 - decel * 1.0, 0.02);
    CHECK_REL(s->w[0][1] * 0.5, s->v[0][0], 0.02); /* rolls without slip */
    CHECK_OK(gp_sim_step(s, 300000, &e), &e);
    CHECK_REL(s->x[0][0] - x0, 0.05 * 0.05 / (2 * decel), 0.03);
    CHECK(fabs(s->v[0][0]) < 1e-3);
    gp_sim_destroy(s);
  }
  { /* mu_r_wall = 1: a grain set rolling at v0 = 0.05 stops within a tiny distance */
    double v[3] = {0.05, 0, 0}, w[3] = {0, 0.1, 0};
    gp_sim *s = one_grain(1, 1e-4, 0.5 - 1e-5, v, w);
    double x0 = s->x[0][0];
    CHECK_OK(gp_sim_step(s, 20000, &e), &e);
    /* it slides (mu_t g decel.) instead of rolling: v0^2/(2 mu g) = 0.003 */
    CHECK(s->x[0][0] - x0 < 0.004);
    CHECK(fabs(s->w[0][1]) < 1e-2);
    gp_sim_destroy(s);
  }
  TEST_END();
}
