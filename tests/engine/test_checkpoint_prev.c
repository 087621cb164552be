/* test_checkpoint_prev.c: the .prev rule (docs/formats.md): the last
 * checkpoint that verified is never deleted or overwritten until a newer one
 * has verified.  Setup: PATH.prev holds A (good), PATH holds B, which is then
 * damaged on disk (torn in half, or one byte flipped in its data), and a run
 * in state C is saved over them.
 *  1. The save fails at each of its points (fault hook): PATH.prev is still
 *     exactly A, and PATH loads as A (through the fallback) or as C.
 *  2. The save is killed at each of its points (forked child): the same.
 *  3. The save goes through: PATH is C, PATH.prev is still A (not the
 *     damaged B); the next save D then rotates normally (PATH D, prev C).
 *  4. The new file itself does not verify (the hook damages PATH.tmp after
 *     its fsync): the save fails saying so, PATH and PATH.prev untouched.
 *  5. gp_checkpoint_remove takes the whole set of files, and again is no error.
 * Before this rule, 1 and 2 left PATH.prev = the damaged B after the
 * rotation, and 3 replaced A by the damaged B. */
#define _POSIX_C_SOURCE 200809L

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "h5.h"
#include "test_checkpoint_util.h"

#define PATH "prev.h5"
#define PREV "prev.h5.prev"
#define TMP "prev.h5.tmp"
#define MAXPTS 128

static int fail_at = -1, kill_at = -1, seen = 0;
static int npoints = 0;

static int count_hook(const char *point) {
  (void)point;
  npoints++;
  return 0;
}
static int fail_hook(const char *point) {
  (void)point;
  return seen++ == fail_at;
}
static int kill_hook(const char *point) {
  (void)point;
  if (seen++ == kill_at) raise(SIGKILL);
  return 0;
}
/* After the new file's fsync: damage it (a flipped byte in the middle). */
static int damage_tmp_hook(const char *point) {
  if (strncmp(point, "fsynced ", 8) != 0) return 0;
  FILE *f = fopen(TMP, "r+b");
  if (!f) return 0;
  long n = ck_file_size(TMP);
  fseek(f, n / 2, SEEK_SET);
  int c = fgetc(f);
  fseek(f, n / 2, SEEK_SET);
  fputc(c ^ 0xff, f);
  fclose(f);
  return 0;
}

/* 1 when the file at path loads (no fallback) as exactly run want. */
static int holds(const char *path, const gp_run *want) {
  gp_error e = {0};
  gp_run *q = NULL;
  struct stat sb;
  if (stat(path, &sb) != 0) return 0;
  /* load PATH alone: copy it where no .prev sits beside it */
  if (!ck_copy_file(path, "prev_probe.h5", -1)) return 0;
  unlink("prev_probe.h5.prev");
  int ok = gp_checkpoint_load("prev_probe.h5", 1, &q, NULL, &e) == GP_OK && q &&
           q->sim->step == want->sim->step && ck_runs_equal(want, q);
  gp_run_destroy(q);
  unlink("prev_probe.h5");
  return ok;
}

/* Flip one byte in the data half of a copy of B: the kind of damage a disk
 * does after the file was written. */
static void damage(const char *how) {
  if (!strcmp(how, "torn")) {
    CHECK(ck_copy_file("prev_b.h5", PATH, ck_file_size("prev_b.h5") / 2));
  } else {
    CHECK(ck_copy_file("prev_b.h5", PATH, -1));
    FILE *f = fopen(PATH, "r+b");
    long n = ck_file_size(PATH);
    CHECK(f != NULL);
    if (!f) return;
    fseek(f, n / 2, SEEK_SET);
    int c = fgetc(f);
    fseek(f, n / 2, SEEK_SET);
    fputc(c ^ 0x5a, f);
    fclose(f);
  }
}

/* PATH = damaged B, PATH.prev = A, no tmp. */
static void reset(const char *how) {
  unlink(TMP);
  CHECK(ck_copy_file("prev_a.h5", PREV, -1));
  damage(how);
}

int main(void) {
  gp_error err = {0};
  gp_run *r = NULL, *ra = NULL, *rb = NULL;
  int done = 0;
  unlink(PATH);
  unlink(PREV);
  unlink(TMP);
  /* r is C now */
  if (!ck_three_states("prev_a.h5", "prev_b.h5", &r, &ra, &rb)) TEST_END();

  static const char *const hows[] = {"torn", "flipped"};
  for (int h = 0; h < 2; h++) {
    const char *how = hows[h];
    reset(how);
    CHECK(!ck_verifies(PATH)); /* the damage is one the checks see */
    CHECK(ck_verifies(PREV));
    /* the points of one save over a damaged PATH */
    npoints = 0;
    gp_h5_fault_hook = count_hook;
    CHECK_OK(gp_checkpoint_save(r, PATH, NULL, &err), &err);
    gp_h5_fault_hook = NULL;
    CHECK(npoints > 20);

    /* 1. failing at each point */
    int fails_ok = 0;
    for (int k = 0; k < npoints; k++) {
      reset(how);
      gp_error e = {0};
      fail_at = k;
      seen = 0;
      gp_h5_fault_hook = fail_hook;
      gp_rc rc = gp_checkpoint_save(r, PATH, NULL, &e);
      gp_h5_fault_hook = NULL;
      int prev_a = holds(PREV, ra);
      gp_run *q = NULL;
      gp_error le = {0};
      int loads = gp_checkpoint_load(PATH, 1, &q, NULL, &le) == GP_OK && q &&
                  ck_runs_equal(q->sim->step == ra->sim->step ? ra : r, q);
      gp_run_destroy(q);
      if (rc != GP_ERR_IO || !prev_a || !loads)
        fprintf(stderr, "  %s, failed at point %d: rc %d, prev is A %d, loads A or C %d: %s\n",
                how, k, (int)rc, prev_a, loads, e.msg);
      CHECK(rc == GP_ERR_IO);
      CHECK(prev_a);
      CHECK(loads);
      fails_ok += rc == GP_ERR_IO && prev_a && loads;
    }
    fprintf(stderr, "%s PATH: 1. a save failing at each of %d points: %d kept A in .prev\n", how,
            npoints, fails_ok);

    /* 2. killed at each point */
    int kills_ok = 0;
    for (int k = 0; k < npoints; k++) {
      reset(how);
      fflush(NULL);
      pid_t pid = fork();
      if (pid == 0) {
        gp_error e = {0};
        kill_at = k;
        seen = 0;
        gp_h5_fault_hook = kill_hook;
        gp_checkpoint_save(r, PATH, NULL, &e);
        _exit(3);
      }
      int st = 0;
      CHECK(pid > 0 && waitpid(pid, &st, 0) == pid);
      CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
      int prev_a = holds(PREV, ra);
      CHECK(prev_a);
      kills_ok += prev_a;
    }
    fprintf(stderr, "%s PATH: 2. a save killed at each of %d points: %d kept A in .prev\n", how,
            npoints, kills_ok);

    /* 3. a save that goes through, then a normal one */
    reset(how);
    CHECK_OK(gp_checkpoint_save(r, PATH, NULL, &err), &err);
    CHECK(holds(PATH, r));
    CHECK(holds(PREV, ra));
    CHECK(!holds(PREV, rb));
    gp_run *c = NULL;
    CHECK_OK(gp_checkpoint_load(PATH, 1, &c, NULL, &err), &err);
    if (c) {
      CHECK_OK(gp_run_advance(c, 10, NULL, NULL, &done, &err), &err); /* D */
      CHECK_OK(gp_checkpoint_save(c, PATH, NULL, &err), &err);
      CHECK(holds(PATH, c));
      CHECK(holds(PREV, r));
    }
    gp_run_destroy(c);
    fprintf(stderr, "%s PATH: 3. saved over it: .prev kept A; the next save rotated C in\n", how);
  }

  /* 4. the new file does not verify */
  {
    CHECK(ck_copy_file("prev_b.h5", PATH, -1));
    CHECK(ck_copy_file("prev_a.h5", PREV, -1));
    gp_error e = {0};
    gp_h5_fault_hook = damage_tmp_hook;
    gp_rc rc = gp_checkpoint_save(r, PATH, NULL, &e);
    gp_h5_fault_hook = NULL;
    CHECK(rc == GP_ERR_IO);
    CHECK(strstr(e.msg, "the new file does not verify, nothing replaced") != NULL);
    CHECK(strstr(e.msg, "saving " PATH) != NULL);
    CHECK(holds(PATH, rb));
    CHECK(holds(PREV, ra));
    CHECK(ck_file_size(TMP) < 0);
    fprintf(stderr, "4. new file damaged before the rename: %s\n", e.msg);
  }

  /* 5. gp_checkpoint_remove takes PATH and every file its saves make beside
   * it (PATH.prev, PATH.tmp, the XDMF companion), and is no error when
   * they are gone already */
  {
    gp_error e = {0};
    CHECK_OK(gp_checkpoint_save(r, PATH, NULL, &e), &e);
    CHECK_OK(gp_checkpoint_save(r, PATH, NULL, &e), &e);
    FILE *t = fopen(TMP, "wb");
    if (t) fclose(t);
    CHECK(ck_file_size(PATH) > 0 && ck_file_size(PREV) > 0 && ck_file_size(TMP) >= 0 &&
          ck_file_size("prev.xmf") > 0);
    CHECK_OK(gp_checkpoint_remove(PATH, &e), &e);
    CHECK(ck_file_size(PATH) < 0 && ck_file_size(PREV) < 0 && ck_file_size(TMP) < 0 &&
          ck_file_size("prev.xmf") < 0);
    CHECK_OK(gp_checkpoint_remove(PATH, &e), &e);
  }

  gp_run_destroy(ra);
  gp_run_destroy(rb);
  gp_run_destroy(r);
  const char *junk[] = {PATH, PREV, TMP, "prev.xmf", "prev_a.h5", "prev_b.h5", "prev_a.xmf",
                        "prev_b.xmf", "prev_probe.h5"};
  for (size_t k = 0; k < sizeof junk / sizeof junk[0]; k++) unlink(junk[k]);
  TEST_END();
}
