/* cli/commands.h: the subcommands of `grainpress` (main.c dispatches): the job
 * commands (commands.c), the inspection commands (inspect.h) and report
 * (report.h).  Each
 * takes argv with argv[0] = the subcommand name, parses it with args.c,
 * prints its own errors to stderr and returns the process exit status
 * (args.h, docs/cli.md "Exit codes"); none of them exits. */
#ifndef GP_RUNNER_COMMANDS_H
#define GP_RUNNER_COMMANDS_H

#include <stdint.h>

#include "cli/args.h"
#include "cli/inspect.h"
#include "cli/report.h"
#include "grainpress/error.h"

/* commands.c */
int gp_cmd_enqueue(int argc, char **argv);
/* the cost of jobs (grains, steps, particle-steps) before running them */
int gp_cmd_cost(int argc, char **argv);
int gp_cmd_work(int argc, char **argv);
int gp_cmd_run(int argc, char **argv);
/* enqueue jobs/demo.ini, run 2 workers until empty, print the summary table,
 * draw the report of its sweep (report.h) */
int gp_cmd_demo(int argc, char **argv);

#endif
