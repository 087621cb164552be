/* health = warn: a grain pushed behind a wall keeps running and is counted,
 * an overlap above overlap_max is recorded, a non-finite grain still fails;
 * the default (abort) still fails on both.  wall_spin = locked: a grain
 * touching a plate does not spin, one off the walls does. */
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "testsim.h"

static gp_sim *pair(double gap, const char *health) {
  gp_params p;
  ts_params(&p, 5, 10, 60);
  snprintf(p.health, sizeof p.health, "%s", health);
  double x[2][3] = {{30, 5, 2.5}, {30 + gap, 5, 2.5}}, d[2] = {1, 1};
  return ts_make(&p, 2, (const double (*)[3])x, d, NULL, 0);
}

static void check_choices(void) {
  gp_params p;
  gp_error e;
  gp_params_defaults(&p);
  CHECK(gp_params_set(&p, "health", "maybe", &e) == GP_OK);
  CHECK(gp_params_resolve(&p, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "health = 'maybe'") && strstr(e.msg, "abort or warn"));
  gp_params_defaults(&p);
  CHECK(gp_params_set(&p, "wall_spin", "stuck", &e) == GP_OK);
  CHECK(gp_params_resolve(&p, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "wall_spin = 'stuck'") && strstr(e.msg, "free or locked"));
  /* defaults stay out of the hash: "" and the default text hash alike,
   * another value does not */
  gp_params a, b, c;
  char ha[17], hb[17], hc[17];
  gp_params_defaults(&a);
  gp_params_defaults(&b);
  gp_params_defaults(&c);
  snprintf(b.health, sizeof b.health, "abort");
  snprintf(b.wall_spin, sizeof b.wall_spin, "free");
  snprintf(c.health, sizeof c.health, "warn");
  CHECK_OK(gp_params_resolve(&a, &e), &e);
  CHECK_OK(gp_params_resolve(&b, &e), &e);
  CHECK_OK(gp_params_resolve(&c, &e), &e);
  gp_params_hash(&a, ha);
  gp_params_hash(&b, hb);
  gp_params_hash(&c, hc);
  CHECK(strcmp(ha, hb) == 0 && strcmp(ha, hc) != 0);
  char canon[4096];
  gp_params_canonical(&a, canon, sizeof canon);
  CHECK(!strstr(canon, "health") && !strstr(canon, "wall_spin"));
  gp_params_canonical(&c, canon, sizeof canon);
  CHECK(strstr(canon, ";health=warn") != NULL);
}

static void check_warn(void) {
  gp_error e;
  double ov = -1;
  int64_t nout = -1;
  /* above the top plate: abort fails, warn runs on, counts it, and the
   * plate's half-space pushes it back in */
  gp_sim *s = pair(2, "abort");
  s->x[0][2] = 5.2;
  CHECK(gp_sim_step(s, 1, &e) == GP_ERR_UNSTABLE && strstr(e.msg, "top plate"));
  gp_sim_destroy(s);
  s = pair(2, "warn");
  s->x[0][2] = 5.2;
  CHECK_OK(gp_sim_step(s, 1, &e), &e);
  gp_sim_health_peaks(s, &ov, &nout);
  CHECK(nout == 1);
  CHECK(ov > 0.05); /* 0.7 of its diameter into the plate */
  CHECK_OK(gp_sim_step(s, 20000, &e), &e);
  CHECK(s->x[0][2] < 5 && s->x[0][2] > 0);
  gp_sim_health_peaks_reset(s);
  CHECK_OK(gp_sim_step(s, 10, &e), &e);
  gp_sim_health_peaks(s, &ov, &nout);
  CHECK(nout == 0);
  gp_sim_destroy(s);
  /* an overlap above overlap_max: recorded, not failed */
  s = pair(0.9, "warn");
  CHECK_OK(gp_sim_step(s, 1, &e), &e);
  gp_sim_health_peaks(s, &ov, &nout);
  CHECK(ov > 0.05 && nout == 0);
  gp_sim_destroy(s);
  /* abort keeps no peaks */
  s = pair(2, "abort");
  CHECK_OK(gp_sim_step(s, 10, &e), &e);
  gp_sim_health_peaks(s, &ov, &nout);
  CHECK(ov == 0 && nout == 0);
  gp_sim_destroy(s);
  /* a non-finite grain fails under warn too */
  s = pair(2, "warn");
  s->v[1][0] = NAN;
  CHECK(gp_sim_step(s, 10, &e) == GP_ERR_UNSTABLE && strstr(e.msg, "non-finite"));
  gp_sim_destroy(s);
}

/* A grain resting on the bottom plate, spun about x and about z (the
 * plate's normal); one in mid-cell spun alike.  Under free the plate's
 * rolling resistance slows the x spin but leaves the z spin; under locked
 * the grain on the plate has no spin at all after one step, and the one in
 * mid-cell keeps its spin. */
static void check_spin(const char *mode) {
  gp_params p;
  ts_params(&p, 5, 10, 60);
  snprintf(p.wall_spin, sizeof p.wall_spin, "%s", mode);
  double x[2][3] = {{20, 5, 0.499}, {40, 5, 2.5}}, d[2] = {1, 1};
  double v[2][3] = {{0, 0, 0}, {0, 0, 0}};
  gp_sim *s = ts_make(&p, 2, (const double (*)[3])x, d, (const double (*)[3])v, 0);
  for (int k = 0; k < 2; k++) {
    s->w[k][0] = 0.3;
    s->w[k][2] = 0.5;
  }
  gp_error e;
  CHECK_OK(gp_sim_step(s, 5, &e), &e);
  if (strcmp(mode, "locked") == 0) {
    CHECK(s->w[0][0] == 0 && s->w[0][1] == 0 && s->w[0][2] == 0);
  } else {
    CHECK(fabs(s->w[0][2] - 0.5) < 1e-9); /* the spin about the plate's normal is free */
  }
  CHECK(fabs(s->w[1][0] - 0.3) < 1e-12 && fabs(s->w[1][2] - 0.5) < 1e-12);
  gp_sim_destroy(s);
}

int main(void) {
  check_choices();
  check_warn();
  check_spin("free");
  check_spin("locked");
  TEST_END();
}
