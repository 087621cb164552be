/* report_walls.h: the walls' page of a sweep report (grainpress report
 * --sweep, docs/cli.md "report"): for a sweep whose jobs set the walls'
 * sliding friction (mu_t_wall, mu_t_piston), what a smoother boundary does
 * to the plug, against the walls' friction, drawn from the summary view
 * and the samples into DIR/walls/ (its own index.html, figures walls1 ..
 * walls5), with the rough-wall jobs of the same cell from any sweep as the
 * reference.  Not here: the paper's figures (report.c), files and gnuplot
 * (report_fig.c). */
#ifndef GP_RUNNER_REPORT_WALLS_H
#define GP_RUNNER_REPORT_WALLS_H

#include <sqlite3.h>
#include <stdio.h>

/* The page of sweep into out/walls when a job of the sweep sets mu_t_wall
 * or mu_t_piston, with a link to it written into html (the sweep page's
 * tables); nothing when none does.  source names the database for the
 * scripts.  Returns an exit status: 0 (also: no page), 1 gnuplot failed on
 * a figure, 3 a database error, 4 the folder cannot be written; the
 * messages go to stderr. */
int gp_report_walls(sqlite3 *d, const char *sweep, const char *out, const char *source,
                    FILE *html);

#endif
