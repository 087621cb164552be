/* The fill reaches the requested initial packing: for phi0 from
 * 0.1 to the densest the lattice allows, fill, settle under the gravity ramp
 * (a short one, t_settle = 3) and measure nu over 5D <= x <= 10D with the
 * coarse graining at t = 0 (docs/physics.md "Observables").  The fill aims at
 * nu = phi0 nu_ref, so nu / nu_ref must come within 0.02 of phi0.  The
 * paper's phi0 = 0.66 at D = 1 is reached with a monolayer reference
 * nu_ref = 0.43 (docs/physics.md "Fill").  phi0 = 0.6 at D = 3 needs a
 * lattice finer than the largest diameter: the grains start shrunk and grow
 * during the settling.  A request above what the fill can reach is refused
 * with a message naming the maximum. */
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "grainpress/observe.h"
#include "grainpress/sim.h"

static double settled_phi0(double D, double W, double phi0, double nu_ref, double t_settle) {
  gp_params p;
  gp_params_defaults(&p);
  p.D = D;
  p.W = W;
  p.phi0 = phi0;
  p.nu_ref = nu_ref;
  p.t_settle = t_settle;
  p.s_max = 1;
  gp_error e;
  gp_sim *s = NULL;
  if (gp_sim_create(&p, &s, &e) != GP_OK) {
    fprintf(stderr, "phi0 = %g D = %g: %s\n", phi0, D, e.msg);
    return NAN;
  }
  gp_sim_record_contacts(s, 1);
  if (gp_sim_step(s, gp_sim_settle_steps(s) - gp_sim_step_count(s), &e) != GP_OK) {
    fprintf(stderr, "settle: %s\n", e.msg);
    gp_sim_destroy(s);
    return NAN;
  }
  gp_profile pr = {0};
  double sum = 0;
  int k = 0;
  if (gp_cg_compute(s, &pr, &e) == GP_OK) {
    for (size_t b = 0; b < pr.nbins; b++) {
      double x = (b + 0.5) * pr.dx;
      if (x >= 5 * D && x <= 10 * D) {
        sum += gp_profile_at(&pr, b, GP_F_NU);
        k++;
      }
    }
  }
  gp_profile_free(&pr);
  gp_sim_destroy(s);
  double got = k ? sum / k / nu_ref : NAN;
  fprintf(stderr, "D = %g W = %g phi0 = %g nu_ref = %g: settled nu / nu_ref = %.4f\n", D, W,
          phi0, nu_ref, got);
  return got;
}

int main(void) {
  const double req[] = {0.1, 0.45, 0.6}; /* 0.6: a lattice of spacing < 1, grown */
  for (size_t i = 0; i < sizeof req / sizeof req[0]; i++)
    CHECK_NEAR(settled_phi0(3, 6, req[i], 0.57, 3), req[i], 0.02);
  CHECK_NEAR(settled_phi0(1, 20, 0.66, 0.43, 3), 0.66, 0.02);

  gp_params p;
  gp_params_defaults(&p);
  p.D = 1; /* one layer of the smallest lattice holds nu <= 0.48 */
  p.W = 20;
  p.phi0 = 0.69;
  p.nu_ref = 0.74;
  gp_error e;
  CHECK(gp_params_resolve(&p, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "phi0 = 0.69") && strstr(e.msg, "at most phi0 ="));
  fprintf(stderr, "refused: %s\n", e.msg);

  /* a tiny phi0 derives a travel far beyond s_max's range (fuzz_jobfile:
   * the lattice site count overflowed); refused with the derived field
   * named, and p untouched */
  gp_params_defaults(&p);
  p.phi0 = 1e-30;
  gp_params before = p;
  CHECK(gp_params_resolve(&p, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "s_max = ") && strstr(e.msg, "derived") && strstr(e.msg, "<= 100000"));
  CHECK(memcmp(&p, &before, sizeof p) == 0);
  fprintf(stderr, "refused: %s\n", e.msg);
  /* an explicit s_max in range can still derive an X beyond its own */
  gp_params_defaults(&p);
  p.phi0 = 0.7;
  p.s_max = 9e4;
  CHECK(gp_params_resolve(&p, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "X = ") && strstr(e.msg, "derived"));
  fprintf(stderr, "refused: %s\n", e.msg);
  /* a vanishing k_n derives dt = 0 (the bound rounds to 0) */
  gp_params_defaults(&p);
  p.k_n = 1e-300;
  CHECK(gp_params_resolve(&p, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "dt = 0, derived") != NULL);
  fprintf(stderr, "refused: %s\n", e.msg);
  /* a tiny I or dt asks for more steps than an int64 run counter holds
   * (before: llround overflowed and the sample interval was called short) */
  const double tiny[][2] = {{1e-300, 0}, {1e-12, 0}, {0.01, 1e-300}};
  for (size_t k = 0; k < sizeof tiny / sizeof tiny[0]; k++) {
    gp_params_defaults(&p);
    p.I = tiny[k][0];
    p.dt = tiny[k][1];
    CHECK(gp_params_resolve(&p, &e) == GP_ERR_INVALID);
    CHECK(strstr(e.msg, "steps") && strstr(e.msg, "at most 1e+15"));
    fprintf(stderr, "refused: %s\n", e.msg);
  }
  gp_params_defaults(&p);
  p.I = 1e-6; /* slow but countable: 9e11 steps */
  CHECK_OK(gp_params_resolve(&p, &e), &e);
  TEST_END();
}
