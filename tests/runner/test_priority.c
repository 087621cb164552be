/* test_priority.c: job priorities.  The priority key of job files (one
 * integer per section, validated, not part of the job's identity) and the
 * claim order: the highest priority first, then the oldest. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "gp_test.h"
#include "jobs/jobfile.h"
#include "queue/queue.h"

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  if (f) {
    fputs(text, f);
    fclose(f);
  }
}

/* Parse text as a job file; the error message in err. */
static gp_rc parse_text(const char *text, gp_joblist *l, gp_error *err) {
  write_file("priority_test.ini", text);
  return gp_jobfile_parse("priority_test.ini", l, err);
}

static void bad(const char *text, const char *want) {
  gp_joblist l;
  gp_error e;
  gp_joblist_init(&l);
  gp_rc rc = parse_text(text, &l, &e);
  CHECK(rc == GP_ERR_INVALID && l.n == 0);
  if (rc == GP_ERR_INVALID && !strstr(e.msg, want))
    fprintf(stderr, "message '%s' lacks '%s'\n", e.msg, want);
  CHECK(rc == GP_ERR_INVALID && strstr(e.msg, want) != NULL);
  gp_joblist_free(&l);
}

static void claim_order(void) {
  gp_error e;
  gp_queue *q = NULL;
  unlink("priority_test.db");
  CHECK_OK(gp_queue_open("priority_test.db", 0, &q, &e), &e);
  if (!q) return;
  /* five jobs, oldest first: priorities 0, 5, -1, 5, 0 */
  int prio[5] = {0, 5, -1, 5, 0};
  int64_t id[5];
  for (int i = 0; i < 5; i++) {
    gp_params p;
    int added, old;
    gp_params_defaults(&p);
    p.D = 2 + i;
    p.phi0 = 0.3;
    CHECK_OK(gp_params_resolve(&p, &e), &e);
    CHECK_OK(gp_queue_enqueue(q, &p, &id[i], &added, NULL, &e), &e);
    CHECK(added);
    CHECK_OK(gp_queue_set_priority(q, id[i], prio[i], &old, &e), &e);
    CHECK(old == 0);
  }
  /* expected: the two 5s (oldest first), the two 0s (oldest first), then -1 */
  int want[5] = {1, 3, 0, 4, 2};
  for (int k = 0; k < 5; k++) {
    gp_job j;
    int got = 0;
    CHECK_OK(gp_queue_claim(q, "w", 60, 0, &j, &got, &e), &e);
    CHECK(got && j.id == id[want[k]]);
    if (got && j.id != id[want[k]])
      fprintf(stderr, "claim %d: job %lld, expected %lld\n", k, (long long)j.id,
              (long long)id[want[k]]);
  }
  /* each change is an event (the one at enqueue too); the same value is not */
  int old;
  CHECK_OK(gp_queue_set_priority(q, id[2], 9, &old, &e), &e);
  CHECK(old == -1);
  CHECK_OK(gp_queue_set_priority(q, id[2], 9, &old, &e), &e);
  CHECK(old == 9);
  sqlite3_stmt *st = NULL;
  sqlite3_prepare_v2(gp_queue_db(q),
                     "SELECT count(*), (SELECT detail FROM events WHERE event = 'priority' "
                     "AND job_id = ?1 ORDER BY id DESC LIMIT 1) FROM events "
                     "WHERE event = 'priority' AND job_id = ?1", -1, &st, NULL);
  sqlite3_bind_int64(st, 1, id[2]);
  CHECK(sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int(st, 0) == 2 &&
        !strcmp((const char *)sqlite3_column_text(st, 1), "-1 -> 9"));
  sqlite3_finalize(st);
  CHECK(gp_queue_set_priority(q, 999, 1, &old, &e) == GP_ERR_INVALID);
  CHECK(strstr(e.msg, "no such job") != NULL);
  gp_queue_close(q);
}

int main(void) {
  gp_joblist l;
  gp_error e;
  gp_joblist_init(&l);
  /* a sweep with a priority, a job without, a job with a negative one */
  CHECK_OK(parse_text("[sweep a]\npriority = 7\nD = 2, 3\nphi0 = 0.3\n\n"
                      "[job b]\nD = 4\nphi0 = 0.3\n\n[job c]\npriority=-2\nD = 5\nphi0 = 0.3\n",
                      &l, &e),
           &e);
  CHECK(l.n == 4);
  if (l.n == 4) {
    CHECK(l.v[0].has_priority && l.v[0].priority == 7);
    CHECK(l.v[1].has_priority && l.v[1].priority == 7);
    CHECK(!l.v[2].has_priority && l.v[2].priority == 0);
    CHECK(l.v[3].has_priority && l.v[3].priority == -2);
  }
  /* not part of the identity: the same job without the key hashes alike */
  gp_joblist l2;
  gp_joblist_init(&l2);
  CHECK_OK(parse_text("[sweep a]\nD = 2\nphi0 = 0.3\n", &l2, &e), &e);
  if (l.n == 4 && l2.n == 1) {
    char h1[17], h2[17];
    gp_params_hash(&l.v[0].p, h1);
    gp_params_hash(&l2.v[0].p, h2);
    CHECK(!strcmp(h1, h2));
    CHECK(!l2.v[0].has_priority);
  }
  gp_joblist_free(&l2);
  gp_joblist_free(&l);

  /* --set priority=N is the same key */
  gp_joblist_init(&l);
  const char *sets[] = {"D=2", "priority=4", "phi0=0.3"};
  CHECK_OK(gp_jobfile_parse_sets(sets, 3, &l, &e), &e);
  CHECK(l.n == 1 && l.v[0].has_priority && l.v[0].priority == 4);
  gp_joblist_free(&l);

  bad("[sweep a]\nD = 2\npriority = 1, 2\n", "priority_test.ini line 3: priority = 1, 2: must be "
      "one integer in [-1000000, 1000000]");
  bad("[job]\nD = 2\npriority = 1.5\n", "line 3: priority = 1.5: must be one integer");
  bad("[job]\nD = 2\npriority = 2000000\n", "line 3: priority = 2000000");
  bad("[job]\nD = 2\npriority =\n", "line 3: priority = : must be one integer");
  bad("[job]\npriority = 1\nD = 2\npriority = 1\n",
      "line 4: duplicate key priority in [job] (first set at line 2)");
  /* a bad priority anywhere: nothing of the file */
  bad("[job a]\nD = 2\n[job b]\nD = 3\npriority = x\n", "line 5: priority = x");

  claim_order();
  unlink("priority_test.ini");
  TEST_END();
}
