/* test_summary_windows.c: gp_summary_compute picks exactly the samples that
 * docs/physics.md "Summary windows" names, on the direct plug length.
 * Synthetic samples with direct plug lengths L set by hand around the window edges 2D and 10D (inside,
 * on, just outside), a straight-line front that lags them by 2 (so a window
 * on the fitted L would pick other samples and other bins), some with
 * failed fits; profiles carry a distinct value of K_y, K_z, alpha, Z per
 * sample inside L/4 <= x <= 3L/4 and a poison value outside, and
 * sigma_xx = 7 + i at x = L.  The piston stress of each sample is the model
 * at the middle of its interval.  The expected averages are computed here
 * from the sample list. */
#include <gsl/gsl_math.h>
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "grainpress/observe.h"

enum { N = 12 };

int main(void) {
  gp_params p = {0};
  p.D = 5.0;
  p.W = 20.0;
  p.mu_t = 0.4;
  p.mu_t_wall = p.mu_t_piston = GP_PARAM_UNSET; /* the walls as rough as the grains */
  p.cg_width = 1.0;
  p.cg_dx = 0.5;
  const double nu_m = 0.6, phi0 = 0.4;
  /* L multiples of 2 put L/4 and 3L/4 on bin edges */
  const double Ls[N] = {4, 8, 10, 12, 20, 30, 40, 48, 50, 52, 60, 30};
  const int ok[N] = {1, 1, 1, 1, 1, 0, 1, 1, 1, 1, 1, 1};
  gp_sample smp[N];
  gp_profile pr[N];
  memset(smp, 0, sizeof smp);
  const double kz_true = 0.6, tt = tan(8.0 * M_PI / 180.0);
  for (int i = 0; i < N; i++) {
    gp_sample *s = &smp[i];
    s->s = Ls[i] * (1.0 - phi0) / phi0; /* L/s = phi0 / (1 - phi0) exactly */
    s->t = s->s;
    s->front.ok = ok[i];
    s->front.L_direct = Ls[i];
    s->front.L = ok[i] ? Ls[i] - 2.0 : NAN;
    s->front.theta_deg = 8.0 + (i == 4 ? 2.0 : 0.0) - (i == 7 ? 2.0 : 0.0);
    s->max_overlap = 0.001 * i;
    /* the mean over the interval since sample i - 1, paired with its middle */
    s->sigma_p = i ? gp_model_sigma_p(&p, nu_m, phi0, tt, kz_true, 0.5 * (Ls[i - 1] + Ls[i])) : 1.0;
    gp_profile_init(&pr[i], 160, 0.5);
    for (size_t k = 0; k < 160; k++) {
      double x = (k + 0.5) * 0.5, *b = pr[i].v + k * GP_NFIELDS;
      int in = x >= 0.25 * Ls[i] && x <= 0.75 * Ls[i];
      b[GP_F_KY] = in ? 0.6 + 0.01 * i : 99.0;
      b[GP_F_KZ] = in ? 0.5 + 0.01 * i : -99.0;
      b[GP_F_ALPHA] = in ? 0.9 + 0.001 * i : 0.0;
      b[GP_F_Z] = in ? 4.0 + 0.1 * i : 0.0;
      b[GP_F_SXX] = 7.0 + i; /* constant: sigma_xx(L) = 7 + i */
    }
  }
  gp_summary sm;
  gp_summary_compute(smp, pr, N, &p, nu_m, 0, 3, phi0, 1, &sm);

  /* expected: 10 <= L <= 50 -> indices 2, 3, 4, 5, 6, 7, 8, 11; theta over
   * those with a fitted front (not 5) */
  const int win[] = {2, 3, 4, 5, 6, 7, 8, 11};
  const int nw = 8, nt = 7;
  double th = 0, ky = 0, kz = 0, al = 0, z = 0, st = 0, th2 = 0, ky2 = 0;
  for (int j = 0; j < nw; j++) {
    int i = win[j];
    if (ok[i]) {
      th += smp[i].front.theta_deg;
      th2 += smp[i].front.theta_deg * smp[i].front.theta_deg;
    }
    ky += 0.6 + 0.01 * i;
    ky2 += (0.6 + 0.01 * i) * (0.6 + 0.01 * i);
    kz += 0.5 + 0.01 * i;
    al += 0.9 + 0.001 * i;
    z += 4.0 + 0.1 * i;
    st += 7.0 + i;
  }
  CHECK(sm.n_theta == nt);
  CHECK(sm.n_K == nw);
  CHECK(sm.n_sigmaT == nw);
  CHECK(sm.n_plug == nw);
  CHECK(sm.n_Ls == nw);
  CHECK(sm.n_samples == N);
  CHECK_NEAR(sm.theta_deg, th / nt, 1e-12);
  CHECK_NEAR(sm.theta_std, sqrt((th2 - th * th / nt) / (nt - 1)), 1e-9);
  CHECK_NEAR(sm.Ky, ky / nw, 1e-12);
  CHECK_NEAR(sm.Ky_std, sqrt((ky2 - ky * ky / nw) / (nw - 1)), 1e-9);
  CHECK_NEAR(sm.Kz, kz / nw, 1e-12);
  CHECK_NEAR(sm.alpha, al / nw, 1e-12);
  CHECK_NEAR(sm.Z, z / nw, 1e-12);
  CHECK_NEAR(sm.sigmaT, st / nw, 1e-12);
  CHECK_NEAR(sm.Ls_slope, phi0 / (1.0 - phi0), 1e-12);
  CHECK_NEAR(sm.Ls_resid, 0.0, 1e-9);
  CHECK(sm.n_Ls_fit == nt);
  CHECK_NEAR(sm.Ls_fit_slope, phi0 / (1.0 - phi0), 1e-12); /* the lagging line, parallel */
  CHECK_NEAR(sm.L_direct_max, 60.0, 0.0);
  { /* the paper's recipe on the fitted L: sigma_xx there, over the fitted fronts */
    double stf = 0;
    for (int j = 0; j < nw; j++)
      if (ok[win[j]]) stf += 7.0 + win[j];
    CHECK(sm.n_sigmaT_Lfit == nt);
    CHECK_NEAR(sm.sigmaT_Lfit, stf / nt, 1e-12);
    CHECK(isfinite(sm.Kz_fit_Lfit) && fabs(sm.Kz_fit_Lfit - kz_true) > 1e-3);
  }
  CHECK_NEAR(sm.Ls_predicted, phi0 / (1.0 - phi0), 1e-15);
  CHECK_REL(sm.sigmaT_pred, gp_sigma_t_pred(&p, nu_m, phi0, tan(th / nt * M_PI / 180.0)), 1e-12);
  CHECK_NEAR(sm.max_overlap, 0.011, 1e-15);
  CHECK(sm.nu_m == nu_m && sm.n_nu_m == 3 && sm.phi0 == phi0 && sm.n_phi0 == 1);
  /* the fit: mid-interval L >= 2D, no upper bound -> i = 3 .. 11 (the
   * middles 6 and 9 of i = 1, 2 are short of 10) */
  CHECK(sm.n_fit == 9);
  CHECK_NEAR(sm.Kz_fit, kz_true, 1e-6);
  CHECK_NEAR(sm.Kz_fit_abs, kz_true, 1e-6);
  CHECK(sm.note[0] == '\0' || strstr(sm.note, "K_z fit:") == NULL);

  /* a short plug whose lines meet phi = 1 behind the piston (no fitted L,
   * front.ok 0) but have a slope: theta and the K_z fit on L_direct come
   * out; the recipe on the fitted L has nothing to stand on */
  for (int i = 0; i < N; i++) {
    smp[i].front.ok = 0;
    smp[i].front.L = NAN;
    smp[i].front.npoints = 5;
    smp[i].front.theta_deg = 3.0;
    smp[i].front.tan_theta = tan(3.0 * M_PI / 180.0);
  }
  smp[3].front.npoints = 2; /* too few points for a line: not counted */
  gp_summary_compute(smp, pr, N, &p, nu_m, 1, 1, phi0, 1, &sm);
  CHECK(sm.n_theta == nw - 1);
  CHECK_NEAR(sm.theta_deg, 3.0, 1e-12);
  CHECK(sm.n_sigmaT_Lfit == 0 && isnan(sm.sigmaT_Lfit) && isnan(sm.Kz_fit_Lfit));
  CHECK(isfinite(sm.Kz_fit) && sm.n_fit == 9);
  CHECK(strstr(sm.note, "no sample in the window has a fitted front") == NULL);

  /* no plug in any sample: NaN with zero counts, never an invented value,
   * and the note says why */
  for (int i = 0; i < N; i++) smp[i].front.ok = 0, smp[i].front.L_direct = 0.0;
  gp_summary_compute(smp, pr, N, &p, nu_m, 1, 1, phi0, 1, &sm);
  CHECK(sm.n_theta == 0 && isnan(sm.theta_deg));
  CHECK(sm.n_K == 0 && isnan(sm.Ky) && isnan(sm.Kz));
  CHECK(sm.n_fit == 0 && isnan(sm.Kz_fit));
  CHECK(isnan(sm.sigmaT) && isnan(sm.sigmaT_pred));
  CHECK(sm.nu_m_fallback == 1);
  CHECK(strstr(sm.note, "no sample with 2D <= L_direct <= 10D") != NULL);
  for (int i = 0; i < N; i++) gp_profile_free(&pr[i]);
  TEST_END();
}
