/* commands.h: the subcommands of `grainpress` (main.c dispatches).  Each
 * takes argv with argv[0] = the subcommand name, prints its own errors to
 * stderr and returns the process exit status (docs/cli.md "Exit codes");
 * none of them exits. */
#ifndef GP_RUNNER_COMMANDS_H
#define GP_RUNNER_COMMANDS_H

#include "grainpress/error.h"

/* Exit codes, stable (docs/cli.md). */
enum {
  GP_EXIT_OK = 0,    /* success */
  GP_EXIT_FAIL = 1,  /* a job failed, or another runtime error */
  GP_EXIT_USAGE = 2, /* bad usage or invalid input; nothing was written */
  GP_EXIT_DB = 3,    /* the database could not be opened, read or written */
  GP_EXIT_IO = 4     /* a file (job file, run directory) could not be read or written */
};

/* The exit code for an error code. */
int gp_exit_code(gp_rc rc);

int gp_cmd_enqueue(int argc, char **argv);
int gp_cmd_work(int argc, char **argv);
int gp_cmd_run(int argc, char **argv);
int gp_cmd_status(int argc, char **argv);
int gp_cmd_show(int argc, char **argv);
int gp_cmd_cancel(int argc, char **argv);
int gp_cmd_retry(int argc, char **argv);
int gp_cmd_query(int argc, char **argv);
/* the cost of jobs (grains, steps, particle-steps) before running them */
int gp_cmd_cost(int argc, char **argv);
/* recompute the summaries of done jobs from their stored rows */
int gp_cmd_summarize(int argc, char **argv);
/* enqueue jobs/demo.ini, run 2 workers until empty, print the summary table */
int gp_cmd_demo(int argc, char **argv);

#endif
