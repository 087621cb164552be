/* test_summary_kz_methods.c: the K_z fits of the summary on synthetic runs
 * with a known K_z ("The paper's methods").
 *  1. Mid-interval pairing: the piston stress of a sample is the mean of the
 *     model over the interval since the previous sample (as the worker
 *     measures it) while the plug grows linearly.  Paired with L at the
 *     middle of the interval the fit recovers K_z; paired with L at the
 *     interval's end (the old recipe) it is biased, which this test also
 *     shows, so it would fail if the pairing went back.
 *  2. The fit with the measured sigma_T: data made with a threshold stress
 *     twice the predicted one; the summary's Kz_fit_meas (sigma_T measured
 *     from the profiles) recovers K_z, the predicted-sigma_T fit does not.
 *  3. Relative and absolute residuals agree on exact data and stay close on
 *     data with 3% noise. */
#include <gsl/gsl_math.h>
#include <math.h>
#include <string.h>

#include "gp_test.h"
#include "grainpress/observe.h"

enum { N = 60, NB = 200 };

static gp_params params(double D) {
  gp_params p = {0};
  p.D = D;
  p.W = 10.0;
  p.mu_t = 0.4;
  p.mu_t_wall = p.mu_t_piston = GP_PARAM_UNSET; /* the walls as rough as the grains */
  p.cg_width = 1.0;
  p.cg_dx = 0.5;
  return p;
}

/* Plug length at piston travel s: none until s0, then L = s - s0. */
static double plug(double s, double s0) { return s > s0 ? s - s0 : 0.0; }

/* Mean of the model with threshold sigma_T over s in [a, b] (midpoint rule). */
static double interval_mean(const gp_params *p, double nu_m, double sigma_T, double kz,
                            double a, double b, double s0) {
  const int K = 2000;
  double sum = 0.0;
  for (int k = 0; k < K; k++) {
    double s = a + (b - a) * (k + 0.5) / K;
    sum += gp_model_sigma_p_T(p, nu_m, sigma_T, kz, plug(s, s0));
  }
  return sum / K;
}

/* A run: samples every ds, direct plug length plug(s), fitted fronts with
 * angle theta, sigma_p the interval mean; profiles with sigma_xx = sxx_L
 * everywhere (so sigma_T measured = sxx_L) and K fields set. */
static void make_run(const gp_params *p, double nu_m, double sigma_T, double kz, double ds,
                     double s0, double sxx_L, double theta_deg, gp_sample *smp,
                     gp_profile *pr) {
  memset(smp, 0, N * sizeof *smp);
  for (int i = 0; i < N; i++) {
    gp_sample *s = &smp[i];
    s->step = i;
    s->s = s->t = ds * i;
    s->front.L_direct = plug(s->s, s0);
    s->front.ok = s->front.L_direct > 0.0;
    s->front.L = s->front.ok ? s->front.L_direct : NAN;
    s->front.theta_deg = theta_deg;
    s->sigma_p = i ? interval_mean(p, nu_m, sigma_T, kz, s->s - ds, s->s, s0) : 0.0;
    gp_profile_init(&pr[i], NB, 0.5);
    for (size_t k = 0; k < NB; k++) {
      double *b = pr[i].v + k * GP_NFIELDS;
      b[GP_F_SXX] = sxx_L;
      b[GP_F_KY] = 0.7;
      b[GP_F_KZ] = 0.6;
      b[GP_F_ALPHA] = 1.0;
      b[GP_F_Z] = 4.0;
    }
  }
}

int main(void) {
  const double nu_m = 0.58, phi0 = 0.5, kz = 0.6, theta = 8.0;
  const double tt = tan(theta * M_PI / 180.0);
  gp_sample smp[N];
  gp_profile pr[N];
  gp_summary sm;

  /* 1. mid-interval pairing, D = 2 (where the end-pairing bias is largest) */
  {
    gp_params p = params(2.0);
    double sT = gp_sigma_t_pred(&p, nu_m, phi0, tt);
    make_run(&p, nu_m, sT, kz, 0.5, 3.0, sT, theta, smp, pr);
    gp_summary_compute(smp, pr, N, &p, nu_m, 0, 1, phi0, 1, &sm);
    CHECK(sm.n_fit > 40);
    CHECK_NEAR(sm.Kz_fit, kz, 0.003);
    /* the same data paired with L at the interval's end */
    double L[N], s[N], kz_end = NAN, kz_end_err = NAN;
    gp_error e;
    for (int i = 0; i < N; i++) {
      L[i] = smp[i].front.L_direct;
      s[i] = smp[i].sigma_p;
    }
    CHECK(gp_fit_kz(L + 1, s + 1, N - 1, &p, nu_m, phi0, tt, &kz_end, &kz_end_err, &e) == GP_OK);
    fprintf(stderr, "pairing at D = 2: mid %.5f, end %.5f (true %.2f)\n", sm.Kz_fit, kz_end, kz);
    CHECK(fabs(kz_end - kz) > 3.0 * fabs(sm.Kz_fit - kz));
    CHECK(fabs(kz_end - kz) > 0.005); /* the old recipe's bias is real (1.5% here) */
    /* the pairs themselves: middles of consecutive plug lengths */
    double pl[N], ps[N];
    size_t m = gp_summary_fit_pairs(smp, N, pl, ps);
    CHECK(m == N - 1);
    CHECK_NEAR(pl[9], 0.5 * (smp[9].front.L_direct + smp[10].front.L_direct), 1e-15);
    CHECK(ps[9] == smp[10].sigma_p);
    for (int i = 0; i < N; i++) gp_profile_free(&pr[i]);
  }

  /* 2. measured sigma_T twice the predicted one, D = 5 */
  {
    gp_params p = params(5.0);
    double sT_pred = gp_sigma_t_pred(&p, nu_m, phi0, tt), sT = 2.0 * sT_pred;
    make_run(&p, nu_m, sT, kz, 0.5, 10.0, sT, theta, smp, pr);
    gp_summary_compute(smp, pr, N, &p, nu_m, 0, 1, phi0, 1, &sm);
    CHECK_REL(sm.sigmaT, sT, 1e-12);
    CHECK_REL(sm.sigmaT_pred, sT_pred, 1e-12);
    CHECK_NEAR(sm.Kz_fit_meas, kz, 0.003);
    CHECK(isfinite(sm.Kz_fit_meas_err) && sm.Kz_fit_meas_err < 0.01);
    CHECK(fabs(sm.Kz_fit - kz) > 0.03); /* the predicted sigma_T misleads the fit */
    fprintf(stderr, "measured sigma_T: Kz_fit_meas %.5f, Kz_fit %.5f (true %.2f)\n",
            sm.Kz_fit_meas, sm.Kz_fit, kz);
    /* directly, on exact model values: to fit precision */
    double L[8], s[8], k = NAN, ke = NAN;
    gp_error e;
    for (int i = 0; i < 8; i++) {
      L[i] = 10.0 + 4.0 * i;
      s[i] = gp_model_sigma_p_T(&p, nu_m, sT, kz, L[i]);
    }
    CHECK(gp_fit_kz_general(L, s, 8, &p, nu_m, sT, 0, &k, &ke, &e) == GP_OK);
    CHECK_NEAR(k, kz, 1e-6);
    CHECK(gp_fit_kz_general(L, s, 8, &p, nu_m, sT, 1, &k, &ke, &e) == GP_OK);
    CHECK_NEAR(k, kz, 1e-6);
    /* the predicted-sigma_T model is the general one at sigma_T predicted */
    CHECK_REL(gp_model_sigma_p(&p, nu_m, phi0, tt, kz, 20.0),
              gp_model_sigma_p_T(&p, nu_m, sT_pred, kz, 20.0), 1e-12);
    /* a missing sigma_T is refused with its value named */
    CHECK(gp_fit_kz_general(L, s, 8, &p, nu_m, NAN, 0, &k, &ke, &e) == GP_ERR_INVALID);
    CHECK(strstr(e.msg, "sigma_T") != NULL && isnan(k));
    for (int i = 0; i < N; i++) gp_profile_free(&pr[i]);
  }

  /* 3. relative against absolute residuals on noisy data */
  {
    gp_params p = params(5.0);
    double sT = gp_sigma_t_pred(&p, nu_m, phi0, tt);
    double L[30], s[30], kr = NAN, ka = NAN, er, ea;
    gp_error e;
    for (int i = 0; i < 30; i++) {
      L[i] = 10.0 + 1.3 * i;
      double noise = 0.03 * sin(12.9898 * i + 78.233); /* deterministic, +-3% */
      s[i] = gp_model_sigma_p_T(&p, nu_m, sT, kz, L[i]) * (1.0 + noise);
    }
    CHECK(gp_fit_kz_general(L, s, 30, &p, nu_m, sT, 0, &kr, &er, &e) == GP_OK);
    CHECK(gp_fit_kz_general(L, s, 30, &p, nu_m, sT, 1, &ka, &ea, &e) == GP_OK);
    fprintf(stderr, "noisy: relative %.5f +- %.5f, absolute %.5f +- %.5f\n", kr, er, ka, ea);
    CHECK_NEAR(kr, kz, 0.01);
    CHECK_NEAR(ka, kz, 0.01);
    CHECK(er > 0.0 && ea > 0.0);
  }
  TEST_END();
}
