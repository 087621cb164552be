/* queue/timing.h: what each finished job took, read from the queue's own
 * events (queue/timing.c): the worker time of its claims and the steps it
 * reached.  `grainpress cost --db` sets it against the cost model, and
 * docs/validation/job_hours.sql is the same reading in SQL. */
#ifndef GP_RUNNER_QUEUE_TIMING_H
#define GP_RUNNER_QUEUE_TIMING_H

#include <stddef.h>
#include <stdint.h>

#include "grainpress/error.h"
#include "queue/db.h"

/* One done job: its claims that ended (released, finished or failed), the
 * sum of their claim-to-end seconds (the time between a stop and the next
 * claim is not counted; a claim lost to a kill has no end and is left
 * out), and the last step it reached (progress_step). */
typedef struct gp_job_time {
  int64_t id;
  int claims;
  double seconds;
  int64_t steps;
} gp_job_time;

/* The done jobs of q in id order (*out, gp_free; NULL when none); each
 * has at least the claim that finished it (ingest copies a task file's
 * events with its job). */
gp_rc gp_queue_job_times(gp_queue *q, gp_job_time **out, size_t *n, gp_error *err);

#endif
