/* cluster.c: `grainpress slurm` and `grainpress ingest`: arguments,
 * messages, exit codes.  The work is in slurm.c (the script, sbatch) and
 * taskfile.c (assign, ingest); docs/cluster.md is the user's side. */
#define _XOPEN_SOURCE 700
#include "cli/cluster.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "util/files.h"
#include "grainpress/alloc.h"
#include "queue/queue.h"
#include "cluster/slurm.h"
#include "cluster/taskfile.h"

static int fail(const char *cmd, const gp_error *e) {
  fprintf(stderr, "grainpress %s: %s\n", cmd, e->msg);
  return gp_exit_code(e->rc);
}

/* The database must exist (these commands never create one). */
static int open_existing(const char *cmd, const char *db, gp_queue **q) {
  struct stat sb;
  gp_error e;
  if (stat(db, &sb) != 0) {
    fprintf(stderr, "grainpress %s: database %s: %s (enqueue jobs first)\n", cmd, db,
            strerror(errno));
    return GP_EXIT_DB;
  }
  if (gp_queue_open(db, 0, q, &e) != GP_OK) return fail(cmd, &e);
  return 0;
}

/* ---- slurm --------------------------------------------------------------- */

static const char SLURM_HELP[] =
    "usage: grainpress slurm --tasks N [--db PATH] [--threads T] [--time [D-]HH:MM:SS]\n"
    "                        [--partition P] [--checkpoint-every S] [--lease S]\n"
    "                        [--assign] [--script FILE] [--submit]\n"
    "Write a Slurm batch script that runs the queued jobs of the database as a job\n"
    "array of N tasks, each task one `grainpress work --until-empty` (exec'd, so\n"
    "Slurm's signals reach it), and with --submit submit it with sbatch.\n"
    "  --tasks N        array tasks (workers), 1..10000 (the cluster's MaxArraySize\n"
    "                   may allow fewer)\n"
    "  --threads T      force-loop threads per job = --cpus-per-task (default 1)\n"
    "  --time T         time limit of each task, [D-]HH:MM:SS, more than 3 minutes\n"
    "                   (default: the partition's); USR1 comes 120 s before it and\n"
    "                   the worker checkpoints, gives its job back and exits\n"
    "  --partition P    the partition (default: the cluster's default)\n"
    "  --checkpoint-every S, --lease S  passed to work (defaults: work's, 300 s\n"
    "                   and 60 s; grainpress work --help)\n"
    "  --assign         deal the queued jobs out to one task file per task now\n"
    "                   (<name>.runs/batch<B>-task<k>.db), each task works only its\n"
    "                   own file, and `grainpress ingest` loads the results; the\n"
    "                   default, and the only way, when the database is on a network\n"
    "                   filesystem (NFS, Lustre, GPFS, BeeGFS, Ceph, SMB...), where\n"
    "                   workers on several hosts must not share one SQLite file\n"
    "  --script FILE    where to write the script (default <name>.sbatch next to\n"
    "                   the database; with --assign <name>.runs/batch<B>.sbatch)\n"
    "  --submit         run sbatch on it and print the Slurm job id on stdout\n"
    "                   (without --submit: the script's path)\n"
    "Explained line by line in docs/cluster.md.\n"
    "Exit status: 0, 1 sbatch failed, 2 bad usage, 3 database error, 4 file error.\n";

int gp_cmd_slurm(int argc, char **argv) {
  const char *db = DEFAULT_DB, *time_arg = NULL, *partition = NULL, *script = NULL;
  long long tasks = 0, threads = 1;
  long time_s = 0;
  double ckpt = -1, lease = 0;
  int submit = 0, assign = 0, code = GP_EXIT_OK;
  gp_queue *q = NULL;
  char *absdb = NULL, *exe = NULL, *cmdline = NULL, runs[1100], path[1200];
  gp_error e;
  const gp_opt opts[] = {
      {.name = "--db", .kind = GP_OPT_TEXT, .out = &db},
      {.name = "--tasks", .kind = GP_OPT_INT, .out = &tasks, .ilo = 1, .ihi = 10000,
       .rule = "must be an integer in 1..10000"},
      {.name = "--threads", .kind = GP_OPT_INT, .out = &threads, .ilo = 1, .ihi = 1024,
       .rule = "must be an integer in 1..1024"},
      {.name = "--time", .kind = GP_OPT_TEXT, .out = &time_arg, .max_len = 64,
       .rule = "must be [D-]HH:MM:SS (minutes, seconds 0..59)"},
      {.name = "--partition", .kind = GP_OPT_TEXT, .out = &partition, .max_len = 256,
       .rule = "must be a partition name (letters, digits, _ . - , only)"},
      {.name = "--checkpoint-every", .kind = GP_OPT_REAL, .out = &ckpt, .lo = 0, .hi = 1e9,
       .rule = "must be seconds >= 0"},
      {.name = "--lease", .kind = GP_OPT_REAL, .out = &lease, .lo = 0.5, .hi = 86400,
       .rule = "must be seconds in 0.5..86400"},
      {.name = "--script", .kind = GP_OPT_TEXT, .out = &script, .max_len = 1000,
       .need = "needs a file name", .rule = "must be a file name"},
      {.name = "--submit", .kind = GP_OPT_FLAG, .out = &submit, .set_to = 1},
      {.name = "--assign", .kind = GP_OPT_FLAG, .out = &assign, .set_to = 1},
  };
  gp_cmdline cl = {.cmd = "slurm", .help = SLURM_HELP, .opts = opts,
                   .nopts = sizeof opts / sizeof opts[0]};
  if (gp_args_done(gp_args_parse(&cl, argc, argv), &code)) return code;
  if (time_arg) {
    time_s = gp_slurm_parse_time(time_arg);
    if (time_s < 0)
      return gp_usage_error("slurm", "--time %s: must be [D-]HH:MM:SS (minutes, seconds 0..59)",
                            time_arg);
    if (time_s <= 180)
      return gp_usage_error("slurm", "--time %s: must be more than 00:03:00 (USR1 comes 120 s "
                            "before the limit, up to 60 s sooner)", time_arg);
  }
  if (partition && strspn(partition, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                     "0123456789_.,-") != strlen(partition))
    return gp_usage_error("slurm", "--partition %s: must be a partition name (letters, digits, "
                          "_ . - , only)", partition);
  if (!tasks) return gp_usage_error("slurm", "%s", "give --tasks N (the number of array tasks)");
  if ((code = open_existing("slurm", db, &q))) goto end;
  absdb = realpath(db, NULL);
  exe = realpath("/proc/self/exe", NULL);
  if (!absdb || !exe) {
    fprintf(stderr, "grainpress slurm: cannot resolve %s: %s\n", absdb ? "/proc/self/exe" : db,
            strerror(errno));
    code = GP_EXIT_IO;
    goto end;
  }
  unsigned long ftype;
  const char *fs = gp_queue_netfs(q, &ftype);
  if (fs && !assign) {
    fprintf(stderr, "grainpress slurm: %s is on a network filesystem (%s, f_type 0x%lx): "
            "the tasks cannot share it, so the queued jobs are assigned to one task file "
            "each now (--assign); load the results with grainpress ingest --db %s when "
            "the array is done (docs/cluster.md)\n", db, fs, ftype, db);
    assign = 1;
  }
  snprintf(runs, sizeof runs, "%s", gp_queue_runs_dir(q));
  if (gp_mkdir_p(runs, &e) != GP_OK) {
    gp_error_prefix(&e, "runs folder %s: ", runs);
    code = fail("slurm", &e);
    goto end;
  }
  /* The command line, for the script's header. */
  {
    size_t len = 0, cap = 64;
    for (int i = 0; i < argc; i++) cap += strlen(argv[i]) + 1;
    cmdline = gp_malloc(cap, "command line");
    len += (size_t)snprintf(cmdline, cap, "grainpress");
    for (int i = 0; i < argc; i++) len += (size_t)snprintf(cmdline + len, cap - len, " %s", argv[i]);
  }
  gp_slurm_script s = {exe, absdb, runs, NULL, (int)tasks, (int)threads, time_s, partition,
                       ckpt, lease, cmdline};
  gp_assignment as;
  if (assign) {
    if (gp_taskfile_assign(q, (int)tasks, &as, &e) != GP_OK) {
      code = fail("slurm", &e);
      goto end;
    }
    s.taskfiles = as.pattern;
    if (as.tasks < tasks)
      fprintf(stderr, "grainpress slurm: %zu job(s) queued: %d task(s), not %lld\n", as.njobs,
              as.tasks, tasks);
    s.tasks = as.tasks;
    fprintf(stderr, "grainpress slurm: assigned %zu job(s) to %d task file(s) %s/batch%d-task"
            "{0..%d}.db\n", as.njobs, as.tasks, runs, as.batch, as.tasks - 1);
    if (script) snprintf(path, sizeof path, "%s", script);
    else snprintf(path, sizeof path, "%s/batch%d.sbatch", runs, as.batch);
  } else {
    sqlite3_stmt *st = NULL;
    int queued = 0;
    if (gp_queue_prepare(q, "SELECT count(*) FROM jobs WHERE state = 'queued'", &st, "count",
                         NULL) == GP_OK && sqlite3_step(st) == SQLITE_ROW)
      queued = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    if (!queued)
      fprintf(stderr, "grainpress slurm: note: no job is queued in %s; the tasks will find "
              "nothing to do\n", db);
    if (script) {
      snprintf(path, sizeof path, "%s", script);
    } else {
      size_t l = strlen(absdb);
      int cut = l > 3 && !strcmp(absdb + l - 3, ".db") ? 3 : 0;
      snprintf(path, sizeof path, "%.*s.sbatch", (int)(l - (size_t)cut), absdb);
    }
  }
  if (gp_slurm_write_script(&s, path, &e) != GP_OK) {
    code = fail("slurm", &e);
    if (assign)
      fprintf(stderr, "grainpress slurm: the jobs stay assigned to the task files (run "
              "grainpress slurm --assign --script FILE again after fixing this, or cancel "
              "and retry the jobs)\n");
    goto end;
  }
  fprintf(stderr, "grainpress slurm: wrote %s (%d array task%s, %lld thread%s each%s%s)\n", path,
          s.tasks, s.tasks == 1 ? "" : "s", threads, threads == 1 ? "" : "s",
          time_s ? ", time limit " : "", time_s ? time_arg : "");
  if (!submit) {
    printf("%s\n", path);
    fprintf(stderr, "submit it with: sbatch %s\n", path);
    goto end;
  }
  char id[64];
  if (gp_slurm_submit(path, id, sizeof id, &e) != GP_OK) {
    fprintf(stderr, "grainpress slurm: %s\nthe script is written: sbatch %s to try again\n",
            e.msg, path);
    code = GP_EXIT_FAIL;
    goto end;
  }
  printf("%s\n", id);
  fprintf(stderr, "grainpress slurm: submitted batch job %s; follow it with squeue -j %s and "
          "grainpress status --db %s%s\n", id, id, db,
          assign ? "; when it is done: grainpress ingest" : "");
end:
  gp_queue_close(q);
  free(absdb); /* from realpath: libc's */
  free(exe);
  gp_free(cmdline);
  return code;
}

/* ---- ingest -------------------------------------------------------------- */

static const char INGEST_HELP[] =
    "usage: grainpress ingest [--db PATH] [FILE...]\n"
    "Load the results of task files (written by the tasks of a `grainpress slurm\n"
    "--assign` array, default: every <name>.runs/batch<B>-task<k>.db of the\n"
    "database) into the database: each job done in a file and not yet done in the\n"
    "database gets its samples, profiles, summary, events and state copied, one\n"
    "transaction per file.  Running it again changes nothing; jobs not finished in\n"
    "a file are listed, and are taken by a later ingest once their task has run\n"
    "again (sbatch the same script: the task resumes them from their checkpoints).\n"
    "Run it on one host, when the array's tasks have ended.\n"
    "Exit status: 0, 2 a file is not a task file of this database, 3 database\n"
    "error, 4 file error.\n";

int gp_cmd_ingest(int argc, char **argv) {
  const char *db = DEFAULT_DB;
  const char **files = gp_calloc((size_t)argc + 1, sizeof *files, "ingest files");
  size_t nfiles = 0, nlist = 0;
  char **list = NULL;
  gp_queue *q = NULL;
  gp_error e;
  int code = GP_EXIT_OK;
  int npos = 0;
  const gp_opt opts[] = {{.name = "--db", .kind = GP_OPT_TEXT, .out = &db}};
  gp_cmdline cl = {.cmd = "ingest", .help = INGEST_HELP, .opts = opts, .nopts = 1,
                   .pos = files, .max_pos = argc, .npos = &npos};
  if (gp_args_done(gp_args_parse(&cl, argc, argv), &code)) goto end;
  nfiles = (size_t)npos;
  if ((code = open_existing("ingest", db, &q))) goto end;
  if (!nfiles) {
    if (gp_taskfile_list(q, &list, &nlist, &e) != GP_OK) {
      code = fail("ingest", &e);
      goto end;
    }
    if (!nlist) {
      fprintf(stderr, "grainpress ingest: no task files in %s (grainpress slurm --assign "
              "writes them)\n", gp_queue_runs_dir(q));
      goto end;
    }
    for (size_t i = 0; i < nlist; i++) files[nfiles++] = list[i];
  }
  int tot[5] = {0, 0, 0, 0, 0};
  for (size_t i = 0; i < nfiles; i++) {
    gp_ingest_stats st;
    if (gp_taskfile_ingest(q, files[i], &st, &e) != GP_OK) {
      code = fail("ingest", &e);
      fprintf(stderr, "grainpress ingest: nothing of %s was loaded\n", files[i]);
      continue;
    }
    fprintf(stderr, "%s: %d done loaded, %d failed loaded, %d in already, %d left alone, "
            "%d unfinished%s%s%s\n", files[i], st.done, st.failed, st.already, st.skipped,
            st.unfinished, st.unfinished ? " (job " : "", st.unfinished_ids,
            st.unfinished ? ")" : "");
    tot[0] += st.done, tot[1] += st.failed, tot[2] += st.already, tot[3] += st.skipped;
    tot[4] += st.unfinished;
  }
  fprintf(stderr, "grainpress ingest: %zu file(s) into %s: %d done and %d failed job(s) "
          "loaded, %d in already, %d left alone, %d unfinished\n", nfiles, db, tot[0], tot[1],
          tot[2], tot[3], tot[4]);
  if (tot[4])
    fprintf(stderr, "unfinished jobs go on when their task runs again: sbatch the batch "
            "script of their file (%s/batch<B>.sbatch), then ingest again\n",
            gp_queue_runs_dir(q));
end:
  gp_queue_close(q);
  gp_taskfile_list_free(list, nlist);
  gp_free(files);
  return code;
}
