/* report/load.c: what the database holds for a job, read into arrays for
 * the figures (the job row, its samples, summary and profiles).  SQL
 * only: no drawing (fig_job.c, fig_sweep.c), no files (page.c). */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "grainpress/observe.h"
#include "queue/queue.h"
#include "report/figs.h"
#include "report/page.h"
#include "report/report.h"
#include "util/exit.h"

/* ---- what the database holds for a job ---------------------------------- */

void gp_rjob_free(rjob *j) {
  gp_free(j->smp);
  j->smp = NULL;
}

/* A failed statement of the report: GP_ERR_DB with SQLite's message. */
gp_rc gp_rdb_error(sqlite3 *d, gp_error *err, const char *what) {
  return gp_error_set(err, GP_ERR_DB, "database: %s: %s", what, sqlite3_errmsg(d));
}

double gp_rcol_d(sqlite3_stmt *st, int c) {
  return sqlite3_column_type(st, c) == SQLITE_NULL ? NAN : sqlite3_column_double(st, c);
}

/* Load job id: params, state, samples, summary.  *found 0 when unknown. */
gp_rc gp_rjob_load(gp_queue *q, int64_t id, rjob *j, int *found, gp_error *err) {
  sqlite3 *d = gp_queue_db(q);
  sqlite3_stmt *st = NULL;
  gp_rc rc;
  memset(j, 0, sizeof *j);
  if ((rc = gp_queue_get(q, id, &j->job, found, err)) != GP_OK || !*found) return rc;
  if (sqlite3_prepare_v2(d, "SELECT coalesce(snapshots, ''), coalesce(progress_s, 0), "
                         "(SELECT count(*) FROM profile_data WHERE job_id = ?1) "
                         "FROM jobs WHERE id = ?1", -1, &st, NULL) != SQLITE_OK)
    goto dberr;
  sqlite3_bind_int64(st, 1, id);
  if (sqlite3_step(st) != SQLITE_ROW) goto dberr;
  snprintf(j->snapfile, sizeof j->snapfile, "%s", (const char *)sqlite3_column_text(st, 0));
  j->progress_s = sqlite3_column_double(st, 1);
  j->nprof = (size_t)sqlite3_column_int64(st, 2);
  sqlite3_finalize(st);
  st = NULL;
  if (!j->snapfile[0] && j->job.p.snapshot_s[0]) {
    char dir[4096];
    gp_queue_job_dir(q, id, dir, sizeof dir);
    snprintf(j->snapfile, sizeof j->snapfile, "%.4000s/snapshots.h5", dir);
  }
  if (sqlite3_prepare_v2(d, "SELECT step, idx, coalesce(front_ok, 0), s, L, L_undisturbed, b, "
                         "tan_theta, sigma_p, L_direct FROM sample_data WHERE job_id = ?1 "
                         "ORDER BY step", -1, &st, NULL) != SQLITE_OK)
    goto dberr;
  sqlite3_bind_int64(st, 1, id);
  size_t cap = 0;
  int r;
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    if (j->ns == cap) {
      cap = cap ? 2 * cap : 64;
      j->smp = gp_realloc(j->smp, cap * sizeof *j->smp, "report samples");
    }
    rsmp *s = &j->smp[j->ns++];
    s->step = sqlite3_column_int64(st, 0);
    s->idx = sqlite3_column_int(st, 1);
    s->ok = sqlite3_column_int(st, 2);
    s->s = gp_rcol_d(st, 3);
    s->L = gp_rcol_d(st, 4);
    s->Lu = gp_rcol_d(st, 5);
    s->b = gp_rcol_d(st, 6);
    s->tt = gp_rcol_d(st, 7);
    s->sigma_p = gp_rcol_d(st, 8);
    s->L_direct = gp_rcol_d(st, 9);
    if (!isfinite(s->L)) s->ok = 0;
    s->P = isfinite(s->L_direct) && s->L_direct > 0 ? s->L_direct : NAN;
  }
  if (r != SQLITE_DONE) goto dberr;
  sqlite3_finalize(st);
  st = NULL;
  if (sqlite3_prepare_v2(d, "SELECT nu_m, phi0_measured, theta_deg, Kz_fit, Kz_fit_err, "
                         "Ls_slope, sigmaT, Kz_fit_meas, Kz_fit_meas_err FROM summaries "
                         "WHERE job_id = ?1", -1, &st, NULL) != SQLITE_OK)
    goto dberr;
  sqlite3_bind_int64(st, 1, id);
  if ((r = sqlite3_step(st)) == SQLITE_ROW) {
    j->sum.has = 1;
    j->sum.nu_m = gp_rcol_d(st, 0);
    j->sum.phi0 = gp_rcol_d(st, 1);
    j->sum.theta_deg = gp_rcol_d(st, 2);
    j->sum.Kz_fit = gp_rcol_d(st, 3);
    j->sum.Kz_fit_err = gp_rcol_d(st, 4);
    j->sum.Ls_slope = gp_rcol_d(st, 5);
    j->sum.sigmaT = gp_rcol_d(st, 6);
    j->sum.Kz_fit_meas = gp_rcol_d(st, 7);
    j->sum.Kz_fit_meas_err = gp_rcol_d(st, 8);
  } else if (r != SQLITE_DONE) {
    goto dberr;
  }
  sqlite3_finalize(st);
  const gp_params *p = &j->job.p;
  snprintf(j->label, sizeof j->label, "job %lld (D = %g, φ_0 = %g, I = %g)", (long long)id, p->D,
           p->phi0, p->I);
  if (strcmp(j->job.state, "done") != 0)
    snprintf(j->state, sizeof j->state, " [%s: s = %.3g of %g so far, drawn from what exists]",
             j->job.state, j->ns ? j->smp[j->ns - 1].s : 0.0, p->s_max);
  return GP_OK;
dberr:
  rc = gp_rdb_error(d, err, "report");
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_rprof_load(sqlite3 *d, int64_t id, int64_t step, rprof *pr, gp_error *err) {
  sqlite3_stmt *st = NULL;
  size_t cap = 0;
  int r;
  pr->v = NULL;
  pr->n = 0;
  if (sqlite3_prepare_v2(d, "SELECT x, nu, sxx, syy, szz, Z, Ky, Kz, mu, alpha FROM "
                         "profile_data WHERE job_id = ?1 AND step = ?2 ORDER BY k", -1, &st,
                         NULL) != SQLITE_OK)
    return gp_rdb_error(d, err, "report profiles");
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_int64(st, 2, step);
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    if (pr->n == cap) {
      cap = cap ? 2 * cap : 256;
      pr->v = gp_realloc(pr->v, cap * sizeof *pr->v, "report profile");
    }
    for (int c = 0; c < PNCOL; c++) pr->v[pr->n][c] = gp_rcol_d(st, c);
    pr->n++;
  }
  gp_rc rc = r == SQLITE_DONE ? GP_OK : gp_rdb_error(d, err, "report profiles");
  sqlite3_finalize(st);
  return rc;
}
