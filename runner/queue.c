/* queue.c: open + migrate, enqueue, claim, lease, release, fail, cancel,
 * retry.  See queue.h for the concurrency contract.  Not here: sample,
 * profile and summary rows (store.c), the worker loop (worker.c). */
#define _XOPEN_SOURCE 700
#include "queue.h"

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
#include "netfs.h"
#include "schema.h"
#include "sqlguard.h"

struct gp_queue {
  sqlite3 *db;
  char *path;
  char *dir;  /* absolute directory of the database */
  char *runs; /* its run directories: <dir>/<db name less .db>.runs; a task file's: <dir> */
  char netfs[32];       /* the network filesystem it is on, "" when local */
  unsigned long ftype;  /* its statfs f_type */
  int taskfile;         /* application_id is GP_TASKFILE_APPID */
  gp_sqlguard guard; /* why the authorizer refused user SQL (sqlguard.h) */
  double busy_since, busy_limit; /* the current wait for a lock; its bound */
  int busy_logged;
  uint32_t busy_rng; /* jitter, seeded by the pid */
};

double gp_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static gp_rc gp_db_error(sqlite3 *db, gp_error *err, const char *what) {
  /* name the file: with several databases in a study, "database disk image
   * is malformed" alone does not say which one */
  const char *file = db ? sqlite3_db_filename(db, "main") : NULL;
  int full = db && (sqlite3_errcode(db) & 0xff) == SQLITE_FULL;
  return gp_error_set(err, GP_ERR_DB, "database %s: %s: %s%s",
                      file && file[0] ? file : "?", what,
                      db ? sqlite3_errmsg(db) : "out of memory",
                      full ? " (no space left on the device)" : "");
}

sqlite3 *gp_queue_db(const gp_queue *q) { return q->db; }
const char *gp_queue_netfs(const gp_queue *q, unsigned long *ftype) {
  if (ftype) *ftype = q->ftype;
  return q->netfs[0] ? q->netfs : NULL;
}
int gp_queue_is_taskfile(const gp_queue *q) { return q->taskfile; }
const char *gp_queue_runs_dir(const gp_queue *q) { return q->runs; }
const char *gp_queue_path(const gp_queue *q) { return q->path; }

void gp_queue_job_dir(const gp_queue *q, int64_t id, char *buf, size_t n) {
  snprintf(buf, n, "%s/job-%lld", q->runs, (long long)id);
}

gp_rc gp_queue_exec(gp_queue *q, const char *sql, gp_error *err) {
  if (sqlite3_exec(q->db, sql, NULL, NULL, NULL) != SQLITE_OK) return gp_db_error(q->db, err, sql);
  return GP_OK;
}

gp_rc gp_queue_error(const gp_queue *q, gp_error *err, const char *what) {
  return gp_db_error(q->db, err, what);
}

int gp_queue_changes(const gp_queue *q) { return sqlite3_changes(q->db); }

gp_rc gp_queue_prepare(gp_queue *q, const char *sql, sqlite3_stmt **st, const char *what,
                       gp_error *err) {
  *st = NULL;
  if (sqlite3_prepare_v2(q->db, sql, -1, st, NULL) != SQLITE_OK)
    return gp_db_error(q->db, err, what);
  return GP_OK;
}

gp_rc gp_queue_step_done(gp_queue *q, sqlite3_stmt *st, const char *what, gp_error *err) {
  if (sqlite3_step(st) != SQLITE_DONE) return gp_db_error(q->db, err, what);
  return GP_OK;
}

gp_rc gp_queue_begin(gp_queue *q, gp_error *err) {
  return gp_queue_exec(q, "BEGIN IMMEDIATE", err);
}

gp_rc gp_queue_end(gp_queue *q, gp_rc rc, gp_error *err) {
  if (rc == GP_OK && (rc = gp_queue_exec(q, "COMMIT", err)) == GP_OK) return GP_OK;
  sqlite3_exec(q->db, "ROLLBACK", NULL, NULL, NULL);
  return rc;
}

gp_rc gp_queue_prepare_query(gp_queue *q, const char *sql, sqlite3_stmt **st, gp_error *err) {
  const char *tail = NULL;
  *st = NULL;
  if (gp_sqlguard_install(q->db, &q->guard) != 0) return gp_db_error(q->db, err, "query guard");
  if (sqlite3_prepare_v2(q->db, sql, -1, st, &tail) != SQLITE_OK) {
    if (q->guard.why[0])
      return gp_error_set(err, GP_ERR_INVALID, "query: read-only statements only: %s",
                          q->guard.why);
    return gp_error_set(err, GP_ERR_INVALID, "query: %s", sqlite3_errmsg(q->db));
  }
  if (!*st) return gp_error_set(err, GP_ERR_INVALID, "query: no SQL statement given");
  if (tail && tail[strspn(tail, " \t\r\n;")])
    return gp_error_set(err, GP_ERR_INVALID, "query: one statement at a time (extra: %.60s)",
                        tail);
  if (!sqlite3_stmt_readonly(*st))
    return gp_error_set(err, GP_ERR_INVALID, "query: read-only statements only");
  return GP_OK;
}

static int user_version(sqlite3 *db) {
  sqlite3_stmt *st = NULL;
  int v = -1;
  if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, NULL) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW)
    v = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  return v;
}

gp_rc gp_queue_migrate(sqlite3 *db, const char *path, gp_error *err) {
  gp_rc rc = GP_OK;
  for (;;) {
    int v = user_version(db);
    if (v < 0) return gp_db_error(db, err, "reading user_version");
    if (v > gp_schema_count)
      return gp_error_set(err, GP_ERR_CORRUPT,
                          "database %s: schema version %d is newer than this grainpress "
                          "(%d); use a newer grainpress", path, v, gp_schema_count);
    if (v == gp_schema_count) return GP_OK;
    if (sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK)
      return gp_db_error(db, err, "begin migration");
    v = user_version(db); /* another process may have migrated meanwhile */
    if (v < gp_schema_count && v >= 0) {
      char set[64];
      snprintf(set, sizeof set, "PRAGMA user_version = %d", v + 1);
      if (sqlite3_exec(db, gp_schema_migrations[v], NULL, NULL, NULL) != SQLITE_OK ||
          sqlite3_exec(db, set, NULL, NULL, NULL) != SQLITE_OK) {
        gp_error e;
        gp_db_error(db, &e, "migration");
        sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
        rc = gp_error_set(err, GP_ERR_DB, "database %s: migration to schema version %d: %s",
                          path, v + 1, e.msg);
        return rc;
      }
    }
    if (sqlite3_exec(db, "COMMIT", NULL, NULL, NULL) != SQLITE_OK) {
      rc = gp_db_error(db, err, "commit migration");
      sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
      return rc;
    }
  }
}

/* PRAGMA journal_mode = mode, checking that SQLite did switch (it keeps the
 * old mode, and says so only in the result row, when it cannot). */
static gp_rc journal_mode(sqlite3 *db, const char *path, const char *mode, gp_error *err) {
  char sql[64];
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  snprintf(sql, sizeof sql, "PRAGMA journal_mode = %s", mode);
  if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK || sqlite3_step(st) != SQLITE_ROW) {
    rc = gp_error_set(err, GP_ERR_DB, "database %s: cannot set journal_mode %s: %s", path, mode,
                      sqlite3_errmsg(db));
  } else if (strcmp((const char *)sqlite3_column_text(st, 0), mode) != 0) {
    rc = gp_error_set(err, GP_ERR_DB,
                      "database %s: journal_mode stays %s, not %s (another process has it "
                      "open?)", path, (const char *)sqlite3_column_text(st, 0), mode);
  }
  sqlite3_finalize(st);
  return rc;
}

/* A database on a network filesystem whose header says WAL (bytes 18, 19
 * of the file are 2: sqlite.org/fileformat.html) is switched to the
 * rollback journal by the open only when no -wal or -shm file says that
 * some process, maybe on another host, has it open in WAL mode now: even
 * opening it then would touch its shared-memory index over the network. */
static gp_rc netfs_wal_guard(const char *path, const char *fs, int readonly, gp_error *err) {
  unsigned char h[20];
  FILE *f = fopen(path, "rb");
  if (!f) return GP_OK; /* a new database */
  size_t got = fread(h, 1, sizeof h, f);
  fclose(f);
  if (got < sizeof h || h[18] != 2 || h[19] != 2) return GP_OK;
  char side[1100];
  struct stat sb;
  for (int k = 0; k < 2; k++) {
    snprintf(side, sizeof side, "%s%s", path, k ? "-shm" : "-wal");
    if (stat(side, &sb) == 0)
      return gp_error_set(err, GP_ERR_DB,
                          "database %s is in WAL mode on a network filesystem (%s) and %s "
                          "exists: a process (on this or another host) has it open in WAL "
                          "mode, which cannot work there.  Stop it, or move the database to "
                          "a local disk (docs/cluster.md)", path, fs, side);
  }
  if (readonly) /* a read-only connection cannot switch it, and WAL would need the index */
    return gp_error_set(err, GP_ERR_DB,
                        "database %s is in WAL mode on a network filesystem (%s): open it "
                        "read-write once on one host to switch it to the rollback journal "
                        "(grainpress status --db %s)", path, fs, path);
  return GP_OK;
}

/* Before anything is written to a database opened for writing: refuse a
 * read-only file or directory (exit 4), a newer schema and an SQLite
 * database of another program (exit 3), so that none of them is changed
 * (not even switched to WAL). */
static gp_rc refuse_foreign(gp_queue *q, const char *path, int v, int readonly,
                            gp_error *err) {
  if (readonly) goto schema;
  if (sqlite3_db_readonly(q->db, "main") == 1)
    return gp_error_set(err, GP_ERR_IO, "database %s: read-only (the file cannot be written); "
                        "nothing changed", path);
  if (access(q->dir, W_OK) != 0)
    return gp_error_set(err, GP_ERR_IO, "database %s: its directory %s is not writable (%s): "
                        "the -wal and -shm files and run directories go there; nothing changed",
                        path, q->dir, strerror(errno));
  if (v > gp_schema_count)
    return gp_error_set(err, GP_ERR_CORRUPT,
                        "database %s: schema version %d is newer than this grainpress "
                        "(%d); use a newer grainpress", path, v, gp_schema_count);
schema:
  if (v == 0) {
    sqlite3_stmt *st = NULL;
    int n = 0;
    if (sqlite3_prepare_v2(q->db, "SELECT count(*) FROM sqlite_master", -1, &st, NULL) ==
            SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
      n = sqlite3_column_int(st, 0);
    else
      n = -1;
    sqlite3_finalize(st);
    if (n < 0) return gp_db_error(q->db, err, "reading the schema");
    if (n > 0)
      return gp_error_set(err, GP_ERR_CORRUPT,
                          "database %s: an SQLite database of another program (%d schema "
                          "objects, no grainpress schema version); nothing changed", path, n);
  }
  return GP_OK;
}

gp_rc gp_queue_check(gp_queue *q, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  if (sqlite3_prepare_v2(q->db, "PRAGMA quick_check", -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(q->db, err, "quick_check");
    goto end;
  }
  int r = sqlite3_step(st);
  if (r != SQLITE_ROW) {
    rc = gp_error_set(err, GP_ERR_CORRUPT, "database %s: damaged: %s", q->path,
                      sqlite3_errmsg(q->db));
    goto end;
  }
  const char *t = (const char *)sqlite3_column_text(st, 0);
  if (!t || strcmp(t, "ok") != 0)
    rc = gp_error_set(err, GP_ERR_CORRUPT, "database %s: damaged (PRAGMA quick_check: %.300s)",
                      q->path, t ? t : "?");
end:
  sqlite3_finalize(st);
  return rc;
}

/* Busy handler: another process holds the lock.  Retry with a growing
 * nap (1 ms doubling to 50 ms, jittered so that eight workers do not retry
 * in step), give up after busy_limit seconds (GP_BUSY_TIMEOUT, default 60;
 * the statement then fails with SQLITE_BUSY), and say so on stderr when a
 * wait passes 2 s, so a long wait is seen, not mistaken for a hang. */
static int on_busy(void *ctx, int count) {
  gp_queue *q = ctx;
  double now = gp_now();
  if (count == 0) {
    q->busy_since = now;
    q->busy_logged = 0;
  }
  double waited = now - q->busy_since;
  if (waited >= q->busy_limit) {
    fprintf(stderr, "grainpress: database %s: still locked by another process after %.1f s; "
            "giving up (GP_BUSY_TIMEOUT=%g)\n", q->path, waited, q->busy_limit);
    return 0;
  }
  if (waited >= 2 && !q->busy_logged) {
    fprintf(stderr, "grainpress: database %s: waiting for another process's lock (%.1f s so "
            "far, at most %g s)\n", q->path, waited, q->busy_limit);
    q->busy_logged = 1;
  }
  int shift = count < 6 ? count : 6;
  q->busy_rng ^= q->busy_rng << 13;
  q->busy_rng ^= q->busy_rng >> 17;
  q->busy_rng ^= q->busy_rng << 5;
  long ns = (1000000L << shift) + (long)(q->busy_rng % 1000u) * 1000L; /* 1..64 ms + jitter */
  if (ns > 50000000L) ns = 50000000L;
  struct timespec ts = {0, ns};
  nanosleep(&ts, NULL);
  return 1;
}

static double busy_limit_env(void) {
  const char *e = getenv("GP_BUSY_TIMEOUT");
  char *end;
  double v = e ? strtod(e, &end) : 0;
  return e && end != e && *end == 0 && v > 0 && v <= 86400 ? v : 60.0;
}

gp_rc gp_queue_open(const char *path, int readonly, gp_queue **out, gp_error *err) {
  gp_rc rc = GP_OK;
  gp_queue *q = gp_calloc(1, sizeof *q, "queue");
  *out = NULL;
  q->path = gp_strdup(path, "queue path");
  if (gp_netfs_probe(path, q->netfs, sizeof q->netfs, &q->ftype) != 1) q->netfs[0] = 0;
  if (q->netfs[0] && (rc = netfs_wal_guard(path, q->netfs, readonly, err)) != GP_OK) goto end;
  int flags = readonly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path, &q->db, flags, NULL) != SQLITE_OK) {
    rc = gp_error_set(err, GP_ERR_IO, "database %s: cannot open: %s", path,
                      q->db ? sqlite3_errmsg(q->db) : "out of memory");
    goto end;
  }
  q->busy_limit = busy_limit_env();
  q->busy_rng = (uint32_t)getpid() * 2654435761u | 1u;
  sqlite3_busy_handler(q->db, on_busy, q);
  sqlite3_extended_result_codes(q->db, 1);
  /* The directory next to the database, absolute, for run directories. */
  {
    char *copy = gp_strdup(path, "db dir"), *slash = strrchr(copy, '/');
    const char *d = ".";
    if (slash == copy) d = "/";
    else if (slash) { *slash = 0; d = copy; }
    char *abs = realpath(d, NULL);
    q->dir = gp_strdup(abs ? abs : d, "db dir");
    free(abs); /* from libc's realpath, not gp_malloc */
    /* one runs folder per database, so that two databases in one directory
     * (the demo's and a study's) never share a job's files */
    const char *name = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    size_t len = strlen(name);
    if (len > 3 && strcmp(name + len - 3, ".db") == 0) len -= 3;
    size_t rn = strlen(q->dir) + len + 8;
    q->runs = gp_malloc(rn, "runs dir");
    snprintf(q->runs, rn, "%s/%.*s.runs", q->dir, (int)len, name);
    gp_free(copy);
  }
  int v = user_version(q->db);
  if (v < 0 && (sqlite3_errcode(q->db) & 0xff) == SQLITE_READONLY) {
    /* WAL mode: even a reader must create or write the -shm file */
    rc = gp_error_set(err, GP_ERR_IO, "database %s: cannot be read: %s (the file or its "
                      "directory is read-only; a database in WAL mode needs both writable, or "
                      "its -wal and -shm files present); nothing changed", path,
                      sqlite3_errmsg(q->db));
    goto end;
  }
  if (v < 0) {
    rc = gp_error_set(err, GP_ERR_CORRUPT, "database %s: not an SQLite database: %s", path,
                      sqlite3_errmsg(q->db));
    goto end;
  }
  if ((rc = refuse_foreign(q, path, v, readonly, err)) != GP_OK) goto end;
  /* A writer reads the whole file once before its first write, so that a
   * damaged database is refused as it is instead of being written to. */
  if (!readonly && (rc = gp_queue_check(q, err)) != GP_OK) goto end;
  /* A task file (taskfile.h) shares the job directories of its main
   * database, whose runs folder holds it. */
  {
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(q->db, "PRAGMA application_id", -1, &st, NULL) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW)
      q->taskfile = sqlite3_column_int64(st, 0) == GP_TASKFILE_APPID;
    sqlite3_finalize(st);
    if (q->taskfile) {
      gp_free(q->runs);
      q->runs = gp_strdup(q->dir, "runs dir");
    }
  }
  if (readonly) {
    if (sqlite3_exec(q->db, "PRAGMA query_only = 1", NULL, NULL, NULL) != SQLITE_OK) {
      rc = gp_db_error(q->db, err, "query_only");
      goto end;
    }
    if (v != gp_schema_count) {
      rc = gp_error_set(err, GP_ERR_CORRUPT,
                        "database %s: schema version %d, this grainpress expects %d (%s)",
                        path, v, gp_schema_count,
                        v < gp_schema_count ? "run grainpress status once to migrate it"
                                            : "use a newer grainpress");
      goto end;
    }
  } else if (q->netfs[0] || q->taskfile) {
    /* Never WAL on a network filesystem (its shared memory index works on
     * one host only); a task file has one writer, so no WAL either, which
     * keeps it one self-contained file for ingest.  The rollback journal
     * with full syncs instead (docs/cluster.md). */
    if ((rc = journal_mode(q->db, path, "delete", err)) != GP_OK ||
        sqlite3_exec(q->db, "PRAGMA synchronous = FULL", NULL, NULL, NULL) != SQLITE_OK) {
      if (rc == GP_OK) rc = gp_db_error(q->db, err, "synchronous");
      goto end;
    }
  } else {
    if ((rc = journal_mode(q->db, path, "wal", err)) != GP_OK ||
        sqlite3_exec(q->db, "PRAGMA synchronous = NORMAL", NULL, NULL, NULL) != SQLITE_OK) {
      if (rc == GP_OK) rc = gp_db_error(q->db, err, "synchronous");
      goto end;
    }
  }
  if ((rc = gp_queue_migrate(q->db, path, err)) != GP_OK) goto end;
  sqlite3_exec(q->db, "PRAGMA foreign_keys = ON", NULL, NULL, NULL);
  *out = q;
  q = NULL;
end:
  gp_queue_close(q);
  return rc;
}

void gp_queue_close(gp_queue *q) {
  if (!q) return;
  sqlite3_close(q->db);
  gp_free(q->path);
  gp_free(q->dir);
  gp_free(q->runs);
  gp_free(q);
}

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

gp_rc gp_queue_fail(gp_queue *q, int64_t id, const char *worker, const char *msg,
                    gp_error *err) {
  return owned_update(q, id, worker,
                      "UPDATE jobs SET state = 'failed', worker = NULL, lease_expires = NULL, "
                      "finished_at = ?3, last_error = ?4 "
                      "WHERE id = ?1 AND worker = ?2 AND state = 'running'",
                      msg, "failed", err);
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
