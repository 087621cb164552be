/* queue/timing.c: the worker time and steps of the done jobs (timing.h).
 * A claim's time runs from its 'claimed' event to the job's next event
 * among released, finished and failed; a claim whose next event is 'lost'
 * or 'taken_over' (its worker was killed) has no end time and is skipped. */
#include "queue/timing.h"

#include "grainpress/alloc.h"

static const char JOB_TIMES_SQL[] =
    "WITH ev AS ("
    "  SELECT job_id, event, at,"
    "         lead(at) OVER (PARTITION BY job_id ORDER BY id) AS next_at,"
    "         lead(event) OVER (PARTITION BY job_id ORDER BY id) AS next_event"
    "  FROM events"
    "  WHERE event IN ('claimed', 'released', 'finished', 'failed', 'lost', 'taken_over')),"
    " run AS ("
    "  SELECT job_id, count(*) AS claims, sum(next_at - at) AS seconds FROM ev"
    "  WHERE event = 'claimed' AND next_event IN ('released', 'finished', 'failed')"
    "  GROUP BY job_id)"
    " SELECT j.id, run.claims, run.seconds, coalesce(j.progress_step, 0)"
    " FROM jobs j JOIN run ON run.job_id = j.id WHERE j.state = 'done' ORDER BY j.id";

gp_rc gp_queue_job_times(gp_queue *q, gp_job_time **out, size_t *n, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_job_time *v = NULL;
  size_t len = 0, cap = 0;
  *out = NULL;
  *n = 0;
  gp_rc rc = gp_queue_prepare(q, JOB_TIMES_SQL, &st, "job times", err);
  if (rc != GP_OK) goto end;
  int s;
  while ((s = sqlite3_step(st)) == SQLITE_ROW) {
    if (len == cap) {
      cap = cap ? 2 * cap : 64;
      v = gp_realloc(v, cap * sizeof *v, "job times");
    }
    v[len].id = sqlite3_column_int64(st, 0);
    v[len].claims = sqlite3_column_int(st, 1);
    v[len].seconds = sqlite3_column_double(st, 2);
    v[len].steps = sqlite3_column_int64(st, 3);
    len++;
  }
  if (s != SQLITE_DONE) {
    rc = gp_queue_error(q, err, "job times");
    goto end;
  }
  *out = v;
  *n = len;
  v = NULL;
end:
  sqlite3_finalize(st);
  gp_free(v);
  return rc;
}
