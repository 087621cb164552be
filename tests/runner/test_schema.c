/* test_schema.c: the database schema against the engine's tables (one
 * jobs column per parameter, one profile column per field, names and
 * types), and the migrations on open from version-1 and version-2
 * database files (data/v1.sql, data/v2.sql: the jobs keep their parameters
 * and hashes and get snapshot_s = "") and the refusal of a database newer
 * than the program. */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "gp_test.h"
#include "grainpress/observe.h"
#include "grainpress/params.h"
#include "queue/queue.h"
#include "queue/schema.h"

/* Columns of a table that are not parameters. */
static const char *const JOB_META[] = {
    "id", "hash", "canonical", "state", "priority", "attempts", "max_attempts", "worker",
    "lease_expires", "heartbeat_at", "checkpoint", "created_at", "started_at", "finished_at",
    "last_error", "progress_step", "progress_s", "progress_L", "progress_sigma_p",
    "progress_rate", "snapshots", "progress_L_direct", NULL};

static int in_list(const char *const *l, const char *s) {
  for (; *l; l++)
    if (!strcmp(*l, s)) return 1;
  return 0;
}

/* Declared type of column name in table, or "" when it is missing. */
static void column_type(sqlite3 *db, const char *table, const char *name, char *type,
                        size_t n) {
  sqlite3_stmt *st;
  char sql[128];
  snprintf(sql, sizeof sql, "PRAGMA table_info(%s)", table);
  type[0] = 0;
  sqlite3_prepare_v2(db, sql, -1, &st, NULL);
  while (sqlite3_step(st) == SQLITE_ROW)
    if (!strcmp((const char *)sqlite3_column_text(st, 1), name))
      snprintf(type, n, "%s", (const char *)sqlite3_column_text(st, 2));
  sqlite3_finalize(st);
}

static void check_columns(sqlite3 *db) {
  size_t np;
  const gp_param_info *t = gp_params_table(&np);
  char type[64];
  /* every parameter has a column of the right type */
  for (size_t i = 0; i < np; i++) {
    column_type(db, "jobs", t[i].name, type, sizeof type);
    const char *want = t[i].type == GP_PT_DOUBLE ? "REAL" : t[i].type == GP_PT_U64 ? "INTEGER"
                                                                                   : "TEXT";
    if (strcmp(type, want) != 0)
      fprintf(stderr, "parameter %s: jobs column type '%s', want %s (add a migration in "
              "schema/)\n", t[i].name, type, want);
    CHECK(strcmp(type, want) == 0);
  }
  /* every other column is bookkeeping, not a stale parameter */
  sqlite3_stmt *st;
  sqlite3_prepare_v2(db, "PRAGMA table_info(jobs)", -1, &st, NULL);
  int ncols = 0;
  while (sqlite3_step(st) == SQLITE_ROW) {
    const char *name = (const char *)sqlite3_column_text(st, 1);
    int known = in_list(JOB_META, name) || gp_params_find(name) != NULL;
    if (!known) fprintf(stderr, "jobs column %s is neither a parameter nor bookkeeping\n", name);
    CHECK(known);
    ncols++;
  }
  sqlite3_finalize(st);
  CHECK(ncols == (int)np + 22);
  /* every profile field has a column */
  for (int f = 0; f < GP_NFIELDS; f++) {
    column_type(db, "profile_data", gp_field_name((gp_field)f), type, sizeof type);
    if (strcmp(type, "REAL")) fprintf(stderr, "field %s: no profile_data column\n",
                                      gp_field_name((gp_field)f));
    CHECK(strcmp(type, "REAL") == 0);
  }
}

static int count(sqlite3 *db, const char *sql) {
  sqlite3_stmt *st;
  int n = -1;
  if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
    n = sqlite3_column_int(st, 0);
  else
    fprintf(stderr, "%s: %s\n", sql, sqlite3_errmsg(db));
  sqlite3_finalize(st);
  return n;
}

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  static char buf[1 << 16];
  size_t got = fread(buf, 1, n < (long)sizeof buf - 1 ? (size_t)n : sizeof buf - 1, f);
  buf[got] = 0;
  fclose(f);
  return buf;
}

/* Load data/NAME.sql into a new database file db (user_version v). */
static void load_fixture(const char *name, const char *db_path, int v) {
  sqlite3 *db;
  char path[1024];
  snprintf(path, sizeof path, "%s/%s.sql", GP_TEST_DATA, name);
  char *sql = slurp(path);
  CHECK(sql != NULL);
  sqlite3_open(db_path, &db);
  CHECK(sql && sqlite3_exec(db, sql, NULL, NULL, NULL) == SQLITE_OK);
  CHECK(count(db, "PRAGMA user_version") == v);
  sqlite3_close(db);
}

/* The job's hash as stored equals the hash of its parameters read back. */
static int hash_kept(const gp_job *job) {
  char hex[17];
  gp_params_hash(&job->p, hex);
  if (strcmp(hex, job->hash)) fprintf(stderr, "job %lld: stored hash %s, parameters hash to %s\n",
                                      (long long)job->id, job->hash, hex);
  return strcmp(hex, job->hash) == 0;
}

int main(void) {
  gp_error e;
  gp_queue *q = NULL;
  const char *fresh = "schema_fresh.db", *old = "schema_v1.db", *newer = "schema_new.db";
  const char *old2 = "schema_v2.db";
  unlink(fresh);
  unlink(old);
  unlink(old2);
  unlink(newer);

  /* A fresh database: every migration, WAL, columns match the engine. */
  CHECK_OK(gp_queue_open(fresh, 0, &q, &e), &e);
  CHECK(q != NULL);
  if (q) {
    sqlite3 *db = gp_queue_db(q);
    CHECK(count(db, "PRAGMA user_version") == gp_schema_count);
    CHECK(gp_schema_count >= 2);
    check_columns(db);
    CHECK(count(db, "SELECT count(*) FROM summary") == 0);
    CHECK(count(db, "SELECT count(*) FROM samples") == 0);
    CHECK(count(db, "SELECT count(*) FROM profiles") == 0);
    CHECK(count(db, "SELECT count(*) FROM fig5_gap") == 0);
    CHECK(count(db, "SELECT count(*) FROM fig6_phi0") == 0);
    CHECK(count(db, "SELECT count(*) FROM fig7_inertial") == 0);
    sqlite3_stmt *st;
    sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, NULL);
    CHECK(sqlite3_step(st) == SQLITE_ROW && !strcmp((const char *)sqlite3_column_text(st, 0), "wal"));
    sqlite3_finalize(st);
    gp_queue_close(q);
    q = NULL;
  }
  /* Opening again changes nothing. */
  CHECK_OK(gp_queue_open(fresh, 0, &q, &e), &e);
  if (q) CHECK(count(gp_queue_db(q), "PRAGMA user_version") == gp_schema_count);
  gp_queue_close(q);
  q = NULL;

  /* A version-1 file migrates on open and keeps its job. */
  load_fixture("v1", old, 1);
  CHECK_OK(gp_queue_open(old, 0, &q, &e), &e);
  if (q) {
    sqlite3 *db = gp_queue_db(q);
    CHECK(count(db, "PRAGMA user_version") == gp_schema_count);
    check_columns(db);
    gp_job job;
    int found = 0;
    CHECK_OK(gp_queue_get(q, 1, &job, &found, &e), &e);
    CHECK(found);
    CHECK_NEAR(job.p.D, 5, 0);
    CHECK(job.p.seed == 7);
    CHECK(!strcmp(job.p.sweep, "old"));
    CHECK(!strcmp(job.p.snapshot_s, ""));
    CHECK(!strcmp(job.state, "queued"));
    CHECK(count(db, "SELECT count(*) FROM jobs WHERE progress_s IS NULL") == 1);
    CHECK(count(db, "SELECT count(*) FROM jobs WHERE snapshots IS NULL") == 1);
    CHECK(count(db, "SELECT count(*) FROM summary") == 0);
    gp_queue_close(q);
    q = NULL;
  }
  /* A version-2 file (before snapshot_s) migrates to 3: the job keeps its
   * parameters and its hash, has no snapshots, and enqueuing the same job
   * with snapshots added finds it instead of adding a new one. */
  load_fixture("v2", old2, 2);
  CHECK_OK(gp_queue_open(old2, 0, &q, &e), &e);
  if (q) {
    sqlite3 *db = gp_queue_db(q);
    CHECK(count(db, "PRAGMA user_version") == gp_schema_count);
    check_columns(db);
    gp_job job;
    int found = 0, added = 1;
    CHECK_OK(gp_queue_get(q, 1, &job, &found, &e), &e);
    CHECK(found);
    CHECK_NEAR(job.p.D, 4, 0);
    CHECK(job.p.seed == 9);
    CHECK(!strcmp(job.p.sweep, "older"));
    CHECK(!strcmp(job.p.snapshot_s, ""));
    CHECK(hash_kept(&job));
    gp_params p = job.p;
    snprintf(p.snapshot_s, sizeof p.snapshot_s, "5, 10");
    CHECK_OK(gp_params_resolve(&p, &e), &e);
    int64_t id = 0;
    char state[16] = "";
    CHECK_OK(gp_queue_enqueue(q, &p, &id, &added, state, &e), &e);
    CHECK(id == 1 && added == 0 && !strcmp(state, "queued"));
    CHECK(count(db, "SELECT count(*) FROM jobs") == 1);
    /* a new job keeps its snapshot list through the table */
    p.seed = 10;
    CHECK_OK(gp_queue_enqueue(q, &p, &id, &added, state, &e), &e);
    CHECK(added == 1);
    CHECK_OK(gp_queue_get(q, id, &job, &found, &e), &e);
    CHECK(found && !strcmp(job.p.snapshot_s, "5, 10"));
    gp_queue_close(q);
    q = NULL;
  }
  /* Read-only open of the migrated file works; writes are refused. */
  CHECK_OK(gp_queue_open(old, 1, &q, &e), &e);
  if (q) CHECK(sqlite3_exec(gp_queue_db(q), "DELETE FROM jobs", NULL, NULL, NULL) != SQLITE_OK);
  if (q) CHECK(count(gp_queue_db(q), "SELECT count(*) FROM jobs") == 1);
  gp_queue_close(q);
  q = NULL;

  /* A database from a newer grainpress is refused, not touched. */
  {
    sqlite3 *db;
    sqlite3_open(newer, &db);
    sqlite3_exec(db, "PRAGMA user_version = 99", NULL, NULL, NULL);
    sqlite3_close(db);
  }
  CHECK(gp_queue_open(newer, 0, &q, &e) == GP_ERR_CORRUPT);
  CHECK(q == NULL);
  CHECK(strstr(e.msg, "99") != NULL);
  TEST_END();
}
