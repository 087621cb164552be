/* commands.h: the subcommands of `grainpress` (main.c dispatches): the job
 * commands (commands.c) and the inspection commands (inspect.c).  Each
 * takes argv with argv[0] = the subcommand name, parses it with args.c,
 * prints its own errors to stderr and returns the process exit status
 * (args.h, docs/cli.md "Exit codes"); none of them exits. */
#ifndef GP_RUNNER_COMMANDS_H
#define GP_RUNNER_COMMANDS_H

#include <stdint.h>

#include "cli/args.h"
#include "grainpress/error.h"

/* The database a command uses without --db. */
#define DEFAULT_DB "grainpress.db"

/* commands.c */
int gp_cmd_enqueue(int argc, char **argv);
/* the cost of jobs (grains, steps, particle-steps) before running them */
int gp_cmd_cost(int argc, char **argv);
int gp_cmd_work(int argc, char **argv);
int gp_cmd_run(int argc, char **argv);
/* enqueue jobs/demo.ini, run 2 workers until empty, print the summary table,
 * draw the report of its sweep (report.h) */
int gp_cmd_demo(int argc, char **argv);

/* inspect.c */
int gp_cmd_status(int argc, char **argv);
int gp_cmd_show(int argc, char **argv);
int gp_cmd_cancel(int argc, char **argv);
int gp_cmd_retry(int argc, char **argv);
int gp_cmd_query(int argc, char **argv);
/* recompute the summaries of done jobs from their stored rows */
int gp_cmd_summarize(int argc, char **argv);
/* Run the read-only statement sql on the database db and print its rows to
 * stdout (CSV with a header when csv, else an aligned table). */
gp_rc gp_run_query(const char *db, const char *sql, int csv, gp_error *err);
/* Print job id of db (its record, parameters, summary, and its events when
 * with_events); returns the exit status. */
int gp_show_job(const char *db, int64_t id, int with_events);

/* cli/report.c: `grainpress report`, argv[0] = "report".  Returns the
 * exit status: 0 written (figures that lack data are listed as not drawn),
 * 1 gnuplot could not draw a figure, 2 bad usage or nothing to report
 * (unknown or empty job or sweep: nothing written), 3 database error,
 * 4 the report folder cannot be written. */
int gp_cmd_report(int argc, char **argv);

#endif
