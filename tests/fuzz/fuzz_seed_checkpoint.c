/* fuzz_seed_checkpoint.c: writes the checkpoint fuzzer's seed (a small run,
 * a few hundred steps in, with contacts and samples) to argv[1]. */
#include <stdio.h>

#include "grainpress/checkpoint.h"

int main(int argc, char **argv) {
  gp_params p;
  gp_error e = {GP_OK, ""};
  gp_run *r = NULL;
  int done = 0;
  if (argc != 2) return 2;
  gp_params_defaults(&p);
  p.D = 2;
  p.W = 3;
  p.phi0 = 0.4;
  p.X = 4;
  p.t_settle = 1;
  p.I = 1;
  p.sample_ds = 0.25;
  p.s_max = 1;
  if (gp_params_resolve(&p, &e) != GP_OK || gp_run_create(&p, 1, &r, &e) != GP_OK ||
      gp_run_advance(r, 3000, NULL, NULL, &done, &e) != GP_OK ||
      gp_checkpoint_save(r, argv[1], NULL, &e) != GP_OK) {
    fprintf(stderr, "%s\n", e.msg);
    return 1;
  }
  gp_run_destroy(r);
  return 0;
}
