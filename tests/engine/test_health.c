/* Health checks stop a run with a message naming the grain, where and when:
 * a non-finite velocity, an overlap above overlap_max, a grain out of the cell. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gp_test.h"
#include "testsim.h"

static gp_sim *pair(double gap) {
  gp_params p;
  ts_params(&p, 5, 10, 60);
  double x[2][3] = {{30, 5, 2.5}, {30 + gap, 5, 2.5}}, d[2] = {1, 1};
  return ts_make(&p, 2, (const double (*)[3])x, d, NULL, 0);
}

int main(void) {
  gp_error e;
  gp_sim *s = pair(2);
  s->v[1][0] = NAN;
  CHECK(gp_sim_step(s, 10, &e) == GP_ERR_UNSTABLE);
  CHECK(strstr(e.msg, "grain 1") && strstr(e.msg, "non-finite") && strstr(e.msg, "t = "));
  gp_sim_destroy(s);

  s = pair(0.9); /* 10% overlap > overlap_max = 5% */
  CHECK(gp_sim_step(s, 1, &e) == GP_ERR_UNSTABLE);
  CHECK(strstr(e.msg, "grains 0 and 1") && strstr(e.msg, "overlap"));
  gp_sim_destroy(s);

  s = pair(2);
  s->x[0][2] = 6; /* above the top plate */
  CHECK(gp_sim_step(s, 1, &e) == GP_ERR_UNSTABLE);
  CHECK(strstr(e.msg, "grain 0") && strstr(e.msg, "top plate"));
  gp_sim_destroy(s);

  /* a call of several steps names the position of the failing step, not
   * the next one's (an explicit step drifts the next step in its force
   * pass): one drift at 100 from z = 6 puts the grain at 6 + 100 dt */
  s = pair(2);
  s->x[0][2] = 6;
  s->v[0][2] = 100;
  const double dz = 100 * s->dt;
  CHECK(gp_sim_step(s, 10, &e) == GP_ERR_UNSTABLE);
  const char *at = strstr(e.msg, "at (");
  double px, py, pz;
  CHECK(at && sscanf(at, "at (%lf, %lf, %lf)", &px, &py, &pz) == 3);
  CHECK(fabs(pz - (6 + dz)) < 0.01 * dz);
  CHECK(strstr(e.msg, "(step 1,"));
  gp_sim_destroy(s);

  s = pair(2);
  CHECK_OK(gp_sim_step(s, 100, &e), &e); /* a healthy pair runs */
  gp_sim_destroy(s);
  TEST_END();
}
