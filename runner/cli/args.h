/* cli/args.h: the one option parser of every grainpress command (main.c
 * dispatches; commands.c, inspect.c and bench.c describe their options in
 * a table and call gp_args_parse).  Options are "--name VALUE" or
 * "--name=VALUE" (flags: "--name"); every command takes --help / -h.  Every
 * usage error is printed alike:
 *
 *     grainpress CMD: WHAT
 *     (see grainpress CMD --help)
 *
 * and gives exit status GP_EXIT_USAGE.  Also here: the one way a command
 * reports an error (gp_report); the exit codes and gp_exit_code are
 * util/exit.h. */
#ifndef GP_RUNNER_ARGS_H
#define GP_RUNNER_ARGS_H

#include <stddef.h>

#include "grainpress/error.h"
#include "util/exit.h"

/* Print "grainpress: MSG" to stderr; returns gp_exit_code(e->rc). */
int gp_report(const gp_error *e);
/* The commands that read a database do not create one: GP_EXIT_DB, with a
 * message, when db does not exist; else 0. */
int gp_db_missing(const char *db);
/* Print "grainpress: MSG" to stderr: the writer of the library's notices
 * (queue/db.h gp_queue_set_notice, set by main.c); ctx is not used. */
void gp_notice(void *ctx, const char *msg);

typedef enum gp_opt_kind {
  GP_OPT_FLAG, /* no value: *(int *)out = set_to */
  GP_OPT_TEXT, /* *(const char **)out = the value (argv text, not copied) */
  GP_OPT_LIST, /* appended to (const char **)out, count in *count (room for argc) */
  GP_OPT_INT,  /* *(long long *)out = a whole integer in [ilo, ihi] */
  GP_OPT_REAL  /* *(double *)out = a finite number in [lo, hi] ((lo, hi] when lo_open) */
} gp_opt_kind;

/* One option of a command. */
typedef struct gp_opt {
  const char *name;  /* "--threads" */
  gp_opt_kind kind;
  void *out;
  const char *rule;  /* the message after "--name VALUE: " for a refused value,
                      * e.g. "must be an integer in 1..1024" */
  const char *need;  /* after "--name " when the value is missing (NULL: "needs a value") */
  long long ilo, ihi;
  double lo, hi;
  int lo_open;
  int set_to;        /* FLAG */
  int *count;        /* LIST: entries so far; any kind: may be NULL, else set to 1 when given */
  size_t max_len;    /* TEXT: longest value accepted (0: any), empty values refused when > 0 */
} gp_opt;

/* A command line: the options, and where the arguments that are not
 * options go (pos[0..max_pos-1], count in *npos; max_pos 0: none taken). */
typedef struct gp_cmdline {
  const char *cmd;   /* "enqueue" */
  const char *help;  /* printed to stdout on --help */
  const gp_opt *opts;
  size_t nopts;
  const char **pos;
  int max_pos;
  int *npos;
  const char *extra; /* usage message for one argument too many ("%s": it) */
} gp_cmdline;

/* Parse argv[1..argc-1] against c.  Returns 0 to go on, -1 when --help was
 * printed (the command then exits GP_EXIT_OK), or GP_EXIT_USAGE after
 * printing the usage error. */
int gp_args_parse(const gp_cmdline *c, int argc, char **argv);

/* Print a usage error of cmd (fmt with one %s, arg) in the one style;
 * returns GP_EXIT_USAGE. */
int gp_usage_error(const char *cmd, const char *fmt, const char *arg);

/* The value of gp_args_parse as the command's exit status, when it ends
 * the command: 1 and *code set (GP_EXIT_OK after --help); else 0. */
int gp_args_done(int r, int *code);

/* The database a command uses without --db. */
#define DEFAULT_DB "grainpress.db"

#endif
