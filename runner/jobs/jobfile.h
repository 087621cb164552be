/* jobfile.h: job files (INI, parsed with libinih) and --set arguments,
 * expanded to validated, resolved parameter sets.  Knows the engine's
 * parameter table only (gp_params_*), nothing of the database.
 *
 * Format (docs/cli.md): sections [job] or [job NAME] hold one job,
 * [sweep] or [sweep NAME] a cartesian product of the listed values
 * ("D = 1, 2, 3"); keys are the engine's parameter names; the sweep label
 * is the key sweep, else the section's NAME.  Section names must be unique
 * within a file.  The key priority (one integer) sets the claim order of
 * every job of its section; it is not a parameter. */
#ifndef GP_RUNNER_JOBFILE_H
#define GP_RUNNER_JOBFILE_H

#include <stddef.h>

#include "grainpress/error.h"
#include "grainpress/params.h"

/* Most jobs one section may expand to. */
#define GP_SWEEP_MAX_JOBS 10000

/* One resolved parameter set and where it came from. */
typedef struct gp_jobspec {
  gp_params p;
  int priority;     /* claim order, higher first (key priority); not a parameter: not
                       in the hash, not in the checkpoint */
  int has_priority; /* 1 when the section (or --set) gave priority */
  char origin[256]; /* "jobs/gap.ini line 3 [sweep gap]" */
} gp_jobspec;

/* Range of the priority key (and of enqueue --priority). */
#define GP_PRIORITY_MIN (-1000000)
#define GP_PRIORITY_MAX 1000000

typedef struct gp_joblist {
  size_t n, cap;
  gp_jobspec *v;
} gp_joblist;

void gp_joblist_init(gp_joblist *l);
void gp_joblist_free(gp_joblist *l);

/* Parse the job file path and append its jobs (resolved with
 * gp_params_resolve) to out.  All or nothing: on any error nothing is
 * appended and err names the file, the line, the value and the allowed
 * range.  Returns GP_ERR_IO for a file that cannot be read, GP_ERR_INVALID
 * for bad content. */
gp_rc gp_jobfile_parse(const char *path, gp_joblist *out, gp_error *err);

/* The same for n "NAME=VALUE" strings (one [sweep] section; a comma list
 * expands).  Errors name the argument ("--set #2 D=-1: ..."). */
gp_rc gp_jobfile_parse_sets(const char *const *sets, size_t n, gp_joblist *out,
                            gp_error *err);

#endif
