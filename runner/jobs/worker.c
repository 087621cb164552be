/* jobs/worker.c: claim -> resume or start -> checkpoint cadence -> finish;
 * signals.  The job's state lives in the database and its checkpoint;
 * this process can die at any instruction and another worker picks the
 * job up from the newest checkpoint once the lease expires.
 *
 * Test hooks, compiled only into the test build (GP_FAULT_INJECTION: the
 * grainpress-fault binary the kill, failure and snapshot tests run, not
 * the grainpress users run): GP_FAULT=ckpt-kill:N dies by
 * SIGKILL in the middle of writing the Nth checkpoint (a half-written
 * checkpoint.h5.tmp is left behind); GP_FAULT=ckpt-torn:N writes the Nth
 * checkpoint, tears checkpoint.h5 to half its size and dies, so the next
 * worker must fall back to checkpoint.h5.prev; GP_FAULT=snap-kill:N dies
 * by SIGKILL right after appending the Nth particle snapshot, before any
 * checkpoint at that step, so the next worker replays it; GP_FAULT=db-full:N
 * lets the database grow by no further page after the Nth checkpoint and
 * GP_FAULT=ckpt-nospace:N fails the Nth checkpoint save with ENOSPC before
 * it starts (the full-disk test's fallbacks where it cannot mount a small
 * filesystem). */
#define _XOPEN_SOURCE 700
#include "jobs/worker.h"

#include <errno.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "grainpress/run.h"
#include "util/files.h"
#include "queue/queue.h"
#include "queue/store.h"

volatile sig_atomic_t gp_worker_stop = 0;

static void on_signal(int sig) { gp_worker_stop = sig; }

void gp_worker_signals_install(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0; /* no SA_RESTART: sleeps and waits return early */
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGUSR1, &sa, NULL); /* Slurm's warning before the time limit (--signal=B:USR1@120) */
}

void gp_worker_opts_default(gp_worker_opts *o) {
  memset(o, 0, sizeof *o);
  o->lease_s = 60;
  o->checkpoint_every = 300;
  o->threads = 1;
  o->poll_s = 1;
}

typedef enum { JOB_DONE, JOB_FAILED, JOB_STOPPED, JOB_LOST } job_outcome;

/* What the sample callback collects between flushes. */
typedef struct cb_ctx {
  gp_pending *pend;
  size_t npend, cap;
  double last_L, last_L_direct;
} cb_ctx;

static int on_sample(void *ctx, const gp_run *run, size_t i) {
  cb_ctx *c = ctx;
  if (c->npend == c->cap) {
    c->cap = c->cap ? 2 * c->cap : 16;
    c->pend = gp_realloc(c->pend, c->cap * sizeof *c->pend, "pending samples");
  }
  c->pend[c->npend].idx = i;
  gp_observer_provisional(gp_run_observer(run), &c->pend[c->npend].front);
  c->last_L = c->pend[c->npend].front.L;
  c->last_L_direct = c->pend[c->npend].front.L_direct;
  c->npend++;
  return gp_worker_stop != 0;
}

static int file_exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

static void log_line(const gp_worker_opts *o, const char *worker, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void log_line(const gp_worker_opts *o, const char *worker, const char *fmt, ...) {
  char msg[4600];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  time_t t = time(NULL);
  struct tm tm;
  char ts[32];
  localtime_r(&t, &tm);
  strftime(ts, sizeof ts, "%Y-%m-%d %H:%M:%S", &tm);
  char line[4800];
  snprintf(line, sizeof line, "%s [%s] %s", ts, worker, msg);
  if (o->say) o->say(o->say_ctx, 0, line);
}

#ifdef GP_FAULT_INJECTION
/* ---- fault hooks (the test build only: grainpress-fault) ------------------ */

/* Parse GP_FAULT ("ckpt-kill:N" / "ckpt-torn:N" / "snap-kill:N"). */
static void fault_config(int *kind, int *nth) {
  const char *f = getenv("GP_FAULT");
  *kind = 0;
  *nth = 0;
  if (!f) return;
  if (strncmp(f, "ckpt-kill:", 10) == 0) *kind = 1, *nth = atoi(f + 10);
  else if (strncmp(f, "ckpt-torn:", 10) == 0) *kind = 2, *nth = atoi(f + 10);
  else if (strncmp(f, "snap-kill:", 10) == 0) *kind = 3, *nth = atoi(f + 10);
  else if (strncmp(f, "db-full:", 8) == 0) *kind = 4, *nth = atoi(f + 8);
  else if (strncmp(f, "ckpt-nospace:", 13) == 0) *kind = 5, *nth = atoi(f + 13);
}

/* GP_FAULT=db-full:N, after the Nth checkpoint: the database may not grow
 * by another page (PRAGMA max_page_count), so the next write that needs one
 * fails with SQLite's own SQLITE_FULL, as on a full disk. */
static void fault_db_full(gp_queue *q, int count) {
  int kind, nth;
  fault_config(&kind, &nth);
  if (kind != 4 || count != nth) return;
  sqlite3_stmt *st = NULL;
  char sql[64];
  if (sqlite3_prepare_v2(gp_queue_db(q), "PRAGMA page_count", -1, &st, NULL) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW) {
    snprintf(sql, sizeof sql, "PRAGMA max_page_count = %d", sqlite3_column_int(st, 0));
    sqlite3_exec(gp_queue_db(q), sql, NULL, NULL, NULL);
  }
  sqlite3_finalize(st);
}

static void truncate_copy(const char *from, const char *to, int inplace) {
  FILE *in = fopen(from, "rb");
  if (!in) return;
  fseek(in, 0, SEEK_END);
  long size = ftell(in);
  fseek(in, 0, SEEK_SET);
  char *buf = gp_malloc((size_t)size + 1, "fault copy");
  size_t got = fread(buf, 1, (size_t)size, in);
  fclose(in);
  FILE *out = fopen(inplace ? from : to, "wb");
  if (out) {
    fwrite(buf, 1, got / 2, out);
    fclose(out);
  }
  gp_free(buf);
}

/* Save the checkpoint (with the fault hook). */
static gp_rc checkpoint_save(const gp_run *run, const char *path, int64_t id, int *count,
                             gp_error *err) {
  char what[64];
  snprintf(what, sizeof what, "job %lld", (long long)id);
  gp_provenance prov = {what};
  int kind, nth;
  fault_config(&kind, &nth);
  (*count)++;
  if (kind == 1 && *count == nth) {
    char scratch[1300], tmp[1300];
    snprintf(scratch, sizeof scratch, "%s.fault", path);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    if (gp_checkpoint_save(run, scratch, &prov, err) == GP_OK) truncate_copy(scratch, tmp, 0);
    remove(scratch);
    raise(SIGKILL);
  }
  if (kind == 5 && *count == nth) {
    errno = ENOSPC;
    return gp_error_set(err, GP_ERR_IO, "saving %s: injected failure: %s", path, strerror(errno));
  }
  gp_rc rc = gp_checkpoint_save(run, path, &prov, err);
  if (rc == GP_OK && kind == 2 && *count == nth) {
    truncate_copy(path, NULL, 1);
    raise(SIGKILL);
  }
  return rc;
}

/* After the snapshot append that makes sp->appended frames: snap-kill:N. */
static void snap_fault(int appended) {
  int kind, nth;
  fault_config(&kind, &nth);
  if (kind == 3 && appended == nth) raise(SIGKILL);
}
#else
/* Save the checkpoint of job id (count: checkpoints so far, for the test
 * build's fault hooks). */
static gp_rc checkpoint_save(const gp_run *run, const char *path, int64_t id, int *count,
                             gp_error *err) {
  char what[64];
  snprintf(what, sizeof what, "job %lld", (long long)id);
  gp_provenance prov = {what};
  (*count)++;
  return gp_checkpoint_save(run, path, &prov, err);
}
#define snap_fault(appended) ((void)(appended))
#define fault_db_full(q, count) ((void)(q), (void)(count))
#endif

/* 1 when a failed write ran out of room: errno (when the failing call left
 * it) or the text of HDF5's error stack (its sec2 driver reports "errno =
 * 28, error message = 'No space left on device'"). EFBIG is RLIMIT_FSIZE. */
static int no_space(int e, const char *msg) {
  return e == ENOSPC || e == EDQUOT || e == EFBIG || strstr(msg, "No space left on device") ||
         strstr(msg, "Disk quota exceeded") || strstr(msg, "File too large") ||
         strstr(msg, "errno = 28,") || strstr(msg, "errno = 27,");
}

static void fmt_eta(double s, char *buf, size_t n) {
  if (!isfinite(s) || s < 0) {
    snprintf(buf, n, "?");
    return;
  }
  long t = (long)(s + 0.5);
  snprintf(buf, n, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

/* ---- particle snapshots (snapshot_s) ------------------------------------
 * The run is advanced so that it stops exactly at the step of each
 * displacement (gp_snapshot_step), the frame is appended to
 * runs/job-<id>/snapshots.h5, and the run goes on; splitting an advance
 * there changes nothing in the run.  A replay after a kill (a resume from a
 * checkpoint older than frames already in the file) skips every
 * displacement whose step the file already holds: the run is bitwise the
 * same, so the frame there is the one it would write again.  The append
 * itself is atomic (gp_snapshot_append), so the file never holds half a
 * frame.  Formats and choices: docs/formats.md "Snapshots of a job". */
typedef struct snap_plan {
  size_t n, next;                  /* displacements, index of the next to take */
  double s[GP_SNAPSHOT_MAX];       /* piston displacement of each */
  int64_t step[GP_SNAPSHOT_MAX];   /* the first step at which the piston is there */
  unsigned char have[GP_SNAPSHOT_MAX]; /* 1: the file holds a frame at that step */
  size_t nframes;                  /* frames in the file */
  int appended;                    /* frames this process appended (fault hook) */
  char path[1100];
} snap_plan;

/* Skip the displacements the file holds already. */
static void snap_skip(snap_plan *sp) {
  while (sp->next < sp->n && sp->have[sp->next]) sp->next++;
}

/* Plan the snapshots of job for run, which is at its current step (new or
 * resumed).  A snapshot file that cannot be read is moved aside to
 * snapshots.h5.refused (kept for inspection) and a new one started; a
 * displacement behind the current step that the file lacks is reported as
 * missed.  GP_ERR_IO (err says why) when the plan cannot be made. */
static gp_rc snap_plan_init(snap_plan *sp, gp_queue *q, const gp_job *job, const gp_run *run,
                            const char *dir, const char *worker, const gp_worker_opts *o,
                            gp_error *err) {
  gp_error e;
  memset(sp, 0, sizeof *sp);
  snprintf(sp->path, sizeof sp->path, "%s/snapshots.h5", dir);
  /* the displacements as gp_params_resolve parsed them when the run was
   * made (or loaded): snapshot_s is parsed once, by the engine */
  const gp_params *rp = gp_sim_params(gp_run_sim(run));
  sp->n = rp->n_snapshot;
  memcpy(sp->s, rp->snapshot, sp->n * sizeof *sp->s);
  if (sp->n == 0) return GP_OK;
  for (size_t k = 0; k < sp->n; k++) sp->step[k] = gp_snapshot_step(run, sp->s[k]);
  if (file_exists(sp->path)) {
    int64_t steps[GP_SNAPSHOT_MAX];
    size_t nf = 0;
    if (gp_snapshot_frames(sp->path, steps, GP_SNAPSHOT_MAX, &nf, &e) != GP_OK) {
      char aside[1200];
      snprintf(aside, sizeof aside, "%s.refused", sp->path);
      log_line(o, worker, "job %lld: %s; moved to %s, starting a new snapshot file",
               (long long)job->id, e.msg, aside);
      if (rename(sp->path, aside) != 0)
        return gp_error_set(err, GP_ERR_IO,
                            "snapshot file %s refused (%s) and cannot be moved aside: %s",
                            sp->path, e.msg, strerror(errno));
      gp_queue_event(q, job->id, worker, "snapshots_refused", e.msg, NULL);
      nf = 0;
    }
    sp->nframes = nf;
    for (size_t k = 0; k < sp->n; k++)
      for (size_t f = 0; f < nf; f++)
        if (steps[f] == sp->step[k]) sp->have[k] = 1;
  }
  int64_t now = gp_sim_step_count(gp_run_sim(run));
  while (sp->next < sp->n && (sp->have[sp->next] || sp->step[sp->next] < now)) {
    if (!sp->have[sp->next]) {
      char d[1400];
      snprintf(d, sizeof d, "s = %g (step %lld): not in %s and the run resumed at step %lld",
               sp->s[sp->next], (long long)sp->step[sp->next], sp->path, (long long)now);
      log_line(o, worker, "job %lld: snapshot missed: %s", (long long)job->id, d);
      gp_queue_event(q, job->id, worker, "snapshot_missed", d, NULL);
    }
    sp->next++;
  }
  return GP_OK;
}

/* Steps the run may go before the next snapshot (INT64_MAX when none is left). */
static int64_t snap_room(const snap_plan *sp, const gp_run *run) {
  if (sp->next >= sp->n) return INT64_MAX;
  return sp->step[sp->next] - gp_sim_step_count(gp_run_sim(run));
}

/* Take the snapshot due at the run's current step, if any.  An error (err
 * set) when a frame cannot be written: the job then fails, and a retry
 * resumes from the checkpoint before it and takes it again. */
static gp_rc snap_take(snap_plan *sp, gp_queue *q, const gp_job *job, const gp_run *run,
                       const char *worker, const gp_worker_opts *o, gp_error *err) {
  gp_error e;
  const gp_sim *sim = gp_run_sim(run);
  while (sp->next < sp->n && sp->step[sp->next] == gp_sim_step_count(sim)) {
    if (gp_snapshot_append(run, sp->path, &e) != GP_OK)
      return gp_error_set(err, e.rc, "snapshot at s = %g (step %lld): %s", sp->s[sp->next],
                          (long long)sp->step[sp->next], e.msg);
    sp->nframes++;
    snap_fault(++sp->appended);
    char d[1300];
    snprintf(d, sizeof d, "s = %g (step %lld, piston at %.6g): frame %zu of %s",
             sp->s[sp->next], (long long)sp->step[sp->next], gp_sim_piston_x(sim), sp->nframes,
             sp->path);
    log_line(o, worker, "job %lld: snapshot %s", (long long)job->id, d);
    gp_queue_event(q, job->id, worker, "snapshot", d, NULL);
    sp->have[sp->next] = 1;
    sp->next++;
    snap_skip(sp);
  }
  return GP_OK;
}

/* ---- one job, in named steps -------------------------------------------
 * job_run: job_open (run directory, resume or start) -> job_snapshots_plan
 * -> job_chunk, job_report and job_checkpoint until done or stopped ->
 * job_finish.  Each step returns a gp_rc: GP_ERR_DB is a database error
 * (in err; the worker stops), any other error fails the job with the
 * message in c->msg. */

/* One claimed job while it runs. */
typedef struct job_ctx {
  gp_queue *q;
  const gp_job *job;
  const char *worker;
  const gp_worker_opts *o;
  char dir[1024], ckpt[1100], prev[1200];
  char msg[4096]; /* why the job failed */
  gp_run *run;
  size_t n;       /* grains */
  cb_ctx cb;
  snap_plan snaps;
  int nckpt;
  /* Chunks of about `target` seconds, so heartbeats (every lease/3, at most
   * 5 s) and signals are seen in time.  The chunk at most doubles from one
   * to the next: the free fall of the settling costs far less per step than
   * the packed bed does, and a rate measured there would overshoot.
   * t_hb = 0 renews the lease after the first chunk: the fill or the load
   * may have taken a good part of the lease the claim started. */
  int64_t chunk;
  double target, t_hb, t_ckpt, t_line, rate;
  /* Heartbeat (lease, progress and the new sample rows) every third of the
   * lease, and at least every 5 s so that status and queries stay current. */
  double hb_every;
} job_ctx;

/* The job fails with the message fmt (into c->msg); returns GP_ERR_IO
 * (any error but GP_ERR_DB would do: the job fails, the worker goes on). */
static gp_rc job_fail(job_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static gp_rc job_fail(job_ctx *c, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(c->msg, sizeof c->msg, fmt, ap);
  va_end(ap);
  return GP_ERR_IO;
}

/* Resume the job from its checkpoint (or the one before it). */
static gp_rc job_resume(job_ctx *c) {
  gp_error e;
  int used_prev = 0;
  if (gp_checkpoint_load(c->ckpt, c->o->threads, &c->run, &used_prev, &e) != GP_OK)
    return job_fail(c, "checkpoint %s unreadable and no usable older one: %s", c->ckpt, e.msg);
  char hex[17];
  gp_params_hash(gp_sim_params(gp_run_sim(c->run)), hex);
  if (strcmp(hex, c->job->hash) != 0)
    return job_fail(c, "checkpoint %s holds parameters with hash %s, the job's is %s", c->ckpt,
                    hex, c->job->hash);
  log_line(c->o, c->worker, "job %lld: resuming from %s at step %lld%s%s",
           (long long)c->job->id, used_prev ? "checkpoint.h5.prev" : "checkpoint.h5",
           (long long)gp_sim_step_count(gp_run_sim(c->run)),
           used_prev ? " (newest refused: " : "", used_prev ? "see show)" : "");
  if (used_prev) {
    gp_error_prefix(&e, "checkpoint.h5 refused, resumed from .prev: ");
    gp_queue_event(c->q, c->job->id, c->worker, "resumed_prev", e.msg, NULL);
  }
  /* the step it goes on from, queryable beside the claims (docs/cli.md "work") */
  char d[64];
  snprintf(d, sizeof d, "step %lld", (long long)gp_sim_step_count(gp_run_sim(c->run)));
  gp_queue_event(c->q, c->job->id, c->worker, "resumed", d, NULL);
  return GP_OK;
}

/* The run directory, the checkpoint path in the job row, and the run:
 * resumed when a checkpoint is there, else started. */
static gp_rc job_open(job_ctx *c, gp_error *err) {
  gp_error e;
  gp_rc rc;
  gp_queue_job_dir(c->q, c->job->id, c->dir, sizeof c->dir);
  snprintf(c->ckpt, sizeof c->ckpt, "%s/checkpoint.h5", c->dir);
  snprintf(c->prev, sizeof c->prev, "%s.prev", c->ckpt);
  if (gp_mkdir_p(c->dir, &e) != GP_OK)
    return job_fail(c, "run directory %s: cannot create: %s", c->dir, e.msg);
  if ((rc = gp_queue_set_checkpoint(c->q, c->job->id, c->ckpt, err)) != GP_OK) return rc;
  if (file_exists(c->ckpt) || file_exists(c->prev)) return job_resume(c);
  if (gp_run_create(&c->job->p, c->o->threads, &c->run, &e) != GP_OK)
    return job_fail(c, "%s", e.msg);
  return GP_OK;
}

/* Plan the snapshots, record the file in the job row, take one due now. */
static gp_rc job_snapshots_plan(job_ctx *c, gp_error *err) {
  gp_error e;
  gp_rc rc;
  if (snap_plan_init(&c->snaps, c->q, c->job, c->run, c->dir, c->worker, c->o, &e) != GP_OK)
    return job_fail(c, "%s", e.msg);
  if (c->snaps.n &&
      (rc = gp_queue_set_snapshots(c->q, c->job->id, c->snaps.path, err)) != GP_OK)
    return rc;
  if (snap_take(&c->snaps, c->q, c->job, c->run, c->worker, c->o, &e) != GP_OK)
    return job_fail(c, "%s", e.msg);
  return GP_OK;
}

/* Advance one chunk (stopping exactly at the next snapshot's step), take
 * the snapshot due, and size the next chunk from this one's rate.  *t1 is
 * the time the advance ended. */
static gp_rc job_chunk(job_ctx *c, int *done, double *t1) {
  gp_error e;
  const gp_sim *sim = gp_run_sim(c->run);
  int64_t s0 = gp_sim_step_count(sim);
  double t0 = gp_now();
  int64_t room = snap_room(&c->snaps, c->run);
  gp_rc rc = gp_run_advance(c->run, room < c->chunk ? room : c->chunk, on_sample, &c->cb, done,
                            &e);
  *t1 = gp_now();
  int64_t steps = gp_sim_step_count(sim) - s0;
  if (rc != GP_OK)
    return job_fail(c, "step %lld: %s", (long long)gp_sim_step_count(sim), e.msg);
  if (snap_take(&c->snaps, c->q, c->job, c->run, c->worker, c->o, &e) != GP_OK)
    return job_fail(c, "%s", e.msg);
  if (steps > 0 && *t1 > t0) {
    double sps = (double)steps / (*t1 - t0);
    c->rate = (double)c->n * sps;
    int64_t want = (int64_t)(sps * c->target);
    if (want > 2 * c->chunk) want = 2 * c->chunk;
    c->chunk = want < 10 ? 10 : want > 1000000 ? 1000000 : want;
  }
  return GP_OK;
}

/* The heartbeat: lease, progress and the pending sample rows.  *mine 0:
 * the job is no longer this worker's (logged here). */
static gp_rc job_heartbeat(job_ctx *c, double t1, int *mine, gp_error *err) {
  const gp_sim *sim = gp_run_sim(c->run);
  const gp_observer *obs = gp_run_observer(c->run);
  gp_progress pr = {gp_sim_step_count(sim), gp_sim_piston_x(sim), c->cb.last_L, NAN, c->rate,
                    c->cb.last_L_direct};
  size_t ns = gp_observer_count(obs);
  if (ns) pr.sigma_p = gp_observer_get(obs, ns - 1)->sigma_p;
  gp_rc rc = gp_store_progress(c->q, c->job->id, c->worker, c->o->lease_s, c->run, c->cb.pend,
                               c->cb.npend, &pr, mine, err);
  if (rc != GP_OK) return rc;
  if (!*mine) {
    /* Cancelled (grainpress cancel) or taken over after the lease ran
     * out: either way not this worker's to write.  The last checkpoint
     * stays for whoever runs the job next (retry resumes from it). */
    gp_job now;
    int found = 0;
    if (gp_queue_get(c->q, c->job->id, &now, &found, NULL) != GP_OK || !found)
      snprintf(now.state, sizeof now.state, "?");
    log_line(c->o, c->worker,
             "job %lld: no longer this worker's (%s); dropping it at step %lld, "
             "its last checkpoint kept", (long long)c->job->id,
             !strcmp(now.state, "cancelled") ? "cancelled" : "lease lost or taken over",
             (long long)gp_sim_step_count(sim));
    return GP_OK;
  }
  c->cb.npend = 0;
  c->t_hb = t1;
  return GP_OK;
}

/* Write the checkpoint (the wall-clock cadence or a signal is due).  Out
 * of space: the machine's disk, not the job's fault: the job is given back
 * (its previous checkpoint is untouched, docs/formats.md), *released is set
 * and GP_ERR_IO returned in err, which stops the worker. */
static gp_rc job_checkpoint(job_ctx *c, int *released, gp_error *err) {
  gp_error e;
  *released = 0;
  errno = 0;
  if (checkpoint_save(c->run, c->ckpt, c->job->id, &c->nckpt, &e) == GP_OK) {
    c->t_ckpt = gp_now();
    fault_db_full(c->q, c->nckpt);
    return GP_OK;
  }
  if (!no_space(errno, e.msg))
    /* A job whose checkpoints cannot be written cannot be interrupted safely. */
    return job_fail(c, "writing checkpoint %s: %s", c->ckpt, e.msg);
  snprintf(c->msg, sizeof c->msg, "writing checkpoint %s: no space left on the device (or the "
           "file-size limit): %s", c->ckpt, e.msg);
  log_line(c->o, c->worker, "job %lld: %s; releasing it for a later retry",
           (long long)c->job->id, c->msg);
  gp_rc rc = gp_queue_release(c->q, c->job->id, c->worker, c->msg, err);
  if (rc != GP_OK) return rc;
  *released = 1;
  return gp_error_set(err, GP_ERR_IO, "job %lld released for a later retry: %s",
                      (long long)c->job->id, c->msg);
}

/* The live progress line on the terminal (--progress), at most twice a second. */
static void job_progress_line(job_ctx *c, double t1) {
  if (!c->o->progress || t1 - c->t_line < 0.5) return;
  const gp_sim *sim = gp_run_sim(c->run);
  const gp_observer *obs = gp_run_observer(c->run);
  char eta[32];
  int64_t step = gp_sim_step_count(sim);
  fmt_eta(c->rate > 0 ? (double)(gp_run_last_step(c->run) - step) * (double)c->n / c->rate
                      : NAN,
          eta, sizeof eta);
  size_t ns = gp_observer_count(obs);
  double sp = ns ? gp_observer_get(obs, ns - 1)->sigma_p : NAN;
  char Ls[32] = "-", Lds[32] = "-", sps[32] = "-";
  if (isfinite(c->cb.last_L)) snprintf(Ls, sizeof Ls, "%.2f", c->cb.last_L);
  if (isfinite(c->cb.last_L_direct)) snprintf(Lds, sizeof Lds, "%.2f", c->cb.last_L_direct);
  if (isfinite(sp)) snprintf(sps, sizeof sps, "%.4g", sp);
  char line[512];
  snprintf(line, sizeof line, "job %lld  s %.2f / %.2f  L %s  L_direct %s  sigma_n^p %s  %.3g "
           "particle-steps/s  ETA %s", (long long)c->job->id, gp_sim_piston_x(sim),
           c->job->p.s_max, Ls, Lds, sps, c->rate, eta);
  if (c->o->say) c->o->say(c->o->say_ctx, 1, line);
  c->t_line = t1;
}

/* health = warn: an event (and a log line) when the run went past a limit
 * that abort would have failed it on, with the largest overlap and the most
 * grains outside the cell (docs/physics.md "Health checks"). */
static gp_rc health_warned(job_ctx *c, const gp_summary *sum, gp_error *err) {
  const gp_params *p = gp_sim_params(gp_run_sim(c->run));
  if (!gp_params_health_warn(p)) return GP_OK;
  if (sum->overlap_peak <= p->overlap_max && sum->n_outside_max <= 0) return GP_OK;
  char d[200];
  snprintf(d, sizeof d, "largest overlap %.4g (overlap_max %g), at most %.0f grain(s) outside "
           "the cell at one step", sum->overlap_peak, p->overlap_max, sum->n_outside_max);
  log_line(c->o, c->worker, "job %lld: health warned: %s", (long long)c->job->id, d);
  return gp_queue_event(c->q, c->job->id, c->worker, "health_warned", d, err);
}

/* The run is done: note the snapshots it stopped before, analyse, and
 * write the results with running -> done in one transaction.  *out
 * JOB_DONE, or JOB_LOST when the job is no longer this worker's. */
static gp_rc job_finish(job_ctx *c, job_outcome *out, gp_error *err) {
  const gp_sim *sim = gp_run_sim(c->run);
  const snap_plan *sp = &c->snaps;
  const char *w = c->worker;
  long long id = (long long)c->job->id;
  gp_error e;
  gp_rc rc;
  int mine = 1;
  if (sp->next < sp->n) {
    /* the stop criterion (L_stop) came before these displacements */
    char d[300];
    snprintf(d, sizeof d, "%zu of %zu not taken: the run stopped at s = %.6g, before s = %g",
             sp->n - sp->next, sp->n, gp_sim_piston_x(sim), sp->s[sp->next]);
    log_line(c->o, w, "job %lld: snapshots: %s", id, d);
    gp_queue_event(c->q, c->job->id, w, "snapshot_missed", d, NULL);
  }
  gp_summary sum;
  if (gp_observer_analyse(gp_run_observer(c->run), &sum, &e) != GP_OK)
    return job_fail(c, "analysis: %s", e.msg);
  if ((rc = gp_store_finish(c->q, c->job->id, w, c->run, &sum, &mine, err)) != GP_OK) return rc;
  if (!mine) {
    log_line(c->o, w, "job %lld: finished but no longer this worker's; results dropped", id);
    *out = JOB_LOST;
    return GP_OK;
  }
  log_line(c->o, w, "job %lld done: %d samples, nu_m %.4g, theta %.3g deg, Kz %.3g", id,
           sum.n_samples, sum.nu_m, sum.theta_deg, sum.Kz);
  if (sum.note[0]) { /* a value left NaN by a failed fit (a GSL error, not an abort) */
    log_line(c->o, w, "job %lld: note: %s", id, sum.note);
    if ((rc = gp_queue_event(c->q, c->job->id, w, "note", sum.note, err)) != GP_OK) return rc;
  }
  if ((rc = health_warned(c, &sum, err)) != GP_OK) return rc;
  *out = JOB_DONE;
  return GP_OK;
}

/* Run one claimed job to an outcome.  *dbrc: a database error (in err),
 * which stops the worker. */
static job_outcome job_run(gp_queue *q, const gp_job *job, const char *worker,
                           const gp_worker_opts *o, gp_error *err, gp_rc *dbrc) {
  job_outcome out = JOB_FAILED;
  job_ctx *c = gp_calloc(1, sizeof *c, "job context");
  c->q = q;
  c->job = job;
  c->worker = worker;
  c->o = o;
  c->cb.last_L = NAN;
  c->cb.last_L_direct = NAN;
  c->chunk = 50;
  c->target = fmin(0.25, o->lease_s / 20.0);
  c->rate = NAN;
  c->hb_every = fmin(o->lease_s / 3.0, 5.0);
  gp_rc rc = job_open(c, err);
  if (rc == GP_OK) {
    gp_particles parts;
    gp_sim_particles(gp_run_sim(c->run), &parts);
    c->n = parts.n;
    rc = job_snapshots_plan(c, err);
  }
  c->t_ckpt = gp_now();
  int done = rc == GP_OK ? gp_run_done(c->run) : 0;
  while (rc == GP_OK && !done) {
    double t1;
    if ((rc = job_chunk(c, &done, &t1)) != GP_OK) break;
    int stop = gp_worker_stop != 0;
    int ckpt_due = !done && (stop || t1 - c->t_ckpt >= o->checkpoint_every);
    if (stop || ckpt_due || done || t1 - c->t_hb >= c->hb_every) {
      int mine = 1;
      if ((rc = job_heartbeat(c, t1, &mine, err)) != GP_OK) break;
      if (!mine) {
        out = JOB_LOST;
        goto end;
      }
    }
    if (ckpt_due) {
      int released = 0;
      rc = job_checkpoint(c, &released, err);
      if (released) {
        out = JOB_STOPPED; /* *dbrc: the GP_ERR_IO in err stops the worker (exit 4) */
        goto end;
      }
      if (rc != GP_OK) break;
    }
    if (stop) {
      if ((rc = gp_queue_release(q, job->id, worker, "signal", err)) != GP_OK) break;
      log_line(o, worker, "job %lld: signal %d: checkpointed at step %lld and released",
               (long long)job->id, (int)gp_worker_stop,
               (long long)gp_sim_step_count(gp_run_sim(c->run)));
      out = JOB_STOPPED;
      goto end;
    }
    job_progress_line(c, t1);
  }
  if (rc == GP_OK) rc = job_finish(c, &out, err);
  if (rc != GP_OK && rc != GP_ERR_DB) {
    log_line(o, worker, "job %lld failed: %s", (long long)job->id, c->msg);
    rc = gp_store_fail(q, job->id, worker, c->run, c->cb.pend, c->cb.npend, c->msg, err);
    out = JOB_FAILED;
  }
end:
  *dbrc = rc;
  gp_run_destroy(c->run);
  gp_free(c->cb.pend);
  gp_free(c);
  return out;
}

/* Sleep up to s seconds, returning early on a signal. */
static void nap(double s) {
  struct timespec ts = {(time_t)s, (long)((s - floor(s)) * 1e9)};
  nanosleep(&ts, NULL);
}

void gp_worker_id(char *buf, size_t n) {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  host[sizeof host - 1] = 0;
  const char *aj = getenv("SLURM_ARRAY_JOB_ID"), *at = getenv("SLURM_ARRAY_TASK_ID");
  const char *job = getenv("SLURM_JOB_ID"), *rc = getenv("SLURM_RESTART_COUNT");
  if (aj && *aj && at && *at)
    snprintf(buf, n, "%s:%ld:slurm-%s_%s.r%s", host, (long)getpid(), aj, at, rc && *rc ? rc : "0");
  else if (job && *job)
    snprintf(buf, n, "%s:%ld:slurm-%s.r%s", host, (long)getpid(), job, rc && *rc ? rc : "0");
  else
    snprintf(buf, n, "%s:%ld", host, (long)getpid());
}

gp_rc gp_worker_run(const char *dbpath, const gp_worker_opts *o, int *ran, int *failed,
                    gp_error *err) {
  gp_rc rc = GP_OK;
  gp_queue *q = NULL;
  char worker[128];
  *ran = *failed = 0;
  gp_worker_id(worker, sizeof worker);
  if ((rc = gp_queue_open(dbpath, 0, &q, err)) != GP_OK) goto end;
  unsigned long ftype;
  const char *fs = gp_queue_netfs(q, &ftype);
  if (fs && !gp_queue_is_taskfile(q)) {
    rc = gp_error_set(err, GP_ERR_INVALID,
                      "database %s is on a network filesystem (%s, statfs f_type 0x%lx): "
                      "workers do not share a queue there (SQLite's WAL works on one host "
                      "only, and locks over %s are unreliable).  Put the database on a local "
                      "disk, or give each Slurm task its own file: grainpress slurm --assign "
                      "(the default there), then grainpress ingest (docs/cluster.md)",
                      dbpath, fs, ftype, fs);
    goto end;
  }
  int njobs = 0;
  while (!gp_worker_stop && (o->max_jobs <= 0 || njobs < o->max_jobs)) {
    gp_job job;
    int got = 0;
    if ((rc = gp_queue_claim(q, worker, o->lease_s, o->only_id, &job, &got, err)) != GP_OK)
      goto end;
    if (!got) {
      if (o->until_empty || o->only_id > 0) break;
      nap(o->poll_s);
      continue;
    }
    njobs++;
    if (job.taken_over)
      log_line(o, worker, "job %lld: taking over from %s (lease expired), attempt %d",
               (long long)job.id, job.prev_worker, job.attempts);
    else
      log_line(o, worker, "job %lld: claimed (D %g, phi0 %g, I %g, seed %llu), attempt %d",
               (long long)job.id, job.p.D, job.p.phi0, job.p.I,
               (unsigned long long)job.p.seed, job.attempts);
    gp_rc dbrc;
    job_outcome r = job_run(q, &job, worker, o, err, &dbrc);
    if (dbrc != GP_OK) {
      rc = dbrc;
      if (r != JOB_STOPPED) {
        /* A database write failed (a full disk, a damaged file): give the
         * job back if the database still takes that one write; otherwise
         * its lease runs out and another worker takes it over then. */
        gp_error re;
        if (gp_queue_release(q, job.id, worker, err->msg, &re) == GP_OK)
          log_line(o, worker, "job %lld: %s; released for a later retry", (long long)job.id,
                   err->msg);
        else
          log_line(o, worker, "job %lld: %s; not released either (%s): its lease runs out in "
                   "%g s, then another worker takes it over", (long long)job.id, err->msg,
                   re.msg, o->lease_s);
      }
      goto end;
    }
    if (r == JOB_DONE) (*ran)++;
    if (r == JOB_FAILED) (*failed)++;
    if (r == JOB_STOPPED) break;
  }
end:
  gp_queue_close(q);
  return rc;
}
