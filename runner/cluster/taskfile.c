/* taskfile.c: assign queued jobs to per-task files, ingest their results.
 * Both sides are plain SQL between two attached databases of one schema
 * (the same migrations made both, so their tables have the same columns in
 * the same order and SELECT * copies rows faithfully). */
#define _XOPEN_SOURCE 700
#include "cluster/taskfile.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "grainpress/alloc.h"
#include "util/files.h"

/* B and k of a file name "batch<B>-task<k>.db"; 0 when it is not one. */
static int taskfile_name(const char *name, int *b, int *k) {
  int used = 0;
  if (sscanf(name, "batch%d-task%d.db%n", b, k, &used) != 2 || used == 0 || name[used]) return 0;
  return *b >= 1 && *k >= 0;
}

static const char *base_name(const char *path) {
  const char *s = strrchr(path, '/');
  return s ? s + 1 : path;
}

/* Run sql on q with ?1 = id (and ?2 = text when text is not NULL); the
 * rows it changed in *changes when changes is not NULL. */
static gp_rc exec_id(gp_queue *q, const char *sql, int64_t id, const char *text, int *changes,
                     gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = gp_queue_prepare(q, sql, &st, sql, err);
  if (rc == GP_OK) {
    sqlite3_bind_int64(st, 1, id);
    if (text) sqlite3_bind_text(st, 2, text, -1, SQLITE_TRANSIENT);
    rc = gp_queue_step_done(q, st, sql, err);
    if (rc == GP_OK && changes) *changes = gp_queue_changes(q);
  }
  sqlite3_finalize(st);
  return rc;
}

/* ATTACH the file at path as schema t of q's connection (outside any
 * transaction: SQLite refuses it inside one). */
static gp_rc attach(gp_queue *q, const char *path, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = gp_queue_prepare(q, "ATTACH ?1 AS t", &st, "attach", err);
  if (rc == GP_OK) {
    sqlite3_bind_text(st, 1, path, -1, SQLITE_TRANSIENT);
    if (gp_queue_step_done(q, st, "attach", err) != GP_OK)
      rc = gp_error_set(err, GP_ERR_IO, "task file %s: cannot open: %s", path, err->msg);
  }
  sqlite3_finalize(st);
  return rc;
}

static int64_t pragma_int(gp_queue *q, const char *sql) {
  sqlite3_stmt *st = NULL;
  int64_t v = -1;
  if (gp_queue_prepare(q, sql, &st, sql, NULL) == GP_OK && sqlite3_step(st) == SQLITE_ROW)
    v = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return v;
}

/* Create an empty task file at path (refused when it exists). */
static gp_rc taskfile_create(const char *path, gp_error *err) {
  struct stat sb;
  sqlite3 *db = NULL;
  gp_rc rc = GP_OK;
  char sql[64];
  if (stat(path, &sb) == 0)
    return gp_error_set(err, GP_ERR_IO, "task file %s exists already", path);
  if (sqlite3_open_v2(path, &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL) != SQLITE_OK) {
    rc = gp_error_set(err, GP_ERR_IO, "task file %s: cannot create: %s", path,
                      db ? sqlite3_errmsg(db) : "out of memory");
    goto end;
  }
  snprintf(sql, sizeof sql, "PRAGMA application_id = %d", GP_TASKFILE_APPID);
  if (sqlite3_exec(db, sql, NULL, NULL, NULL) != SQLITE_OK ||
      sqlite3_exec(db, "PRAGMA journal_mode = DELETE", NULL, NULL, NULL) != SQLITE_OK) {
    rc = gp_error_set(err, GP_ERR_DB, "task file %s: %s", path, sqlite3_errmsg(db));
    goto end;
  }
  rc = gp_queue_migrate(db, path, err);
end:
  sqlite3_close(db);
  return rc;
}

gp_rc gp_taskfile_assign(gp_queue *q, int ntasks, gp_assignment *a, gp_error *err) {
  sqlite3_stmt *st = NULL;
  int64_t *ids = NULL;
  size_t n = 0, cap = 0;
  gp_rc rc = GP_OK;
  int attached = 0, in_tx = 0;
  const char *runs = gp_queue_runs_dir(q);
  memset(a, 0, sizeof *a);
  if ((rc = gp_queue_prepare(q, "SELECT id FROM jobs WHERE state = 'queued' "
                             "ORDER BY priority DESC, id", &st, "assign", err)) != GP_OK)
    goto end;
  while (sqlite3_step(st) == SQLITE_ROW) {
    if (n == cap) {
      cap = cap ? 2 * cap : 64;
      ids = gp_realloc(ids, cap * sizeof *ids, "assigned ids");
    }
    ids[n++] = sqlite3_column_int64(st, 0);
  }
  sqlite3_finalize(st);
  st = NULL;
  if (n == 0) {
    rc = gp_error_set(err, GP_ERR_INVALID, "database %s: no queued jobs to assign",
                      gp_queue_path(q));
    goto end;
  }
  if ((rc = gp_mkdir_p(runs, err)) != GP_OK) {
    gp_error_prefix(err, "runs folder %s: ", runs);
    goto end;
  }
  {
    DIR *d = opendir(runs);
    struct dirent *e;
    int b, k, top = 0;
    while (d && (e = readdir(d)))
      if (taskfile_name(e->d_name, &b, &k) && b > top) top = b;
    if (d) closedir(d);
    a->batch = top + 1;
  }
  a->tasks = ntasks < (int)n ? ntasks : (int)n;
  snprintf(a->pattern, sizeof a->pattern, "%s/batch%d-task%%d.db", runs, a->batch);
  for (int k = 0; k < a->tasks; k++) {
    char path[1200], worker[1300];
    snprintf(path, sizeof path, "%s/batch%d-task%d.db", runs, a->batch, k);
    snprintf(worker, sizeof worker, "assigned:%s", base_name(path));
    if ((rc = taskfile_create(path, err)) != GP_OK) goto end;
    if ((rc = attach(q, path, err)) != GP_OK) goto end;
    attached = 1;
    if ((rc = gp_queue_begin(q, err)) != GP_OK) goto end;
    in_tx = 1;
    for (size_t i = (size_t)k; i < n; i += (size_t)a->tasks) {
      int mine = 0;
      if ((rc = exec_id(q, "UPDATE main.jobs SET state = 'running', worker = ?2, "
                        "lease_expires = NULL, "
                        "heartbeat_at = (julianday('now') - 2440587.5) * 86400.0 "
                        "WHERE id = ?1 AND state = 'queued'", ids[i], worker, &mine, err)) !=
          GP_OK)
        goto end;
      if (!mine) continue; /* claimed meanwhile by a worker on this host */
      if ((rc = exec_id(q, "INSERT INTO t.jobs SELECT * FROM main.jobs WHERE id = ?1", ids[i],
                        NULL, NULL, err)) != GP_OK ||
          (rc = exec_id(q, "UPDATE t.jobs SET state = 'queued', worker = NULL, "
                        "lease_expires = NULL, heartbeat_at = NULL, attempts = 0 "
                        "WHERE id = ?1", ids[i], NULL, NULL, err)) != GP_OK)
        goto end;
      char detail[1300];
      snprintf(detail, sizeof detail, "batch %d task %d: %s", a->batch, k, path);
      if ((rc = gp_queue_event(q, ids[i], NULL, "assigned", detail, err)) != GP_OK) goto end;
      a->njobs++;
    }
    in_tx = 0;
    if ((rc = gp_queue_end(q, GP_OK, err)) != GP_OK) goto end;
    gp_queue_exec(q, "DETACH t", NULL);
    attached = 0;
  }
end:
  if (in_tx) gp_queue_end(q, rc, NULL);
  if (attached) gp_queue_exec(q, "DETACH t", NULL);
  sqlite3_finalize(st);
  gp_free(ids);
  return rc;
}

/* Copy job id's rows and state from t into main, with an event. */
static gp_rc ingest_job(gp_queue *q, int64_t id, const char *file, gp_error *err) {
  static const char *const SQL[] = {
      "DELETE FROM main.sample_data WHERE job_id = ?1",
      "INSERT INTO main.sample_data SELECT * FROM t.sample_data WHERE job_id = ?1",
      "DELETE FROM main.profile_data WHERE job_id = ?1",
      "INSERT INTO main.profile_data SELECT * FROM t.profile_data WHERE job_id = ?1",
      "DELETE FROM main.summaries WHERE job_id = ?1",
      "INSERT INTO main.summaries SELECT * FROM t.summaries WHERE job_id = ?1",
      "INSERT INTO main.events (job_id, at, worker, event, detail) "
      "SELECT job_id, at, worker, event, detail FROM t.events WHERE job_id = ?1 ORDER BY id",
  };
  gp_rc rc;
  for (size_t i = 0; i < sizeof SQL / sizeof SQL[0]; i++)
    if ((rc = exec_id(q, SQL[i], id, NULL, NULL, err)) != GP_OK) return rc;
  /* The job's row: every column (state, worker, times, attempts, errors,
   * checkpoint, progress, and those later migrations add) but the id and
   * the priority, which may have been changed in main since. */
  char cols[4096] = "", sql[9000];
  size_t len = 0;
  sqlite3_stmt *st = NULL;
  if ((rc = gp_queue_prepare(q, "SELECT name FROM pragma_table_info('jobs', 'main') "
                             "WHERE name NOT IN ('id', 'priority') ORDER BY cid", &st,
                             "ingest: jobs columns", err)) != GP_OK)
    return rc;
  while (sqlite3_step(st) == SQLITE_ROW && len + 80 < sizeof cols)
    len += (size_t)snprintf(cols + len, sizeof cols - len, "%s\"%s\"", len ? ", " : "",
                            (const char *)sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  snprintf(sql, sizeof sql, "UPDATE main.jobs SET (%s) = (SELECT %s FROM t.jobs WHERE id = ?1) "
           "WHERE id = ?1", cols, cols);
  if ((rc = exec_id(q, sql, id, NULL, NULL, err)) != GP_OK) return rc;
  return gp_queue_event(q, id, NULL, "ingested", file, err);
}

gp_rc gp_taskfile_ingest(gp_queue *q, const char *path, gp_ingest_stats *s, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  int in_tx = 0, attached = 0;
  const char *file = base_name(path);
  char assigned[300];
  size_t ulen = 0;
  memset(s, 0, sizeof *s);
  snprintf(assigned, sizeof assigned, "assigned:%s", file);
  struct stat sb;
  if (stat(path, &sb) != 0)
    return gp_error_set(err, GP_ERR_IO, "task file %s: %s", path, strerror(errno));
  if ((rc = attach(q, path, err)) != GP_OK) return rc;
  attached = 1;
  if (pragma_int(q, "PRAGMA t.application_id") != GP_TASKFILE_APPID) {
    rc = gp_error_set(err, GP_ERR_INVALID, "%s is not a grainpress task file (application_id)",
                      path);
    goto end;
  }
  int64_t vt = pragma_int(q, "PRAGMA t.user_version"), vm = pragma_int(q, "PRAGMA user_version");
  if (vt != vm) {
    rc = gp_error_set(err, GP_ERR_INVALID, "task file %s: schema version %lld, the database's "
                      "is %lld (open it once with this grainpress: grainpress status --db %s)",
                      path, (long long)vt, (long long)vm, path);
    goto end;
  }
  if ((rc = gp_queue_begin(q, err)) != GP_OK) goto end;
  in_tx = 1;
  if ((rc = gp_queue_prepare(q, "SELECT t.id, t.hash, t.state, m.hash, m.state, m.worker, "
                             "coalesce(t.last_error, '') = coalesce(m.last_error, '') "
                             "FROM t.jobs t LEFT JOIN main.jobs m ON m.id = t.id ORDER BY t.id",
                             &st, "ingest", err)) != GP_OK)
    goto end;
  /* Decide for every job first (the reads), then copy: no statement of
   * the file stays open while main is written. */
  int64_t *todo = NULL;
  size_t ntodo = 0, cap = 0;
  int r;
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    int64_t id = sqlite3_column_int64(st, 0);
    const char *th = (const char *)sqlite3_column_text(st, 1);
    const char *ts = (const char *)sqlite3_column_text(st, 2);
    const char *mh = (const char *)sqlite3_column_text(st, 3);
    const char *ms = (const char *)sqlite3_column_text(st, 4);
    const char *mw = (const char *)sqlite3_column_text(st, 5);
    int same_error = sqlite3_column_int(st, 6);
    if (!mh) {
      rc = gp_error_set(err, GP_ERR_INVALID, "task file %s: job %lld is not in %s: the file "
                        "belongs to another database", path, (long long)id, gp_queue_path(q));
      break;
    }
    if (strcmp(th, mh) != 0) {
      rc = gp_error_set(err, GP_ERR_INVALID, "task file %s: job %lld has parameters hash %s, "
                        "job %lld of %s has %s: the file belongs to another database", path,
                        (long long)id, th, (long long)id, gp_queue_path(q), mh);
      break;
    }
    int take = 0;
    if (!strcmp(ts, "done")) {
      if (!strcmp(ms, "done")) s->already++;
      else if (!strcmp(ms, "cancelled")) s->skipped++;
      else take = 1, s->done++;
    } else if (!strcmp(ts, "failed")) {
      if (!strcmp(ms, "running") && mw && !strcmp(mw, assigned)) take = 1, s->failed++;
      else if (!strcmp(ms, "failed") && same_error) s->already++;
      else s->skipped++;
    } else if (!strcmp(ts, "cancelled")) {
      s->skipped++;
    } else {
      s->unfinished++;
      if (ulen + 24 < sizeof s->unfinished_ids)
        ulen += (size_t)snprintf(s->unfinished_ids + ulen, sizeof s->unfinished_ids - ulen,
                                 "%s%lld", ulen ? ", " : "", (long long)id);
    }
    if (take) {
      if (ntodo == cap) {
        cap = cap ? 2 * cap : 64;
        todo = gp_realloc(todo, cap * sizeof *todo, "ingest ids");
      }
      todo[ntodo++] = id;
    }
  }
  if (rc == GP_OK && r != SQLITE_DONE) rc = gp_queue_error(q, err, "ingest");
  sqlite3_finalize(st);
  st = NULL;
  for (size_t i = 0; rc == GP_OK && i < ntodo; i++) rc = ingest_job(q, todo[i], file, err);
  gp_free(todo);
end:
  sqlite3_finalize(st);
  if (in_tx) rc = gp_queue_end(q, rc, err);
  if (attached) gp_queue_exec(q, "DETACH t", NULL);
  return rc;
}

static int by_batch_task(const void *x, const void *y) {
  const char *a = base_name(*(char *const *)x), *b = base_name(*(char *const *)y);
  int ba, ka, bb, kb;
  taskfile_name(a, &ba, &ka);
  taskfile_name(b, &bb, &kb);
  return ba != bb ? (ba > bb) - (ba < bb) : (ka > kb) - (ka < kb);
}

gp_rc gp_taskfile_list(gp_queue *q, char ***paths, size_t *n, gp_error *err) {
  const char *runs = gp_queue_runs_dir(q);
  DIR *d = opendir(runs);
  struct dirent *e;
  size_t cap = 0;
  *paths = NULL;
  *n = 0;
  if (!d) {
    if (errno == ENOENT) return GP_OK;
    return gp_error_set(err, GP_ERR_IO, "runs folder %s: %s", runs, strerror(errno));
  }
  while ((e = readdir(d))) {
    int b, k;
    if (!taskfile_name(e->d_name, &b, &k)) continue;
    if (*n == cap) {
      cap = cap ? 2 * cap : 16;
      *paths = gp_realloc(*paths, cap * sizeof **paths, "task files");
    }
    size_t len = strlen(runs) + strlen(e->d_name) + 2;
    (*paths)[*n] = gp_malloc(len, "task file path");
    snprintf((*paths)[*n], len, "%s/%s", runs, e->d_name);
    (*n)++;
  }
  closedir(d);
  if (*n > 1) qsort(*paths, *n, sizeof **paths, by_batch_task);
  return GP_OK;
}

void gp_taskfile_list_free(char **paths, size_t n) {
  for (size_t i = 0; i < n; i++) gp_free(paths[i]);
  gp_free(paths);
}
