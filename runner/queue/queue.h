/* queue.h: the job queue in SQLite.  Opening migrates the schema
 * (schema/NNN_*.sql, PRAGMA user_version); enqueue, claim, heartbeat,
 * release, fail, cancel and retry are each one short transaction; finish
 * (running -> done) runs inside the store's.
 *
 * Concurrency: WAL mode (the rollback journal on a network filesystem and
 * in task files: netfs.h), a busy timeout, claims inside BEGIN IMMEDIATE.
 * A claimed job is the claiming worker's while its lease lasts; every
 * later write for the job checks (id, worker, state = 'running') in the
 * same statement, so a worker that lost its lease changes nothing.
 * All job values reach SQL as bound parameters; column names come from
 * the engine's parameter table only. */
#ifndef GP_RUNNER_QUEUE_H
#define GP_RUNNER_QUEUE_H

#include <stddef.h>
#include <stdint.h>

#include <sqlite3.h>

#include "grainpress/error.h"
#include "grainpress/params.h"
#include "util/exit.h" /* GP_ERR_DB */

typedef struct gp_queue gp_queue;

/* A claimed (or looked-up) job. */
typedef struct gp_job {
  int64_t id;
  gp_params p;
  char hash[17];
  char state[16];
  int attempts, max_attempts;
  int taken_over;         /* 1 when the claim took an expired lease over */
  char prev_worker[128];  /* the worker whose lease expired, when taken_over */
} gp_job;

/* Progress written with each heartbeat (NaN: unknown). */
typedef struct gp_progress {
  int64_t step;
  double s, L, sigma_p, rate;
  double L_direct; /* the direct plug length (L: the straight-line front's, NaN before a plug) */
} gp_progress;

/* Open (creating when missing unless readonly) and migrate the database at
 * path.  readonly: SQLITE_OPEN_READONLY and PRAGMA query_only, no
 * migration (an outdated database is refused).  GP_ERR_IO when the file
 * cannot be opened or (not readonly) the file or its directory cannot be
 * written, GP_ERR_CORRUPT when it is not a grainpress database or is newer
 * than this program or damaged (gp_queue_check); none of these is changed. */
gp_rc gp_queue_open(const char *path, int readonly, gp_queue **out, gp_error *err);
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

/* Insert the resolved params p as a queued job unless a job with the same
 * hash exists.  *id gets the job's id, *added 1 when it is new; state (16
 * bytes, may be NULL) the existing job's state.  No transaction of its own. */
gp_rc gp_queue_enqueue(gp_queue *q, const gp_params *p, int64_t *id, int *added, char *state,
                       gp_error *err);

/* Claim the best queued job (or one whose lease expired), or job only_id
 * when only_id > 0.  Jobs that used up max_attempts are marked failed on
 * the way.  *got is 0 when there is nothing to claim. */
gp_rc gp_queue_claim(gp_queue *q, const char *worker, double lease_s, int64_t only_id,
                     gp_job *job, int *got, gp_error *err);

/* Renew the lease of job id for worker (and store pr, which may be NULL).
 * *mine is 0 when the job is no longer this worker's (taken over,
 * cancelled): the worker must drop it. */
gp_rc gp_queue_heartbeat(gp_queue *q, int64_t id, const char *worker, double lease_s,
                         const gp_progress *pr, int *mine, gp_error *err);

/* Give job id back to the queue (a clean stop: attempts not counted). */
gp_rc gp_queue_release(gp_queue *q, int64_t id, const char *worker, const char *why,
                       gp_error *err);

/* running -> done: mark job id done when it is still worker's (*mine 1),
 * else change nothing (*mine 0).  No transaction of its own: the store
 * calls it inside the one that writes the job's results (gp_store_finish). */
gp_rc gp_queue_finish(gp_queue *q, int64_t id, const char *worker, int *mine, gp_error *err);

/* Mark job id failed with message msg (when it is still worker's). */
gp_rc gp_queue_fail(gp_queue *q, int64_t id, const char *worker, const char *msg,
                    gp_error *err);

/* Record the checkpoint path of job id. */
gp_rc gp_queue_set_checkpoint(gp_queue *q, int64_t id, const char *path, gp_error *err);
/* Record the path of job id's snapshot file (column snapshots). */
gp_rc gp_queue_set_snapshots(gp_queue *q, int64_t id, const char *path, gp_error *err);

/* cancel: queued/running/failed -> cancelled; retry: failed/cancelled ->
 * queued with attempts reset.  GP_ERR_INVALID naming the state otherwise,
 * or when there is no such job. */
gp_rc gp_queue_cancel(gp_queue *q, int64_t id, gp_error *err);
gp_rc gp_queue_retry(gp_queue *q, int64_t id, gp_error *err);

/* Set the priority of job id (claims take the highest first, then the
 * oldest); *old gets the previous value.  An event records a change.  No
 * transaction of its own (enqueue calls it inside its own).  GP_ERR_INVALID
 * when there is no such job. */
gp_rc gp_queue_set_priority(gp_queue *q, int64_t id, int priority, int *old, gp_error *err);

/* Append an event row (job, worker, event, detail). */
gp_rc gp_queue_event(gp_queue *q, int64_t id, const char *worker, const char *event,
                     const char *detail, gp_error *err);

/* Read job id (params, state, attempts).  *found 0 when there is none. */
gp_rc gp_queue_get(gp_queue *q, int64_t id, gp_job *job, int *found, gp_error *err);

/* Unix time in seconds. */
double gp_now(void);


#endif
