/* util/exit.h: the exit codes of every grainpress command (docs/cli.md
 * "Exit codes") and the exit code of an error code.  Only cli/ uses them:
 * it reports an error and exits with its code (cli/args.h gp_report), and
 * a report's from what the report did (cli/report.h gp_report_tell).  The
 * library below returns a gp_rc with its message and prints nothing
 * (tests/lint/check_prints.sh). */
#ifndef GP_UTIL_EXIT_H
#define GP_UTIL_EXIT_H

#include "grainpress/error.h"

/* Exit codes, stable (docs/cli.md). */
enum {
  GP_EXIT_OK = 0,    /* success */
  GP_EXIT_FAIL = 1,  /* a job failed, or another runtime error */
  GP_EXIT_USAGE = 2, /* bad usage or invalid input; nothing was written */
  GP_EXIT_DB = 3,    /* the database could not be opened, read or written */
  GP_EXIT_IO = 4     /* a file (job file, run directory) could not be read or written */
};

/* The runner's own error code for a failed database operation (exit code
 * 3); outside the engine's enum on purpose, never returned by the engine. */
#define GP_ERR_DB ((gp_rc)(GP_ERR_INTERNAL + 16))

/* The exit code for an error code (the runner's one error convention:
 * functions return a gp_rc with a gp_error; a command turns it into its
 * exit status at the edge, cli/args.h gp_report). */
int gp_exit_code(gp_rc rc);

#endif
