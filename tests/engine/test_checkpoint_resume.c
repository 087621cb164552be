/* test_checkpoint_resume.c: bitwise resume.  A run of 2N steps, against a
 * run of N steps, checkpoint, load (in this process, and in a fresh process
 * started from this binary), N more steps: the particle state, contact
 * history, neighbour-list state and observer samples must be identical,
 * bit for bit, for 1 and for 2 threads.  Also: taking a checkpoint does not
 * perturb the run that took it, and splits before the first sample, in mid
 * interval and right after a sample all resume exactly.  Each second half
 * spans neighbour rebuilds and samples with the piston moving.  The thread
 * count changes nothing: the 1- and 2-thread runs are the same run, and a
 * checkpoint of one resumes on the other (forces.c sums every grain's
 * pairs in list order whatever the split). */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test_checkpoint_util.h"

#define TOTAL 3000

/* The child: load in, advance nsteps, save out. */
static int child_main(const char *in, const char *out, int threads, int64_t nsteps) {
  gp_error err = {0};
  gp_run *r = NULL;
  int done = 0;
  if (gp_checkpoint_load(in, threads, &r, NULL, &err) != GP_OK) {
    fprintf(stderr, "child: %s\n", err.msg);
    return 2;
  }
  if (gp_run_advance(r, nsteps, NULL, NULL, &done, &err) != GP_OK ||
      gp_checkpoint_save(r, out, NULL, &err) != GP_OK) {
    fprintf(stderr, "child: %s\n", err.msg);
    gp_run_destroy(r);
    return 3;
  }
  gp_run_destroy(r);
  return 0;
}

static int run_child(const char *self, const char *in, const char *out, int threads,
                     int64_t nsteps) {
  char th[16], ns[32];
  snprintf(th, sizeof th, "%d", threads);
  snprintf(ns, sizeof ns, "%lld", (long long)nsteps);
  fflush(NULL);
  pid_t pid = fork();
  if (pid == 0) {
    execl(self, self, "--child", in, out, th, ns, (char *)NULL);
    _exit(127);
  }
  int st = 0;
  if (pid < 0 || waitpid(pid, &st, 0) != pid) return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

static int stop_after_sample(void *ctx, const gp_run *run, size_t i) {
  (void)run;
  return i + 1 >= *(size_t *)ctx; /* stop once this many samples exist */
}

/* One split: N1 steps (or up to the sample count *stop_samples when not
 * NULL), checkpoint, then the rest, three ways, against ref. */
static void one_split(const char *self, const gp_params *p, int threads, const gp_run *ref,
                      int64_t n1, size_t *stop_samples, int fresh) {
  gp_error err = {0};
  gp_run *a = NULL, *b = NULL, *c = NULL;
  int done = 0;
  char mid[64], out[64];
  snprintf(mid, sizeof mid, "resume_t%d_mid.h5", threads);
  snprintf(out, sizeof out, "resume_t%d_out.h5", threads);
  unlink(mid);
  unlink(out);
  CHECK_OK(gp_run_create(p, threads, &a, &err), &err);
  if (!a) return;
  CHECK_OK(gp_run_advance(a, n1, stop_samples ? stop_after_sample : NULL, stop_samples, &done,
                          &err),
           &err);
  int64_t at = a->sim->step, builds_at = a->sim->nl.nbuilds;
  size_t samples_at = gp_observer_count(a->obs);
  CHECK_OK(gp_checkpoint_save(a, mid, NULL, &err), &err);
  /* the run that took the checkpoint goes on undisturbed */
  CHECK_OK(gp_run_advance(a, TOTAL - at, NULL, NULL, &done, &err), &err);
  fprintf(stderr, "threads %d, split at step %lld (%zu samples, %lld builds): ", threads,
          (long long)at, samples_at, (long long)builds_at);
  int same = ck_runs_equal(ref, a);
  CHECK(same);
  /* load in this process */
  CHECK_OK(gp_checkpoint_load(mid, threads, &b, NULL, &err), &err);
  if (b) {
    CHECK(b->sim->step == at);
    CHECK_OK(gp_run_advance(b, TOTAL - at, NULL, NULL, &done, &err), &err);
    CHECK(b->sim->nl.nbuilds > builds_at + 2);       /* rebuilds after the load */
    CHECK(gp_observer_count(b->obs) > samples_at + 1); /* samples after the load */
    int same_b = ck_runs_equal(ref, b);
    CHECK(same_b);
    same &= same_b;
  }
  /* load in a fresh process */
  if (fresh) {
    int rc = run_child(self, mid, out, threads, TOTAL - at);
    CHECK(rc == 0);
    CHECK_OK(gp_checkpoint_load(out, threads, &c, NULL, &err), &err);
    if (c) {
      int same_c = ck_runs_equal(ref, c);
      CHECK(same_c);
      same &= same_c;
    }
  }
  fprintf(stderr, "%s\n", same ? "bitwise identical" : "DIFFERENT");
  gp_run_destroy(a);
  gp_run_destroy(b);
  gp_run_destroy(c);
  unlink(mid);
  unlink(out);
  snprintf(mid, sizeof mid, "resume_t%d_mid.xmf", threads);
  snprintf(out, sizeof out, "resume_t%d_out.xmf", threads);
  unlink(mid);
  unlink(out);
}

/* Checkpoint after n1 steps on `from` threads, resume on `to`: the run of ref. */
static void cross_resume(const gp_params *p, int from, int to, const gp_run *ref, int64_t n1) {
  gp_error err = {0};
  gp_run *a = NULL, *b = NULL;
  int done = 0;
  const char *mid = "resume_cross_mid.h5";
  unlink(mid);
  CHECK_OK(gp_run_create(p, from, &a, &err), &err);
  if (!a) return;
  CHECK_OK(gp_run_advance(a, n1, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_checkpoint_save(a, mid, NULL, &err), &err);
  CHECK_OK(gp_checkpoint_load(mid, to, &b, NULL, &err), &err);
  if (b) {
    CHECK_OK(gp_run_advance(b, TOTAL - n1, NULL, NULL, &done, &err), &err);
    int same = ck_runs_equal(ref, b);
    CHECK(same);
    fprintf(stderr, "checkpoint on %d thread(s) at step %lld, resumed on %d: %s\n", from,
            (long long)n1, to, same ? "bitwise identical" : "DIFFERENT");
  }
  gp_run_destroy(a);
  gp_run_destroy(b);
  unlink(mid);
  unlink("resume_cross_mid.xmf");
}

int main(int argc, char **argv) {
  if (argc == 6 && strcmp(argv[1], "--child") == 0)
    return child_main(argv[2], argv[3], atoi(argv[4]), atoll(argv[5]));
  gp_params p;
  gp_error err = {0};
  ck_small_params(&p);
  gp_run *ref1 = NULL;
  for (int threads = 1; threads <= 2; threads++) {
    gp_run *ref = NULL;
    int done = 0;
    CHECK_OK(gp_run_create(&p, threads, &ref, &err), &err);
    if (!ref) break;
    CHECK_OK(gp_run_advance(ref, TOTAL, NULL, NULL, &done, &err), &err);
    CHECK(ref->sim->step == TOTAL);
    CHECK(done == 0);
    CHECK(ck_open_contacts(ref->sim) > 0);
    if (threads == 1) {
      one_split(argv[0], &p, threads, ref, 100, NULL, 0); /* settling, no sample yet */
      size_t three = 3;                                    /* right after a sample */
      one_split(argv[0], &p, threads, ref, TOTAL, &three, 1);
    }
    one_split(argv[0], &p, threads, ref, TOTAL / 2 + 1, NULL, 1);
    if (threads == 1) {
      ref1 = ref;
      continue;
    }
    int same = ck_runs_equal(ref1, ref);
    CHECK(same);
    fprintf(stderr, "1 and 2 threads: %s\n", same ? "bitwise identical" : "DIFFERENT");
    cross_resume(&p, 1, 2, ref1, TOTAL / 2 + 7);
    cross_resume(&p, 2, 1, ref1, TOTAL / 3);
    gp_run_destroy(ref);
  }
  gp_run_destroy(ref1);
  TEST_END();
}
