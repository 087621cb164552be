/* store.c: samples, profiles and summaries as rows.  NaN values are
 * stored as NULL (SQLite's own rule for bound NaN, made explicit here). */
#include "store.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "grainpress/alloc.h"

static void bind_d(sqlite3_stmt *st, int k, double v) {
  if (isfinite(v)) sqlite3_bind_double(st, k, v);
  else sqlite3_bind_null(st, k);
}

static const char SAMPLE_SQL[] =
    "INSERT INTO sample_data (job_id, step, idx, t, s, sigma_p, sigma_p_now, max_overlap, "
    "ekin, n_contacts, top_contact_x, front_ok, npoints, b, tan_theta, theta_deg, L, "
    "L_undisturbed, resid, L_direct, L_top, final) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, "
    "?19, ?20, ?21, ?22) ON CONFLICT (job_id, step) DO UPDATE SET idx = excluded.idx, "
    "t = excluded.t, s = excluded.s, sigma_p = excluded.sigma_p, "
    "sigma_p_now = excluded.sigma_p_now, max_overlap = excluded.max_overlap, "
    "ekin = excluded.ekin, n_contacts = excluded.n_contacts, "
    "top_contact_x = excluded.top_contact_x, front_ok = excluded.front_ok, "
    "npoints = excluded.npoints, b = excluded.b, tan_theta = excluded.tan_theta, "
    "theta_deg = excluded.theta_deg, L = excluded.L, L_undisturbed = excluded.L_undisturbed, "
    "resid = excluded.resid, L_direct = excluded.L_direct, L_top = excluded.L_top, "
    "final = excluded.final";

static gp_rc sample_put(sqlite3 *db, sqlite3_stmt *st, int64_t id, size_t idx,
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
  if (sqlite3_step(st) != SQLITE_DONE) return gp_db_error(db, err, "write sample");
  return GP_OK;
}

/* UPDATE ... WHERE id AND worker AND running; *mine from changes(). */
static gp_rc owned(sqlite3 *db, const char *sql, int64_t id, const char *worker, double a,
                   double b, int *mine, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(db, err, "job update");
    goto end;
  }
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_text(st, 2, worker, -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(st, 3, a);
  sqlite3_bind_double(st, 4, b);
  if (sqlite3_step(st) != SQLITE_DONE) {
    rc = gp_db_error(db, err, "job update");
    goto end;
  }
  *mine = sqlite3_changes(db) > 0;
end:
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_store_progress(gp_queue *q, int64_t id, const char *worker, double lease_s,
                        const gp_run *run, const gp_pending *pend, size_t n,
                        const gp_progress *pr, int *mine, gp_error *err) {
  sqlite3 *db = gp_queue_db(q);
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  int in_tx = 0;
  *mine = 0;
  if ((rc = gp_queue_exec(q, "BEGIN IMMEDIATE", err)) != GP_OK) goto end;
  in_tx = 1;
  if ((rc = gp_queue_heartbeat(q, id, worker, lease_s, pr, mine, err)) != GP_OK) goto end;
  if (!*mine) goto end;
  if (n) {
    if (sqlite3_prepare_v2(db, SAMPLE_SQL, -1, &st, NULL) != SQLITE_OK) {
      rc = gp_db_error(db, err, "write sample");
      goto end;
    }
    const gp_observer *o = gp_run_observer(run);
    for (size_t i = 0; i < n; i++)
      if ((rc = sample_put(db, st, id, pend[i].idx, gp_observer_get(o, pend[i].idx),
                           &pend[i].front, 0, err)) != GP_OK)
        goto end;
  }
  rc = gp_queue_exec(q, "COMMIT", err);
  in_tx = 0;
end:
  if (in_tx) sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
  sqlite3_finalize(st);
  return rc;
}

static gp_rc profiles_put(sqlite3 *db, int64_t id, const gp_observer *o, gp_error *err) {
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
  if (sqlite3_prepare_v2(db, "DELETE FROM profile_data WHERE job_id = ?", -1, &del, NULL) !=
          SQLITE_OK ||
      sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(db, err, "write profiles");
    goto end;
  }
  sqlite3_bind_int64(del, 1, id);
  if (sqlite3_step(del) != SQLITE_DONE) {
    rc = gp_db_error(db, err, "write profiles");
    goto end;
  }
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
      if (sqlite3_step(st) != SQLITE_DONE) {
        rc = gp_db_error(db, err, "write profiles");
        goto end;
      }
    }
  }
end:
  sqlite3_finalize(st);
  sqlite3_finalize(del);
  return rc;
}

static gp_rc summary_put(sqlite3 *db, int64_t id, const gp_summary *m, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  if (sqlite3_prepare_v2(db,
                         "INSERT OR REPLACE INTO summaries (job_id, nu_m, nu_m_fallback, "
                         "phi0_measured, theta_deg, theta_std, n_theta, Ls_slope, Ls_slope_err, "
                         "Ls_predicted, n_Ls, Ky, Ky_std, Kz, Kz_std, n_K, Kz_fit, Kz_fit_err, "
                         "n_fit, sigmaT, sigmaT_std, sigmaT_pred, n_sigmaT, alpha, Z, n_plug, "
                         "max_overlap, n_samples, engine_version) VALUES (?1, ?2, ?3, ?4, ?5, "
                         "?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, "
                         "?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, ?29)",
                         -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(db, err, "write summary");
    goto end;
  }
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
  if (sqlite3_step(st) != SQLITE_DONE) rc = gp_db_error(db, err, "write summary");
end:
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_store_finish(gp_queue *q, int64_t id, const char *worker, const gp_run *run,
                      const gp_summary *sum, int *mine, gp_error *err) {
  sqlite3 *db = gp_queue_db(q);
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  int in_tx = 0;
  double now = gp_now();
  *mine = 0;
  if ((rc = gp_queue_exec(q, "BEGIN IMMEDIATE", err)) != GP_OK) goto end;
  in_tx = 1;
  if ((rc = owned(db,
                  "UPDATE jobs SET state = 'done', worker = NULL, lease_expires = NULL, "
                  "finished_at = ?3, heartbeat_at = ?4, last_error = NULL "
                  "WHERE id = ?1 AND worker = ?2 AND state = 'running'",
                  id, worker, now, now, mine, err)) != GP_OK || !*mine)
    goto end;
  if (sqlite3_prepare_v2(db, SAMPLE_SQL, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(db, err, "write sample");
    goto end;
  }
  const gp_observer *o = gp_run_observer(run);
  size_t ns = gp_observer_count(o);
  for (size_t i = 0; i < ns; i++) {
    const gp_sample *s = gp_observer_get(o, i);
    if ((rc = sample_put(db, st, id, i, s, &s->front, 1, err)) != GP_OK) goto end;
  }
  /* Rows of steps this run does not have (none unless the run changed). */
  {
    sqlite3_stmt *d = NULL;
    if (sqlite3_prepare_v2(db, "DELETE FROM sample_data WHERE job_id = ? AND final = 0", -1,
                           &d, NULL) != SQLITE_OK) {
      rc = gp_db_error(db, err, "clean samples");
      goto end;
    }
    sqlite3_bind_int64(d, 1, id);
    int r = sqlite3_step(d);
    sqlite3_finalize(d);
    if (r != SQLITE_DONE) {
      rc = gp_db_error(db, err, "clean samples");
      goto end;
    }
  }
  if ((rc = profiles_put(db, id, o, err)) != GP_OK) goto end;
  if ((rc = summary_put(db, id, sum, err)) != GP_OK) goto end;
  char detail[128];
  snprintf(detail, sizeof detail, "%zu samples", ns);
  if ((rc = gp_queue_event(q, id, worker, "finished", detail, err)) != GP_OK) goto end;
  rc = gp_queue_exec(q, "COMMIT", err);
  in_tx = 0;
end:
  if (in_tx) sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
  sqlite3_finalize(st);
  return rc;
}
