/* observe/cg.c: one-dimensional coarse graining along x (docs/physics.md "Coarse graining";
 * Goldhirsch 2010, Granular Matter 12:239; Weinhart et al. 2012, 2013).
 *
 * Fields on bins centred at x_k = (k + 1/2) dx from the piston face, each a
 * sum over grains (and contacts) weighted by a Gaussian kernel of standard
 * deviation w cut at 3 w and renormalised over the cut support, divided by
 * the cross-section W D:
 *   nu(x)    = sum_i V_i K(x - x_i) / (W D)
 *   rho(x)   = sum_i m_i K(x - x_i) / (W D),  V(x) = sum_i m_i v_i K / (W D rho)
 *   sigma_ab = sum_i m_i v_ia v_ib K / (W D) - rho V_a V_b                (kinetic)
 *            + sum_c F_a r_b (1/|dx_c|) int_branch K / (W D)             (contact)
 *   Z(x)     = sum_i z_i K(x - x_i) / sum_i K(x - x_i)
 * with F the force on grain P (the lower id, or the grain of a wall
 * contact) and r the branch from I (or the contact point) to P, so that a
 * compressed contact (F parallel to r) gives a positive stress: compression
 * positive.  This file knows nothing of samples or fronts (front.c,
 * observer.c) and is a pure function of its input arrays. */
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_math.h>
#include <math.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "grainpress/observe.h"

/* Threshold under which a branch counts as perpendicular to x (in units of w). */
#define GP_CG_PERP 1e-6

static const char *const gp_field_names[GP_NFIELDS] = {
    "nu", "rho", "vx", "vy", "vz", "sxx", "syy", "szz", "sxy", "sxz", "syz",
    "Z",  "Ky",  "Kz", "mu", "alpha"};

const char *gp_field_name(gp_field f) {
  if ((int)f < 0 || f >= GP_NFIELDS) return "?";
  return gp_field_names[f];
}

void gp_profile_init(gp_profile *pr, size_t nbins, double dx) {
  pr->nbins = nbins;
  pr->dx = dx;
  pr->v = nbins ? gp_calloc(nbins * GP_NFIELDS, sizeof(double), "profile") : NULL;
}

void gp_profile_free(gp_profile *pr) {
  if (!pr) return;
  gp_free(pr->v);
  pr->v = NULL;
  pr->nbins = 0;
}

/* The cut, renormalised Gaussian: value and cumulative. */
typedef struct gp_kernel {
  double w, cut, amp; /* amp = 1 / (sqrt(2 pi) w erf(3/sqrt 2)) */
  double inv_s2w;     /* 1 / (sqrt(2) w) */
  double half_inv_erfc; /* 1 / (2 erf(3/sqrt 2)) */
} gp_kernel;

static void gp_kernel_init(gp_kernel *k, double w) {
  double e = erf(3.0 / M_SQRT2);
  k->w = w;
  k->cut = 3.0 * w;
  k->amp = 1.0 / (sqrt(2.0 * M_PI) * w * e);
  k->inv_s2w = 1.0 / (M_SQRT2 * w);
  k->half_inv_erfc = 0.5 / e;
}

static inline double gp_kernel_value(const gp_kernel *k, double u) {
  if (u < -k->cut || u > k->cut) return 0.0;
  double z = u / k->w;
  return k->amp * exp(-0.5 * z * z);
}

/* int_{-inf}^{u} K: 0 below the cut, 1 above. */
static inline double gp_kernel_cumulative(const gp_kernel *k, double u) {
  if (u <= -k->cut) return 0.0;
  if (u >= k->cut) return 1.0;
  return 0.5 + erf(u * k->inv_s2w) * k->half_inv_erfc;
}

/* Bins whose centre lies within [lo, hi] (piston frame), clipped to [0, nb). */
static int gp_bin_range(double lo, double hi, double dx, size_t nb, size_t *k0, size_t *k1) {
  double a = ceil(lo / dx - 0.5), b = floor(hi / dx - 0.5);
  if (b < 0.0 || a > (double)nb - 1.0 || a > b) return 0;
  *k0 = a < 0.0 ? 0 : (size_t)a;
  *k1 = b > (double)nb - 1.0 ? nb - 1 : (size_t)b;
  return 1;
}

/* Major principal direction with a reusable workspace (NaN on failure). */
static double gp_alpha_ws(const double s6[6], gsl_eigen_symmv_workspace *ws) {
  for (int i = 0; i < 6; i++)
    if (!isfinite(s6[i])) return NAN;
  if (!ws) return NAN;
  /* s6 = (xx, yy, zz, xy, xz, yz) */
  double a[9] = {s6[0], s6[3], s6[4], s6[3], s6[1], s6[5], s6[4], s6[5], s6[2]};
  double ev[3], evec[9];
  gsl_matrix_view A = gsl_matrix_view_array(a, 3, 3);
  gsl_vector_view eval = gsl_vector_view_array(ev, 3);
  gsl_matrix_view V = gsl_matrix_view_array(evec, 3, 3);
  if (gsl_eigen_symmv(&A.matrix, &eval.vector, &V.matrix, ws) != GSL_SUCCESS) return NAN;
  /* Compression positive: the major principal stress is the largest eigenvalue. */
  if (gsl_eigen_symmv_sort(&eval.vector, &V.matrix, GSL_EIGEN_SORT_VAL_DESC) != GSL_SUCCESS)
    return NAN;
  return fabs(gsl_matrix_get(&V.matrix, 0, 0));
}

double gp_alpha_of(const double s6[6]) {
  gp_gsl_quiet();
  gsl_eigen_symmv_workspace *ws = gsl_eigen_symmv_alloc(3);
  double a = gp_alpha_ws(s6, ws);
  if (ws) gsl_eigen_symmv_free(ws);
  return a;
}

/* Per-bin derived fields (docs/physics.md "Observables"):
 * K_y = s_yy / s_xx, K_z = (s_zz - rho g D / 2) / s_xx (rho = rho_p nu: the
 * weight of the column over the half gap), mu = |s_xz| / s_zz, alpha. */
static void gp_profile_derive(gp_profile *pr, double D, double g) {
  gsl_eigen_symmv_workspace *ws = gsl_eigen_symmv_alloc(3);
  for (size_t k = 0; k < pr->nbins; k++) {
    double *b = pr->v + k * GP_NFIELDS;
    double sxx = b[GP_F_SXX], szz = b[GP_F_SZZ];
    b[GP_F_KY] = sxx > 0.0 ? b[GP_F_SYY] / sxx : NAN;
    b[GP_F_KZ] = sxx > 0.0 ? (szz - 0.5 * b[GP_F_RHO] * g * D) / sxx : NAN;
    b[GP_F_MU] = szz > 0.0 ? fabs(b[GP_F_SXZ]) / szz : NAN;
    double s6[6] = {sxx, b[GP_F_SYY], szz, b[GP_F_SXY], b[GP_F_SXZ], b[GP_F_SYZ]};
    int any = 0;
    for (int i = 0; i < 6; i++) any |= s6[i] != 0.0;
    b[GP_F_ALPHA] = any ? gp_alpha_ws(s6, ws) : NAN;
  }
  if (ws) gsl_eigen_symmv_free(ws);
}

/* The input's sizes and contacts are valid. */
static gp_rc cg_check(const gp_cg_input *in, gp_error *err) {
  if (!(in->W > 0.0) || !(in->D > 0.0))
    return gp_error_set(err, GP_ERR_INVALID, "coarse graining: cross-section W = %g, D = %g must be > 0",
                        in->W, in->D);
  if (!(in->width > 0.0) || !(in->dx > 0.0))
    return gp_error_set(err, GP_ERR_INVALID, "coarse graining: width = %g and dx = %g must be > 0",
                        in->width, in->dx);
  if (!(in->length > 0.0) || !isfinite(in->length))
    return gp_error_set(err, GP_ERR_INVALID, "coarse graining: length = %g (far wall - piston) must be > 0",
                        in->length);
  for (size_t c = 0; c < in->ncontacts; c++) {
    const gp_contact *ct = &in->contacts[c];
    if (ct->i >= in->n || (ct->kind == GP_CONTACT_PAIR && ct->j >= in->n))
      return gp_error_set(err, GP_ERR_INVALID,
                          "coarse graining: contact %zu names grain %u/%u of %zu", c, ct->i,
                          ct->j, in->n);
  }
  return GP_OK;
}

/* Grain sums: nu, rho, momentum, m v v, Z (zc: each grain's pair contacts). */
static void cg_grain_sums(const gp_cg_input *in, const gp_kernel *K, size_t nb, const int *zc,
                          gp_profile *out, double *mvv, double *zsum, double *ksum) {
  const double dx = in->dx;
  for (size_t i = 0; i < in->n; i++) {
    double xp = in->x[i][0] - in->x0;
    size_t k0, k1;
    if (!gp_bin_range(xp - K->cut, xp + K->cut, dx, nb, &k0, &k1)) continue;
    double r = in->r[i], m = in->m[i];
    double vol = 4.0 / 3.0 * M_PI * r * r * r;
    const double *v = in->v[i];
    for (size_t k = k0; k <= k1; k++) {
      double wk = gp_kernel_value(K, (k + 0.5) * dx - xp);
      if (wk == 0.0) continue;
      double *b = out->v + k * GP_NFIELDS;
      b[GP_F_NU] += vol * wk;
      b[GP_F_RHO] += m * wk;
      b[GP_F_VX] += m * v[0] * wk;
      b[GP_F_VY] += m * v[1] * wk;
      b[GP_F_VZ] += m * v[2] * wk;
      double *q = mvv + 6 * k;
      q[0] += m * v[0] * v[0] * wk;
      q[1] += m * v[1] * v[1] * wk;
      q[2] += m * v[2] * v[2] * wk;
      q[3] += m * v[0] * v[1] * wk;
      q[4] += m * v[0] * v[2] * wk;
      q[5] += m * v[1] * v[2] * wk;
      zsum[k] += zc[i] * wk;
      ksum[k] += wk;
    }
  }
}

/* Contact sums: F_a r_b times the kernel averaged along the branch,
 * (Phi(x - lo) - Phi(x - hi)) / (hi - lo) over the branch's x-extent
 * [lo, hi], or the kernel at the contact point for a branch perpendicular
 * to x (Weinhart et al. 2012, eq. 13 reduced to one dimension). */
static void cg_contact_sums(const gp_cg_input *in, const gp_kernel *K, size_t nb,
                            gp_profile *out) {
  const double dx = in->dx;
  for (size_t c = 0; c < in->ncontacts; c++) {
    const gp_contact *ct = &in->contacts[c];
    double xP = in->x[ct->i][0] - in->x0;
    double xI = xP - ct->branch[0];
    double lo = fmin(xP, xI), hi = fmax(xP, xI), ext = hi - lo;
    double fr[3][3];
    for (int a = 0; a < 3; a++)
      for (int bb = 0; bb < 3; bb++) fr[a][bb] = ct->f[a] * ct->branch[bb];
    /* symmetric part, stored once per index */
    double s6[6] = {fr[0][0], fr[1][1], fr[2][2], 0.5 * (fr[0][1] + fr[1][0]),
                    0.5 * (fr[0][2] + fr[2][0]), 0.5 * (fr[1][2] + fr[2][1])};
    static const int fi[6] = {GP_F_SXX, GP_F_SYY, GP_F_SZZ, GP_F_SXY, GP_F_SXZ, GP_F_SYZ};
    size_t k0, k1;
    if (ext < GP_CG_PERP * K->w) {
      double xc = ct->c[0] - in->x0;
      if (!gp_bin_range(xc - K->cut, xc + K->cut, dx, nb, &k0, &k1)) continue;
      for (size_t k = k0; k <= k1; k++) {
        double wk = gp_kernel_value(K, (k + 0.5) * dx - xc);
        double *b = out->v + k * GP_NFIELDS;
        for (int q = 0; q < 6; q++) b[fi[q]] += s6[q] * wk;
      }
    } else {
      if (!gp_bin_range(lo - K->cut, hi + K->cut, dx, nb, &k0, &k1)) continue;
      double inv_ext = 1.0 / ext;
      for (size_t k = k0; k <= k1; k++) {
        double xk = (k + 0.5) * dx;
        double wk = (gp_kernel_cumulative(K, xk - lo) - gp_kernel_cumulative(K, xk - hi)) * inv_ext;
        if (wk == 0.0) continue;
        double *b = out->v + k * GP_NFIELDS;
        for (int q = 0; q < 6; q++) b[fi[q]] += s6[q] * wk;
      }
    }
  }
}

gp_rc gp_cg_compute_arrays(const gp_cg_input *in, gp_profile *out, gp_error *err) {
  gp_rc rc = cg_check(in, err);
  if (rc) return rc;

  size_t nb = (size_t)floor(in->length / in->dx);
  if (nb < 1) nb = 1;
  if (out->nbins != nb || !out->v) {
    gp_free(out->v);
    gp_profile_init(out, nb, in->dx);
  } else {
    memset(out->v, 0, nb * GP_NFIELDS * sizeof(double));
  }
  out->dx = in->dx;

  gp_kernel K;
  gp_kernel_init(&K, in->width);
  const double inv_area = 1.0 / (in->W * in->D);
  double *zsum = gp_calloc(nb, sizeof(double), "cg Z sum");
  double *ksum = gp_calloc(nb, sizeof(double), "cg number density");
  double *mvv = gp_calloc(nb * 6, sizeof(double), "cg m v v");
  int *zc = gp_calloc(in->n ? in->n : 1, sizeof(int), "cg contacts per grain");

  /* Pair contacts per grain, for Z (wall contacts are not counted: Z is the
   * grain-grain coordination, docs/physics.md). */
  for (size_t c = 0; c < in->ncontacts; c++) {
    const gp_contact *ct = &in->contacts[c];
    if (ct->kind != GP_CONTACT_PAIR) continue;
    zc[ct->i]++;
    zc[ct->j]++;
  }

  cg_grain_sums(in, &K, nb, zc, out, mvv, zsum, ksum);

  cg_contact_sums(in, &K, nb, out);

  /* Normalise by the cross-section; kinetic stress about the local mean velocity. */
  for (size_t k = 0; k < nb; k++) {
    double *b = out->v + k * GP_NFIELDS;
    b[GP_F_NU] *= inv_area;
    double rho = b[GP_F_RHO] *= inv_area;
    double V[3] = {0.0, 0.0, 0.0};
    if (rho > 0.0) {
      for (int a = 0; a < 3; a++) V[a] = b[GP_F_VX + a] * inv_area / rho;
    }
    b[GP_F_VX] = V[0];
    b[GP_F_VY] = V[1];
    b[GP_F_VZ] = V[2];
    const double *q = mvv + 6 * k;
    b[GP_F_SXX] = b[GP_F_SXX] * inv_area + q[0] * inv_area - rho * V[0] * V[0];
    b[GP_F_SYY] = b[GP_F_SYY] * inv_area + q[1] * inv_area - rho * V[1] * V[1];
    b[GP_F_SZZ] = b[GP_F_SZZ] * inv_area + q[2] * inv_area - rho * V[2] * V[2];
    b[GP_F_SXY] = b[GP_F_SXY] * inv_area + q[3] * inv_area - rho * V[0] * V[1];
    b[GP_F_SXZ] = b[GP_F_SXZ] * inv_area + q[4] * inv_area - rho * V[0] * V[2];
    b[GP_F_SYZ] = b[GP_F_SYZ] * inv_area + q[5] * inv_area - rho * V[1] * V[2];
    b[GP_F_Z] = ksum[k] > 0.0 ? zsum[k] / ksum[k] : 0.0;
  }
  gp_profile_derive(out, in->D, in->g);

  gp_free(zsum);
  gp_free(ksum);
  gp_free(mvv);
  gp_free(zc);
  return GP_OK;
}

gp_rc gp_cg_compute(const gp_sim *s, gp_profile *out, gp_error *err) {
  const gp_params *p = gp_sim_params(s);
  gp_particles pa;
  gp_sim_particles(s, &pa);
  size_t nc = 0;
  const gp_contact *ct = gp_sim_contacts(s, &nc);
  double xp = gp_sim_piston_x(s);
  gp_cg_input in = {.n = pa.n, .x = pa.x, .v = pa.v, .r = pa.r, .m = pa.m,
                    .contacts = ct, .ncontacts = ct ? nc : 0,
                    .W = p->W, .D = p->D, .x0 = xp, .length = p->X - xp,
                    .width = p->cg_width, .dx = p->cg_dx, .g = gp_sim_gravity(s)};
  gp_rc rc = gp_cg_compute_arrays(&in, out, err);
  if (rc != GP_OK) gp_error_prefix(err, "step %lld: ", (long long)gp_sim_step_count(s));
  return rc;
}
