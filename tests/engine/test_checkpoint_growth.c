/* Bitwise resume in the growth phase of a dense fill (docs/physics.md
 * "Fill"): the contacts see min(r, cap(step)), a pure function of the step,
 * so a checkpoint taken while the grains grow must resume exactly.  A run of
 * 2N steps against N steps, save, load, N more, with N inside the growth
 * phase and the 2N steps past it.  A settling too short to grow the grains
 * at a safe rate is refused. */
#include <stdlib.h>
#include <string.h>

#include "test_checkpoint_util.h"

int main(void) {
  gp_params p;
  ck_small_params(&p);
  p.phi0 = 0.6; /* denser than the spacing-1 lattice holds: a < 1, grains grow */
  gp_error err = {0};
  p.t_settle = 0.1; /* far too short to grow the grains slowly: refused */
  gp_params q = p;
  CHECK(gp_params_resolve(&q, &err) == GP_ERR_INVALID);
  CHECK(strstr(err.msg, "t_settle = 0.1") && strstr(err.msg, "use t_settle >="));
  p.t_settle = 2;
  gp_run *ref = NULL, *half = NULL, *back = NULL;
  int done = 0;
  CHECK_OK(gp_run_create(&p, 1, &ref, &err), &err);
  CHECK_OK(gp_run_create(&p, 1, &half, &err), &err);
  if (!ref || !half) TEST_END();
  int64_t grow = ref->sim->grow_steps;
  CHECK(ref->sim->fill_a < 1.0);
  CHECK(grow > 20);
  int64_t n = grow / 2;
  CHECK_OK(gp_run_advance(ref, 2 * grow, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_run_advance(half, n, NULL, NULL, &done, &err), &err);
  const char *path = "ckpt_growth.h5";
  CHECK_OK(gp_checkpoint_save(half, path, NULL, &err), &err);
  CHECK_OK(gp_checkpoint_load(path, 1, &back, NULL, &err), &err);
  if (back) {
    CHECK_OK(gp_run_advance(back, 2 * grow - n, NULL, NULL, &done, &err), &err);
    CHECK(back->sim->step == ref->sim->step);
    CHECK(ck_runs_equal(ref, back));
  }
  gp_run_destroy(ref);
  gp_run_destroy(half);
  gp_run_destroy(back);
  remove(path);
  remove("ckpt_growth.h5.prev");
  remove("ckpt_growth.xmf");
  TEST_END();
}
