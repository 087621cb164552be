/* report/walls.h: the walls' page of a sweep report (grainpress report
 * --sweep, docs/cli.md "report"): for a sweep whose jobs set the walls'
 * sliding friction (mu_t_wall, mu_t_piston), what a smoother boundary does
 * to the plug, against the walls' friction, drawn from the summary view
 * and the samples into DIR/walls/ (its own index.html, figures walls1 ..
 * walls5), with the rough-wall jobs of the same cell from any sweep as the
 * reference.  Not here: the paper's figures (fig_job.c, fig_sweep.c),
 * files and gnuplot (page.c). */
#ifndef GP_RUNNER_REPORT_WALLS_H
#define GP_RUNNER_REPORT_WALLS_H

#include <sqlite3.h>
#include <stdio.h>

#include "grainpress/error.h"
#include "report/outcome.h"

/* The page of sweep into out/walls when a job of the sweep sets mu_t_wall
 * or mu_t_piston, with a link to it written into html (the sweep page's
 * tables); nothing when none does.  The page is a part of res (a
 * GP_REPORT_WALLS outcome: its figures not drawn, its counts).  source
 * names the database for the scripts.  Returns GP_OK (also: no page), else
 * the error in err, also an event of the page's outcome: GP_ERR_DB a
 * database error, GP_ERR_IO the folder or its index.html cannot be
 * written. */
gp_rc gp_report_walls(sqlite3 *d, const char *sweep, const char *out, const char *source,
                      FILE *html, gp_report_out *res, gp_error *err);

#endif
