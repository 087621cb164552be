/* jobs/worker.h: the worker loop of `grainpress work` and `grainpress run`:
 * claim a job -> resume from its checkpoint or start it -> advance in
 * short chunks, heartbeat, write samples, checkpoint on the wall-clock
 * cadence and on SIGINT/SIGTERM/SIGUSR1 -> finish (summary, rows, state) -> repeat.
 * One worker is one process with one database connection; `work --jobs N`
 * forks N of them (cli/commands.c). */
#ifndef GP_RUNNER_WORKER_H
#define GP_RUNNER_WORKER_H

#include <signal.h>
#include <stdint.h>

#include "grainpress/error.h"

typedef struct gp_worker_opts {
  double lease_s;          /* lease length; heartbeat every min(lease/3, 5 s) (60) */
  double checkpoint_every; /* wall seconds between checkpoints; 0: after every chunk (300) */
  int threads;             /* force-loop threads per job (1) */
  int max_jobs;            /* stop after this many jobs; 0: no limit */
  int until_empty;         /* return when nothing is claimable */
  int64_t only_id;         /* > 0: claim this job only (grainpress run) */
  int progress;            /* 1: a live progress line (terminal), 0: plain log lines */
  double poll_s;           /* wait between claims when the queue is empty (1) */
  /* Where the worker's messages go (cli/ writes them to stderr; NULL: they
   * are dropped): each log line, "YYYY-MM-DD HH:MM:SS [WORKER ID] MESSAGE"
   * without a newline, with progress_line 0; with progress set, also the
   * live progress line, which replaces the one before, with progress_line 1.
   * ctx is say_ctx. */
  void (*say)(void *ctx, int progress_line, const char *text);
  void *say_ctx;
} gp_worker_opts;

void gp_worker_opts_default(gp_worker_opts *o);

/* Set by SIGINT/SIGTERM/SIGUSR1 (the signal number); the worker
 * checkpoints, releases its job and returns. */
extern volatile sig_atomic_t gp_worker_stop;

/* Install the SIGINT/SIGTERM/SIGUSR1 handler (no SA_RESTART, so waits
 * return).  USR1 is what the batch script of grainpress slurm asks Slurm to
 * send before the time limit. */
void gp_worker_signals_install(void);

/* Run the worker loop on the database dbpath until the options say stop
 * (or a signal).  *ran and *failed count the jobs this worker finished and
 * those it marked failed.  Returns GP_OK unless the database or the run
 * directory failed. */
gp_rc gp_worker_run(const char *dbpath, const gp_worker_opts *o, int *ran, int *failed,
                    gp_error *err);

/* This process's worker id: host:pid, and under Slurm
 * host:pid:slurm-<array job>_<task>.r<restarts> (SLURM_ARRAY_JOB_ID,
 * SLURM_ARRAY_TASK_ID, SLURM_RESTART_COUNT; slurm-<job id>.r<n> outside an
 * array).  Truncated to n bytes. */
void gp_worker_id(char *buf, size_t n);

#endif
