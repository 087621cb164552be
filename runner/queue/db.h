/* queue/db.h: the queue's database handle (queue/db.c): open (creating
 * and migrating the schema: schema/NNN_*.sql, PRAGMA user_version), check,
 * close, and the statement and transaction helpers the rest of the queue
 * and the runner use so that they never hold the connection.  The jobs'
 * transitions are queue/queue.h. */
#ifndef GP_QUEUE_DB_H
#define GP_QUEUE_DB_H

#include <stddef.h>
#include <stdint.h>

#include <sqlite3.h>

#include "grainpress/error.h"
#include "util/exit.h" /* GP_ERR_DB */

typedef struct gp_queue gp_queue;

/* Open (creating when missing unless readonly) and migrate the database at
 * path.  readonly: SQLITE_OPEN_READONLY and PRAGMA query_only, no
 * migration (an outdated database is refused).  GP_ERR_IO when the file
 * cannot be opened or (not readonly) the file or its directory cannot be
 * written, GP_ERR_CORRUPT when it is not a grainpress database or is newer
 * than this program or damaged (gp_queue_check); none of these is changed. */
gp_rc gp_queue_open(const char *path, int readonly, gp_queue **out, gp_error *err);
/* Where the queue's notices go: the busy handler's word when a wait for
 * another process's lock passes 2 s and when it gives up (GP_BUSY_TIMEOUT),
 * one line without a newline ("database PATH: waiting for another
 * process's lock (2.0 s so far, at most 60 s)").  Process-wide, as SQLite's
 * SQLITE_CONFIG_LOG is: a wait can come in any open or statement of any
 * part of the runner.  cli/ sets a writer to stderr once at start-up;
 * unset (or fn NULL) the notices are dropped. */
typedef void (*gp_queue_notice_fn)(void *ctx, const char *msg);
void gp_queue_set_notice(gp_queue_notice_fn fn, void *ctx);

/* PRAGMA quick_check: GP_ERR_CORRUPT naming the file and the first
 * problem when the database is damaged.  Reads the whole file; every open
 * for writing runs it before the first write, so that nothing is written to
 * a damaged database and no worker starts a job against one. */
gp_rc gp_queue_check(gp_queue *q, gp_error *err);
/* Close; NULL is a no-op. */
void gp_queue_close(gp_queue *q);

/* PRAGMA application_id of a task file: a database that holds the jobs
 * assigned to one Slurm array task (taskfile.h).  It lives in the runs
 * folder of its main database and shares its job directories; it never
 * uses WAL. */
#define GP_TASKFILE_APPID 0x47505431 /* "GPT1" */

/* The connection itself, for the tests that poke the schema; the runner's
 * own code goes through the functions below. */
sqlite3 *gp_queue_db(const gp_queue *q);
/* The network filesystem the database is on ("nfs", "lustre", ...; its
 * f_type in *ftype when ftype is not NULL), or NULL when it is local.  On
 * a network filesystem the database uses the rollback journal, never WAL. */
const char *gp_queue_netfs(const gp_queue *q, unsigned long *ftype);
/* 1 when the database is a task file (GP_TASKFILE_APPID). */
int gp_queue_is_taskfile(const gp_queue *q);
/* The absolute folder of the job directories (<name>.runs; a task file's
 * own folder). */
const char *gp_queue_runs_dir(const gp_queue *q);
const char *gp_queue_path(const gp_queue *q);
/* The directory of job id's files: <dir of the database>/<its name less
 * .db>.runs/job-<id> (grainpress.db: grainpress.runs/job-1). */
void gp_queue_job_dir(const gp_queue *q, int64_t id, char *buf, size_t n);

/* Apply the pending migrations of schema/ to db (each in BEGIN IMMEDIATE,
 * so concurrent openers migrate once).  For gp_queue_open and tests. */
gp_rc gp_queue_migrate(sqlite3 *db, const char *path, gp_error *err);

/* Run one statement without results ("BEGIN IMMEDIATE", "COMMIT", ...). */
gp_rc gp_queue_exec(gp_queue *q, const char *sql, gp_error *err);

/* One transaction: gp_queue_begin (BEGIN IMMEDIATE), the work, then
 * rc = gp_queue_end(q, rc, err): COMMIT when rc is GP_OK, else (or when the
 * COMMIT fails) ROLLBACK; returns the first error. */
gp_rc gp_queue_begin(gp_queue *q, gp_error *err);
gp_rc gp_queue_end(gp_queue *q, gp_rc rc, gp_error *err);

/* The small statement helpers the store and the inspection commands use,
 * so that they never hold the connection: prepare sql into *st (NULL on
 * error), step st to its end, rows changed by the last statement, and
 * err set from the connection's last error ("database: WHAT: ..."). */
gp_rc gp_queue_prepare(gp_queue *q, const char *sql, sqlite3_stmt **st, const char *what,
                       gp_error *err);
gp_rc gp_queue_step_done(gp_queue *q, sqlite3_stmt *st, const char *what, gp_error *err);
int gp_queue_changes(const gp_queue *q);
gp_rc gp_queue_error(const gp_queue *q, gp_error *err, const char *what);
/* A user's statement (grainpress query): exactly one, read-only, and
 * passed by the authorizer of sqlguard.h (no ATTACH, VACUUM INTO, writing
 * pragmas, load_extension, ...); GP_ERR_INVALID saying why not
 * ("query: ..."). *st NULL on error. */
gp_rc gp_queue_prepare_query(gp_queue *q, const char *sql, sqlite3_stmt **st, gp_error *err);

/* Unix time in seconds. */
double gp_now(void);

#endif
