/* cli/inspect.h: the inspection commands of `grainpress` (cli/inspect.c):
 * query, status, show, cancel, retry, summarize, and the printers the job
 * commands reuse (gp_run_query, gp_show_job).  Each command takes argv
 * with argv[0] = the subcommand name and returns the exit status. */
#ifndef GP_CLI_INSPECT_H
#define GP_CLI_INSPECT_H

#include <stdint.h>

#include "grainpress/error.h"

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

#endif
