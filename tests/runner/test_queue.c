/* test_queue.c: the queue's claim/lease protocol without running jobs:
 * duplicates by hash, one claim per job, take-over after lease expiry, a
 * stale worker's writes refused, release, give-up after max_attempts,
 * cancel and retry rules. */
#define _POSIX_C_SOURCE 200809L
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gp_test.h"
#include "queue/queue.h"

static gp_params job_params(double D, uint64_t seed) {
  gp_params p;
  gp_error e;
  gp_params_defaults(&p);
  p.D = D;
  p.phi0 = 0.3;
  p.seed = seed;
  if (gp_params_resolve(&p, &e) != GP_OK) fprintf(stderr, "resolve: %s\n", e.msg);
  return p;
}

static void nap(double s) {
  struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
  nanosleep(&ts, NULL);
}

int main(void) {
  gp_error e;
  gp_queue *q = NULL;
  const char *path = "queue_test.db";
  unlink(path);
  CHECK_OK(gp_queue_open(path, 0, &q, &e), &e);
  if (!q) TEST_END();
  int64_t id1, id2, id3;
  int added;
  char state[16];
  gp_params p1 = job_params(3, 1), p2 = job_params(4, 1), p1b = job_params(3, 1);
  CHECK_OK(gp_queue_enqueue(q, &p1, &id1, &added, state, &e), &e);
  CHECK(added == 1);
  CHECK_OK(gp_queue_enqueue(q, &p2, &id2, &added, state, &e), &e);
  CHECK(added == 1 && id2 != id1);
  /* same parameters, other sweep label: the same job */
  snprintf(p1b.sweep, sizeof p1b.sweep, "other");
  CHECK_OK(gp_queue_enqueue(q, &p1b, &id3, &added, state, &e), &e);
  CHECK(added == 0 && id3 == id1 && !strcmp(state, "queued"));

  gp_job a, b, c;
  int got;
  CHECK_OK(gp_queue_claim(q, "w1", 0.3, 0, &a, &got, &e), &e);
  CHECK(got && a.id == id1 && a.attempts == 1 && !a.taken_over);
  CHECK_NEAR(a.p.D, 3, 0);
  CHECK(memcmp(&a.p, &p1, sizeof p1) == 0); /* parameters round-trip bitwise */
  CHECK_OK(gp_queue_claim(q, "w2", 0.3, 0, &b, &got, &e), &e);
  CHECK(got && b.id == id2);
  CHECK_OK(gp_queue_claim(q, "w3", 0.3, 0, &c, &got, &e), &e);
  CHECK(!got); /* both held under live leases */

  /* w2 keeps its lease alive, w1 does not */
  nap(0.2);
  int mine;
  CHECK_OK(gp_queue_heartbeat(q, id2, "w2", 0.3, NULL, &mine, &e), &e);
  CHECK(mine);
  nap(0.2);
  CHECK_OK(gp_queue_claim(q, "w3", 5, 0, &c, &got, &e), &e);
  CHECK(got && c.id == id1 && c.taken_over && !strcmp(c.prev_worker, "w1") && c.attempts == 2);
  /* the stale worker can no longer touch the job */
  CHECK_OK(gp_queue_heartbeat(q, id1, "w1", 5, NULL, &mine, &e), &e);
  CHECK(!mine);
  CHECK_OK(gp_queue_fail(q, id1, "w1", "stale", &e), &e);
  gp_job now;
  int found;
  CHECK_OK(gp_queue_get(q, id1, &now, &found, &e), &e);
  CHECK(found && !strcmp(now.state, "running"));

  /* a clean release does not count as an attempt */
  CHECK_OK(gp_queue_release(q, id1, "w3", "test", &e), &e);
  CHECK_OK(gp_queue_get(q, id1, &now, &found, &e), &e);
  CHECK(!strcmp(now.state, "queued") && now.attempts == 1);

  /* a job that keeps dying is given up after max_attempts */
  sqlite3_exec(gp_queue_db(q), "UPDATE jobs SET max_attempts = 2", NULL, NULL, NULL);
  CHECK_OK(gp_queue_claim(q, "w4", 0.1, id1, &c, &got, &e), &e);
  CHECK(got && c.attempts == 2);
  nap(0.2);
  CHECK_OK(gp_queue_claim(q, "w5", 0.1, id1, &c, &got, &e), &e);
  CHECK(!got);
  CHECK_OK(gp_queue_get(q, id1, &now, &found, &e), &e);
  CHECK(!strcmp(now.state, "failed"));

  /* cancel and retry */
  CHECK(gp_queue_cancel(q, 999, &e) == GP_ERR_INVALID);
  CHECK_OK(gp_queue_retry(q, id1, &e), &e);
  CHECK_OK(gp_queue_get(q, id1, &now, &found, &e), &e);
  CHECK(!strcmp(now.state, "queued") && now.attempts == 0);
  CHECK(gp_queue_retry(q, id1, &e) == GP_ERR_INVALID); /* queued: nothing to retry */
  CHECK(strstr(e.msg, "queued") != NULL);
  CHECK_OK(gp_queue_cancel(q, id2, &e), &e); /* running under w2 */
  CHECK_OK(gp_queue_heartbeat(q, id2, "w2", 5, NULL, &mine, &e), &e);
  CHECK(!mine); /* its worker learns at the next heartbeat */
  sqlite3_exec(gp_queue_db(q), "UPDATE jobs SET state = 'done' WHERE id = 1", NULL, NULL, NULL);
  CHECK(gp_queue_cancel(q, id1, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "done") != NULL);
  gp_queue_close(q);
  TEST_END();
}
