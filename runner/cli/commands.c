/* cli/commands.c: the job commands of grainpress: enqueue, cost, work, run, demo.
 * Each parses its options with the one parser (args.c), then leaves the
 * work to jobfile.c (job files), queue.c (the database) and worker.c
 * (running jobs).  The inspection commands (query, status, show, cancel,
 * retry) and the table printer are in inspect.c. */
#define _XOPEN_SOURCE 700
#include "cli/commands.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/args.h"
#include "grainpress/alloc.h"
#include "grainpress/run.h"
#include "grainpress/sim.h"
#include "jobs/jobfile.h"
#include "queue/queue.h"
#include "queue/timing.h"
#include "report/report.h"
#include "jobs/worker.h"

/* ---- arguments of enqueue, work, run and demo --------------------------- */

/* The options a command takes (cmd_args_get). */
enum {
  ARG_JOBS_IN = 1,   /* --set NAME=VALUE and job FILEs */
  ARG_ONE_FILE = 2,  /* at most one job FILE (demo) */
  ARG_WORKER = 4,    /* --threads, --lease, --checkpoint-every */
  ARG_NJOBS = 8,     /* --jobs N */
  ARG_WORK = 16,     /* --max-jobs, --until-empty */
  ARG_PRIORITY = 32, /* --priority N */
  ARG_RATE = 64      /* --rate R, --implicit-rate RI (cost) */
};

typedef struct cmd_args {
  const char *db;
  const char **sets; /* argv strings, not owned */
  const char **files; /* argv strings, not owned */
  int nsets, nfiles;
  gp_worker_opts o;
  long long njobs;
  int priority, has_priority;
  double rate, implicit_rate; /* NaN unless --rate, --implicit-rate */
} cmd_args;

static void cmd_args_free(cmd_args *a) {
  gp_free(a->sets);
  gp_free(a->files);
}

#define PRIORITY_RANGE "[-1000000, 1000000]" /* GP_PRIORITY_MIN, GP_PRIORITY_MAX */

/* The worker's messages (worker.h say) on stderr; ctx: the worker's
 * options.  With their live progress line on, each line first clears it. */
static void worker_say(void *ctx, int progress_line, const char *text) {
  const gp_worker_opts *o = ctx;
  const char *clear = progress_line || o->progress ? "\r\033[K" : "";
  fprintf(stderr, "%s%s%s", clear, text, progress_line ? "" : "\n");
}

/* Defaults (database db, njobs workers), then argv[1..] of cmd with the
 * options in `what`.  1 when the command ends here with *code (0 after
 * --help, else a usage error's, printed). */
static int cmd_args_get(const char *cmd, const char *help, unsigned what, int argc, char **argv,
                        const char *db, long long njobs, cmd_args *a, int *code) {
  memset(a, 0, sizeof *a);
  a->db = db;
  a->sets = gp_calloc((size_t)argc + 1, sizeof *a->sets, "sets");
  a->files = gp_calloc((size_t)argc + 1, sizeof *a->files, "files");
  gp_worker_opts_default(&a->o);
  a->o.say = worker_say;
  a->o.say_ctx = &a->o; /* a outlives every worker run of the command */
  a->njobs = njobs;
  a->rate = a->implicit_rate = NAN;
  long long threads = a->o.threads, max_jobs = 0, priority = 0;
  gp_opt opts[12];
  size_t n = 0;
  opts[n++] = (gp_opt){.name = "--db", .kind = GP_OPT_TEXT, .out = &a->db};
  if (what & ARG_JOBS_IN)
    opts[n++] = (gp_opt){.name = "--set", .kind = GP_OPT_LIST, .out = a->sets,
                         .need = "needs NAME=VALUE", .count = &a->nsets};
  if (what & ARG_PRIORITY)
    opts[n++] = (gp_opt){.name = "--priority", .kind = GP_OPT_INT, .out = &priority,
                         .rule = "must be an integer in " PRIORITY_RANGE,
                         .ilo = GP_PRIORITY_MIN, .ihi = GP_PRIORITY_MAX,
                         .count = &a->has_priority};
  if (what & ARG_RATE) {
    opts[n++] = (gp_opt){.name = "--rate", .kind = GP_OPT_REAL, .out = &a->rate,
                         .rule = "must be particle-steps per second > 0", .lo = 0,
                         .hi = INFINITY, .lo_open = 1};
    opts[n++] = (gp_opt){.name = "--implicit-rate", .kind = GP_OPT_REAL,
                         .out = &a->implicit_rate,
                         .rule = "must be particle-steps per second > 0", .lo = 0,
                         .hi = INFINITY, .lo_open = 1};
  }
  if (what & ARG_WORKER) {
    opts[n++] = (gp_opt){.name = "--threads", .kind = GP_OPT_INT, .out = &threads,
                         .rule = "must be an integer in 1..1024", .ilo = 1, .ihi = 1024};
    opts[n++] = (gp_opt){.name = "--lease", .kind = GP_OPT_REAL, .out = &a->o.lease_s,
                         .rule = "must be seconds in 0.5..86400", .lo = 0.5, .hi = 86400};
    opts[n++] = (gp_opt){.name = "--checkpoint-every", .kind = GP_OPT_REAL,
                         .out = &a->o.checkpoint_every, .rule = "must be seconds >= 0",
                         .lo = 0, .hi = INFINITY};
  }
  if (what & ARG_NJOBS)
    opts[n++] = (gp_opt){.name = "--jobs", .kind = GP_OPT_INT, .out = &a->njobs,
                         .rule = "must be an integer in 1..1024", .ilo = 1, .ihi = 1024};
  if (what & ARG_WORK) {
    opts[n++] = (gp_opt){.name = "--max-jobs", .kind = GP_OPT_INT, .out = &max_jobs,
                         .rule = "must be an integer >= 1", .ilo = 1, .ihi = 1000000000};
    opts[n++] = (gp_opt){.name = "--until-empty", .kind = GP_OPT_FLAG,
                         .out = &a->o.until_empty, .set_to = 1};
  }
  gp_cmdline cl = {.cmd = cmd, .help = help, .opts = opts, .nopts = n, .pos = a->files,
                   .npos = &a->nfiles,
                   .max_pos = (what & ARG_JOBS_IN) ? argc : (what & ARG_ONE_FILE) ? 1 : 0,
                   .extra = (what & ARG_ONE_FILE) ? "one job file only (extra: %s)" : NULL};
  int r = gp_args_parse(&cl, argc, argv);
  a->o.threads = (int)threads;
  a->o.max_jobs = (int)max_jobs;
  a->priority = (int)priority;
  return gp_args_done(r, code);
}

/* ---- enqueue ---------------------------------------------------------- */

static const char ENQUEUE_HELP[] =
    "usage: grainpress enqueue [--db PATH] [--priority N] FILE... \n"
    "       grainpress enqueue [--db PATH] [--priority N] --set NAME=VALUE [--set ...]\n"
    "Add the jobs of job files (INI: [job] / [sweep] sections, docs/cli.md) or of\n"
    "--set parameters (a comma list sweeps) to the queue.  Everything is validated\n"
    "first: one bad job anywhere and nothing is written (exit 2).  A job whose\n"
    "parameters (seed included) are already in the database is not added again.\n"
    "  --priority N  claim order, an integer in " PRIORITY_RANGE ", higher first\n"
    "                (default 0, or the job file's priority key, which --priority\n"
    "                overrides); not part of a job's identity: for a job already\n"
    "                present and not done, its priority is changed to N\n"
    "Prints the id of each added job on stdout, one per line.\n";

/* The jobs of one command line, parsed, then enqueued in one transaction. */
typedef struct batch {
  gp_joblist l;
  int64_t *ids;
  int *added;
  char (*states)[16]; /* of jobs already present */
  char (*notes)[64];  /* what happened to the priority of a job already present */
} batch;

static void batch_free(batch *b) {
  gp_joblist_free(&b->l);
  gp_free(b->ids);
  gp_free(b->added);
  gp_free(b->states);
  gp_free(b->notes);
}

/* Parse the files and sets of a into b->l (all or nothing). */
static gp_rc batch_parse(batch *b, const cmd_args *a, gp_error *err) {
  gp_rc rc = GP_OK;
  memset(b, 0, sizeof *b);
  gp_joblist_init(&b->l);
  for (int f = 0; f < a->nfiles; f++)
    if ((rc = gp_jobfile_parse(a->files[f], &b->l, err)) != GP_OK) return rc;
  if (a->nsets) rc = gp_jobfile_parse_sets(a->sets, (size_t)a->nsets, &b->l, err);
  return rc;
}

/* Enqueue all of b->l in one transaction.  A job's priority is a's
 * --priority, else its file's priority key, else left alone (0 for a new
 * job); a job already present gets it unless it is done. */
static gp_rc batch_enqueue(gp_queue *q, batch *b, const cmd_args *a, gp_error *err) {
  size_t n = b->l.n;
  b->ids = gp_calloc(n + 1, sizeof *b->ids, "ids");
  b->added = gp_calloc(n + 1, sizeof *b->added, "added");
  b->states = gp_calloc(n + 1, sizeof *b->states, "states");
  b->notes = gp_calloc(n + 1, sizeof *b->notes, "notes");
  gp_rc rc = gp_queue_begin(q, err);
  if (rc != GP_OK) return rc;
  for (size_t i = 0; i < n; i++) {
    const gp_jobspec *js = &b->l.v[i];
    if ((rc = gp_queue_enqueue(q, &js->p, &b->ids[i], &b->added[i], b->states[i], err)) !=
        GP_OK)
      goto fail;
    int has = a->has_priority || js->has_priority, old;
    int prio = a->has_priority ? a->priority : js->priority;
    if (!has) continue;
    if (!b->added[i] && !strcmp(b->states[i], "done")) {
      snprintf(b->notes[i], sizeof b->notes[i], "; done, so its priority is left as it was");
      continue;
    }
    if ((rc = gp_queue_set_priority(q, b->ids[i], prio, &old, err)) != GP_OK) goto fail;
    if (b->added[i]) continue;
    if (old != prio)
      snprintf(b->notes[i], sizeof b->notes[i], "; priority changed from %d to %d", old, prio);
    else
      snprintf(b->notes[i], sizeof b->notes[i], "; priority %d already", prio);
  }
fail:
  return gp_queue_end(q, rc, err);
}

/* Open db and enqueue b (parsed); on failure prints "grainpress CMD: ..."
 * and returns the exit code, else 0. */
static int batch_open_enqueue(const char *cmd, batch *b, const cmd_args *a) {
  gp_queue *q = NULL;
  gp_error e;
  int code = 0;
  if (gp_queue_open(a->db, 0, &q, &e) != GP_OK) {
    code = gp_report(&e);
  } else if (batch_enqueue(q, b, a, &e) != GP_OK) {
    fprintf(stderr, "grainpress %s: %s\nnothing was enqueued\n", cmd, e.msg);
    code = gp_exit_code(e.rc);
  }
  gp_queue_close(q);
  return code;
}

static void describe(const gp_params *p, char *buf, size_t n) {
  snprintf(buf, n, "D=%g W=%g phi0=%g I=%g seed=%llu%s%s", p->D, p->W, p->phi0, p->I,
           (unsigned long long)p->seed, p->sweep[0] ? " sweep=" : "", p->sweep);
}

int gp_cmd_enqueue(int argc, char **argv) {
  cmd_args a;
  batch b;
  gp_error e;
  memset(&b, 0, sizeof b);
  int code;
  if (cmd_args_get("enqueue", ENQUEUE_HELP, ARG_JOBS_IN | ARG_PRIORITY, argc, argv,
                   DEFAULT_DB, 1, &a, &code))
    goto end;
  if (!a.nfiles && !a.nsets) {
    code = gp_usage_error("enqueue", "%s", "give job files or --set NAME=VALUE");
    goto end;
  }
  if (batch_parse(&b, &a, &e) != GP_OK) {
    fprintf(stderr, "grainpress enqueue: %s\nnothing was enqueued\n", e.msg);
    code = e.rc == GP_ERR_IO ? GP_EXIT_USAGE : gp_exit_code(e.rc);
    goto end;
  }
  if ((code = batch_open_enqueue("enqueue", &b, &a))) goto end;
  int nadd = 0;
  for (size_t i = 0; i < b.l.n; i++) {
    char d[300];
    describe(&b.l.v[i].p, d, sizeof d);
    if (b.added[i]) {
      printf("%lld\n", (long long)b.ids[i]);
      nadd++;
    } else {
      fprintf(stderr, "job %lld already present (%s): %s from %s; not added%s\n",
              (long long)b.ids[i], b.states[i], d, b.l.v[i].origin, b.notes[i]);
    }
  }
  fprintf(stderr, "enqueued %d new job(s), %zu already present, database %s\n", nadd,
          b.l.n - (size_t)nadd, a.db);
end:
  batch_free(&b);
  cmd_args_free(&a);
  return code;
}

/* ---- cost ------------------------------------------------------------- */

static const char COST_HELP[] =
    "usage: grainpress cost [--rate R [--implicit-rate RI]] FILE... | --set NAME=VALUE ...\n"
    "       grainpress cost --db PATH [--rate R [--implicit-rate RI]]\n"
    "The cost of each job of job files or --set parameters, before running them:\n"
    "grains N (the job's own fill), steps to s_max at its dt and particle-steps\n"
    "(the most the job can take), the steps to its expected stop (a job with\n"
    "L_stop stops when its plug is that long: gp_params_stop_travel's estimate)\n"
    "and their particle-steps, and with --rate R (explicit particle-steps per\n"
    "second of one job, from `grainpress bench` on this machine) the hours to\n"
    "the expected stop; an implicit_damping job's at --implicit-rate RI (its\n"
    "particle-steps per second, from `grainpress bench --integrator\n"
    "implicit_damping`), or without it each of its steps counted as 2.4\n"
    "explicit ones.\n"
    "Writes nothing; no database.\n"
    "With --db (and no jobs), the done jobs of that database set against the\n"
    "same model: the expected steps and the steps each took, its worker hours\n"
    "(the claims' time, from the queue's events) and the particle-steps per\n"
    "second of worker time it ran at; with --rate, the hours the model predicts\n"
    "and measured / predicted.  Opens the database read-only.\n"
    "  --db PATH  a results database (read, never written)\n"
    "  --rate R            explicit particle-steps per second per job, > 0\n"
    "  --implicit-rate RI  implicit_damping particle-steps per second per job,\n"
    "                      > 0 (needs --rate)\n";

/* What an implicit_damping step costs in explicit steps when no
 * --implicit-rate is given: the bench bed's explicit over implicit rate,
 * two one-thread workers side by side (docs/performance.md "The model
 * against the jobs that ran"). */
#define COST_IMPLICIT_STEP 2.4

/* The rates a cost is counted at: explicit particle-steps per second, and
 * implicit_damping ones (NaN: COST_IMPLICIT_STEP explicit steps each). */
typedef struct cost_rates {
  double rate, implicit_rate;
} cost_rates;

/* The model of one resolved job: its grains, the steps to s_max, and the
 * steps to its expected stop, and whether they are implicit_damping ones. */
typedef struct cost_model {
  size_t n;
  int64_t full, stop;
  int implicit;
} cost_model;

/* " at R particle-steps/s (implicit_damping RI)" of the totals. */
static void cost_rates_print(const cost_rates *r) {
  printf(" at %.3g particle-steps/s", r->rate);
  if (isfinite(r->implicit_rate)) printf(" (implicit_damping %.3g)", r->implicit_rate);
}

/* Hours of ps particle-steps of the job c at the rates r (r->rate finite). */
static double cost_hours(const cost_model *c, const cost_rates *r, double ps) {
  if (c->implicit && isfinite(r->implicit_rate)) return ps / r->implicit_rate / 3600.0;
  return ps * (c->implicit ? COST_IMPLICIT_STEP : 1.0) / r->rate / 3600.0;
}

static gp_rc cost_of(const gp_params *p, cost_model *c, gp_error *e) {
  gp_run *r = NULL;
  gp_rc rc = gp_run_create(p, 1, &r, e);
  if (rc != GP_OK) return rc;
  gp_particles pa;
  gp_sim_particles(gp_run_sim(r), &pa);
  c->n = pa.n;
  c->full = gp_run_last_step(r);
  c->stop = gp_run_step_at(r, gp_params_stop_travel(p));
  if (c->stop > c->full) c->stop = c->full;
  c->implicit = gp_params_implicit(p);
  gp_run_destroy(r);
  return GP_OK;
}

/* cost --db: the done jobs of db against the model (COST_HELP).  An exit code. */
static int cost_db(const char *db, const cost_rates *r) {
  gp_queue *q = NULL;
  gp_job_time *t = NULL;
  size_t n = 0;
  gp_error e = {0};
  int code = gp_db_missing(db);
  if (code != GP_EXIT_OK) return code;
  if (gp_queue_open(db, 1, &q, &e) != GP_OK || gp_queue_job_times(q, &t, &n, &e) != GP_OK) {
    code = gp_report(&e);
    goto end;
  }
  printf("%5s %-14s %-16s %8s %10s %10s %10s %6s %8s %10s", "job", "sweep", "integrator", "N",
         "steps", "stop", "taken", "taken%", "hours", "p-steps/s");
  const int hours = isfinite(r->rate);
  if (hours) printf(" %8s %9s", "model_h", "meas/mod");
  printf("\n");
  double tot_model = 0, tot_taken = 0, tot_sec = 0;
  for (size_t i = 0; i < n; i++) {
    gp_job job;
    int found = 0;
    cost_model c;
    if (gp_queue_get(q, t[i].id, &job, &found, &e) != GP_OK || !found ||
        cost_of(&job.p, &c, &e) != GP_OK) {
      fprintf(stderr, "grainpress cost: job %lld: %s\n", (long long)t[i].id,
              found ? e.msg : "not in the database");
      code = found ? gp_exit_code(e.rc) : GP_EXIT_FAIL;
      goto end;
    }
    const double ps_taken = (double)t[i].steps * (double)c.n;
    const double model_h = hours ? cost_hours(&c, r, (double)c.stop * (double)c.n) : 0.0;
    tot_model += model_h;
    tot_taken += ps_taken;
    tot_sec += t[i].seconds;
    printf("%5lld %-14.14s %-16s %8zu %10lld %10lld %10lld %6.1f %8.3g %10.3g",
           (long long)t[i].id, job.p.sweep[0] ? job.p.sweep : "-", job.p.integrator, c.n,
           (long long)c.full, (long long)c.stop, (long long)t[i].steps,
           c.stop > 0 ? 100.0 * (double)t[i].steps / (double)c.stop : 0.0, t[i].seconds / 3600.0,
           t[i].seconds > 0 ? ps_taken / t[i].seconds : 0.0);
    if (hours)
      printf(" %8.3g %9.3g", model_h, model_h > 0 ? t[i].seconds / 3600.0 / model_h : 0.0);
    printf("\n");
  }
  printf("total %zu done job(s): %.3g particle-steps taken, %.3g worker hours, "
         "%.3g particle-steps/s",
         n, tot_taken, tot_sec / 3600.0, tot_sec > 0 ? tot_taken / tot_sec : 0.0);
  if (hours) {
    printf("; the model: %.3g hours", tot_model);
    cost_rates_print(r);
    printf(", measured / model %.3g", tot_model > 0 ? tot_sec / 3600.0 / tot_model : 0.0);
  }
  printf("\n");
end:
  gp_free(t);
  gp_queue_close(q);
  return code;
}

int gp_cmd_cost(int argc, char **argv) {
  cmd_args a;
  batch b;
  gp_error e;
  memset(&b, 0, sizeof b);
  int code = GP_EXIT_OK;
  if (cmd_args_get("cost", COST_HELP, ARG_JOBS_IN | ARG_RATE, argc, argv, NULL, 1, &a, &code))
    goto end;
  const cost_rates r = {a.rate, a.implicit_rate};
  if (isfinite(r.implicit_rate) && !isfinite(r.rate)) {
    code = gp_usage_error("cost", "%s", "--implicit-rate needs --rate (the explicit jobs' rate)");
    goto end;
  }
  if (a.db && (a.nfiles || a.nsets)) {
    code = gp_usage_error("cost", "%s", "give job files or --set, or --db, not both");
    goto end;
  }
  if (a.db) {
    code = cost_db(a.db, &r);
    goto end;
  }
  if (!a.nfiles && !a.nsets) {
    code = gp_usage_error("cost", "%s", "give job files or --set NAME=VALUE, or --db PATH");
    goto end;
  }
  if (batch_parse(&b, &a, &e) != GP_OK) {
    fprintf(stderr, "grainpress cost: %s\n", e.msg);
    code = e.rc == GP_ERR_IO ? GP_EXIT_USAGE : gp_exit_code(e.rc);
    goto end;
  }
  printf("%6s %6s %5s %6s %8s %10s %8s %10s %10s %10s", "D", "W", "phi0", "I", "N", "steps",
         "X", "p-steps", "stop", "p-stop");
  const int hours = isfinite(r.rate);
  if (hours) printf(" %8s", "hours");
  printf("  job\n");
  double total = 0.0, total_stop = 0.0, total_hours = 0.0;
  for (size_t i = 0; i < b.l.n; i++) {
    const gp_params *p = &b.l.v[i].p;
    cost_model c;
    if (cost_of(p, &c, &e) != GP_OK) {
      fprintf(stderr, "grainpress cost: %s: %s\n", b.l.v[i].origin, e.msg);
      code = gp_exit_code(e.rc);
      goto end;
    }
    const double ps = (double)c.full * (double)c.n, pstop = (double)c.stop * (double)c.n;
    total += ps;
    total_stop += pstop;
    const double h = hours ? cost_hours(&c, &r, pstop) : 0.0;
    total_hours += h;
    printf("%6g %6.4g %5g %6g %8zu %10lld %8g %10.3g %10lld %10.3g", p->D, p->W, p->phi0, p->I,
           c.n, (long long)c.full, p->X, ps, (long long)c.stop, pstop);
    if (hours) printf(" %8.3g", h);
    printf("  %s\n", b.l.v[i].origin);
  }
  printf("total %zu job(s): %.3g particle-steps to s_max, %.3g to the expected stop", b.l.n,
         total, total_stop);
  if (hours) {
    printf(", %.3g hours", total_hours);
    cost_rates_print(&r);
  }
  printf("\n");
end:
  batch_free(&b);
  cmd_args_free(&a);
  return code;
}

/* ---- work and run ------------------------------------------------------ */

static const char WORK_HELP[] =
    "usage: grainpress work [--db PATH] [--jobs N] [--threads T] [--max-jobs K]\n"
    "                       [--until-empty] [--lease SECONDS] [--checkpoint-every SECONDS]\n"
    "Claim queued jobs (the highest priority first, then the oldest) and run them,\n"
    "one after the other.\n"
    "  --jobs N              run N workers as separate processes (default 1)\n"
    "  --threads T           force-loop threads per job (default 1)\n"
    "  --max-jobs K          each worker stops after K jobs\n"
    "  --until-empty         return when nothing is queued and no lease has expired\n"
    "                        (otherwise poll for new jobs until SIGINT/SIGTERM)\n"
    "  --lease SECONDS       lease length (default 60), renewed with the progress and\n"
    "                        new samples every third of it or 5 s, whichever is less; a\n"
    "                        job whose lease expired is taken over by another worker\n"
    "  --checkpoint-every S  wall seconds between checkpoints (default 300; 0: as often\n"
    "                        as possible)\n"
    "A job cancelled while it runs is dropped at the worker's next heartbeat (its\n"
    "last checkpoint is kept for retry) and the worker goes on with the next job.\n"
    "SIGINT/SIGTERM/SIGUSR1: checkpoint, give the job back to the queue, exit 0.\n"
    "Exit status: 0, or 1 when a job failed, 3 on a database error.\n";

static const char RUN_HELP[] =
    "usage: grainpress run [--db PATH] [--threads T] [--checkpoint-every S] [--lease S]\n"
    "                      (--set NAME=VALUE ... | FILE)\n"
    "Enqueue one job (or find it when its parameters are already queued) and work it\n"
    "in the foreground; prints its summary.  Exit status 1 when the job failed or\n"
    "was cancelled meanwhile.\n";

/* Fork n workers, forward SIGINT/SIGTERM to them, wait.  In a child,
 * *child is set and the child's exit code returned. */
static int work_fork(const char *db, const gp_worker_opts *o, int n, int *child) {
  pid_t *pids = gp_calloc((size_t)n, sizeof *pids, "worker pids");
  int code = GP_EXIT_OK, forwarded = 0;
  *child = 0;
  fflush(NULL);
  for (int k = 0; k < n; k++) {
    pid_t pid = fork();
    if (pid < 0) {
      fprintf(stderr, "grainpress work: fork: %s\n", strerror(errno));
      code = GP_EXIT_FAIL;
      n = k;
      break;
    }
    if (pid == 0) {
      gp_free(pids);
      int ran, failed;
      gp_error e;
      *child = 1;
      if (gp_worker_run(db, o, &ran, &failed, &e) != GP_OK) return gp_report(&e);
      return failed ? GP_EXIT_FAIL : GP_EXIT_OK;
    }
    pids[k] = pid;
  }
  for (int left = n; left > 0;) {
    int status;
    pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        if (gp_worker_stop && !forwarded) {
          for (int k = 0; k < n; k++)
            if (pids[k] > 0) kill(pids[k], SIGTERM);
          forwarded = 1;
        }
        continue;
      }
      break;
    }
    for (int k = 0; k < n; k++)
      if (pids[k] == pid) pids[k] = 0;
    left--;
    int c = WIFEXITED(status) ? WEXITSTATUS(status) : GP_EXIT_FAIL;
    if (c > code) code = c;
  }
  gp_free(pids);
  return code;
}

int gp_cmd_work(int argc, char **argv) {
  cmd_args a;
  int code;
  if (cmd_args_get("work", WORK_HELP, ARG_WORKER | ARG_NJOBS | ARG_WORK, argc, argv, DEFAULT_DB,
                   1, &a, &code))
    goto end;
  a.o.progress = a.njobs == 1 && isatty(STDERR_FILENO);
  gp_worker_signals_install();
  if (a.njobs > 1) {
    int child;
    code = work_fork(a.db, &a.o, (int)a.njobs, &child);
    goto end;
  }
  int ran, failed;
  gp_error e;
  if (gp_worker_run(a.db, &a.o, &ran, &failed, &e) != GP_OK) code = gp_report(&e);
  else code = failed ? GP_EXIT_FAIL : GP_EXIT_OK;
end:
  cmd_args_free(&a);
  return code;
}

/* The state of job id now (read-only), "?" when it cannot be read. */
static void job_state_now(const char *db, int64_t id, char *buf, size_t n) {
  gp_queue *q = NULL;
  gp_error e;
  gp_job job;
  int found = 0;
  snprintf(buf, n, "?");
  if (gp_queue_open(db, 1, &q, &e) == GP_OK && gp_queue_get(q, id, &job, &found, &e) == GP_OK &&
      found)
    snprintf(buf, n, "%s", job.state);
  gp_queue_close(q);
}

int gp_cmd_run(int argc, char **argv) {
  cmd_args a;
  batch b;
  gp_error e;
  memset(&b, 0, sizeof b);
  int code;
  if (cmd_args_get("run", RUN_HELP, ARG_JOBS_IN | ARG_WORKER, argc, argv, DEFAULT_DB, 1,
                   &a, &code))
    goto end;
  if (batch_parse(&b, &a, &e) != GP_OK) {
    fprintf(stderr, "grainpress run: %s\n", e.msg);
    code = GP_EXIT_USAGE;
    goto end;
  }
  if (b.l.n != 1) {
    fprintf(stderr, "grainpress run: these parameters make %zu jobs; run takes one "
            "(use enqueue + work for sweeps)\n", b.l.n);
    code = GP_EXIT_USAGE;
    goto end;
  }
  if ((code = batch_open_enqueue("run", &b, &a))) goto end;
  int64_t id = b.ids[0];
  if (!b.added[0] && !strcmp(b.states[0], "done")) {
    fprintf(stderr, "job %lld has these parameters and is done already\n", (long long)id);
    code = gp_show_job(a.db, id, 0);
    goto end;
  }
  fprintf(stderr, "job %lld (%s)\n", (long long)id, b.added[0] ? "new" : b.states[0]);
  a.o.only_id = id;
  a.o.max_jobs = 1;
  a.o.progress = isatty(STDERR_FILENO);
  gp_worker_signals_install();
  int ran, failed;
  if (gp_worker_run(a.db, &a.o, &ran, &failed, &e) != GP_OK) { code = gp_report(&e); goto end; }
  if (gp_worker_stop) goto end;
  if (failed) { code = GP_EXIT_FAIL; goto end; }
  if (!ran) {
    char now[16];
    job_state_now(a.db, id, now, sizeof now);
    fprintf(stderr, "grainpress run: job %lld did not finish here: it is %s now (see "
            "grainpress show %lld)\n", (long long)id, now, (long long)id);
    code = GP_EXIT_FAIL;
    goto end;
  }
  code = gp_show_job(a.db, id, 0);
end:
  batch_free(&b);
  cmd_args_free(&a);
  return code;
}

/* ---- demo -------------------------------------------------------------- */

#ifndef GP_SOURCE_DIR
#define GP_SOURCE_DIR "."
#endif
#define DEMO_DB "grainpress-demo.db"
#define DEMO_FILE GP_SOURCE_DIR "/jobs/demo.ini"

static const char DEMO_HELP[] =
    "usage: grainpress demo [--db PATH] [--jobs N] [--threads T] [FILE]\n"
    "The whole path in one command: enqueue the jobs of FILE (default the source\n"
    "tree's jobs/demo.ini: three gap spacings, a few minutes on 2 cores), run N\n"
    "worker processes (default 2) until the queue is empty, then print the summary\n"
    "table of those jobs from SQL (and the query that made it), and draw the\n"
    "paper's figures of the sweep (grainpress report --with-jobs) into <db name\n"
    "less .db>-report/ (./grainpress-demo-report/index.html).  The database\n"
    "defaults to ./" DEMO_DB ", its run directories to ./grainpress-demo.runs/;\n"
    "running the demo again resumes or reuses what is there.  SIGINT/SIGTERM: the\n"
    "workers checkpoint and stop; run the demo again to go on.\n"
    "Exit status: 0, 1 when a job failed, 2 bad input, 3 database error.\n";

/* The report of the demo's sweep (report/) into <db less .db>-report/,
 * with a job report per job; prints where it is.  Returns its exit code. */
static int demo_report(const char *db, const batch *b) {
  const char *sweep = b->l.n ? b->l.v[0].p.sweep : "";
  if (!sweep[0]) {
    fprintf(stderr, "grainpress demo: the jobs have no sweep label: no report (grainpress "
            "report --job ID --out DIR draws one job)\n");
    return GP_EXIT_OK;
  }
  char out[4096];
  size_t n = strlen(db);
  if (n > 3 && !strcmp(db + n - 3, ".db")) n -= 3;
  snprintf(out, sizeof out, "%.*s-report", (int)(n < 4000 ? n : 4000), db);
  fprintf(stderr, "\ngrainpress demo: drawing the paper's figures: grainpress report --db %s "
          "--sweep %s --with-jobs --out %s\n", db, sweep, out);
  fflush(stdout);
  gp_report_out res;
  gp_error e;
  gp_report_sweep(db, sweep, out, 1, &res, &e);
  int code = gp_report_tell(&res); /* its errors are events of res */
  gp_report_out_free(&res);
  if (code == GP_EXIT_OK || code == GP_EXIT_FAIL)
    fprintf(stderr, "grainpress demo: report in %s/index.html (open it in a browser)\n", out);
  return code;
}

int gp_cmd_demo(int argc, char **argv) {
  cmd_args a;
  batch b;
  gp_error e;
  char *sql = NULL;
  memset(&b, 0, sizeof b);
  int code;
  if (cmd_args_get("demo", DEMO_HELP, ARG_ONE_FILE | ARG_WORKER | ARG_NJOBS, argc, argv, DEMO_DB, 2,
                   &a, &code))
    goto end;
  if (!a.nfiles) a.files[a.nfiles++] = DEMO_FILE;
  if (batch_parse(&b, &a, &e) != GP_OK) {
    fprintf(stderr, "grainpress demo: %s\nnothing was enqueued\n", e.msg);
    code = GP_EXIT_USAGE;
    goto end;
  }
  if ((code = batch_open_enqueue("demo", &b, &a))) goto end;
  fprintf(stderr, "grainpress demo: %zu job(s) from %s in %s:", b.l.n, a.files[0], a.db);
  for (size_t i = 0; i < b.l.n; i++)
    fprintf(stderr, " %lld (%s)", (long long)b.ids[i], b.added[i] ? "new" : b.states[i]);
  fprintf(stderr, "\ngrainpress demo: %lld worker(s) until the queue is empty "
          "(progress: grainpress status --db %s)\n", a.njobs, a.db);
  a.o.until_empty = 1;
  a.o.progress = 0;
  gp_worker_signals_install();
  int child = 0;
  int wc = work_fork(a.db, &a.o, (int)a.njobs, &child);
  if (child) {
    code = wc;
    goto end;
  }
  if (gp_worker_stop) {
    fprintf(stderr, "grainpress demo: stopped by a signal; the jobs are checkpointed, run "
            "the demo again to go on\n");
    code = GP_EXIT_OK;
    goto end;
  }
  /* The summary of these jobs, by SQL, as a user would ask for it. */
  size_t cap = 600 + 24 * b.l.n, len;
  sql = gp_malloc(cap, "demo query");
  len = (size_t)snprintf(sql, cap,
                         "SELECT job_id, D, W, phi0, I, nu_m, phi0_measured, theta_deg, "
                         "Ls_slope, Ls_predicted, Ky, Kz, Kz_fit, Kz_fit_err, sigmaT, "
                         "sigmaT_pred, alpha, Z, max_overlap, n_samples "
                         "FROM summary WHERE job_id IN (");
  for (size_t i = 0; i < b.l.n; i++)
    len += (size_t)snprintf(sql + len, cap - len, "%s%lld", i ? ", " : "", (long long)b.ids[i]);
  snprintf(sql + len, cap - len, ") ORDER BY D, job_id");
  printf("\n$ grainpress query --db %s \"%s\"\n\n", a.db, sql);
  fflush(stdout);
  if (gp_run_query(a.db, sql, 0, &e) != GP_OK) { code = gp_report(&e); goto end; }
  code = demo_report(a.db, &b);
  if (wc != GP_EXIT_OK) {
    fprintf(stderr, "grainpress demo: a job failed (grainpress status --db %s)\n", a.db);
    code = wc;
  }
end:
  gp_free(sql);
  batch_free(&b);
  cmd_args_free(&a);
  return code;
}
