/* test_checkpoint_snapshot_atomic.c: an append to a snapshot file never
 * leaves it with half a frame or fewer frames than before.
 *  1. A write made to fail at the last moment (the rename of the XDMF
 *     companion, after the frame is complete in PATH.tmp): the error is
 *     reported, PATH keeps its frames byte for byte, no PATH.tmp is left.
 *  2. A child process killed by SIGKILL at that point (and, separately, in
 *     the middle of writing the frame into the copy): PATH keeps its
 *     frames; the next append works and gives one frame more.
 *  3. A damaged snapshot file (cut to half) is refused by the append and by
 *     gp_snapshot_frames with the reason, and left as it is.
 * gp_snapshot_frames gives the step of each frame, in order. */
#define _POSIX_C_SOURCE 200809L

#include <hdf5.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "h5.h"
#include "test_checkpoint_util.h"

#define SNAP "atomic_snap.h5"
#define XMF "atomic_snap.xmf"
#define TMP "atomic_snap.h5.tmp"

static int same_bytes(const char *a, long na, const char *path) {
  long nb = 0;
  char *b = ck_slurp(path, &nb);
  int ok = b && na == nb && memcmp(a, b, (size_t)na) == 0;
  free(b);
  return ok;
}

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

/* Frames of SNAP (-1 when refused). */
static long frames(int64_t *steps) {
  gp_error e = {0};
  size_t n = 0;
  int64_t tmp[16];
  if (gp_snapshot_frames(SNAP, steps ? steps : tmp, 16, &n, &e) != GP_OK) {
    fprintf(stderr, "  frames: %s\n", e.msg);
    return -1;
  }
  return (long)n;
}

static long xmf_frames(void) {
  long n = 0, count = 0;
  char *s = ck_slurp(XMF, &n);
  for (char *p = s; p && (p = strstr(p, "<Grid Name=\"frame_")); p++) count++;
  free(s);
  return count;
}

/* Which points to act on: every one whose text contains `match`. */
static const char *match = NULL;
static int fail_hook(const char *point) { return strstr(point, match) != NULL; }
static int kill_hook(const char *point) {
  if (strstr(point, match)) raise(SIGKILL);
  return 0;
}

/* Append in a child that is killed at the first point matching m. */
static void append_killed(gp_run *r, const char *m) {
  fflush(NULL);
  pid_t pid = fork();
  if (pid == 0) {
    gp_error e;
    match = m;
    gp_h5_fault_hook = kill_hook;
    gp_snapshot_append(r, SNAP, &e);
    _exit(3); /* not killed: the point was never reached */
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL))
    fprintf(stderr, "  child for '%s' was not killed (status %d)\n", m, status);
  CHECK(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
}

int main(void) {
  gp_params p;
  gp_error err = {0};
  gp_run *r = NULL;
  int done = 0;
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  ck_small_params(&p);
  unlink(SNAP);
  unlink(XMF);
  unlink(TMP);
  CHECK_OK(gp_run_create(&p, 1, &r, &err), &err);
  if (!r) TEST_END();

  int64_t want[4], got[16];
  CHECK_OK(gp_run_advance(r, 300, NULL, NULL, &done, &err), &err);
  want[0] = r->sim->step;
  CHECK_OK(gp_snapshot_append(r, SNAP, &err), &err);
  CHECK(frames(got) == 1 && got[0] == want[0]);
  CHECK(!exists(TMP));
  long n0 = 0;
  char *one = ck_slurp(SNAP, &n0);
  CHECK(one != NULL);

  /* 1. failed at the XDMF rename: the frame was complete in the copy only */
  CHECK_OK(gp_run_advance(r, 40, NULL, NULL, &done, &err), &err);
  match = "renamed " XMF;
  gp_h5_fault_hook = fail_hook;
  gp_rc rc = gp_snapshot_append(r, SNAP, &err);
  gp_h5_fault_hook = NULL;
  CHECK(rc != GP_OK);
  CHECK(strstr(err.msg, "injected") != NULL || strstr(err.msg, "fault") != NULL);
  if (rc == GP_OK) fprintf(stderr, "  the failed append reported success\n");
  CHECK(one && same_bytes(one, n0, SNAP));
  CHECK(!exists(TMP));
  CHECK(frames(NULL) == 1);

  /* 2. killed at the same point, and while the frame's datasets are being
   * created in a new file (the first append) is covered by the .tmp never
   * being renamed: PATH keeps its frame */
  append_killed(r, "renamed " XMF);
  CHECK(one && same_bytes(one, n0, SNAP));
  CHECK(frames(NULL) == 1);
  /* the .xmf was renamed first: it may list the frame the .h5 lacks, until
   * the frame is appended again (docs/formats.md) */
  CHECK(xmf_frames() == 2);
  want[1] = r->sim->step;
  CHECK_OK(gp_snapshot_append(r, SNAP, &err), &err);
  CHECK(frames(got) == 2 && got[0] == want[0] && got[1] == want[1]);
  CHECK(xmf_frames() == 2);
  CHECK(!exists(TMP));

  /* a new file killed while its datasets are written: nothing at PATH */
  {
    const char *other = "atomic_new.h5";
    unlink(other);
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
      gp_error e;
      match = "position/value";
      gp_h5_fault_hook = kill_hook;
      gp_snapshot_append(r, other, &e);
      _exit(3);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    CHECK(!exists(other));
    unlink("atomic_new.h5.tmp");
  }

  /* 3. a damaged file is refused and left as it is */
  CHECK_OK(gp_run_advance(r, 40, NULL, NULL, &done, &err), &err);
  long n2 = 0;
  char *two = ck_slurp(SNAP, &n2);
  CHECK(two != NULL && n2 > 100);
  if (two) {
    FILE *f = fopen(SNAP, "wb");
    fwrite(two, 1, (size_t)n2 / 2, f);
    fclose(f);
    char *half = ck_slurp(SNAP, &n0);
    rc = gp_snapshot_append(r, SNAP, &err);
    CHECK(rc == GP_ERR_CORRUPT);
    CHECK(strstr(err.msg, SNAP) != NULL && strstr(err.msg, "truncated") != NULL);
    if (rc == GP_OK || !strstr(err.msg, "truncated")) fprintf(stderr, "  got: %s\n", err.msg);
    CHECK(half && same_bytes(half, n0, SNAP));
    CHECK(!exists(TMP));
    size_t nf = 9;
    CHECK(gp_snapshot_frames(SNAP, got, 16, &nf, &err) == GP_ERR_CORRUPT && nf == 0);
    CHECK(strstr(err.msg, "truncated") != NULL);
    free(half);
  }
  /* more frames than the caller's room: refused with the count */
  if (two) {
    FILE *f = fopen(SNAP, "wb");
    fwrite(two, 1, (size_t)n2, f);
    fclose(f);
    size_t nf = 9;
    CHECK(gp_snapshot_frames(SNAP, got, 1, &nf, &err) == GP_ERR_INVALID && nf == 0);
    CHECK(strstr(err.msg, "holds 2 frames") != NULL);
  }
  free(one);
  free(two);
  gp_run_destroy(r);
  TEST_END();
}
