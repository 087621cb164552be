/* queue/queue.c: the jobs' transitions: enqueue, claim, lease
 * (heartbeat), finish, release, fail, cancel, retry, priority, and the
 * job rows' parameters.  See queue.h for the concurrency contract.  Not
 * here: opening and migrating the database (db.c), sample, profile and
 * summary rows (store.c), the worker loop (jobs/worker.c). */
#define _XOPEN_SOURCE 700
#include "queue/queue.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "grainpress/alloc.h"
#include "queue/netfs.h"
#include "queue/schema.h"
#include "queue/db_impl.h"
#include "queue/sqlguard.h"

/* ---- parameters <-> columns ------------------------------------------ */

/* "D","W",... in table order, into buf; with prefix/suffix per column. */
static void param_columns(char *buf, size_t n, const char *each) {
  size_t np, len = 0;
  const gp_param_info *t = gp_params_table(&np);
  buf[0] = 0;
  for (size_t i = 0; i < np && len < n; i++)
    len += (size_t)snprintf(buf + len, n - len, "%s%s", i ? ", " : "",
                            each ? each : t[i].name);
}

static void quoted_columns(char *buf, size_t n) {
  size_t np, len = 0;
  const gp_param_info *t = gp_params_table(&np);
  buf[0] = 0;
  for (size_t i = 0; i < np && len < n; i++)
    len += (size_t)snprintf(buf + len, n - len, "%s\"%s\"", i ? ", " : "", t[i].name);
}

static void bind_params(sqlite3_stmt *st, int first, const gp_params *p) {
  size_t np;
  const gp_param_info *t = gp_params_table(&np);
  for (size_t i = 0; i < np; i++) {
    const char *field = (const char *)p + t[i].offset;
    int k = first + (int)i;
    if (t[i].type == GP_PT_DOUBLE) {
      double v;
      memcpy(&v, field, sizeof v);
      sqlite3_bind_double(st, k, v); /* GP_PARAM_UNSET, NaN, binds NULL (SQLite's rule) */
    } else if (t[i].type == GP_PT_U64) {
      uint64_t v;
      memcpy(&v, field, sizeof v);
      sqlite3_bind_int64(st, k, (sqlite3_int64)v);
    } else {
      sqlite3_bind_text(st, k, field, -1, SQLITE_TRANSIENT);
    }
  }
}

/* Columns first.. of st into p (defaults for anything not in the table). */
static void read_params(sqlite3_stmt *st, int first, gp_params *p) {
  size_t np;
  const gp_param_info *t = gp_params_table(&np);
  gp_params_defaults(p);
  for (size_t i = 0; i < np; i++) {
    char *field = (char *)p + t[i].offset;
    int k = first + (int)i;
    if (t[i].type == GP_PT_DOUBLE) {
      double v = sqlite3_column_type(st, k) == SQLITE_NULL ? GP_PARAM_UNSET
                                                           : sqlite3_column_double(st, k);
      memcpy(field, &v, sizeof v);
    } else if (t[i].type == GP_PT_U64) {
      uint64_t v = (uint64_t)sqlite3_column_int64(st, k);
      memcpy(field, &v, sizeof v);
    } else {
      const unsigned char *s = sqlite3_column_text(st, k);
      snprintf(field, t[i].size, "%s", s ? (const char *)s : "");
    }
  }
}

gp_rc gp_queue_event(gp_queue *q, int64_t id, const char *worker, const char *event,
                     const char *detail, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  if (sqlite3_prepare_v2(q->db,
                         "INSERT INTO events (job_id, at, worker, event, detail) "
                         "VALUES (?, ?, ?, ?, ?)", -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, "event");
    goto end;
  }
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_double(st, 2, gp_now());
  sqlite3_bind_text(st, 3, worker, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 4, event, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 5, detail, -1, SQLITE_TRANSIENT);
  if (sqlite3_step(st) != SQLITE_DONE) rc = gp_db_error(q->db, err, "event");
end:
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_queue_enqueue(gp_queue *q, const gp_params *p, int64_t *id, int *added, char *state,
                       gp_error *err) {
  gp_rc rc = GP_OK;
  sqlite3_stmt *st = NULL;
  char cols[2048], marks[1024], sql[4096];
  char hex[17];
  size_t need = gp_params_canonical(p, NULL, 0);
  char *canon = gp_malloc(need + 1, "canonical params");
  gp_params_canonical(p, canon, need + 1);
  gp_params_hash(p, hex);
  quoted_columns(cols, sizeof cols);
  param_columns(marks, sizeof marks, "?");
  snprintf(sql, sizeof sql,
           "INSERT INTO jobs (hash, canonical, state, created_at, %s) "
           "VALUES (?, ?, 'queued', ?, %s) ON CONFLICT (hash) DO NOTHING", cols, marks);
  *added = 0;
  if (sqlite3_prepare_v2(q->db, sql, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, "enqueue");
    goto end;
  }
  sqlite3_bind_text(st, 1, hex, -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 2, canon, -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(st, 3, gp_now());
  bind_params(st, 4, p);
  if (sqlite3_step(st) != SQLITE_DONE) {
    rc = gp_db_error(q->db, err, "enqueue");
    goto end;
  }
  *added = sqlite3_changes(q->db) > 0;
  sqlite3_finalize(st);
  st = NULL;
  if (sqlite3_prepare_v2(q->db, "SELECT id, state FROM jobs WHERE hash = ?", -1, &st, NULL) !=
      SQLITE_OK) {
    rc = gp_db_error(q->db, err, "enqueue lookup");
    goto end;
  }
  sqlite3_bind_text(st, 1, hex, -1, SQLITE_TRANSIENT);
  if (sqlite3_step(st) != SQLITE_ROW) {
    rc = gp_db_error(q->db, err, "enqueue lookup");
    goto end;
  }
  *id = sqlite3_column_int64(st, 0);
  if (state) snprintf(state, 16, "%s", (const char *)sqlite3_column_text(st, 1));
  if (*added) rc = gp_queue_event(q, *id, NULL, "enqueued", canon, err);
end:
  sqlite3_finalize(st);
  gp_free(canon);
  return rc;
}

/* Read job id into job (inside the caller's transaction, if any). */
static gp_rc job_read(gp_queue *q, int64_t id, gp_job *job, int *found, gp_error *err) {
  gp_rc rc = GP_OK;
  sqlite3_stmt *st = NULL;
  char cols[2048], sql[4096];
  quoted_columns(cols, sizeof cols);
  snprintf(sql, sizeof sql,
           "SELECT id, hash, state, attempts, max_attempts, %s FROM jobs WHERE id = ?", cols);
  *found = 0;
  if (sqlite3_prepare_v2(q->db, sql, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, "read job");
    goto end;
  }
  sqlite3_bind_int64(st, 1, id);
  int r = sqlite3_step(st);
  if (r == SQLITE_ROW) {
    memset(job, 0, sizeof *job);
    job->id = sqlite3_column_int64(st, 0);
    snprintf(job->hash, sizeof job->hash, "%s", (const char *)sqlite3_column_text(st, 1));
    snprintf(job->state, sizeof job->state, "%s", (const char *)sqlite3_column_text(st, 2));
    job->attempts = sqlite3_column_int(st, 3);
    job->max_attempts = sqlite3_column_int(st, 4);
    read_params(st, 5, &job->p);
    *found = 1;
  } else if (r != SQLITE_DONE) {
    rc = gp_db_error(q->db, err, "read job");
  }
end:
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_queue_get(gp_queue *q, int64_t id, gp_job *job, int *found, gp_error *err) {
  return job_read(q, id, job, found, err);
}

gp_rc gp_queue_claim(gp_queue *q, const char *worker, double lease_s, int64_t only_id,
                     gp_job *job, int *got, gp_error *err) {
  gp_rc rc = GP_OK;
  sqlite3_stmt *sel = NULL, *upd = NULL, *giveup = NULL;
  int in_tx = 0;
  *got = 0;
  if ((rc = gp_queue_begin(q, err)) != GP_OK) goto end;
  in_tx = 1;
  if (sqlite3_prepare_v2(q->db,
                         "SELECT id, state, attempts, max_attempts, worker FROM jobs "
                         "WHERE (state = 'queued' OR (state = 'running' AND lease_expires < ?1)) "
                         "AND (?2 <= 0 OR id = ?2) "
                         "ORDER BY priority DESC, id LIMIT 1", -1, &sel, NULL) != SQLITE_OK ||
      sqlite3_prepare_v2(q->db,
                         "UPDATE jobs SET state = 'running', worker = ?1, lease_expires = ?2, "
                         "heartbeat_at = ?3, attempts = attempts + 1, "
                         "started_at = coalesce(started_at, ?3) WHERE id = ?4", -1, &upd,
                         NULL) != SQLITE_OK ||
      sqlite3_prepare_v2(q->db,
                         "UPDATE jobs SET state = 'failed', worker = NULL, lease_expires = NULL, "
                         "finished_at = ?1, last_error = ?2 WHERE id = ?3", -1, &giveup,
                         NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, "claim");
    goto end;
  }
  for (;;) {
    double now = gp_now();
    sqlite3_reset(sel);
    sqlite3_bind_double(sel, 1, now);
    sqlite3_bind_int64(sel, 2, only_id);
    int r = sqlite3_step(sel);
    if (r == SQLITE_DONE) break;
    if (r != SQLITE_ROW) {
      rc = gp_db_error(q->db, err, "claim");
      goto end;
    }
    int64_t id = sqlite3_column_int64(sel, 0);
    int running = strcmp((const char *)sqlite3_column_text(sel, 1), "running") == 0;
    int attempts = sqlite3_column_int(sel, 2), max_attempts = sqlite3_column_int(sel, 3);
    char prev[128] = "";
    if (sqlite3_column_text(sel, 4))
      snprintf(prev, sizeof prev, "%s", (const char *)sqlite3_column_text(sel, 4));
    sqlite3_reset(sel);
    if (attempts >= max_attempts) {
      char msg[300];
      snprintf(msg, sizeof msg, "gave up after %d attempts (last worker %s lost its lease)",
               attempts, prev[0] ? prev : "?");
      sqlite3_reset(giveup);
      sqlite3_bind_double(giveup, 1, now);
      sqlite3_bind_text(giveup, 2, msg, -1, SQLITE_TRANSIENT);
      sqlite3_bind_int64(giveup, 3, id);
      if (sqlite3_step(giveup) != SQLITE_DONE) {
        rc = gp_db_error(q->db, err, "give up job");
        goto end;
      }
      if ((rc = gp_queue_event(q, id, prev, "gave_up", msg, err)) != GP_OK) goto end;
      continue;
    }
    sqlite3_bind_text(upd, 1, worker, -1, SQLITE_TRANSIENT);
    sqlite3_bind_double(upd, 2, now + lease_s);
    sqlite3_bind_double(upd, 3, now);
    sqlite3_bind_int64(upd, 4, id);
    if (sqlite3_step(upd) != SQLITE_DONE) {
      rc = gp_db_error(q->db, err, "claim");
      goto end;
    }
    int found = 0;
    if ((rc = job_read(q, id, job, &found, err)) != GP_OK) goto end;
    job->taken_over = running;
    snprintf(job->prev_worker, sizeof job->prev_worker, "%s", prev);
    char detail[200];
    snprintf(detail, sizeof detail, "attempt %d%s%s", job->attempts,
             running ? ", lease of " : "", running ? prev : "");
    if ((rc = gp_queue_event(q, id, worker, running ? "taken_over" : "claimed", detail, err)) !=
        GP_OK)
      goto end;
    *got = found;
    break;
  }
end:
  if (in_tx) rc = gp_queue_end(q, rc, err);
  if (rc != GP_OK) *got = 0;
  sqlite3_finalize(sel);
  sqlite3_finalize(upd);
  sqlite3_finalize(giveup);
  return rc;
}

static void bind_opt(sqlite3_stmt *st, int k, double v) {
  if (isfinite(v)) sqlite3_bind_double(st, k, v);
  else sqlite3_bind_null(st, k);
}

gp_rc gp_queue_heartbeat(gp_queue *q, int64_t id, const char *worker, double lease_s,
                         const gp_progress *pr, int *mine, gp_error *err) {
  gp_rc rc = GP_OK;
  sqlite3_stmt *st = NULL;
  double now = gp_now();
  *mine = 0;
  if (sqlite3_prepare_v2(q->db,
                         "UPDATE jobs SET lease_expires = ?1, heartbeat_at = ?2, "
                         "progress_step = coalesce(?5, progress_step), "
                         "progress_s = coalesce(?6, progress_s), progress_L = ?7, "
                         "progress_sigma_p = coalesce(?8, progress_sigma_p), "
                         "progress_rate = coalesce(?9, progress_rate), "
                         "progress_L_direct = coalesce(?10, progress_L_direct) "
                         "WHERE id = ?3 AND worker = ?4 AND state = 'running'", -1, &st,
                         NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, "heartbeat");
    goto end;
  }
  sqlite3_bind_double(st, 1, now + lease_s);
  sqlite3_bind_double(st, 2, now);
  sqlite3_bind_int64(st, 3, id);
  sqlite3_bind_text(st, 4, worker, -1, SQLITE_TRANSIENT);
  if (pr) {
    sqlite3_bind_int64(st, 5, pr->step);
    bind_opt(st, 6, pr->s);
    bind_opt(st, 7, pr->L);
    bind_opt(st, 8, pr->sigma_p);
    bind_opt(st, 9, pr->rate);
    bind_opt(st, 10, pr->L_direct);
  }
  if (sqlite3_step(st) != SQLITE_DONE) {
    rc = gp_db_error(q->db, err, "heartbeat");
    goto end;
  }
  *mine = sqlite3_changes(q->db) > 0;
end:
  sqlite3_finalize(st);
  return rc;
}

/* One UPDATE of job id still held by worker (sql binds ?1 id, ?2 worker,
 * ?3 now, ?4 text); *changed 1 when it was still the worker's.  No
 * transaction of its own. */
static gp_rc owned_stmt(gp_queue *q, int64_t id, const char *worker, const char *sql,
                        const char *text, const char *what, int *changed, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = gp_queue_prepare(q, sql, &st, what, err);
  *changed = 0;
  if (rc != GP_OK) goto end;
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_text(st, 2, worker, -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(st, 3, gp_now());
  sqlite3_bind_text(st, 4, text, -1, SQLITE_TRANSIENT);
  if ((rc = gp_queue_step_done(q, st, what, err)) != GP_OK) goto end;
  *changed = sqlite3_changes(q->db) > 0;
end:
  sqlite3_finalize(st);
  return rc;
}

/* owned_stmt plus its event (when it changed the job), in a transaction. */
static gp_rc owned_update(gp_queue *q, int64_t id, const char *worker, const char *sql,
                          const char *text, const char *event, gp_error *err) {
  int changed = 0;
  gp_rc rc = gp_queue_begin(q, err);
  if (rc != GP_OK) return rc;
  rc = owned_stmt(q, id, worker, sql, text, event, &changed, err);
  if (rc == GP_OK && changed) rc = gp_queue_event(q, id, worker, event, text, err);
  return gp_queue_end(q, rc, err);
}

gp_rc gp_queue_finish(gp_queue *q, int64_t id, const char *worker, int *mine, gp_error *err) {
  return owned_stmt(q, id, worker,
                    "UPDATE jobs SET state = 'done', worker = NULL, lease_expires = NULL, "
                    "finished_at = ?3, heartbeat_at = ?3, last_error = NULL "
                    "WHERE id = ?1 AND worker = ?2 AND state = 'running'",
                    NULL, "job update", mine, err);
}

gp_rc gp_queue_release(gp_queue *q, int64_t id, const char *worker, const char *why,
                       gp_error *err) {
  return owned_update(q, id, worker,
                      "UPDATE jobs SET state = 'queued', worker = NULL, lease_expires = NULL, "
                      "attempts = max(attempts - 1, 0), heartbeat_at = ?3 "
                      "WHERE id = ?1 AND worker = ?2 AND state = 'running'",
                      why, "released", err);
}

gp_rc gp_queue_mark_failed(gp_queue *q, int64_t id, const char *worker, const char *msg,
                           int *mine, gp_error *err) {
  gp_rc rc = owned_stmt(q, id, worker,
                        "UPDATE jobs SET state = 'failed', worker = NULL, lease_expires = NULL, "
                        "finished_at = ?3, last_error = ?4 "
                        "WHERE id = ?1 AND worker = ?2 AND state = 'running'",
                        msg, "failed", mine, err);
  if (rc == GP_OK && *mine) rc = gp_queue_event(q, id, worker, "failed", msg, err);
  return rc;
}

gp_rc gp_queue_fail(gp_queue *q, int64_t id, const char *worker, const char *msg,
                    gp_error *err) {
  int mine = 0;
  gp_rc rc = gp_queue_begin(q, err);
  if (rc != GP_OK) return rc;
  return gp_queue_end(q, gp_queue_mark_failed(q, id, worker, msg, &mine, err), err);
}

/* Run `sql` (UPDATE ... SET col = ?1 WHERE id = ?2) with a text and an id. */
static gp_rc set_job_text(gp_queue *q, const char *sql, const char *what, int64_t id,
                          const char *text, gp_error *err) {
  gp_rc rc = GP_OK;
  sqlite3_stmt *st = NULL;
  if (sqlite3_prepare_v2(q->db, sql, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, what);
    goto end;
  }
  sqlite3_bind_text(st, 1, text, -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(st, 2, id);
  if (sqlite3_step(st) != SQLITE_DONE) rc = gp_db_error(q->db, err, what);
end:
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_queue_set_checkpoint(gp_queue *q, int64_t id, const char *path, gp_error *err) {
  return set_job_text(q, "UPDATE jobs SET checkpoint = ?1 WHERE id = ?2", "set checkpoint", id,
                      path, err);
}

gp_rc gp_queue_set_snapshots(gp_queue *q, int64_t id, const char *path, gp_error *err) {
  return set_job_text(q, "UPDATE jobs SET snapshots = ?1 WHERE id = ?2", "set snapshots", id,
                      path, err);
}

/* state change of job id allowed from the states in `from` (SQL list). */
static gp_rc user_transition(gp_queue *q, int64_t id, const char *sql, const char *allowed,
                             const char *event, gp_error *err) {
  gp_rc rc = GP_OK;
  sqlite3_stmt *st = NULL;
  int in_tx = 0;
  gp_job job;
  int found = 0;
  if ((rc = gp_queue_begin(q, err)) != GP_OK) goto end;
  in_tx = 1;
  if ((rc = job_read(q, id, &job, &found, err)) != GP_OK) goto end;
  if (!found) {
    rc = gp_error_set(err, GP_ERR_INVALID, "job %lld: no such job", (long long)id);
    goto end;
  }
  if (!strstr(allowed, job.state)) {
    rc = gp_error_set(err, GP_ERR_INVALID, "job %lld is %s: %s applies to %s jobs only",
                      (long long)id, job.state, event, allowed);
    goto end;
  }
  if (sqlite3_prepare_v2(q->db, sql, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, event);
    goto end;
  }
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_double(st, 2, gp_now());
  if (sqlite3_step(st) != SQLITE_DONE) {
    rc = gp_db_error(q->db, err, event);
    goto end;
  }
  char detail[64];
  snprintf(detail, sizeof detail, "was %s", job.state);
  if ((rc = gp_queue_event(q, id, NULL, event, detail, err)) != GP_OK) goto end;
end:
  if (in_tx) rc = gp_queue_end(q, rc, err);
  sqlite3_finalize(st);
  return rc;
}

gp_rc gp_queue_cancel(gp_queue *q, int64_t id, gp_error *err) {
  return user_transition(q, id,
                         "UPDATE jobs SET state = 'cancelled', worker = NULL, "
                         "lease_expires = NULL, finished_at = ?2 WHERE id = ?1",
                         "queued, running or failed", "cancelled", err);
}

gp_rc gp_queue_retry(gp_queue *q, int64_t id, gp_error *err) {
  return user_transition(q, id,
                         "UPDATE jobs SET state = 'queued', attempts = 0, worker = NULL, "
                         "lease_expires = NULL, finished_at = NULL, heartbeat_at = ?2 "
                         "WHERE id = ?1",
                         "failed or cancelled", "retried", err);
}

gp_rc gp_queue_set_priority(gp_queue *q, int64_t id, int priority, int *old, gp_error *err) {
  gp_rc rc = GP_OK;
  sqlite3_stmt *st = NULL;
  *old = 0;
  if (sqlite3_prepare_v2(q->db, "SELECT priority FROM jobs WHERE id = ?", -1, &st, NULL) !=
      SQLITE_OK) {
    rc = gp_db_error(q->db, err, "read priority");
    goto end;
  }
  sqlite3_bind_int64(st, 1, id);
  if (sqlite3_step(st) != SQLITE_ROW) {
    rc = gp_error_set(err, GP_ERR_INVALID, "job %lld: no such job", (long long)id);
    goto end;
  }
  *old = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  st = NULL;
  if (*old == priority) goto end;
  if (sqlite3_prepare_v2(q->db, "UPDATE jobs SET priority = ? WHERE id = ?", -1, &st, NULL) !=
      SQLITE_OK) {
    rc = gp_db_error(q->db, err, "set priority");
    goto end;
  }
  sqlite3_bind_int(st, 1, priority);
  sqlite3_bind_int64(st, 2, id);
  if (sqlite3_step(st) != SQLITE_DONE) {
    rc = gp_db_error(q->db, err, "set priority");
    goto end;
  }
  char detail[64];
  snprintf(detail, sizeof detail, "%d -> %d", *old, priority);
  rc = gp_queue_event(q, id, NULL, "priority", detail, err);
end:
  sqlite3_finalize(st);
  return rc;
}
