/* report/paper.h: the paper's table from a results database (`grainpress report
 * --paper`, docs/cli.md "report"; the rows and their rules:
 * docs/validation.md "The table"). */
#ifndef GP_RUNNER_PAPER_H
#define GP_RUNNER_PAPER_H

#include "grainpress/error.h"

/* The table (markdown) of database db into *table (a NUL-terminated
 * string, the caller's: free() it; the command prints it) and, when out is
 * not NULL, out/paper.md and out/paper.html (each replaced atomically).
 * Jobs whose plug never reached min_plug D are left out, and jobs not
 * integrated by integrator (a value of the parameter `integrator`; NULL:
 * its default) at that integrator's default dt.  The database is opened
 * read-only.  Returns GP_OK, or the error in err (*table NULL):
 * GP_ERR_INVALID when integrator is no integrator (checked before the
 * database is opened), GP_ERR_DB (or another database error) when the
 * database cannot be read, GP_ERR_IO when the folder cannot be written. */
gp_rc gp_report_paper(const char *db, const char *out, double min_plug, const char *integrator,
                      char **table, gp_error *err);

#endif
