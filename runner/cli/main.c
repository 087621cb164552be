/* cli/main.c: the grainpress command: subcommand dispatch, --help, --version.
 * The only place that decides the process's exit status (docs/cli.md). */
#include <stdio.h>
#include <string.h>

#include "cli/bench.h"
#include "cli/cluster.h"
#include "cli/commands.h"
#include "gp_revision.h" /* GP_GIT_REVISION, written at build time */
#include "grainpress/error.h"
#include "queue/db.h"

static const char HELP[] =
    "usage: grainpress COMMAND [--db PATH] [options]   (grainpress COMMAND --help)\n"
    "DEM compaction of grains by a piston in a Hele-Shaw cell, and parameter\n"
    "studies through an SQLite job queue (default database ./grainpress.db).\n"
    "\n"
    "  enqueue FILE... | --set NAME=VALUE...   add jobs (job files in jobs/)\n"
    "  cost [--rate R] FILE... | --set ...     grains, steps, hours of jobs, before running\n"
    "  work [--jobs N] [--until-empty] ...     run queued jobs\n"
    "  run --set NAME=VALUE...                 enqueue one job and run it here\n"
    "  status                                  counts by state, running jobs\n"
    "  show ID                                 one job: parameters, state, summary\n"
    "  cancel ID / retry ID                    cancel a job / re-queue a failed one\n"
    "  summarize ID... | --all                 recompute done jobs' summaries from\n"
    "                                          their stored samples and profiles\n"
    "  query [--csv] \"SQL\"                     read-only SQL (views summary, samples,\n"
    "                                          profiles, fig5_gap, fig6_phi0, fig7_inertial)\n"
    "  demo [--jobs N] [FILE]                  enqueue jobs/demo.ini, run 2 workers,\n"
    "                                          print the summary table, draw the report\n"
    "  slurm --tasks N [--submit] ...          a Slurm array of N workers (docs/cluster.md)\n"
    "  ingest [FILE...]                        load the results of Slurm task files\n"
    "  report (--job ID | --sweep NAME) --out DIR  the paper's figures (gnuplot),\n"
    "                                          index.html; read-only\n"
    "  bench                                   the standard benchmark problem\n"
    "\n"
    "Exit status: 0 ok, 1 a job failed or other error, 2 usage or invalid input\n"
    "(nothing written), 3 database error, 4 file I/O error.\n";

typedef struct cmd {
  const char *name;
  int (*fn)(int, char **);
} cmd;

static const cmd CMDS[] = {
    {"enqueue", gp_cmd_enqueue}, {"work", gp_cmd_work},     {"run", gp_cmd_run},
    {"status", gp_cmd_status},   {"show", gp_cmd_show},     {"cancel", gp_cmd_cancel},
    {"retry", gp_cmd_retry},     {"query", gp_cmd_query},   {"bench", gp_cmd_bench},
    {"demo", gp_cmd_demo},       {"summarize", gp_cmd_summarize},
    {"cost", gp_cmd_cost},       {"slurm", gp_cmd_slurm},   {"ingest", gp_cmd_ingest},
    {"report", gp_cmd_report},
};

int main(int argc, char **argv) {
  gp_gsl_quiet(); /* GSL errors become return codes, never abort() */
  gp_queue_set_notice(gp_notice, NULL); /* the queue's lock-wait notices */
  if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") ||
      !strcmp(argv[1], "help")) {
    fputs(HELP, argc < 2 ? stderr : stdout);
    return argc < 2 ? GP_EXIT_USAGE : GP_EXIT_OK;
  }
  if (!strcmp(argv[1], "--version")) {
    printf("grainpress " GP_VERSION " (" GP_GIT_REVISION ")\n");
    return GP_EXIT_OK;
  }
  for (size_t i = 0; i < sizeof CMDS / sizeof CMDS[0]; i++)
    if (!strcmp(argv[1], CMDS[i].name)) return CMDS[i].fn(argc - 1, argv + 1);
  fprintf(stderr, "grainpress: unknown command '%s'\n\n%s", argv[1], HELP);
  return GP_EXIT_USAGE;
}
