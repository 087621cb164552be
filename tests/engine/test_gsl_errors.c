/* test_gsl_errors.c: GSL errors become error codes and NaN with a message,
 * never an abort ("GSL's default error handler aborts the process:
 * switch it off and turn GSL errors into job errors").
 *
 * Each case runs in a forked child that starts with GSL's default handler
 * (abort) put back, so a path that forgets to switch it off dies by SIGABRT
 * and the parent sees it.  The control case shows that the harness does see
 * an abort: a raw GSL error under the default handler kills the child. */
#define _POSIX_C_SOURCE 200809L
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "gp_test.h"
#include "grainpress/observe.h"
#include "grainpress/run.h"

/* A call that makes GSL raise an error (n < p): GSL_ERROR under the default
 * handler aborts; with the handler off it returns NULL. */
static int raw_gsl_error(void) {
  gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust,
                                                                 &fp, 0, 1);
  if (w) gsl_multifit_nlinear_free(w);
  return w == NULL;
}

static gp_params fit_params(void) {
  gp_params p;
  gp_params_defaults(&p); /* mu_t 0.4 enters the model */
  p.D = 5.0;
  p.W = 20.0;
  return p;
}

/* Fronts so far away (L = 1e300) that the model overflows: the K_z fit's QR
 * factorisation raises a GSL error (qrpt.c: "rank must have 0 < rank <= N"). */
static int case_fit(void) {
  gp_params p = fit_params();
  double L[2] = {1e300, 2e300}, s[2] = {1, 2}, kz = 0, kerr = 0;
  gp_error e;
  memset(&e, 0, sizeof e);
  gp_rc rc = gp_fit_kz(L, s, 2, &p, 0.6, 0.5, tan(10.0 * M_PI / 180.0), &kz, &kerr, &e);
  int ok = rc == GP_ERR_NUMERIC && isnan(kz) && isnan(kerr) && strstr(e.msg, "K_z fit: GSL");
  if (!ok) fprintf(stderr, "fit: rc %d kz %g msg '%s'\n", (int)rc, kz, e.msg);
  return ok;
}

/* The same failure inside the summary: K_z_fit is NaN, the note says why,
 * the values that do not depend on the fit are there. */
static int case_summary(void) {
  gp_params p = fit_params();
  enum { N = 6 };
  gp_sample smp[N];
  gp_profile pr[N];
  memset(smp, 0, sizeof smp);
  memset(pr, 0, sizeof pr);
  for (int i = 0; i < N; i++) {
    smp[i].step = 100 * i;
    smp[i].s = i;
    smp[i].max_overlap = 0.01;
    smp[i].sigma_p = NAN; /* the in-window samples stay out of the fit */
    smp[i].front.ok = 1;
    smp[i].front.theta_deg = 10.0;
    smp[i].front.L_direct = smp[i].front.L = 2.0 * p.D + 5.0 * i;
  }
  smp[4].front.L_direct = 1e300; /* two plugs out of the window, in the fit */
  smp[4].sigma_p = 1;
  smp[5].front.L_direct = 2e300;
  smp[5].sigma_p = 2;
  gp_summary sum;
  gp_summary_compute(smp, pr, N, &p, 0.6, 0, 3, 0.5, 1, &sum);
  int ok = isnan(sum.Kz_fit) && isnan(sum.Kz_fit_err) && sum.n_fit == 2 &&
           strstr(sum.note, "K_z fit: GSL") != NULL && fabs(sum.theta_deg - 10.0) < 1e-12 &&
           sum.n_theta == 4 && isfinite(sum.sigmaT_pred) && sum.n_samples == N;
  if (!ok)
    fprintf(stderr, "summary: Kz_fit %g n_fit %d theta %g n_theta %d note '%s'\n", sum.Kz_fit,
            sum.n_fit, sum.theta_deg, sum.n_theta, sum.note);
  /* a good fit leaves no note about itself (sigma_T measured is missing:
   * these samples have no profiles) */
  smp[4].front.L_direct = 12.0; /* paired with the middles 18.5 and 13 */
  smp[4].sigma_p = gp_model_sigma_p(&p, 0.6, 0.5, tan(10.0 * M_PI / 180.0), 0.6, 18.5);
  smp[5].front.L_direct = 14.0;
  smp[5].sigma_p = gp_model_sigma_p(&p, 0.6, 0.5, tan(10.0 * M_PI / 180.0), 0.6, 13.0);
  gp_summary_compute(smp, pr, N, &p, 0.6, 0, 3, 0.5, 1, &sum);
  if (!(fabs(sum.Kz_fit - 0.6) < 1e-6) || strstr(sum.note, "K_z fit:") ||
      !strstr(sum.note, "no measured sigma_T")) {
    fprintf(stderr, "summary, good fit: Kz_fit %g note '%s'\n", sum.Kz_fit, sum.note);
    ok = 0;
  }
  return ok;
}

/* Creating a job's simulation switches the handler off for the whole
 * process: every worker (and each one `work --jobs N` forks) creates one
 * (gp_run_create or a checkpoint load) before any GSL call of the job. */
static int case_sim_create(void) {
  gp_params p;
  gp_error e;
  gp_run *r = NULL;
  gp_params_defaults(&p);
  p.D = 2;
  p.W = 4;
  p.phi0 = 0.3;
  p.s_max = 1;
  if (gp_params_resolve(&p, &e) != GP_OK || gp_run_create(&p, 1, &r, &e) != GP_OK) {
    fprintf(stderr, "sim: %s\n", e.msg);
    return 0;
  }
  gp_run_destroy(r);
  return raw_gsl_error();
}

static int case_raw(void) { return raw_gsl_error(); }

/* Run fn in a child that has GSL's default (aborting) handler.  Returns the
 * child's wait status. */
static int in_child(int (*fn)(void)) {
  fflush(NULL);
  pid_t pid = fork();
  if (pid == 0) {
    gsl_set_error_handler(NULL); /* the default: print and abort() */
    signal(SIGABRT, SIG_DFL);
    _exit(fn() ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

static int aborted(int status) { return WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT; }
static int passed(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

int main(void) {
  fprintf(stderr, "(the control case makes GSL print an error and abort a child)\n");
  CHECK(aborted(in_child(case_raw))); /* the harness sees an abort */
  int st = in_child(case_fit);
  CHECK(passed(st) && !aborted(st));
  st = in_child(case_summary);
  CHECK(passed(st) && !aborted(st));
  st = in_child(case_sim_create);
  CHECK(passed(st) && !aborted(st));
  TEST_END();
}
