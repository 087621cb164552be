/* test_cg_lattice.c: the coarse-graining kernel on grain arrays, no
 * contacts: a uniform simple-cubic lattice gives its known solid fraction
 * pi/6 away from the ends, the density integrates to the total mass over
 * W D (mass conservation of the cut, renormalised kernel), and the kinetic
 * stress is the momentum flux about the local mean velocity. */
#include <gsl/gsl_math.h>
#include <math.h>
#include <stdlib.h>

#include "gp_test.h"
#include "grainpress/alloc.h"
#include "grainpress/observe.h"

/* A small deterministic generator (no dependence on libc rand). */
static double uni(unsigned long long *s) {
  *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(*s >> 11) / 9007199254740992.0;
}

static void lattice(void) {
  /* spacing 1, d = 1, x in (0, 40), y in (0, 4), z in (0, 3): nu = pi/6 */
  const int nx = 40, ny = 4, nz = 3;
  size_t n = (size_t)nx * ny * nz, i = 0;
  double (*x)[3] = gp_calloc(n, sizeof *x, "x");
  double (*v)[3] = gp_calloc(n, sizeof *v, "v");
  double *r = gp_calloc(n, sizeof *r, "r"), *m = gp_calloc(n, sizeof *m, "m");
  for (int a = 0; a < nx; a++)
    for (int b = 0; b < ny; b++)
      for (int c = 0; c < nz; c++, i++) {
        x[i][0] = 100.0 + a + 0.5; /* lab frame, piston at 100 */
        x[i][1] = b + 0.5;
        x[i][2] = c + 0.5;
        r[i] = 0.5;
        m[i] = 1.0;
        v[i][0] = 0.3; /* a uniform drift: no kinetic stress */
        v[i][2] = -0.1;
      }
  gp_cg_input in = {.n = n, .x = (const double (*)[3])x, .v = (const double (*)[3])v,
                    .r = r, .m = m, .W = ny, .D = nz, .x0 = 100.0, .length = nx,
                    .width = 1.0, .dx = 0.5, .g = 1.0};
  gp_profile pr = {0, 0, NULL};
  gp_error err;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  CHECK(pr.nbins == 80);
  int interior = 0;
  for (size_t k = 0; k < pr.nbins; k++) {
    double xk = (k + 0.5) * pr.dx;
    if (xk < 3.5 || xk > nx - 3.5) continue;
    interior++;
    CHECK_REL(gp_profile_at(&pr, k, GP_F_NU), M_PI / 6.0, 2e-3);
    CHECK_REL(gp_profile_at(&pr, k, GP_F_RHO), 1.0, 2e-3);
    CHECK_NEAR(gp_profile_at(&pr, k, GP_F_VX), 0.3, 1e-12);
    CHECK_NEAR(gp_profile_at(&pr, k, GP_F_VZ), -0.1, 1e-12);
    CHECK_NEAR(gp_profile_at(&pr, k, GP_F_SXX), 0.0, 1e-12);
    CHECK_NEAR(gp_profile_at(&pr, k, GP_F_SXZ), 0.0, 1e-12);
    CHECK_NEAR(gp_profile_at(&pr, k, GP_F_Z), 0.0, 0.0);
    CHECK_NEAR(gp_profile_at(&pr, k, GP_F_SYY), 0.0, 1e-12);
  }
  CHECK(interior > 60);
  /* the kernel is cut by the piston: nu there is about half */
  CHECK(gp_profile_at(&pr, 0, GP_F_NU) < 0.7 * M_PI / 6.0);
  /* profile mean over the plug-like interior */
  CHECK_REL(gp_profile_mean(&pr, GP_F_NU, 5.0, 30.0), M_PI / 6.0, 2e-3);
  gp_profile_free(&pr);
  gp_profile_free(&pr); /* twice is harmless */
  gp_free(x); gp_free(v); gp_free(r); gp_free(m);
}

static void mass(void) {
  /* random polydisperse grains away from the ends: sum dx rho = M / (W D) */
  const size_t n = 500;
  const double W = 5.0, D = 4.0, len = 30.0, x0 = -7.0;
  double (*x)[3] = gp_calloc(n, sizeof *x, "x");
  double (*v)[3] = gp_calloc(n, sizeof *v, "v");
  double *r = gp_calloc(n, sizeof *r, "r"), *m = gp_calloc(n, sizeof *m, "m");
  unsigned long long seed = 12345;
  double M = 0.0, Vs = 0.0;
  for (size_t i = 0; i < n; i++) {
    x[i][0] = x0 + 3.0 + (len - 6.0) * uni(&seed);
    x[i][1] = W * uni(&seed);
    x[i][2] = D * uni(&seed);
    double d = 0.5 + 0.5 * uni(&seed);
    r[i] = d / 2;
    m[i] = d * d * d;
    M += m[i];
    Vs += M_PI * d * d * d / 6.0;
    for (int a = 0; a < 3; a++) v[i][a] = uni(&seed) - 0.5;
  }
  gp_cg_input in = {.n = n, .x = (const double (*)[3])x, .v = (const double (*)[3])v,
                    .r = r, .m = m, .W = W, .D = D, .x0 = x0, .length = len,
                    .width = 1.0, .dx = 0.5, .g = 1.0};
  gp_profile pr = {0, 0, NULL};
  gp_error err;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  double im = 0.0, inu = 0.0, ipx = 0.0, px = 0.0;
  for (size_t k = 0; k < pr.nbins; k++) {
    im += pr.dx * gp_profile_at(&pr, k, GP_F_RHO);
    inu += pr.dx * gp_profile_at(&pr, k, GP_F_NU);
    ipx += pr.dx * gp_profile_at(&pr, k, GP_F_RHO) * gp_profile_at(&pr, k, GP_F_VX);
  }
  for (size_t i = 0; i < n; i++) px += m[i] * v[i][0];
  CHECK_REL(im, M / (W * D), 1e-4);
  CHECK_REL(inu, Vs / (W * D), 1e-4);
  CHECK_NEAR(ipx, px / (W * D), 1e-4 * M / (W * D));
  /* a finer grid changes nothing but the sampling */
  in.dx = 0.1;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  CHECK(pr.nbins == 300);
  im = 0.0;
  for (size_t k = 0; k < pr.nbins; k++) im += pr.dx * gp_profile_at(&pr, k, GP_F_RHO);
  CHECK_REL(im, M / (W * D), 1e-6);
  gp_profile_free(&pr);
  gp_free(x); gp_free(v); gp_free(r); gp_free(m);
}

static void kinetic(void) {
  /* two grains at one x, velocities +u and -u along x: mean velocity 0,
   * sigma_xx = 2 m u^2 K(x - x0) / (W D) (compression positive) */
  double x[2][3] = {{10.0, 0.5, 0.5}, {10.0, 1.5, 0.5}};
  double v[2][3] = {{2.0, 0.0, 0.0}, {-2.0, 0.0, 0.0}};
  double r[2] = {0.5, 0.5}, m[2] = {1.0, 1.0};
  gp_cg_input in = {.n = 2, .x = (const double (*)[3])x, .v = (const double (*)[3])v,
                    .r = r, .m = m, .W = 2.0, .D = 1.0, .x0 = 0.0, .length = 20.0,
                    .width = 1.0, .dx = 0.5, .g = 1.0};
  gp_profile pr = {0, 0, NULL};
  gp_error err;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  double amp = 1.0 / (sqrt(2.0 * M_PI) * erf(3.0 / M_SQRT2));
  size_t k = 20; /* centre 10.25 */
  double K = amp * exp(-0.5 * 0.25 * 0.25);
  CHECK_REL(gp_profile_at(&pr, k, GP_F_SXX), 2.0 * 4.0 * K / 2.0, 1e-12);
  CHECK_NEAR(gp_profile_at(&pr, k, GP_F_VX), 0.0, 1e-14);
  CHECK_NEAR(gp_profile_at(&pr, k, GP_F_SYY), 0.0, 1e-14);
  CHECK_REL(gp_profile_at(&pr, k, GP_F_RHO), 2.0 * K / 2.0, 1e-12);
  /* outside the cut at 3 w nothing */
  CHECK_NEAR(gp_profile_at(&pr, 26, GP_F_RHO), 0.0, 0.0); /* centre 13.25 */
  /* invalid input is refused with a message naming the value */
  in.length = -1.0;
  CHECK(gp_cg_compute_arrays(&in, &pr, &err) == GP_ERR_INVALID);
  CHECK(err.msg[0] != '\0');
  gp_profile_free(&pr);
}

int main(void) {
  lattice();
  mass();
  kinetic();
  TEST_END();
}
