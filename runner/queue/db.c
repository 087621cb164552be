/* queue/db.c: the queue's database: open (WAL or the rollback journal,
 * netfs.h), migrate the schema, refuse a foreign file, authorise user SQL
 * (sqlguard.h), the busy handler, and the small statement helpers every
 * part of the queue uses.  See queue.h for the concurrency contract.  Not
 * here: the jobs' transitions (queue.c), sample, profile and summary rows
 * (store.c). */
#define _XOPEN_SOURCE 700
#include "queue/db.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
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


double gp_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

gp_rc gp_db_error(sqlite3 *db, gp_error *err, const char *what) {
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

static gp_queue_notice_fn notice_fn;
static void *notice_ctx;

void gp_queue_set_notice(gp_queue_notice_fn fn, void *ctx) {
  notice_fn = fn;
  notice_ctx = ctx;
}

static void notice(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void notice(const char *fmt, ...) {
  if (!notice_fn) return;
  char msg[4400];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  notice_fn(notice_ctx, msg);
}

/* Busy handler: another process holds the lock.  Retry with a growing
 * nap (1 ms doubling to 50 ms, jittered so that eight workers do not retry
 * in step), give up after busy_limit seconds (GP_BUSY_TIMEOUT, default 60;
 * the statement then fails with SQLITE_BUSY), and say so (a notice) when a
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
    notice("database %s: still locked by another process after %.1f s; giving up "
           "(GP_BUSY_TIMEOUT=%g)", q->path, waited, q->busy_limit);
    return 0;
  }
  if (waited >= 2 && !q->busy_logged) {
    notice("database %s: waiting for another process's lock (%.1f s so far, at most %g s)",
           q->path, waited, q->busy_limit);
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

