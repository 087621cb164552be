/* queue/queue.h: the job queue in SQLite: its jobs (queue/queue.c).  The
 * handle, its opening and migration and the statement helpers are
 * queue/db.h, included here.  Enqueue, claim, heartbeat,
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
#include "queue/db.h"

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
/* The same (and its event) inside the caller's transaction, as
 * gp_queue_finish: *mine 0 when the job was no longer worker's. */
gp_rc gp_queue_mark_failed(gp_queue *q, int64_t id, const char *worker, const char *msg,
                           int *mine, gp_error *err);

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


#endif
