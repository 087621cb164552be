/* observe/front.c: the front of one sample (docs/physics.md "Observables", paper eq. for
 * phi and L): phi = nu / nu_m, a straight line phi D = b - x tan(theta)
 * fitted (gsl_fit_linear) through the bins with phi0 + 0.1 <= phi <= 0.9,
 * the plug length L = (b - D) / tan(theta) where the line meets phi = 1,
 * the undisturbed front where it meets phi = phi0, and two direct plug
 * lengths that need no fit (where phi last falls below 0.9; where contact
 * with the top plate ends).  Also the profile mean used everywhere else.
 * No state: the observer decides nu_m and phi0. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_math.h>
#include <math.h>

#include "grainpress/alloc.h"
#include "grainpress/observe.h"

double gp_profile_mean(const gp_profile *pr, gp_field f, double a, double b) {
  if (!pr || !pr->v || pr->nbins == 0 || !(b >= a)) return NAN;
  double dx = pr->dx, integral = 0.0, len = 0.0, single = 0.0;
  int nsingle = 0;
  double prev_x = NAN, prev_v = NAN;
  for (size_t k = 0; k < pr->nbins; k++) {
    double x = (k + 0.5) * dx;
    if (x < a - 1e-12 * dx || x > b + 1e-12 * dx) continue;
    double v = gp_profile_at(pr, k, f);
    if (isfinite(v)) {
      single += v;
      nsingle++;
      /* trapezoid over consecutive finite bins; a NaN bin breaks the chain */
      if (isfinite(prev_v) && fabs(x - prev_x - dx) < 1e-9 * dx) {
        integral += 0.5 * (prev_v + v) * dx;
        len += dx;
      }
    }
    prev_x = x;
    prev_v = v;
  }
  if (len > 0.0) return integral / len;
  if (nsingle > 0) return single / nsingle;
  return NAN;
}

/* Where phi last falls below 0.9 scanning from the piston (linear
 * interpolation between bins); 0 when phi never reaches 0.9, the last bin
 * centre when it never falls below.  Bins within 3 w of the far wall are
 * skipped (the kernel's boundary deficit there is no front). */
static double gp_front_direct(const gp_profile *pr, double nu_m, double x_max) {
  double L = 0.0;
  int above = 0;
  for (size_t k = 0; k < pr->nbins; k++) {
    double x = (k + 0.5) * pr->dx;
    if (x > x_max) break;
    double phi = gp_profile_at(pr, k, GP_F_NU) / nu_m;
    if (phi >= 0.9) {
      above = 1;
      L = x;
    } else if (above) {
      double phi_prev = gp_profile_at(pr, k - 1, GP_F_NU) / nu_m;
      L = x - pr->dx + pr->dx * (phi_prev - 0.9) / (phi_prev - phi);
      above = 0;
    }
  }
  return L;
}

void gp_front_fit(const gp_profile *pr, const gp_params *p, double nu_m, double phi0,
                  double top_contact_x, gp_front *out) {
  double *xs = NULL, *ys = NULL;
  out->ok = 0;
  out->npoints = 0;
  out->b = out->tan_theta = out->theta_deg = NAN;
  out->L = out->L_undisturbed = out->resid = NAN;
  out->L_direct = NAN;
  out->L_top = isfinite(top_contact_x) ? top_contact_x : NAN;
  if (!pr || !pr->v || pr->nbins == 0 || !(nu_m > 0.0) || !isfinite(phi0)) return;

  const double D = p->D, cut = 3.0 * p->cg_width;
  const double x_len = pr->nbins * pr->dx;
  /* The kernel is cut by the piston and the far wall within 3 w of them: nu
   * drops there for no physical reason, so those bins take no part in the
   * front (docs/physics.md). */
  const double x_lo = cut, x_hi = x_len - cut;
  out->L_direct = gp_front_direct(pr, nu_m, x_hi);

  xs = gp_malloc(pr->nbins * sizeof(double), "front x");
  ys = gp_malloc(pr->nbins * sizeof(double), "front phi D");
  size_t n = 0;
  for (size_t k = 0; k < pr->nbins; k++) {
    double x = (k + 0.5) * pr->dx;
    if (x < x_lo || x > x_hi) continue;
    double phi = gp_profile_at(pr, k, GP_F_NU) / nu_m;
    if (phi >= phi0 + 0.1 && phi <= 0.9) {
      xs[n] = x;
      ys[n] = phi * D;
      n++;
    }
  }
  out->npoints = (int)n;
  if (n < 3) goto end;
  {
    double c0, c1, cov00, cov01, cov11, sumsq;
    gp_gsl_quiet();
    if (gsl_fit_linear(xs, 1, ys, 1, n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq) != GSL_SUCCESS)
      goto end;
    out->b = c0;
    out->tan_theta = -c1;
    out->theta_deg = atan(-c1) * 180.0 / M_PI;
    out->resid = sqrt(sumsq / (double)n);
    if (!(out->tan_theta > 0.0)) goto end;
    /* Before a plug exists (phi never reaches 0.9) the straight line's L
     * means nothing, and a line that meets phi = 1 behind the piston (L < 0)
     * is no plug either: both stay undefined (NaN, NULL in the database). */
    double L = (c0 - D) / out->tan_theta;
    if (!(out->L_direct > 0.0) || !(L >= 0.0)) goto end;
    out->L = L;
    out->L_undisturbed = (c0 - phi0 * D) / out->tan_theta;
    out->ok = isfinite(out->L);
  }
end:
  gp_free(xs);
  gp_free(ys);
}
