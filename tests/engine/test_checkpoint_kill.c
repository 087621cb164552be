/* test_checkpoint_kill.c: a checkpoint write that dies or fails anywhere
 * loses nothing.  Setup: PATH holds checkpoint A, PATH.prev an older A0, and
 * a run in state B is saved over them.
 *  1. Killed at each point of the write (a forked child SIGKILLs itself from
 *     the fault hook at the k-th point: file created, each dataset written,
 *     tmp fsynced, XDMF renamed, prev removed, prev linked, renamed): PATH
 *     then loads, in this (another) process, as exactly A before the rename
 *     and exactly B after it; PATH.prev, when present, is A0 or A.
 *  2. Failing at each point (the hook returns an error): the save reports
 *     "injected failure at POINT", PATH is still A, no PATH.tmp is left.
 *  3. Killed at random times while saving A and B in a loop: PATH always
 *     loads, as A or B.
 *  4. Fallback: a truncated or missing PATH loads PATH.prev (and says so);
 *     with both bad, both reasons are given and nothing is loaded. */
#define _POSIX_C_SOURCE 200809L

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "h5.h"
#include "test_checkpoint_util.h"

#define PATH "kill.h5"
#define PREV "kill.h5.prev"
#define TMP "kill.h5.tmp"
#define MAXPTS 128

static char *points[MAXPTS];
static int npoints = 0;
static int kill_at = -1, fail_at = -1, seen = 0;

static int record_hook(const char *point) {
  if (npoints < MAXPTS) points[npoints++] = strdup(point);
  return 0;
}

static int kill_hook(const char *point) {
  (void)point;
  if (seen++ == kill_at) raise(SIGKILL);
  return 0;
}

static int fail_hook(const char *point) {
  (void)point;
  return seen++ == fail_at;
}

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}


/* PATH = A, PATH.prev = A0, no tmp. */
static void reset_files(void) {
  unlink(TMP);
  CHECK(ck_copy_file("kill_a.h5", PATH, -1));
  CHECK(ck_copy_file("kill_a0.h5", PREV, -1));
}

/* 0: failed to load, 1: equals a, 2: equals b, 3: loaded but equals neither. */
static int load_which(const char *path, const gp_run *a, const gp_run *b, int *used_prev,
                      char *msg, size_t n) {
  gp_error err = {0};
  gp_run *q = NULL;
  int up = 0;
  gp_rc rc = gp_checkpoint_load(path, 1, &q, &up, &err);
  if (used_prev) *used_prev = up;
  if (msg) snprintf(msg, n, "%s", err.msg);
  if (rc != GP_OK || !q) {
    fprintf(stderr, "  load %s: %s\n", path, err.msg);
    return 0;
  }
  /* compare with the one of the same step (quiet about the other) */
  int which = q->sim->step == a->sim->step ? (ck_runs_equal(a, q) ? 1 : 3)
              : b && q->sim->step == b->sim->step ? (ck_runs_equal(b, q) ? 2 : 3)
                                                  : 3;
  gp_run_destroy(q);
  return which;
}

int main(void) {
  gp_error err = {0};
  gp_run *r = NULL, *ra = NULL, *ra0 = NULL;
  unlink(PATH);
  unlink(PREV);
  unlink(TMP);

  /* r is B now */
  if (!ck_three_states("kill_a0.h5", "kill_a.h5", &r, &ra0, &ra)) TEST_END();
  fprintf(stderr, "A against B (differences expected):\n");
  CHECK(!ck_runs_equal(ra, r)); /* A and B can be told apart */
  CHECK(ck_open_contacts(r->sim) > 0);

  /* The points of one save of B over A. */
  reset_files();
  gp_h5_fault_hook = record_hook;
  CHECK_OK(gp_checkpoint_save(r, PATH, NULL, &err), &err);
  gp_h5_fault_hook = NULL;
  int renamed = -1, ndatasets = 0;
  for (int k = 0; k < npoints; k++) {
    if (strcmp(points[k], "renamed " PATH) == 0) renamed = k;
    if (strncmp(points[k], "dataset ", 8) == 0) ndatasets++;
  }
  fprintf(stderr, "%d fault points in one save (%d datasets), the rename is point %d\n",
          npoints, ndatasets, renamed);
  CHECK(renamed > 0 && renamed == npoints - 1);
  CHECK(ndatasets >= 20);
  CHECK(npoints > 0 && strcmp(points[0], "create " TMP) == 0);

  /* 1. killed at each point */
  int kills_ok = 0;
  for (int k = 0; k < npoints; k++) {
    reset_files();
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
      gp_error e = {0};
      kill_at = k;
      seen = 0;
      gp_h5_fault_hook = kill_hook;
      gp_checkpoint_save(r, PATH, NULL, &e);
      _exit(3); /* not killed: the point list was wrong */
    }
    int st = 0;
    CHECK(pid > 0 && waitpid(pid, &st, 0) == pid);
    int killed = WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
    CHECK(killed);
    int used_prev = -1;
    int which = load_which(PATH, ra, r, &used_prev, NULL, 0);
    int want = k < renamed ? 1 : 2;
    if (which != want || used_prev != 0)
      fprintf(stderr, "  killed at point %d (%s): loaded %d, want %d\n", k, points[k], which,
              want);
    CHECK(which == want);
    CHECK(used_prev == 0);
    CHECK(ck_verifies(PATH));
    if (exists(PREV)) {
      int wp = load_which(PREV, ra0, ra, NULL, NULL, 0);
      CHECK(wp == 1 || wp == 2);
    }
    /* the next save goes through, whatever the kill left behind */
    CHECK_OK(gp_checkpoint_save(r, PATH, NULL, &err), &err);
    CHECK(load_which(PATH, r, NULL, NULL, NULL, 0) == 1);
    CHECK(!exists(TMP));
    kills_ok += killed && which == want;
  }
  fprintf(stderr, "1. killed at each of %d points: %d came through\n", npoints, kills_ok);

  /* 2. failing at each point */
  int fails_ok = 0;
  for (int k = 0; k < npoints; k++) {
    reset_files();
    fail_at = k;
    seen = 0;
    gp_error e = {0};
    gp_h5_fault_hook = fail_hook;
    gp_rc rc = gp_checkpoint_save(r, PATH, NULL, &e);
    gp_h5_fault_hook = NULL;
    char want_msg[700];
    snprintf(want_msg, sizeof want_msg, "injected failure at %s", points[k]);
    CHECK(rc == GP_ERR_IO);
    int msg_ok = strstr(e.msg, want_msg) != NULL && strstr(e.msg, "saving " PATH) != NULL;
    if (!msg_ok) fprintf(stderr, "  failure at %s reported as: %s\n", points[k], e.msg);
    CHECK(msg_ok);
    CHECK(!exists(TMP));
    int which = load_which(PATH, ra, r, NULL, NULL, 0);
    CHECK(which == (k < renamed ? 1 : 2));
    fails_ok += rc == GP_ERR_IO && msg_ok && which == (k < renamed ? 1 : 2);
  }
  fprintf(stderr, "2. failed at each of %d points: %d came through\n", npoints, fails_ok);

  /* 3. killed at random times in a save loop of A and B */
  {
    int trials = 12, midwrite = 0, ok = 0;
    for (int t = 0; t < trials; t++) {
      reset_files();
      fflush(NULL);
      pid_t pid = fork();
      if (pid == 0) {
        gp_error e = {0};
        for (long i = 0;; i++)
          if (gp_checkpoint_save(i % 2 ? ra : r, PATH, NULL, &e) != GP_OK) _exit(4);
      }
      struct timespec ts = {0, (long)(1 + 37 * t % 29) * 1000000L};
      nanosleep(&ts, NULL);
      kill(pid, SIGKILL);
      int st = 0;
      CHECK(waitpid(pid, &st, 0) == pid);
      CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
      midwrite += exists(TMP);
      int which = load_which(PATH, ra, r, NULL, NULL, 0);
      CHECK(which == 1 || which == 2);
      CHECK(ck_verifies(PATH));
      ok += which == 1 || which == 2;
    }
    fprintf(stderr, "3. %d random kills (%d mid-write, a .tmp left): %d loaded as A or B\n",
            trials, midwrite, ok);
  }

  /* 4. fallback to PATH.prev */
  {
    char msg[1200];
    int used_prev = -1;
    CHECK(ck_copy_file("kill_a.h5", PREV, -1));
    CHECK(ck_copy_file("kill_a.h5", "kill_full.h5", -1));
    CHECK(ck_copy_file("kill_full.h5", PATH, ck_file_size("kill_full.h5") / 2)); /* torn newest */
    CHECK(load_which(PATH, ra, NULL, &used_prev, msg, sizeof msg) == 1);
    CHECK(used_prev == 1);
    CHECK(strstr(msg, "truncated") != NULL);
    CHECK(strstr(msg, "loaded the previous checkpoint " PREV) != NULL);
    fprintf(stderr, "4. torn newest: %s\n", msg);

    unlink(PATH); /* missing newest */
    used_prev = -1;
    CHECK(load_which(PATH, ra, NULL, &used_prev, msg, sizeof msg) == 1);
    CHECK(used_prev == 1);
    CHECK(strstr(msg, "No such file") != NULL);

    /* both bad: nothing loaded, both reasons given */
    CHECK(ck_copy_file("kill_full.h5", PATH, ck_file_size("kill_full.h5") / 2));
    CHECK(ck_copy_file("kill_full.h5", PREV, 100));
    gp_run *q = (gp_run *)&q;
    gp_error e = {0};
    CHECK(gp_checkpoint_load(PATH, 1, &q, &used_prev, &e) == GP_ERR_CORRUPT);
    CHECK(q == NULL);
    CHECK(strstr(e.msg, "checkpoint " PATH ":") != NULL);
    CHECK(strstr(e.msg, "and the previous one: checkpoint " PREV ":") != NULL);
    fprintf(stderr, "   both bad: %s\n", e.msg);

    unlink(PREV); /* bad, no prev */
    CHECK(gp_checkpoint_load(PATH, 1, &q, &used_prev, &e) == GP_ERR_CORRUPT);
    CHECK(q == NULL);
    CHECK(strstr(e.msg, "no previous checkpoint " PREV " to fall back to") != NULL);
  }

  for (int k = 0; k < npoints; k++) free(points[k]);
  gp_run_destroy(ra0);
  gp_run_destroy(ra);
  gp_run_destroy(r);
  const char *junk[] = {PATH, PREV, TMP, "kill.xmf", "kill_a.h5", "kill_a0.h5", "kill_a.xmf",
                        "kill_a0.xmf", "kill_full.h5"};
  for (size_t k = 0; k < sizeof junk / sizeof junk[0]; k++) unlink(junk[k]);
  TEST_END();
}
