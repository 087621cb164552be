/* test_cg_contact.c: the contact part of the coarse-grained stress, on
 * hand-built static contacts.  Checks: a compressed pair gives positive
 * stress (compression positive) whose x-integral is f (x) r / (W D); the
 * kernel integrated along the branch matches the closed form; a branch
 * perpendicular to x uses the kernel at the contact point; a grain resting
 * on the bottom plate; a gap-filling column under gravity carries its
 * weight, sigma_zz = rho g D / 2, which is exactly what K_z subtracts. */
#include <gsl/gsl_math.h>
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "grainpress/alloc.h"
#include "grainpress/observe.h"

static double amp(void) { return 1.0 / (sqrt(2.0 * M_PI) * erf(3.0 / M_SQRT2)); }
static double Kc(double u) { /* cumulative of the cut kernel, w = 1 */
  if (u <= -3.0) return 0.0;
  if (u >= 3.0) return 1.0;
  return 0.5 + 0.5 * erf(u / M_SQRT2) / erf(3.0 / M_SQRT2);
}

static double integral(const gp_profile *pr, gp_field f) {
  double s = 0.0;
  for (size_t k = 0; k < pr->nbins; k++) s += pr->dx * gp_profile_at(pr, k, f);
  return s;
}

static void pair(void) {
  /* grain 0 (P) at x = 10.9, grain 1 (I) at x = 10, radii 0.5: overlap 0.1;
   * repulsive force k delta on P along +x, branch x_P - x_I = (0.9, 0, 0). */
  double x[2][3] = {{10.9, 1.0, 1.0}, {10.0, 1.0, 1.0}};
  double v[2][3] = {{0}};
  double r[2] = {0.5, 0.5}, m[2] = {1, 1};
  gp_contact c;
  memset(&c, 0, sizeof c);
  c.i = 0; c.j = 1; c.kind = GP_CONTACT_PAIR; c.overlap = 0.1;
  c.f[0] = 1e4; c.branch[0] = 0.9;
  c.c[0] = 10.45; c.c[1] = 1.0; c.c[2] = 1.0;
  const double W = 2.0, D = 2.0;
  gp_cg_input in = {.n = 2, .x = (const double (*)[3])x, .v = (const double (*)[3])v, .r = r,
                    .m = m, .contacts = &c, .ncontacts = 1, .W = W, .D = D, .x0 = 0.0,
                    .length = 20.0, .width = 1.0, .dx = 0.5, .g = 0.0};
  gp_profile pr = {0, 0, NULL};
  gp_error err;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  /* compression positive, and the integral is f r / (W D) */
  CHECK(gp_profile_at(&pr, 20, GP_F_SXX) > 0.0);
  CHECK_REL(integral(&pr, GP_F_SXX), 1e4 * 0.9 / (W * D), 1e-4);
  CHECK_NEAR(integral(&pr, GP_F_SZZ), 0.0, 1e-12);
  /* closed form at bin 21 (x = 10.75): (Phi(x - 10) - Phi(x - 10.9)) / 0.9 */
  double xk = 10.75;
  CHECK_REL(gp_profile_at(&pr, 21, GP_F_SXX),
            1e4 * 0.9 / (W * D) * (Kc(xk - 10.0) - Kc(xk - 10.9)) / 0.9, 1e-12);
  /* alpha = 1 for a pure sxx state, K_y = 0, mu undefined */
  CHECK_NEAR(gp_profile_at(&pr, 21, GP_F_ALPHA), 1.0, 1e-12);
  CHECK_NEAR(gp_profile_at(&pr, 21, GP_F_KY), 0.0, 1e-12);
  CHECK(isnan(gp_profile_at(&pr, 21, GP_F_MU)));
  /* Z: one pair contact, each grain has 1 contact */
  CHECK_NEAR(gp_profile_at(&pr, 21, GP_F_Z), 1.0, 1e-12);
  /* far from everything: no stress, derived fields undefined */
  CHECK_NEAR(gp_profile_at(&pr, 39, GP_F_SXX), 0.0, 0.0);
  CHECK(isnan(gp_profile_at(&pr, 39, GP_F_KY)));
  CHECK(isnan(gp_profile_at(&pr, 39, GP_F_ALPHA)));

  /* a diagonal pair in the x-z plane: every component integrates to f_a r_b */
  double bx = 0.6, bz = 0.6, len = sqrt(bx * bx + bz * bz);
  x[0][0] = 10.0 + bx; x[0][2] = 1.0 + bz;
  c.branch[0] = bx; c.branch[2] = bz;
  c.f[0] = 500.0 * bx / len; c.f[2] = 500.0 * bz / len;
  c.f[1] = 30.0; /* a tangential bit, off the branch: only the symmetric part is kept */
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  CHECK_REL(integral(&pr, GP_F_SXX), c.f[0] * bx / (W * D), 1e-4);
  CHECK_REL(integral(&pr, GP_F_SZZ), c.f[2] * bz / (W * D), 1e-4);
  CHECK_REL(integral(&pr, GP_F_SXZ), 0.5 * (c.f[0] * bz + c.f[2] * bx) / (W * D), 1e-4);
  CHECK_REL(integral(&pr, GP_F_SXY), 0.5 * c.f[1] * bx / (W * D), 1e-4);
  CHECK_REL(integral(&pr, GP_F_SYZ), 0.5 * c.f[1] * bz / (W * D), 1e-4);
  CHECK_NEAR(integral(&pr, GP_F_SYY), 0.0, 1e-12);

  /* perpendicular to x (along z): the kernel at the contact point */
  memset(c.f, 0, sizeof c.f);
  memset(c.branch, 0, sizeof c.branch);
  x[0][0] = 10.0; x[0][2] = 1.9;
  c.branch[2] = 0.9; c.f[2] = 2e3; c.c[0] = 10.0;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  CHECK_REL(gp_profile_at(&pr, 20, GP_F_SZZ), 2e3 * 0.9 / (W * D) * amp() * exp(-0.5 * 0.0625),
            1e-12);
  CHECK_REL(integral(&pr, GP_F_SZZ), 2e3 * 0.9 / (W * D), 1e-3);
  gp_profile_free(&pr);
}

static void resting(void) {
  /* one grain of d = 1 resting on the bottom plate under g = 1: overlap
   * delta = m g / k, force m g up, branch x_i - c = (0, 0, 0.5 - delta/2..)
   * with c at the plate; the z-integrated stress is m g (z_i - 0). */
  double k = 1e5, delta = 1.0 / k, z = 0.5 - delta;
  double x[1][3] = {{8.0, 0.5, z}}, v[1][3] = {{0}};
  double r[1] = {0.5}, m[1] = {1.0};
  gp_contact c;
  memset(&c, 0, sizeof c);
  c.i = 0; c.kind = GP_CONTACT_BOTTOM; c.overlap = delta;
  c.f[2] = k * delta;
  c.c[0] = 8.0; c.c[1] = 0.5; c.c[2] = 0.0;
  c.branch[2] = z - 0.0;
  const double W = 1.0, D = 1.0;
  gp_cg_input in = {.n = 1, .x = (const double (*)[3])x, .v = (const double (*)[3])v, .r = r,
                    .m = m, .contacts = &c, .ncontacts = 1, .W = W, .D = D, .x0 = 0.0,
                    .length = 16.0, .width = 1.0, .dx = 0.5, .g = 1.0};
  gp_profile pr = {0, 0, NULL};
  gp_error err;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  CHECK_REL(integral(&pr, GP_F_SZZ), 1.0 * z / (W * D), 1e-3);
  CHECK(gp_profile_at(&pr, 16, GP_F_SZZ) > 0.0);
  CHECK_NEAR(gp_profile_at(&pr, 16, GP_F_ALPHA), 0.0, 1e-12); /* major stress along z */
  CHECK_NEAR(gp_profile_at(&pr, 16, GP_F_Z), 0.0, 0.0);      /* walls are not in Z */
  gp_profile_free(&pr);
}

static void column(void) {
  /* a simple-cubic slab of unit grains, nz = D layers, filling the gap from
   * plate to plate, static under g = 1: per column the bottom plate pushes
   * nz, the pair between layers l and l+1 carries nz - 1 - l, the top plate
   * touches with zero force.  Then sigma_zz (the gap average) = rho g D / 2. */
  const int nx = 30, ny = 3, nz = 4;
  const double W = ny, D = nz;
  size_t n = (size_t)nx * ny * nz, nc = (size_t)nx * ny * (nz + 1);
  double (*x)[3] = gp_calloc(n, sizeof *x, "x");
  double (*v)[3] = gp_calloc(n, sizeof *v, "v");
  double *r = gp_calloc(n, sizeof *r, "r"), *m = gp_calloc(n, sizeof *m, "m");
  gp_contact *c = gp_calloc(nc, sizeof *c, "contacts");
  size_t i = 0, q = 0;
  for (int a = 0; a < nx; a++)
    for (int b = 0; b < ny; b++) {
      size_t base = i;
      for (int l = 0; l < nz; l++, i++) {
        x[i][0] = a + 0.5; x[i][1] = b + 0.5; x[i][2] = l + 0.5;
        r[i] = 0.5; m[i] = 1.0;
      }
      c[q].i = (uint32_t)base; c[q].kind = GP_CONTACT_BOTTOM;
      c[q].f[2] = nz; c[q].branch[2] = 0.5; c[q].c[0] = a + 0.5; q++;
      for (int l = 0; l + 1 < nz; l++) {
        /* P = the lower index = the lower grain; force on it from the one above is down */
        c[q].i = (uint32_t)(base + l); c[q].j = (uint32_t)(base + l + 1);
        c[q].kind = GP_CONTACT_PAIR;
        c[q].branch[2] = -1.0; c[q].f[2] = -(double)(nz - 1 - l);
        c[q].c[0] = a + 0.5; c[q].c[2] = l + 1.0; q++;
      }
      c[q].i = (uint32_t)(base + nz - 1); c[q].kind = GP_CONTACT_TOP;
      c[q].f[2] = 0.0; c[q].branch[2] = -0.5; c[q].c[0] = a + 0.5; c[q].c[2] = D; q++;
    }
  gp_cg_input in = {.n = n, .x = (const double (*)[3])x, .v = (const double (*)[3])v, .r = r,
                    .m = m, .contacts = c, .ncontacts = q, .W = W, .D = D, .x0 = -5.0,
                    .length = nx + 10.0, .width = 1.0, .dx = 0.5, .g = 1.0};
  gp_profile pr = {0, 0, NULL};
  gp_error err;
  CHECK_OK(gp_cg_compute_arrays(&in, &pr, &err), &err);
  int checked = 0;
  for (size_t k = 0; k < pr.nbins; k++) {
    double xk = (k + 0.5) * pr.dx - 5.0; /* lab frame */
    if (xk < 4.0 || xk > nx - 4.0) continue;
    double rho = gp_profile_at(&pr, k, GP_F_RHO);
    CHECK_REL(rho, 6.0 / M_PI * gp_profile_at(&pr, k, GP_F_NU), 1e-12);
    CHECK_REL(gp_profile_at(&pr, k, GP_F_SZZ), 0.5 * rho * 1.0 * D, 2e-3);
    CHECK_REL(gp_profile_at(&pr, k, GP_F_SZZ), 0.5 * D, 2e-3); /* rho = 1 */
    /* inner pairs count twice in Z, plate contacts not: (2 (nz-1)) / nz */
    CHECK_REL(gp_profile_at(&pr, k, GP_F_Z), 2.0 * (nz - 1) / nz, 1e-12);
    checked++;
  }
  CHECK(checked > 40);
  /* whole-cell virial: int sigma_zz dx W D = sum_i m_i g z_i */
  double vir = 0.0;
  for (size_t j = 0; j < n; j++) vir += m[j] * x[j][2];
  CHECK_REL(integral(&pr, GP_F_SZZ) * W * D, vir, 1e-3);
  /* a contact naming a grain that does not exist is refused */
  c[0].i = (uint32_t)n;
  CHECK(gp_cg_compute_arrays(&in, &pr, &err) == GP_ERR_INVALID);
  gp_profile_free(&pr);
  gp_free(x); gp_free(v); gp_free(r); gp_free(m); gp_free(c);
}

static void alpha(void) {
  double d1[6] = {3.0, 1.0, 2.0, 0, 0, 0};
  CHECK_NEAR(gp_alpha_of(d1), 1.0, 1e-14);
  double d2[6] = {1.0, 0.5, 2.0, 0, 0, 0};
  CHECK_NEAR(gp_alpha_of(d2), 0.0, 1e-14);
  /* rotate diag(3, 1, 1) by beta about y: the major axis is (cos b, 0, sin b) */
  double b = 0.3, cb = cos(b), sb = sin(b);
  double rot[6] = {3 * cb * cb + sb * sb, 1.0, 3 * sb * sb + cb * cb, 0.0, 2 * cb * sb, 0.0};
  CHECK_NEAR(gp_alpha_of(rot), cb, 1e-12);
  double bad[6] = {NAN, 0, 0, 0, 0, 0};
  CHECK(isnan(gp_alpha_of(bad)));
}

int main(void) {
  pair();
  resting();
  column();
  alpha();
  TEST_END();
}
