/* observe/summary.c: the run summary (docs/physics.md "Observables", "Summary windows"):
 * window averages of theta, K_y, K_z, sigma_T, alpha and Z, the slope of
 * L(s), the threshold stress predicted by limit equilibrium (paper eq.
 * "threshold") and K_z fitted to the piston stress with the paper's model
 * (paper eq. "model" at x = 0) by GSL nonlinear least squares.  Works on
 * samples whose fronts are already fitted; choosing nu_m and phi0 is the
 * observer's job (observer.c). */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "grainpress/observe.h"

/* rho_p = 6 / pi: a grain of diameter d has mass d^3 (docs/physics.md "Units"). */
#define GP_RHO_P (6.0 / M_PI)
#define GP_G 1.0

/* The model with a wall friction mu_w = gp_params_mu_t_wall (the plates';
 * mu_t when not set) and the internal friction mu = mu_t (docs/physics.md
 * "The model with a wall friction"): the force balance of a slice has the
 * plates' friction in its two terms, the wedge's base traction T_b is
 * plate friction and the traction T_i on its failure plane internal.  At
 * mu_w = mu these are the paper's equations "threshold" and "model".
 *
 * The wedge's friction mu_w + mu phi0^2 cos^2 theta as lead * bracket, lead
 * = mu and bracket = mu_w / mu + phi0^2 cos^2 theta: at mu_w = mu the bracket
 * is the paper's (1 + phi0^2 cos^2 theta) to the bit, so the rough-wall
 * jobs' summaries keep their bits.  mu = 0: lead 1, bracket mu_w. */
static double gp_wedge_bracket(const gp_params *p, double phi0, double cos2, double *lead) {
  double mu = p->mu_t, mu_w = gp_params_mu_t_wall(p);
  *lead = mu > 0.0 ? mu : 1.0;
  return mu > 0.0 ? mu_w / mu + phi0 * phi0 * cos2 : mu_w;
}

double gp_sigma_t_pred(const gp_params *p, double nu_m, double phi0, double tan_theta) {
  /* sigma_T = D rho_p nu_m g (mu_w + mu phi0^2 cos^2 theta) / (2 tan theta) */
  if (!(tan_theta > 0.0)) return NAN;
  double cos2 = 1.0 / (1.0 + tan_theta * tan_theta), lead;
  double br = gp_wedge_bracket(p, phi0, cos2, &lead);
  return lead * p->D * GP_RHO_P * nu_m * GP_G * br / (2.0 * tan_theta);
}

double gp_model_sigma_p(const gp_params *p, double nu_m, double phi0, double tan_theta,
                        double kz, double L) {
  /* sigma_xx(0) = (D rho_p nu_m g / (2 K_z))
   *   ((K_z (mu_w + mu phi0^2 cos^2 theta) / tan theta + 1) exp(2 mu_w K_z L / D) - 1) */
  if (!(tan_theta > 0.0) || !(kz > 0.0)) return NAN;
  double mu_w = gp_params_mu_t_wall(p), D = p->D;
  double cos2 = 1.0 / (1.0 + tan_theta * tan_theta), lead;
  double br = gp_wedge_bracket(p, phi0, cos2, &lead);
  double a = D * GP_RHO_P * nu_m * GP_G / (2.0 * kz);
  return a * ((lead * kz * br / tan_theta + 1.0) * exp(2.0 * mu_w * kz * L / D) - 1.0);
}

double gp_model_sigma_p_T(const gp_params *p, double nu_m, double sigma_T, double kz,
                          double L) {
  /* The model of gp_model_sigma_p with its first term, the predicted
   * threshold stress, written as sigma_T:
   *   sigma(L) = sigma_T e^(a L) + (D rho_p nu_m g / (2 K_z)) (e^(a L) - 1),
   *   a = 2 mu_w K_z / D */
  if (!(kz > 0.0) || !isfinite(sigma_T)) return NAN;
  double e = exp(2.0 * gp_params_mu_t_wall(p) * kz * L / p->D);
  return sigma_T * e + p->D * GP_RHO_P * nu_m * GP_G / (2.0 * kz) * (e - 1.0);
}

typedef struct gp_kzfit {
  const double *L, *s;
  size_t n;
  const gp_params *p;
  double nu_m, sigma_T;
  double scale; /* 0: relative residuals; else absolute ones divided by this */
} gp_kzfit;

/* Residual i at K_z: (model - sigma) / sigma (relative: every sample weighs
 * alike across the exponential range), or (model - sigma) / scale with one
 * scale for all (absolute).  K_z = exp(q) keeps it positive. */
static double gp_kzfit_resid(const gp_kzfit *d, double kz, size_t i) {
  double m = gp_model_sigma_p_T(d->p, d->nu_m, d->sigma_T, kz, d->L[i]);
  return (m - d->s[i]) / (d->scale > 0.0 ? d->scale : d->s[i]);
}

static int gp_kzfit_f(const gsl_vector *x, void *data, gsl_vector *r) {
  const gp_kzfit *d = data;
  double kz = exp(gsl_vector_get(x, 0));
  for (size_t i = 0; i < d->n; i++) {
    double ri = gp_kzfit_resid(d, kz, i);
    gsl_vector_set(r, i, isfinite(ri) ? ri : 1e100);
  }
  return GSL_SUCCESS;
}

static double gp_kzfit_cost(const gp_kzfit *d, double kz) {
  double c = 0.0;
  for (size_t i = 0; i < d->n; i++) {
    double ri = gp_kzfit_resid(d, kz, i);
    c += isfinite(ri) ? ri * ri : 1e200;
  }
  return c;
}

gp_rc gp_fit_kz(const double *L, const double *sigma, size_t n, const gp_params *p,
                double nu_m, double phi0, double tan_theta, double *kz, double *kz_err,
                gp_error *err) {
  *kz = NAN;
  *kz_err = NAN;
  if (!(tan_theta > 0.0) || !(nu_m > 0.0) || !isfinite(phi0))
    return gp_error_set(err, GP_ERR_INVALID,
                        "K_z fit: needs tan(theta) = %g > 0, nu_m = %g > 0, finite phi0 = %g",
                        tan_theta, nu_m, phi0);
  return gp_fit_kz_general(L, sigma, n, p, nu_m, gp_sigma_t_pred(p, nu_m, phi0, tan_theta), 0,
                           kz, kz_err, err);
}

gp_rc gp_fit_kz_general(const double *L, const double *sigma, size_t n, const gp_params *p,
                        double nu_m, double sigma_T, int absolute, double *kz,
                        double *kz_err, gp_error *err) {
  gp_rc rc = GP_OK;
  double *Ls = NULL, *ss = NULL;
  gsl_multifit_nlinear_workspace *w = NULL;
  gsl_matrix *covar = NULL;
  *kz = NAN;
  *kz_err = NAN;
  if (!(nu_m > 0.0) || !isfinite(sigma_T)) {
    rc = gp_error_set(err, GP_ERR_INVALID, "K_z fit: needs nu_m = %g > 0, finite sigma_T = %g",
                      nu_m, sigma_T);
    goto end;
  }
  Ls = gp_malloc((n ? n : 1) * sizeof(double), "K_z fit L");
  ss = gp_malloc((n ? n : 1) * sizeof(double), "K_z fit sigma");
  size_t m = 0;
  for (size_t i = 0; i < n; i++) {
    if (!(L[i] >= 2.0 * p->D) || !(sigma[i] > 0.0) || !isfinite(L[i]) || !isfinite(sigma[i]))
      continue;
    Ls[m] = L[i];
    ss[m] = sigma[i];
    m++;
  }
  if (m < 2) {
    rc = gp_error_set(err, GP_ERR_INVALID,
                      "K_z fit: %zu sample(s) with L >= 2D = %g and sigma_p > 0, need >= 2", m,
                      2.0 * p->D);
    goto end;
  }
  double smax = 0.0;
  for (size_t i = 0; i < m; i++) smax = fmax(smax, ss[i]);
  gp_kzfit d = {Ls, ss, m, p, nu_m, sigma_T, absolute ? smax : 0.0};
  /* Start from the best of a coarse log scan, K_z in [0.02, 20]. */
  double q0 = log(0.5), c0 = INFINITY;
  for (int j = 0; j <= 60; j++) {
    double q = log(0.02) + j * (log(20.0) - log(0.02)) / 60.0;
    double c = gp_kzfit_cost(&d, exp(q));
    if (c < c0) {
      c0 = c;
      q0 = q;
    }
  }
  gp_gsl_quiet();
  gsl_multifit_nlinear_fdf fdf = {.f = gp_kzfit_f, .df = NULL, .fvv = NULL, .n = m, .p = 1,
                                  .params = &d};
  gsl_multifit_nlinear_parameters fpar = gsl_multifit_nlinear_default_parameters();
  w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fpar, m, 1);
  covar = gsl_matrix_alloc(1, 1);
  if (!w || !covar) {
    rc = gp_error_set(err, GP_ERR_NUMERIC, "K_z fit: GSL workspace allocation failed (n = %zu)", m);
    goto end;
  }
  double x0v[1] = {q0};
  gsl_vector_view x0 = gsl_vector_view_array(x0v, 1);
  int info = 0;
  int st = gsl_multifit_nlinear_init(&x0.vector, &fdf, w);
  if (st == GSL_SUCCESS) st = gsl_multifit_nlinear_driver(200, 1e-12, 1e-12, 1e-12, NULL, NULL, &info, w);
  /* ENOPROG: no step lowers the cost any more, i.e. we sit on the minimum
   * to working precision (happens for noise-free data). */
  if (st != GSL_SUCCESS && st != GSL_ENOPROG) {
    rc = gp_error_set(err, GP_ERR_NUMERIC, "K_z fit: GSL %s after %zu iterations (n = %zu)",
                      gsl_strerror(st), gsl_multifit_nlinear_niter(w), m);
    goto end;
  }
  double q = gsl_vector_get(gsl_multifit_nlinear_position(w), 0);
  gsl_vector *f = gsl_multifit_nlinear_residual(w);
  double chi2 = 0.0;
  for (size_t i = 0; i < m; i++) chi2 += gsl_vector_get(f, i) * gsl_vector_get(f, i);
  st = gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, covar);
  if (st != GSL_SUCCESS || !isfinite(q)) {
    rc = gp_error_set(err, GP_ERR_NUMERIC, "K_z fit: covariance failed (%s), ln K_z = %g",
                      gsl_strerror(st), q);
    goto end;
  }
  *kz = exp(q);
  /* Standard error: residual variance chi2 / (n - 1) times the covariance;
   * d K_z = K_z d q. */
  *kz_err = *kz * sqrt(chi2 / (double)(m - 1) * gsl_matrix_get(covar, 0, 0));
end:
  if (w) gsl_multifit_nlinear_free(w);
  if (covar) gsl_matrix_free(covar);
  gp_free(Ls);
  gp_free(ss);
  return rc;
}

/* Running mean and sample standard deviation. */
typedef struct gp_acc {
  double sum, sum2;
  int n;
} gp_acc;

static void gp_acc_add(gp_acc *a, double v) {
  if (!isfinite(v)) return;
  a->sum += v;
  a->sum2 += v * v;
  a->n++;
}
static double gp_acc_mean(const gp_acc *a) { return a->n ? a->sum / a->n : NAN; }
static double gp_acc_std(const gp_acc *a) {
  if (a->n < 2) return NAN;
  double m = a->sum / a->n, v = (a->sum2 - a->n * m * m) / (a->n - 1);
  return v > 0.0 ? sqrt(v) : 0.0;
}

/* Field f at x by linear interpolation between bin centres (NaN outside). */
static double gp_profile_interp(const gp_profile *pr, gp_field f, double x) {
  if (!pr->v || pr->nbins == 0) return NAN;
  double u = x / pr->dx - 0.5;
  if (u < 0.0 || u > (double)(pr->nbins - 1)) return NAN;
  size_t k = (size_t)floor(u);
  if (k >= pr->nbins - 1) return gp_profile_at(pr, pr->nbins - 1, f);
  double t = u - (double)k;
  return (1.0 - t) * gp_profile_at(pr, k, f) + t * gp_profile_at(pr, k + 1, f);
}

/* The plug length the windows rest on: the direct one (docs/physics.md
 * "Plug length"; the straight-line L lags it on a concave front). */
static double gp_plug_length(const gp_sample *s) { return s->front.L_direct; }

/* In the summary's averaging window: 2D <= L <= 10D. */
static int gp_in_window(const gp_sample *s, double D) {
  double L = gp_plug_length(s);
  return L >= 2.0 * D && L <= 10.0 * D;
}

/* A front whose straight line has a slope (three points or more, falling)
 * in a sample with a plug, whether or not the line meets phi = 1 in front of
 * the piston.  In a short plug the grains have not reached nu_m yet
 * (phi < 1 all along, the fallback nu_m being the last sample's), so the
 * line's L lies behind the piston and the front has no fitted L; its angle
 * is the front's all the same (docs/physics.md "Front"). */
static int gp_front_has_angle(const gp_front *f) {
  return f->npoints >= 3 && f->tan_theta > 0.0 && isfinite(f->theta_deg) && f->L_direct > 0.0;
}

/* The straight-line front's L (NaN without a fitted front). */
static double gp_fitted_length(const gp_sample *s) { return s->front.ok ? s->front.L : NAN; }

/* Mid-interval pairs on the plug length len() gives. */
static size_t gp_fit_pairs_on(const gp_sample *smp, size_t n, double (*len)(const gp_sample *),
                              double *L, double *sigma) {
  size_t m = 0;
  for (size_t i = 1; i < n; i++) {
    double a = len(&smp[i - 1]), b = len(&smp[i]);
    if (!isfinite(a) || !isfinite(b) || !isfinite(smp[i].sigma_p)) continue;
    L[m] = 0.5 * (a + b);
    sigma[m] = smp[i].sigma_p;
    m++;
  }
  return m;
}

size_t gp_summary_fit_pairs(const gp_sample *smp, size_t n, double *L, double *sigma) {
  return gp_fit_pairs_on(smp, n, gp_plug_length, L, sigma);
}

/* Slope of y(x) by least squares with its standard error and rms residual;
 * NaN with fewer than 3 points. */
static void gp_line_slope(const double *x, const double *y, size_t n, double *slope,
                          double *slope_err, double *resid) {
  *slope = *slope_err = NAN;
  if (resid) *resid = NAN;
  if (n < 3) return;
  double c0, c1, c00, c01, c11, ss;
  gp_gsl_quiet();
  if (gsl_fit_linear(x, 1, y, 1, n, &c0, &c1, &c00, &c01, &c11, &ss) != GSL_SUCCESS) return;
  *slope = c1;
  *slope_err = sqrt(c11);
  if (resid) *resid = sqrt(ss / (double)n);
}

/* Append "what: why" to the summary's note. */
static void gp_note(gp_summary *out, const char *what, const char *why) {
  size_t len = strlen(out->note);
  snprintf(out->note + len, sizeof out->note - len, "%s%s: %s", len ? "; " : "", what, why);
}

/* One K_z fit into (*kz, *kz_err), its failure into the note. */
static void gp_summary_fit(gp_summary *out, const char *what, const double *L,
                           const double *sigma, size_t n, const gp_params *p, double sigma_T,
                           int absolute, double *kz, double *kz_err) {
  gp_error e;
  if (gp_fit_kz_general(L, sigma, n, p, out->nu_m, sigma_T, absolute, kz, kz_err, &e) != GP_OK) {
    *kz = *kz_err = NAN;
    gp_note(out, what, e.msg);
  }
}

/* The mobilised wall friction over the window samples that have it. */
static void gp_summary_mobilised(const gp_sample *smp, size_t n, double D, gp_summary *out) {
  gp_acc pl = {0}, pi = {0};
  for (size_t i = 0; i < n; i++) {
    if (!gp_in_window(&smp[i], D)) continue;
    gp_acc_add(&pl, smp[i].mu_mob_plates);
    gp_acc_add(&pi, smp[i].mu_mob_piston);
  }
  out->mu_mob_plates = gp_acc_mean(&pl);
  out->mu_mob_plates_std = gp_acc_std(&pl);
  out->n_mob = pl.n;
  out->mu_mob_piston = gp_acc_mean(&pi);
  out->mu_mob_piston_std = gp_acc_std(&pi);
  out->n_mob_piston = pi.n;
}

/* The K_z fits of the piston stress against L (fl, fs: scratch of n
 * entries): on the predicted sigma_T, with absolute residuals, on the
 * measured sigma_T and on the fitted front's L; tt = tan(theta), nls the
 * samples in the window. */
static void summary_kz_fits(const gp_sample *smp, size_t n, const gp_params *p, double tt,
                            size_t nls, double *fl, double *fs, gp_summary *out) {
  const double D = p->D;
  size_t nfit = gp_summary_fit_pairs(smp, n, fl, fs);
  size_t nfit_used = 0;
  for (size_t i = 0; i < nfit; i++)
    if (fl[i] >= 2.0 * D && fs[i] > 0.0) nfit_used++;
  out->n_fit = (int)nfit_used;
  out->Kz_fit = out->Kz_fit_err = out->Kz_fit_meas = out->Kz_fit_meas_err = NAN;
  out->Kz_fit_abs = out->Kz_fit_abs_err = NAN;
  if (!(tt > 0.0)) {
    gp_note(out, "K_z fits", "no front angle");
  } else {
    gp_summary_fit(out, "K_z fit", fl, fs, nfit, p, out->sigmaT_pred, 0, &out->Kz_fit,
                   &out->Kz_fit_err);
    gp_summary_fit(out, "K_z fit (absolute residuals)", fl, fs, nfit, p, out->sigmaT_pred, 1,
                   &out->Kz_fit_abs, &out->Kz_fit_abs_err);
  }
  if (isfinite(out->sigmaT))
    gp_summary_fit(out, "K_z fit (measured sigma_T)", fl, fs, nfit, p, out->sigmaT, 0,
                   &out->Kz_fit_meas, &out->Kz_fit_meas_err);
  else if (nls > 0)
    gp_note(out, "K_z fit (measured sigma_T)", "no measured sigma_T");
  /* The paper's recipe as written, on the straight-line front's L: pairs on
   * its mid-interval value (docs/validation.md compares the two). */
  out->Kz_fit_Lfit = out->Kz_fit_Lfit_err = NAN;
  nfit = gp_fit_pairs_on(smp, n, gp_fitted_length, fl, fs);
  if (tt > 0.0 && nfit > 0)
    gp_summary_fit(out, "K_z fit (fitted L)", fl, fs, nfit, p, out->sigmaT_pred, 0,
                   &out->Kz_fit_Lfit, &out->Kz_fit_Lfit_err);
}

void gp_summary_compute(const gp_sample *smp, const gp_profile *pr, size_t n,
                        const gp_params *p, double nu_m, int nu_m_fallback, int n_nu_m,
                        double phi0, int n_phi0, gp_summary *out) {
  const double D = p->D;
  memset(out, 0, sizeof *out);
  out->nu_m = nu_m;
  out->nu_m_fallback = nu_m_fallback;
  out->n_nu_m = n_nu_m;
  out->phi0 = phi0;
  out->n_phi0 = n_phi0;
  out->n_samples = (int)n;

  gp_acc th = {0}, ky = {0}, kz = {0}, st = {0}, stf = {0}, al = {0}, zz = {0};
  size_t cap = n ? n : 1;
  double *xs = gp_malloc(cap * sizeof(double), "summary s");
  double *ys = gp_malloc(cap * sizeof(double), "summary L");
  double *xf = gp_malloc(cap * sizeof(double), "summary s (fitted L)");
  double *yf = gp_malloc(cap * sizeof(double), "summary fitted L");
  double *fl = gp_malloc(cap * sizeof(double), "summary fit L");
  double *fs = gp_malloc(cap * sizeof(double), "summary fit sigma");
  size_t nls = 0, nlf = 0;
  double max_ov = NAN, L_max = NAN, ov_peak = 0, out_max = 0;
  int nplug = 0, nk = 0;
  for (size_t i = 0; i < n; i++) {
    const gp_sample *s = &smp[i];
    if (isfinite(s->max_overlap) && !(s->max_overlap <= max_ov)) max_ov = s->max_overlap;
    if (s->overlap_peak > ov_peak) ov_peak = s->overlap_peak;
    if (s->n_outside > out_max) out_max = s->n_outside;
    double L = gp_plug_length(s);
    if (isfinite(L) && !(L <= L_max)) L_max = L;
    if (!gp_in_window(s, D)) continue;
    if (s->front.ok || gp_front_has_angle(&s->front)) gp_acc_add(&th, s->front.theta_deg);
    if (s->front.ok) {
      gp_acc_add(&stf, gp_profile_interp(&pr[i], GP_F_SXX, s->front.L));
      xf[nlf] = s->s;
      yf[nlf] = s->front.L;
      nlf++;
    }
    xs[nls] = s->s;
    ys[nls] = L;
    nls++;
    double a = 0.25 * L, b = 0.75 * L;
    double kyi = gp_profile_mean(&pr[i], GP_F_KY, a, b);
    double kzi = gp_profile_mean(&pr[i], GP_F_KZ, a, b);
    if (isfinite(kyi) && isfinite(kzi)) {
      gp_acc_add(&ky, kyi);
      gp_acc_add(&kz, kzi);
      nk++;
    }
    gp_acc_add(&st, gp_profile_interp(&pr[i], GP_F_SXX, L));
    double ali = gp_profile_mean(&pr[i], GP_F_ALPHA, a, b);
    double zi = gp_profile_mean(&pr[i], GP_F_Z, a, b);
    if (isfinite(ali) && isfinite(zi)) {
      gp_acc_add(&al, ali);
      gp_acc_add(&zz, zi);
      nplug++;
    }
  }
  out->max_overlap = max_ov;
  out->overlap_peak = ov_peak;
  out->n_outside_max = out_max;
  out->L_direct_max = L_max;
  if (nls == 0) {
    char why[160];
    snprintf(why, sizeof why, "no sample with 2D <= L_direct <= 10D (D = %g; longest L_direct %.3g)",
             D, L_max);
    gp_note(out, "theta, L(s), K_y, K_z, sigma_T, alpha, Z", why);
  } else if (th.n == 0) {
    gp_note(out, "theta", "no sample in the window has a fitted front");
  }

  out->theta_deg = gp_acc_mean(&th);
  out->theta_std = gp_acc_std(&th);
  out->n_theta = th.n;
  double tt = tan(out->theta_deg * M_PI / 180.0);

  out->Ls_predicted = phi0 < 1.0 ? phi0 / (1.0 - phi0) : NAN;
  gp_line_slope(xs, ys, nls, &out->Ls_slope, &out->Ls_slope_err, &out->Ls_resid);
  out->n_Ls = isfinite(out->Ls_slope) ? (int)nls : 0;
  gp_line_slope(xf, yf, nlf, &out->Ls_fit_slope, &out->Ls_fit_slope_err, NULL);
  out->n_Ls_fit = isfinite(out->Ls_fit_slope) ? (int)nlf : 0;
  if (nls > 0 && nls < 3) gp_note(out, "L(s) slope", "fewer than 3 samples in the window");

  out->Ky = gp_acc_mean(&ky);
  out->Ky_std = gp_acc_std(&ky);
  out->Kz = gp_acc_mean(&kz);
  out->Kz_std = gp_acc_std(&kz);
  out->n_K = nk;

  out->sigmaT = gp_acc_mean(&st);
  out->sigmaT_std = gp_acc_std(&st);
  out->n_sigmaT = st.n;
  out->sigmaT_pred = gp_sigma_t_pred(p, nu_m, phi0, tt);
  out->sigmaT_Lfit = gp_acc_mean(&stf);
  out->sigmaT_Lfit_std = gp_acc_std(&stf);
  out->n_sigmaT_Lfit = stf.n;

  summary_kz_fits(smp, n, p, tt, nls, fl, fs, out);

  out->alpha = gp_acc_mean(&al);
  out->Z = gp_acc_mean(&zz);
  out->n_plug = nplug;
  gp_summary_mobilised(smp, n, D, out);

  gp_free(xs);
  gp_free(ys);
  gp_free(xf);
  gp_free(yf);
  gp_free(fl);
  gp_free(fs);
}
