/* queue/store.h: a run's samples, profiles and summary as database rows
 * (tables sample_data, profile_data, summaries of schema/001_init.sql).
 * Rows are keyed by (job, step) and written with upserts, so a run that
 * is resumed from an older checkpoint and replays samples leaves neither
 * duplicates nor gaps. */
#ifndef GP_RUNNER_STORE_H
#define GP_RUNNER_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "grainpress/observe.h"
#include "grainpress/run.h"
#include "queue/queue.h"

/* A sample written while the job runs, with its provisional front. */
typedef struct gp_pending {
  size_t idx;      /* observer index */
  gp_front front;  /* gp_observer_provisional right after the sample */
} gp_pending;

/* In one transaction: renew job id's lease for worker (with progress pr)
 * and, when the job is still the worker's, upsert the n pending sample rows
 * of run.  *mine 0: the job is no longer this worker's, nothing written. */
gp_rc gp_store_progress(gp_queue *q, int64_t id, const char *worker, double lease_s,
                        const gp_run *run, const gp_pending *pend, size_t n,
                        const gp_progress *pr, int *mine, gp_error *err);

/* In one transaction: mark job id failed with msg (gp_queue_fail, if
 * still worker's) and, when run is not NULL, keep what it had computed:
 * the n pending sample rows (as gp_store_progress writes them) and the
 * profiles of every sample of run, so that a run the engine stopped (an
 * overlap past overlap_max, a grain out of the cell) can be studied up to
 * the step it failed at.  No summary: that is for done jobs.  When the
 * rows cannot be written, the job is still marked failed (gp_queue_fail). */
gp_rc gp_store_fail(gp_queue *q, int64_t id, const char *worker, const gp_run *run,
                    const gp_pending *pend, size_t n, const char *msg, gp_error *err);

/* In one transaction: mark job id done (gp_queue_finish, if still
 * worker's), upsert every sample row of run with its final front, replace
 * the job's profile rows and write its summary.  *mine as above. */
gp_rc gp_store_finish(gp_queue *q, int64_t id, const char *worker, const gp_run *run,
                      const gp_summary *sum, int *mine, gp_error *err);

/* Recompute the summary of done job id from its rows with this build's
 * analysis (gp_observer_analyse on the stored samples and profiles, which
 * hold every value the analysis reads, bit for bit), and in one
 * transaction rewrite its sample fronts and summary row and log a
 * "summarized" event.  The result is *sum.  GP_ERR_INVALID for an unknown
 * or not-done job, GP_ERR_CORRUPT for missing profile rows; nothing is
 * written then. */
gp_rc gp_store_resummarize(gp_queue *q, int64_t id, gp_summary *sum, gp_error *err);

#endif
