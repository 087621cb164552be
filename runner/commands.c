/* commands.c: the grainpress subcommands: argument parsing, output
 * formatting, exit codes.  The work itself is in jobfile.c (job files),
 * queue.c and store.c (the database) and worker.c (running jobs). */
#define _XOPEN_SOURCE 700
#include "commands.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "grainpress/alloc.h"
#include "grainpress/run.h"
#include "grainpress/sim.h"
#include "jobfile.h"
#include "queue.h"
#include "store.h"
#include "worker.h"

#define DEFAULT_DB "grainpress.db"

int gp_exit_code(gp_rc rc) {
  switch ((int)rc) {
  case GP_OK: return GP_EXIT_OK;
  case GP_ERR_INVALID: return GP_EXIT_USAGE;
  case GP_ERR_IO: return GP_EXIT_IO;
  case GP_ERR_CORRUPT: return GP_EXIT_DB;
  default: return (int)rc == (int)GP_ERR_DB ? GP_EXIT_DB : GP_EXIT_FAIL;
  }
}

static int report(const gp_error *e) {
  fprintf(stderr, "grainpress: %s\n", e->msg);
  return gp_exit_code(e->rc);
}

static int usage_error(const char *cmd, const char *fmt, const char *arg) {
  fprintf(stderr, "grainpress %s: ", cmd);
  fprintf(stderr, fmt, arg);
  fprintf(stderr, "\n(see grainpress %s --help)\n", cmd);
  return GP_EXIT_USAGE;
}

/* "--name VALUE" or "--name=VALUE" at argv[*i]; advances *i. 1 when matched. */
static int opt_value(int argc, char **argv, int *i, const char *name, const char **val,
                     int *missing) {
  size_t n = strlen(name);
  if (strncmp(argv[*i], name, n) != 0) return 0;
  if (argv[*i][n] == '=') {
    *val = argv[*i] + n + 1;
    return 1;
  }
  if (argv[*i][n] != 0) return 0;
  if (*i + 1 >= argc) {
    *missing = 1;
    return 1;
  }
  *val = argv[++*i];
  return 1;
}

static int parse_double(const char *s, double *out) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || end == s || *end || !isfinite(v)) return -1;
  *out = v;
  return 0;
}

static int parse_int(const char *s, long long *out) {
  char *end;
  errno = 0;
  long long v = strtoll(s, &end, 10);
  if (errno || end == s || *end) return -1;
  *out = v;
  return 0;
}

static int is_help(const char *a) { return !strcmp(a, "--help") || !strcmp(a, "-h"); }

/* ---- arguments of enqueue, work, run and demo --------------------------- */

/* The options a command takes (cmd_args_parse). */
enum {
  ARG_JOBS_IN = 1,   /* --set NAME=VALUE and job FILEs */
  ARG_ONE_FILE = 2,  /* at most one job FILE (demo) */
  ARG_WORKER = 4,    /* --threads, --lease, --checkpoint-every */
  ARG_NJOBS = 8,     /* --jobs N */
  ARG_WORK = 16,     /* --max-jobs, --until-empty */
  ARG_PRIORITY = 32  /* --priority N */
};

typedef struct cmd_args {
  const char *db;
  const char **sets; /* argv strings, not owned */
  const char **files; /* argv strings, not owned */
  int nsets, nfiles;
  gp_worker_opts o;
  long long njobs;
  int priority, has_priority;
} cmd_args;

static void cmd_args_init(cmd_args *a, int argc, const char *db, long long njobs) {
  memset(a, 0, sizeof *a);
  a->db = db;
  a->sets = gp_calloc((size_t)argc + 1, sizeof *a->sets, "sets");
  a->files = gp_calloc((size_t)argc + 1, sizeof *a->files, "files");
  gp_worker_opts_default(&a->o);
  a->njobs = njobs;
}

static void cmd_args_free(cmd_args *a) {
  gp_free(a->sets);
  gp_free(a->files);
}

#define PRIORITY_RANGE "[-1000000, 1000000]" /* GP_PRIORITY_MIN, GP_PRIORITY_MAX */

/* Parse argv[1..] of cmd, accepting the options in `what`.  0: parsed;
 * -1: --help printed; > 0: the exit code of a usage error (printed). */
static int cmd_args_parse(const char *cmd, const char *help, unsigned what, int argc,
                          char **argv, cmd_args *a) {
  for (int i = 1; i < argc; i++) {
    const char *v = NULL, *arg = argv[i];
    int missing = 0;
    double d;
    long long k;
    if (is_help(arg)) {
      fputs(help, stdout);
      return -1;
    }
    if (opt_value(argc, argv, &i, "--db", &v, &missing)) {
      if (missing) return usage_error(cmd, "%s needs a value", "--db");
      a->db = v;
    } else if ((what & ARG_JOBS_IN) && opt_value(argc, argv, &i, "--set", &v, &missing)) {
      if (missing) return usage_error(cmd, "%s needs NAME=VALUE", "--set");
      a->sets[a->nsets++] = v;
    } else if ((what & ARG_PRIORITY) && opt_value(argc, argv, &i, "--priority", &v, &missing)) {
      if (missing || parse_int(v, &k) || k < GP_PRIORITY_MIN || k > GP_PRIORITY_MAX)
        return usage_error(cmd, "--priority %s: must be an integer in " PRIORITY_RANGE,
                           v ? v : "");
      a->priority = (int)k;
      a->has_priority = 1;
    } else if ((what & ARG_WORKER) && opt_value(argc, argv, &i, "--threads", &v, &missing)) {
      if (missing || parse_double(v, &d) || d < 1 || d > 1024 || d != floor(d))
        return usage_error(cmd, "--threads %s: must be an integer in 1..1024", v ? v : "");
      a->o.threads = (int)d;
    } else if ((what & ARG_WORKER) && opt_value(argc, argv, &i, "--lease", &v, &missing)) {
      if (missing || parse_double(v, &d) || d < 0.5 || d > 86400)
        return usage_error(cmd, "--lease %s: must be seconds in 0.5..86400", v ? v : "");
      a->o.lease_s = d;
    } else if ((what & ARG_WORKER) &&
               opt_value(argc, argv, &i, "--checkpoint-every", &v, &missing)) {
      if (missing || parse_double(v, &d) || d < 0)
        return usage_error(cmd, "--checkpoint-every %s: must be seconds >= 0", v ? v : "");
      a->o.checkpoint_every = d;
    } else if ((what & ARG_NJOBS) && opt_value(argc, argv, &i, "--jobs", &v, &missing)) {
      if (missing || parse_int(v, &a->njobs) || a->njobs < 1 || a->njobs > 1024)
        return usage_error(cmd, "--jobs %s: must be an integer in 1..1024", v ? v : "");
    } else if ((what & ARG_WORK) && opt_value(argc, argv, &i, "--max-jobs", &v, &missing)) {
      if (missing || parse_int(v, &k) || k < 1 || k > 1000000000)
        return usage_error(cmd, "--max-jobs %s: must be an integer >= 1", v ? v : "");
      a->o.max_jobs = (int)k;
    } else if ((what & ARG_WORK) && !strcmp(arg, "--until-empty")) {
      a->o.until_empty = 1;
    } else if (arg[0] == '-' && arg[1]) {
      return usage_error(cmd, "unknown option %s", arg);
    } else if ((what & ARG_JOBS_IN) || ((what & ARG_ONE_FILE) && a->nfiles == 0)) {
      a->files[a->nfiles++] = argv[i];
    } else {
      return usage_error(cmd, (what & ARG_ONE_FILE) ? "one job file only (extra: %s)"
                                                    : "unexpected argument %s", arg);
    }
  }
  return 0;
}

/* cmd_args_init and cmd_args_parse; 1 when the command ends here with
 * *code (0 after --help, else a usage error's). */
static int cmd_args_get(const char *cmd, const char *help, unsigned what, int argc, char **argv,
                        const char *db, long long njobs, cmd_args *a, int *code) {
  cmd_args_init(a, argc, db, njobs);
  int r = cmd_args_parse(cmd, help, what, argc, argv, a);
  *code = r < 0 ? GP_EXIT_OK : r;
  return r != 0;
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
  gp_rc rc = gp_queue_exec(q, "BEGIN IMMEDIATE", err);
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
  return gp_queue_exec(q, "COMMIT", err);
fail:
  sqlite3_exec(gp_queue_db(q), "ROLLBACK", NULL, NULL, NULL);
  return rc;
}

/* Open db and enqueue b (parsed); on failure prints "grainpress CMD: ..."
 * and returns the exit code, else 0. */
static int batch_open_enqueue(const char *cmd, batch *b, const cmd_args *a) {
  gp_queue *q = NULL;
  gp_error e;
  int code = 0;
  if (gp_queue_open(a->db, 0, &q, &e) != GP_OK) {
    code = report(&e);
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
    code = usage_error("enqueue", "%s", "give job files or --set NAME=VALUE");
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
    "usage: grainpress cost [--rate R] FILE... | --set NAME=VALUE [--set ...]\n"
    "The cost of each job of job files or --set parameters, before running them:\n"
    "grains N (the job's own fill), steps to s_max at its dt, particle-steps, and\n"
    "with --rate R (particle-steps per second of one job, from `grainpress bench`\n"
    "on this machine) the hours it takes.  A job with L_stop may stop earlier:\n"
    "the figures are for the full travel.  Writes nothing; no database.\n"
    "  --rate R   particle-steps per second per job, > 0\n";

int gp_cmd_cost(int argc, char **argv) {
  double rate = NAN;
  int code = GP_EXIT_OK;
  /* --rate is this command's own; the rest is the job input of enqueue */
  char **rest = gp_calloc((size_t)argc + 1, sizeof *rest, "cost args");
  int nrest = 0;
  for (int i = 0; i < argc; i++) {
    const char *v = NULL;
    int missing = 0;
    if (i > 0 && opt_value(argc, argv, &i, "--rate", &v, &missing)) {
      if (missing || parse_double(v, &rate) || !(rate > 0) || !isfinite(rate)) {
        gp_free(rest);
        return usage_error("cost", "--rate %s: must be particle-steps per second > 0",
                           v ? v : "");
      }
    } else {
      rest[nrest++] = argv[i];
    }
  }
  cmd_args a;
  batch b;
  gp_error e;
  memset(&b, 0, sizeof b);
  if (cmd_args_get("cost", COST_HELP, ARG_JOBS_IN, nrest, rest, DEFAULT_DB, 1, &a, &code))
    goto end;
  if (!a.nfiles && !a.nsets) {
    code = usage_error("cost", "%s", "give job files or --set NAME=VALUE");
    goto end;
  }
  if (batch_parse(&b, &a, &e) != GP_OK) {
    fprintf(stderr, "grainpress cost: %s\n", e.msg);
    code = e.rc == GP_ERR_IO ? GP_EXIT_USAGE : gp_exit_code(e.rc);
    goto end;
  }
  printf("%6s %6s %5s %6s %8s %10s %8s %10s", "D", "W", "phi0", "I", "N", "steps", "X",
         "p-steps");
  if (isfinite(rate)) printf(" %8s", "hours");
  printf("  job\n");
  double total = 0.0;
  for (size_t i = 0; i < b.l.n; i++) {
    const gp_params *p = &b.l.v[i].p;
    gp_run *r = NULL;
    if (gp_run_create(p, 1, &r, &e) != GP_OK) {
      fprintf(stderr, "grainpress cost: %s: %s\n", b.l.v[i].origin, e.msg);
      code = gp_exit_code(e.rc);
      goto end;
    }
    gp_particles pa;
    gp_sim_particles(gp_run_sim(r), &pa);
    int64_t steps = gp_run_last_step(r);
    double ps = (double)steps * (double)pa.n;
    gp_run_destroy(r);
    total += ps;
    printf("%6g %6.4g %5g %6g %8zu %10lld %8g %10.3g", p->D, p->W, p->phi0, p->I, pa.n,
           (long long)steps, p->X, ps);
    if (isfinite(rate)) printf(" %8.3g", ps / rate / 3600.0);
    printf("  %s\n", b.l.v[i].origin);
  }
  printf("total %zu job(s): %.3g particle-steps", b.l.n, total);
  if (isfinite(rate)) printf(", %.3g hours at %.3g particle-steps/s", total / rate / 3600.0, rate);
  printf("\n");
end:
  batch_free(&b);
  cmd_args_free(&a);
  gp_free(rest);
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
    "SIGINT/SIGTERM: checkpoint, give the job back to the queue, exit 0.\n"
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
      if (gp_worker_run(db, o, &ran, &failed, &e) != GP_OK) return report(&e);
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
  if (gp_worker_run(a.db, &a.o, &ran, &failed, &e) != GP_OK) code = report(&e);
  else code = failed ? GP_EXIT_FAIL : GP_EXIT_OK;
end:
  cmd_args_free(&a);
  return code;
}

static int print_summary_of(const char *db, int64_t id);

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
    code = print_summary_of(a.db, id);
    goto end;
  }
  fprintf(stderr, "job %lld (%s)\n", (long long)id, b.added[0] ? "new" : b.states[0]);
  a.o.only_id = id;
  a.o.max_jobs = 1;
  a.o.progress = isatty(STDERR_FILENO);
  gp_worker_signals_install();
  int ran, failed;
  if (gp_worker_run(a.db, &a.o, &ran, &failed, &e) != GP_OK) { code = report(&e); goto end; }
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
  code = print_summary_of(a.db, id);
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
    "table of those jobs from SQL (and the query that made it).  The database\n"
    "defaults to ./" DEMO_DB ", its run directories to ./grainpress-demo.runs/;\n"
    "running the demo again resumes or reuses what is there.  SIGINT/SIGTERM: the\n"
    "workers checkpoint and stop; run the demo again to go on.\n"
    "Exit status: 0, 1 when a job failed, 2 bad input, 3 database error.\n";

static gp_rc run_query(const char *db, const char *sql, int csv, gp_error *err);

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
  if (run_query(a.db, sql, 0, &e) != GP_OK) { code = report(&e); goto end; }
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

/* ---- query and table output -------------------------------------------- */

/* A cell as text: shortest %.Ng that reads back exactly (csv) or %.6g. */
static void cell_text(sqlite3_stmt *st, int c, int csv, char *buf, size_t n) {
  switch (sqlite3_column_type(st, c)) {
  case SQLITE_NULL: snprintf(buf, n, "%s", csv ? "" : "-"); break;
  case SQLITE_INTEGER: snprintf(buf, n, "%lld", (long long)sqlite3_column_int64(st, c)); break;
  case SQLITE_FLOAT: {
    double v = sqlite3_column_double(st, c);
    if (!csv) {
      snprintf(buf, n, "%.6g", v);
      break;
    }
    for (int prec = 15; prec <= 17; prec++) {
      snprintf(buf, n, "%.*g", prec, v);
      if (strtod(buf, NULL) == v) break;
    }
    break;
  }
  default: snprintf(buf, n, "%s", (const char *)sqlite3_column_text(st, c)); break;
  }
}

static void csv_field(FILE *f, const char *s) {
  if (!strpbrk(s, ",\"\n\r")) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"') fputc('"', f);
    fputc(*s, f);
  }
  fputc('"', f);
}

/* Run one prepared statement and print its rows (CSV with header or an
 * aligned table).  Returns GP_OK or a database error. */
static gp_rc print_rows(sqlite3 *db, sqlite3_stmt *st, int csv, FILE *f, gp_error *err) {
  int nc = sqlite3_column_count(st);
  size_t nrows = 0, cap = 0;
  char **cells = NULL;
  size_t *width = gp_calloc((size_t)nc + 1, sizeof *width, "column widths");
  gp_rc rc = GP_OK;
  if (csv) {
    for (int c = 0; c < nc; c++) {
      if (c) fputc(',', f);
      csv_field(f, sqlite3_column_name(st, c));
    }
    fputc('\n', f);
  }
  for (int c = 0; c < nc; c++) width[c] = strlen(sqlite3_column_name(st, c));
  int r;
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    char buf[4096];
    for (int c = 0; c < nc; c++) {
      cell_text(st, c, csv, buf, sizeof buf);
      if (csv) {
        if (c) fputc(',', f);
        csv_field(f, buf);
        continue;
      }
      if (nrows * (size_t)nc + (size_t)c >= cap) {
        cap = cap ? 2 * cap : 256;
        cells = gp_realloc(cells, cap * sizeof *cells, "table cells");
      }
      cells[nrows * (size_t)nc + (size_t)c] = gp_strdup(buf, "table cell");
      if (strlen(buf) > width[c]) width[c] = strlen(buf);
    }
    if (csv) fputc('\n', f);
    else nrows++;
  }
  if (r != SQLITE_DONE) rc = gp_db_error(db, err, "query");
  if (!csv && rc == GP_OK) {
    for (int c = 0; c < nc; c++)
      fprintf(f, "%s%-*s", c ? "  " : "", (int)width[c], sqlite3_column_name(st, c));
    fputc('\n', f);
    for (int c = 0; c < nc; c++) {
      fprintf(f, "%s", c ? "  " : "");
      for (size_t k = 0; k < width[c]; k++) fputc('-', f);
    }
    fputc('\n', f);
    for (size_t i = 0; i < nrows; i++) {
      for (int c = 0; c < nc; c++) {
        const char *s = cells[i * (size_t)nc + (size_t)c];
        int numeric = s[0] && strspn(s, "0123456789.-+eE") == strlen(s);
        fprintf(f, numeric ? "%s%*s" : "%s%-*s", c ? "  " : "", (int)width[c], s);
      }
      fputc('\n', f);
    }
    fprintf(f, "(%zu row%s)\n", nrows, nrows == 1 ? "" : "s");
  }
  if (!csv)
    for (size_t i = 0; i < nrows * (size_t)nc; i++) gp_free(cells[i]);
  gp_free(cells);
  gp_free(width);
  return rc;
}

static const char QUERY_HELP[] =
    "usage: grainpress query [--db PATH] [--csv | --table] \"SQL\"\n"
    "Run one read-only SQL statement (the database is opened read-only) and print\n"
    "its rows as an aligned table (default) or as CSV with a header line (--csv).\n"
    "Views: summary, samples, profiles, fig5_gap, fig6_phi0, fig7_inertial;\n"
    "tables: jobs, sample_data, profile_data, summaries, events (docs/cli.md).\n";

/* The commands that read a database do not create one: GP_EXIT_DB, with a
 * message, when db does not exist; else 0. */
static int db_missing(const char *db) {
  struct stat sb;
  if (stat(db, &sb) == 0) return 0;
  fprintf(stderr, "grainpress: database %s: %s (enqueue jobs first)\n", db, strerror(errno));
  return GP_EXIT_DB;
}

static gp_rc run_query(const char *db, const char *sql, int csv, gp_error *err) {
  gp_queue *q = NULL;
  sqlite3_stmt *st = NULL;
  gp_rc rc = gp_queue_open(db, 1, &q, err);
  if (rc != GP_OK) goto end;
  const char *tail = NULL;
  if (sqlite3_prepare_v2(gp_queue_db(q), sql, -1, &st, &tail) != SQLITE_OK) {
    rc = gp_error_set(err, GP_ERR_INVALID, "query: %s", sqlite3_errmsg(gp_queue_db(q)));
    goto end;
  }
  if (!st) {
    rc = gp_error_set(err, GP_ERR_INVALID, "query: no SQL statement given");
    goto end;
  }
  if (tail && tail[strspn(tail, " \t\r\n;")]) {
    rc = gp_error_set(err, GP_ERR_INVALID, "query: one statement at a time (extra: %.60s)",
                      tail);
    goto end;
  }
  if (!sqlite3_stmt_readonly(st)) {
    rc = gp_error_set(err, GP_ERR_INVALID, "query: read-only statements only");
    goto end;
  }
  rc = print_rows(gp_queue_db(q), st, csv, stdout, err);
end:
  sqlite3_finalize(st);
  gp_queue_close(q);
  return rc;
}

int gp_cmd_query(int argc, char **argv) {
  const char *db = DEFAULT_DB, *sql = NULL;
  int csv = 0;
  for (int i = 1; i < argc; i++) {
    const char *v = NULL;
    int missing = 0;
    if (is_help(argv[i])) {
      fputs(QUERY_HELP, stdout);
      return GP_EXIT_OK;
    } else if (opt_value(argc, argv, &i, "--db", &v, &missing)) {
      if (missing) return usage_error("query", "%s needs a value", "--db");
      db = v;
    } else if (!strcmp(argv[i], "--csv")) {
      csv = 1;
    } else if (!strcmp(argv[i], "--table")) {
      csv = 0;
    } else if (argv[i][0] == '-' && argv[i][1] && !sql) {
      return usage_error("query", "unknown option %s", argv[i]);
    } else if (!sql) {
      sql = argv[i];
    } else {
      return usage_error("query", "one SQL argument only (extra: %s); quote the statement",
                         argv[i]);
    }
  }
  if (!sql) return usage_error("query", "%s", "give an SQL statement");
  gp_error e;
  int r = db_missing(db);
  if (r) return r;
  if (run_query(db, sql, csv, &e) != GP_OK) return report(&e);
  return GP_EXIT_OK;
}

/* ---- status and show --------------------------------------------------- */

static const char STATUS_HELP[] =
    "usage: grainpress status [--db PATH]\n"
    "Counts of jobs by state, and the running jobs with their progress, worker and\n"
    "the age of their last heartbeat.\n";

static int simple_args(const char *cmd, const char *help, int argc, char **argv,
                       const char **db, const char **pos) {
  for (int i = 1; i < argc; i++) {
    const char *v = NULL;
    int missing = 0;
    if (is_help(argv[i])) {
      fputs(help, stdout);
      return -1;
    } else if (opt_value(argc, argv, &i, "--db", &v, &missing)) {
      if (missing) return usage_error(cmd, "%s needs a value", "--db");
      *db = v;
    } else if (pos && !*pos && !(argv[i][0] == '-' && argv[i][1])) {
      *pos = argv[i];
    } else {
      return usage_error(cmd, "unexpected argument %s", argv[i]);
    }
  }
  if (pos && !*pos) return usage_error(cmd, "%s", "give a job id");
  return 0;
}

static int open_or_report(const char *db, int readonly, gp_queue **q) {
  gp_error e;
  int r = db_missing(db);
  if (r) return r;
  if (gp_queue_open(db, readonly, q, &e) != GP_OK) return report(&e);
  return 0;
}

int gp_cmd_status(int argc, char **argv) {
  const char *db = DEFAULT_DB;
  int r = simple_args("status", STATUS_HELP, argc, argv, &db, NULL);
  if (r) return r < 0 ? GP_EXIT_OK : r;
  gp_queue *q = NULL;
  if ((r = open_or_report(db, 0, &q))) return r;
  gp_error e;
  int code = GP_EXIT_OK;
  sqlite3_stmt *st = NULL;
  char sql[1024];
  printf("database %s\n", db);
  if (sqlite3_prepare_v2(gp_queue_db(q),
                         "SELECT sum(state = 'queued'), sum(state = 'running'), "
                         "sum(state = 'done'), sum(state = 'failed'), sum(state = 'cancelled'), "
                         "count(*) FROM jobs", -1, &st, NULL) != SQLITE_OK ||
      sqlite3_step(st) != SQLITE_ROW) {
    code = report((gp_db_error(gp_queue_db(q), &e, "status"), &e));
    goto end;
  }
  printf("jobs %d: queued %d  running %d  done %d  failed %d  cancelled %d\n",
         sqlite3_column_int(st, 5), sqlite3_column_int(st, 0), sqlite3_column_int(st, 1),
         sqlite3_column_int(st, 2), sqlite3_column_int(st, 3), sqlite3_column_int(st, 4));
  sqlite3_finalize(st);
  st = NULL;
  snprintf(sql, sizeof sql,
           "SELECT id AS job, sweep, worker, printf('%%.0f s', %.3f - heartbeat_at) AS heartbeat, "
           "printf('%%.0f s', lease_expires - %.3f) AS lease_left, attempts, "
           "printf('%%.2f / %%.2f', coalesce(progress_s, 0), s_max) AS \"s / s_max\", "
           "coalesce(printf('%%.2f', progress_L), '-') AS L, "
           "coalesce(printf('%%.2f', progress_L_direct), '-') AS L_direct, "
           "progress_sigma_p AS sigma_p, progress_rate AS \"particle-steps/s\" "
           "FROM jobs WHERE state = 'running' ORDER BY id", gp_now(), gp_now());
  if (sqlite3_prepare_v2(gp_queue_db(q), sql, -1, &st, NULL) != SQLITE_OK) {
    code = report((gp_db_error(gp_queue_db(q), &e, "status"), &e));
    goto end;
  }
  printf("\nrunning:\n");
  if (print_rows(gp_queue_db(q), st, 0, stdout, &e) != GP_OK) code = report(&e);
  sqlite3_finalize(st);
  st = NULL;
  if (sqlite3_prepare_v2(gp_queue_db(q),
                         "SELECT id AS job, sweep, attempts, last_error FROM jobs "
                         "WHERE state = 'failed' ORDER BY id", -1, &st, NULL) == SQLITE_OK) {
    printf("\nfailed:\n");
    if (print_rows(gp_queue_db(q), st, 0, stdout, &e) != GP_OK) code = report(&e);
  }
end:
  sqlite3_finalize(st);
  gp_queue_close(q);
  return code;
}

/* Print the rows of sql (one bound integer ?1 = id) as "name: value" lines. */
static gp_rc print_record(sqlite3 *db, const char *sql, int64_t id, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = GP_OK;
  if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK) {
    rc = gp_db_error(db, err, "show");
    goto end;
  }
  sqlite3_bind_int64(st, 1, id);
  int r;
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    for (int c = 0; c < sqlite3_column_count(st); c++) {
      char buf[4096];
      cell_text(st, c, 1, buf, sizeof buf);
      printf("  %-16s %s\n", sqlite3_column_name(st, c), buf);
    }
  }
  if (r != SQLITE_DONE) rc = gp_db_error(db, err, "show");
end:
  sqlite3_finalize(st);
  return rc;
}

static const char SHOW_HELP[] =
    "usage: grainpress show [--db PATH] ID\n"
    "Everything about job ID: parameters, state, attempts, errors and events,\n"
    "the checkpoint file, the summary.\n";

static int show_job(const char *db, int64_t id, int with_events) {
  gp_queue *q = NULL;
  int r;
  if ((r = open_or_report(db, 1, &q))) return r;
  gp_error e;
  gp_job job;
  int found = 0, code = GP_EXIT_OK;
  if (gp_queue_get(q, id, &job, &found, &e) != GP_OK) { code = report(&e); goto end; }
  if (!found) {
    fprintf(stderr, "grainpress show: job %lld: no such job in %s\n", (long long)id, db);
    code = GP_EXIT_USAGE;
    goto end;
  }
  sqlite3 *d = gp_queue_db(q);
  char dir[4096];
  gp_queue_job_dir(q, id, dir, sizeof dir);
  printf("job %lld\n", (long long)id);
  if (print_record(d, "SELECT state, priority, attempts, max_attempts, worker, "
                   "datetime(created_at, 'unixepoch', 'localtime') AS created, "
                   "datetime(started_at, 'unixepoch', 'localtime') AS started, "
                   "datetime(finished_at, 'unixepoch', 'localtime') AS finished, "
                   "datetime(heartbeat_at, 'unixepoch', 'localtime') AS heartbeat, "
                   "datetime(lease_expires, 'unixepoch', 'localtime') AS lease_expires, "
                   "last_error, hash, checkpoint, snapshots, progress_step, progress_s, "
                   "progress_L, progress_L_direct, "
                   "(SELECT count(*) FROM sample_data WHERE job_id = ?1) AS sample_rows, "
                   "(SELECT count(*) FROM profile_data WHERE job_id = ?1) AS profile_rows "
                   "FROM jobs WHERE id = ?1", id, &e) != GP_OK) {
    code = report(&e);
    goto end;
  }
  printf("  %-16s %s\n", "run_dir", dir);
  printf("parameters\n");
  size_t np;
  const gp_param_info *t = gp_params_table(&np);
  for (size_t i = 0; i < np; i++) {
    if (t[i].type == GP_PT_STRING)
      printf("  %-16s %s\n", t[i].name, (const char *)&job.p + t[i].offset);
    else
      printf("  %-16s %.17g\n", t[i].name, gp_params_get(&job.p, &t[i]));
  }
  printf("summary%s\n", strcmp(job.state, "done") ? " (none: the job is not done)" : "");
  if (print_record(d, "SELECT * FROM summaries WHERE job_id = ?1", id, &e) != GP_OK) {
    code = report(&e);
    goto end;
  }
  if (with_events) {
    sqlite3_stmt *st = NULL;
    printf("events\n");
    if (sqlite3_prepare_v2(d, "SELECT datetime(at, 'unixepoch', 'localtime') AS at, worker, "
                           "event, detail FROM events WHERE job_id = ?1 ORDER BY id", -1, &st,
                           NULL) == SQLITE_OK) {
      sqlite3_bind_int64(st, 1, id);
      if (print_rows(d, st, 0, stdout, &e) != GP_OK) code = report(&e);
    }
    sqlite3_finalize(st);
  }
end:
  gp_queue_close(q);
  return code;
}

static int print_summary_of(const char *db, int64_t id) { return show_job(db, id, 0); }

static int parse_id(const char *cmd, const char *s, int64_t *id) {
  long long v;
  if (parse_int(s, &v) || v < 1) return usage_error(cmd, "job id %s: must be an integer >= 1", s);
  *id = v;
  return 0;
}

int gp_cmd_show(int argc, char **argv) {
  const char *db = DEFAULT_DB, *pos = NULL;
  int64_t id;
  int r = simple_args("show", SHOW_HELP, argc, argv, &db, &pos);
  if (r) return r < 0 ? GP_EXIT_OK : r;
  if ((r = parse_id("show", pos, &id))) return r;
  return show_job(db, id, 1);
}

static const char CANCEL_HELP[] =
    "usage: grainpress cancel [--db PATH] ID\n"
    "Cancel a queued, running or failed job (a running job's worker drops it at its\n"
    "next heartbeat).  Done jobs cannot be cancelled.\n";
static const char RETRY_HELP[] =
    "usage: grainpress retry [--db PATH] ID\n"
    "Put a failed or cancelled job back in the queue with its attempts reset; it\n"
    "resumes from its checkpoint when it has one.\n";

static int transition(const char *cmd, const char *help, int argc, char **argv,
                      gp_rc (*fn)(gp_queue *, int64_t, gp_error *)) {
  const char *db = DEFAULT_DB, *pos = NULL;
  int64_t id;
  int r = simple_args(cmd, help, argc, argv, &db, &pos);
  if (r) return r < 0 ? GP_EXIT_OK : r;
  if ((r = parse_id(cmd, pos, &id))) return r;
  gp_queue *q = NULL;
  if ((r = open_or_report(db, 0, &q))) return r;
  gp_error e;
  int code = GP_EXIT_OK;
  if (fn(q, id, &e) != GP_OK) code = report(&e);
  else printf("job %lld %s\n", (long long)id, fn == gp_queue_cancel ? "cancelled" : "queued");
  gp_queue_close(q);
  return code;
}

int gp_cmd_cancel(int argc, char **argv) {
  return transition("cancel", CANCEL_HELP, argc, argv, gp_queue_cancel);
}

int gp_cmd_retry(int argc, char **argv) {
  return transition("retry", RETRY_HELP, argc, argv, gp_queue_retry);
}

/* ---- summarize ----------------------------------------------------------- */

static const char SUMMARIZE_HELP[] =
    "usage: grainpress summarize [--db PATH] (ID... | --all)\n"
    "Recompute the summary of each done job (or of every done job) from its stored\n"
    "samples and profiles with this build's analysis, and rewrite its summary row\n"
    "and the final fronts of its samples (one transaction per job; an event\n"
    "'summarized' names the build).  For databases made by an older grainpress: a\n"
    "summary recomputed by the build that ran the job is bitwise the same.\n"
    "Prints one line per job.  Exit status: 0 all done, 2 bad usage or a job that\n"
    "is unknown or not done (nothing written for it; the others are still done),\n"
    "3 database error.\n";

static int summarize_one(gp_queue *q, int64_t id) {
  gp_summary s;
  gp_error e;
  if (gp_store_resummarize(q, id, &s, &e) != GP_OK) return report(&e);
  printf("job %lld: %d samples, nu_m %.4g, theta %.3g deg, L_direct(s) slope %.3g, K_y %.3g, "
         "K_z %.3g, K_z fit %.3g (measured sigma_T: %.3g)%s%s\n",
         (long long)id, s.n_samples, s.nu_m, s.theta_deg, s.Ls_slope, s.Ky, s.Kz, s.Kz_fit,
         s.Kz_fit_meas, s.note[0] ? "; note: " : "", s.note);
  return GP_EXIT_OK;
}

int gp_cmd_summarize(int argc, char **argv) {
  const char *db = DEFAULT_DB;
  int all = 0, nids = 0, code = GP_EXIT_OK, r;
  int64_t *ids = gp_malloc((size_t)(argc > 0 ? argc : 1) * sizeof *ids, "summarize ids");
  for (int i = 1; i < argc; i++) {
    const char *v = NULL;
    int missing = 0;
    if (is_help(argv[i])) {
      fputs(SUMMARIZE_HELP, stdout);
      gp_free(ids);
      return GP_EXIT_OK;
    } else if (opt_value(argc, argv, &i, "--db", &v, &missing)) {
      if (missing) {
        gp_free(ids);
        return usage_error("summarize", "%s needs a value", "--db");
      }
      db = v;
    } else if (!strcmp(argv[i], "--all")) {
      all = 1;
    } else if (argv[i][0] == '-' && argv[i][1]) {
      gp_free(ids);
      return usage_error("summarize", "unexpected argument %s", argv[i]);
    } else if ((r = parse_id("summarize", argv[i], &ids[nids]))) {
      gp_free(ids);
      return r;
    } else {
      nids++;
    }
  }
  if (all == (nids > 0)) {
    gp_free(ids);
    return usage_error("summarize", "%s", "give job ids or --all (not both)");
  }
  gp_queue *q = NULL;
  if ((r = open_or_report(db, 0, &q))) {
    gp_free(ids);
    return r;
  }
  if (all) {
    sqlite3_stmt *st = NULL;
    gp_error e;
    if (sqlite3_prepare_v2(gp_queue_db(q), "SELECT id FROM jobs WHERE state = 'done' ORDER BY id",
                           -1, &st, NULL) != SQLITE_OK) {
      code = report((gp_db_error(gp_queue_db(q), &e, "summarize"), &e));
    } else {
      while (sqlite3_step(st) == SQLITE_ROW) {
        ids = gp_realloc(ids, (size_t)(nids + 1) * sizeof *ids, "summarize ids");
        ids[nids++] = sqlite3_column_int64(st, 0);
      }
    }
    sqlite3_finalize(st);
    if (code == GP_EXIT_OK && nids == 0) printf("no done jobs in %s\n", db);
  }
  for (int i = 0; i < nids && code != GP_EXIT_DB; i++) {
    int c = summarize_one(q, ids[i]);
    if (c != GP_EXIT_OK && (code == GP_EXIT_OK || c == GP_EXIT_DB)) code = c;
  }
  gp_queue_close(q);
  gp_free(ids);
  return code;
}
