/* queue/store.c: samples, profiles and summaries as rows.  NaN values are
 * stored as NULL (SQLite's own rule for bound NaN, made explicit here). */
#include "queue/store.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gp_revision.h" /* GP_GIT_REVISION, written at build time */
#include "grainpress/alloc.h"

static void bind_d(sqlite3_stmt *st, int k, double v) {
  if (isfinite(v)) sqlite3_bind_double(st, k, v);
  else sqlite3_bind_null(st, k);
}

static const char SAMPLE_SQL[] =
    "INSERT INTO sample_data (job_id, step, idx, t, s, sigma_p, sigma_p_now, max_overlap, "
    "ekin, n_contacts, top_contact_x, front_ok, npoints, b, tan_theta, theta_deg, L, "
    "L_undisturbed, resid, L_direct, L_top, final, mu_mob_plates, mu_mob_piston, "
    "overlap_peak, n_outside) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, "
    "?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26) "
    "ON CONFLICT (job_id, step) DO UPDATE SET idx = excluded.idx, "
    "t = excluded.t, s = excluded.s, sigma_p = excluded.sigma_p, "
    "sigma_p_now = excluded.sigma_p_now, max_overlap = excluded.max_overlap, "
    "ekin = excluded.ekin, n_contacts = excluded.n_contacts, "
    "top_contact_x = excluded.top_contact_x, front_ok = excluded.front_ok, "
    "npoints = excluded.npoints, b = excluded.b, tan_theta = excluded.tan_theta, "
    "theta_deg = excluded.theta_deg, L = excluded.L, L_undisturbed = excluded.L_undisturbed, "
    "resid = excluded.resid, L_direct = excluded.L_direct, L_top = excluded.L_top, "
    "final = excluded.final, mu_mob_plates = excluded.mu_mob_plates, "
    "mu_mob_piston = excluded.mu_mob_piston, overlap_peak = excluded.overlap_peak, "
    "n_outside = excluded.n_outside";

static gp_rc sample_put(gp_queue *q, sqlite3_stmt *st, int64_t id, size_t idx,
                        const gp_sample *s, const gp_front *f, int final, gp_error *err) {
  sqlite3_reset(st);
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_int64(st, 2, s->step);
  sqlite3_bind_int64(st, 3, (sqlite3_int64)idx);
  bind_d(st, 4, s->t);
  bind_d(st, 5, s->s);
  bind_d(st, 6, s->sigma_p);
  bind_d(st, 7, s->sigma_p_now);
  bind_d(st, 8, s->max_overlap);
  bind_d(st, 9, s->ekin);
  bind_d(st, 10, s->n_contacts);
  bind_d(st, 11, s->top_contact_x);
  sqlite3_bind_int(st, 12, f->ok);
  sqlite3_bind_int(st, 13, f->npoints);
  bind_d(st, 14, f->b);
  bind_d(st, 15, f->tan_theta);
  bind_d(st, 16, f->theta_deg);
  bind_d(st, 17, f->L);
  bind_d(st, 18, f->L_undisturbed);
  bind_d(st, 19, f->resid);
  bind_d(st, 20, f->L_direct);
  bind_d(st, 21, f->L_top);
  sqlite3_bind_int(st, 22, final);
  bind_d(st, 23, s->mu_mob_plates);
  bind_d(st, 24, s->mu_mob_piston);
  bind_d(st, 25, s->overlap_peak);
  bind_d(st, 26, s->n_outside);
  return gp_queue_step_done(q, st, "write sample", err);
}

/* The n pending sample rows of run, with their provisional fronts. */
static gp_rc pending_put(gp_queue *q, int64_t id, const gp_run *run, const gp_pending *pend,
                         size_t n, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  if (!n) return GP_OK;
  if ((rc = gp_queue_prepare(q, SAMPLE_SQL, &st, "write sample", err)) != GP_OK) goto end;
  const gp_observer *o = gp_run_observer(run);
  for (size_t i = 0; i < n && rc == GP_OK; i++)
    rc = sample_put(q, st, id, pend[i].idx, gp_observer_get(o, pend[i].idx), &pend[i].front, 0,
                    err);
end:
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_store_progress(gp_queue *q, int64_t id, const char *worker, double lease_s,
                        const gp_run *run, const gp_pending *pend, size_t n,
                        const gp_progress *pr, int *mine, gp_error *err) {
  *mine = 0;
  gp_rc rc = gp_queue_begin(q, err);
  if (rc != GP_OK) return rc;
  if ((rc = gp_queue_heartbeat(q, id, worker, lease_s, pr, mine, err)) == GP_OK && *mine)
    rc = pending_put(q, id, run, pend, n, err);
  return gp_queue_end(q, rc, err);
}

static gp_rc profiles_put(gp_queue *q, int64_t id, const gp_observer *o, gp_error *err) {
  sqlite3_stmt *st = NULL, *del = NULL;
  gp_rc rc = GP_OK;
  char sql[2048], cols[1024] = "", marks[512] = "";
  size_t cl = 0, ml = 0;
  for (int f = 0; f < GP_NFIELDS; f++) {
    cl += (size_t)snprintf(cols + cl, sizeof cols - cl, ", \"%s\"", gp_field_name((gp_field)f));
    ml += (size_t)snprintf(marks + ml, sizeof marks - ml, ", ?%d", f + 5);
  }
  snprintf(sql, sizeof sql, "INSERT INTO profile_data (job_id, step, k, x%s) "
           "VALUES (?1, ?2, ?3, ?4%s)", cols, marks);
  if ((rc = gp_queue_prepare(q, "DELETE FROM profile_data WHERE job_id = ?", &del,
                             "write profiles", err)) != GP_OK ||
      (rc = gp_queue_prepare(q, sql, &st, "write profiles", err)) != GP_OK)
    goto end;
  sqlite3_bind_int64(del, 1, id);
  if ((rc = gp_queue_step_done(q, del, "write profiles", err)) != GP_OK) goto end;
  size_t ns = gp_observer_count(o);
  for (size_t i = 0; i < ns; i++) {
    const gp_sample *s = gp_observer_get(o, i);
    const gp_profile *pr = gp_observer_profile(o, i);
    if (!pr) continue;
    for (size_t k = 0; k < pr->nbins; k++) {
      sqlite3_reset(st);
      sqlite3_bind_int64(st, 1, id);
      sqlite3_bind_int64(st, 2, s->step);
      sqlite3_bind_int64(st, 3, (sqlite3_int64)k);
      sqlite3_bind_double(st, 4, ((double)k + 0.5) * pr->dx);
      for (int f = 0; f < GP_NFIELDS; f++) bind_d(st, f + 5, gp_profile_at(pr, k, (gp_field)f));
      if ((rc = gp_queue_step_done(q, st, "write profiles", err)) != GP_OK) goto end;
    }
  }
end:
  sqlite3_finalize(st);
  sqlite3_finalize(del);
  return rc;
}

gp_rc gp_store_fail(gp_queue *q, int64_t id, const char *worker, const gp_run *run,
                    const gp_pending *pend, size_t n, const char *msg, gp_error *err) {
  int mine = 0;
  gp_rc rc = gp_queue_begin(q, err);
  if (rc != GP_OK) return rc;
  if ((rc = gp_queue_mark_failed(q, id, worker, msg, &mine, err)) == GP_OK && mine && run &&
      (rc = pending_put(q, id, run, pend, n, err)) == GP_OK)
    rc = profiles_put(q, id, gp_run_observer(run), err);
  rc = gp_queue_end(q, rc, err);
  /* the rows did not go in (a full disk): the failed state alone, which
   * needs far less room */
  if (rc != GP_OK && mine && run) rc = gp_queue_fail(q, id, worker, msg, err);
  return rc;
}

static gp_rc summary_put(gp_queue *q, int64_t id, const gp_summary *m, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  if ((rc = gp_queue_prepare(q,
                         "INSERT OR REPLACE INTO summaries (job_id, nu_m, nu_m_fallback, "
                         "phi0_measured, theta_deg, theta_std, n_theta, Ls_slope, Ls_slope_err, "
                         "Ls_predicted, n_Ls, Ky, Ky_std, Kz, Kz_std, n_K, Kz_fit, Kz_fit_err, "
                         "n_fit, sigmaT, sigmaT_std, sigmaT_pred, n_sigmaT, alpha, Z, n_plug, "
                         "max_overlap, n_samples, engine_version, Ls_resid, Ls_fit_slope, "
                         "Ls_fit_slope_err, n_Ls_fit, Kz_fit_meas, Kz_fit_meas_err, Kz_fit_abs, "
                         "Kz_fit_abs_err, L_direct_max, note, sigmaT_Lfit, sigmaT_Lfit_std, "
                         "n_sigmaT_Lfit, Kz_fit_Lfit, Kz_fit_Lfit_err, mu_mob_plates, "
                         "mu_mob_plates_std, n_mob, mu_mob_piston, mu_mob_piston_std, "
                         "n_mob_piston, overlap_peak, n_outside_max) VALUES (?1, ?2, ?3, ?4, ?5, "
                         "?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, "
                         "?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, ?29, ?30, ?31, ?32, ?33, "
                         "?34, ?35, ?36, ?37, ?38, ?39, ?40, ?41, ?42, ?43, ?44, ?45, ?46, ?47, "
                         "?48, ?49, ?50, ?51, ?52)",
                         &st, "write summary", err)) != GP_OK)
    goto end;
  sqlite3_bind_int64(st, 1, id);
  bind_d(st, 2, m->nu_m);
  sqlite3_bind_int(st, 3, m->nu_m_fallback);
  bind_d(st, 4, m->phi0);
  bind_d(st, 5, m->theta_deg);
  bind_d(st, 6, m->theta_std);
  sqlite3_bind_int(st, 7, m->n_theta);
  bind_d(st, 8, m->Ls_slope);
  bind_d(st, 9, m->Ls_slope_err);
  bind_d(st, 10, m->Ls_predicted);
  sqlite3_bind_int(st, 11, m->n_Ls);
  bind_d(st, 12, m->Ky);
  bind_d(st, 13, m->Ky_std);
  bind_d(st, 14, m->Kz);
  bind_d(st, 15, m->Kz_std);
  sqlite3_bind_int(st, 16, m->n_K);
  bind_d(st, 17, m->Kz_fit);
  bind_d(st, 18, m->Kz_fit_err);
  sqlite3_bind_int(st, 19, m->n_fit);
  bind_d(st, 20, m->sigmaT);
  bind_d(st, 21, m->sigmaT_std);
  bind_d(st, 22, m->sigmaT_pred);
  sqlite3_bind_int(st, 23, m->n_sigmaT);
  bind_d(st, 24, m->alpha);
  bind_d(st, 25, m->Z);
  sqlite3_bind_int(st, 26, m->n_plug);
  bind_d(st, 27, m->max_overlap);
  sqlite3_bind_int(st, 28, m->n_samples);
  sqlite3_bind_text(st, 29, GP_VERSION " " GP_GIT_REVISION, -1, SQLITE_STATIC);
  bind_d(st, 30, m->Ls_resid);
  bind_d(st, 31, m->Ls_fit_slope);
  bind_d(st, 32, m->Ls_fit_slope_err);
  sqlite3_bind_int(st, 33, m->n_Ls_fit);
  bind_d(st, 34, m->Kz_fit_meas);
  bind_d(st, 35, m->Kz_fit_meas_err);
  bind_d(st, 36, m->Kz_fit_abs);
  bind_d(st, 37, m->Kz_fit_abs_err);
  bind_d(st, 38, m->L_direct_max);
  if (m->note[0]) sqlite3_bind_text(st, 39, m->note, -1, SQLITE_TRANSIENT);
  else sqlite3_bind_null(st, 39);
  bind_d(st, 40, m->sigmaT_Lfit);
  bind_d(st, 41, m->sigmaT_Lfit_std);
  sqlite3_bind_int(st, 42, m->n_sigmaT_Lfit);
  bind_d(st, 43, m->Kz_fit_Lfit);
  bind_d(st, 44, m->Kz_fit_Lfit_err);
  bind_d(st, 45, m->mu_mob_plates);
  bind_d(st, 46, m->mu_mob_plates_std);
  sqlite3_bind_int(st, 47, m->n_mob);
  bind_d(st, 48, m->mu_mob_piston);
  bind_d(st, 49, m->mu_mob_piston_std);
  sqlite3_bind_int(st, 50, m->n_mob_piston);
  bind_d(st, 51, m->overlap_peak);
  bind_d(st, 52, m->n_outside_max);
  rc = gp_queue_step_done(q, st, "write summary", err);
end:
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_store_finish(gp_queue *q, int64_t id, const char *worker, const gp_run *run,
                      const gp_summary *sum, int *mine, gp_error *err) {
  sqlite3_stmt *st = NULL, *d = NULL;
  *mine = 0;
  gp_rc rc = gp_queue_begin(q, err);
  if (rc != GP_OK) return rc;
  if ((rc = gp_queue_finish(q, id, worker, mine, err)) != GP_OK || !*mine) goto end;
  if ((rc = gp_queue_prepare(q, SAMPLE_SQL, &st, "write sample", err)) != GP_OK) goto end;
  const gp_observer *o = gp_run_observer(run);
  size_t ns = gp_observer_count(o);
  for (size_t i = 0; i < ns; i++) {
    const gp_sample *s = gp_observer_get(o, i);
    if ((rc = sample_put(q, st, id, i, s, &s->front, 1, err)) != GP_OK) goto end;
  }
  /* Rows of steps this run does not have (none unless the run changed). */
  if ((rc = gp_queue_prepare(q, "DELETE FROM sample_data WHERE job_id = ? AND final = 0", &d,
                             "clean samples", err)) != GP_OK)
    goto end;
  sqlite3_bind_int64(d, 1, id);
  if ((rc = gp_queue_step_done(q, d, "clean samples", err)) != GP_OK) goto end;
  if ((rc = profiles_put(q, id, o, err)) != GP_OK) goto end;
  if ((rc = summary_put(q, id, sum, err)) != GP_OK) goto end;
  char detail[128];
  snprintf(detail, sizeof detail, "%zu samples", ns);
  rc = gp_queue_event(q, id, worker, "finished", detail, err);
end:
  sqlite3_finalize(st);
  sqlite3_finalize(d);
  return gp_queue_end(q, rc, err);
}

/* Column c of st as a double, NaN for NULL (the store's rule for NaN). */
static double col_d(sqlite3_stmt *st, int c) {
  return sqlite3_column_type(st, c) == SQLITE_NULL ? NAN : sqlite3_column_double(st, c);
}

/* The samples and profiles of job id, read back into o in step order. */
static gp_rc observer_load(gp_queue *q, int64_t id, const gp_params *p, gp_observer *o,
                           gp_error *err) {
  sqlite3_stmt *ss = NULL, *ps = NULL;
  gp_profile pr = {0, 0.0, NULL};
  gp_rc rc = GP_OK;
  if ((rc = gp_queue_prepare(q,
                             "SELECT step, t, s, sigma_p, sigma_p_now, max_overlap, ekin, "
                             "n_contacts, top_contact_x, mu_mob_plates, mu_mob_piston, "
                             "overlap_peak, n_outside "
                             "FROM sample_data WHERE job_id = ?1 "
                             "ORDER BY step",
                             &ss, "read samples", err)) != GP_OK)
    goto end;
  char sql[1024], cols[768] = "";
  size_t cl = 0;
  for (int f = 0; f < GP_NFIELDS; f++)
    cl += (size_t)snprintf(cols + cl, sizeof cols - cl, ", \"%s\"", gp_field_name((gp_field)f));
  snprintf(sql, sizeof sql,
           "SELECT k%s FROM profile_data WHERE job_id = ?1 AND step = ?2 ORDER BY k", cols);
  if ((rc = gp_queue_prepare(q, sql, &ps, "read profiles", err)) != GP_OK) goto end;
  sqlite3_bind_int64(ss, 1, id);
  int r;
  while ((r = sqlite3_step(ss)) == SQLITE_ROW) {
    gp_sample smp;
    memset(&smp, 0, sizeof smp);
    smp.step = sqlite3_column_int64(ss, 0);
    smp.t = col_d(ss, 1);
    smp.s = col_d(ss, 2);
    smp.sigma_p = col_d(ss, 3);
    smp.sigma_p_now = col_d(ss, 4);
    smp.max_overlap = col_d(ss, 5);
    smp.ekin = col_d(ss, 6);
    smp.n_contacts = col_d(ss, 7);
    smp.top_contact_x = col_d(ss, 8);
    smp.mu_mob_plates = col_d(ss, 9);
    smp.mu_mob_piston = col_d(ss, 10);
    smp.overlap_peak = sqlite3_column_double(ss, 11); /* NULL (before the column): 0 */
    smp.n_outside = sqlite3_column_double(ss, 12);
    /* the profile: bins 0 .. n-1 in order, none missing */
    sqlite3_reset(ps);
    sqlite3_bind_int64(ps, 1, id);
    sqlite3_bind_int64(ps, 2, smp.step);
    size_t nb = 0;
    while ((r = sqlite3_step(ps)) == SQLITE_ROW) {
      if (sqlite3_column_int64(ps, 0) != (sqlite3_int64)nb) {
        rc = gp_error_set(err, GP_ERR_CORRUPT, "job %lld step %lld: profile bin %lld missing",
                          (long long)id, (long long)smp.step, (long long)nb);
        goto end;
      }
      if (nb == pr.nbins) { /* one buffer for every sample, grown when a profile is longer */
        pr.nbins = pr.nbins ? 2 * pr.nbins : 256;
        pr.v = gp_realloc(pr.v, pr.nbins * GP_NFIELDS * sizeof(double), "profile rows");
      }
      for (int f = 0; f < GP_NFIELDS; f++) pr.v[nb * GP_NFIELDS + (size_t)f] = col_d(ps, f + 1);
      nb++;
    }
    if (r != SQLITE_DONE) {
      rc = gp_queue_error(q, err, "read profiles");
      goto end;
    }
    if (nb == 0) {
      rc = gp_error_set(err, GP_ERR_CORRUPT, "job %lld step %lld: sample without a profile",
                        (long long)id, (long long)smp.step);
      goto end;
    }
    gp_profile view = {nb, p->cg_dx, pr.v};
    if ((rc = gp_observer_restore(o, &smp, &view, err)) != GP_OK) goto end;
  }
  if (r != SQLITE_DONE) rc = gp_queue_error(q, err, "read samples");
end:
  gp_profile_free(&pr);
  sqlite3_finalize(ss);
  sqlite3_finalize(ps);
  return rc;
}

gp_rc gp_store_resummarize(gp_queue *q, int64_t id, gp_summary *sum, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_observer *o = NULL;
  int found = 0;
  gp_job job;
  gp_rc rc = gp_queue_begin(q, err);
  if (rc != GP_OK) return rc;
  if ((rc = gp_queue_get(q, id, &job, &found, err)) != GP_OK) goto end;
  if (!found) {
    rc = gp_error_set(err, GP_ERR_INVALID, "job %lld: no such job", (long long)id);
    goto end;
  }
  if (strcmp(job.state, "done") != 0) {
    rc = gp_error_set(err, GP_ERR_INVALID, "job %lld is %s: only done jobs have a summary",
                      (long long)id, job.state);
    goto end;
  }
  o = gp_observer_create(&job.p);
  if ((rc = observer_load(q, id, &job.p, o, err)) != GP_OK) goto end;
  if ((rc = gp_observer_analyse(o, sum, err)) != GP_OK) goto end;
  if ((rc = gp_queue_prepare(q, SAMPLE_SQL, &st, "write sample", err)) != GP_OK) goto end;
  size_t ns = gp_observer_count(o);
  for (size_t i = 0; i < ns; i++) {
    const gp_sample *s = gp_observer_get(o, i);
    if ((rc = sample_put(q, st, id, i, s, &s->front, 1, err)) != GP_OK) goto end;
  }
  if ((rc = summary_put(q, id, sum, err)) != GP_OK) goto end;
  char detail[600];
  snprintf(detail, sizeof detail, "%zu samples, by " GP_VERSION " " GP_GIT_REVISION "%s%.500s",
           ns, sum->note[0] ? "; note: " : "", sum->note);
  rc = gp_queue_event(q, id, NULL, "summarized", detail, err);
end:
  sqlite3_finalize(st);
  gp_observer_destroy(o);
  return gp_queue_end(q, rc, err);
}
