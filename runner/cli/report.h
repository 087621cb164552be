/* cli/report.h: the `grainpress report` command (cli/report.c), and the
 * one teller of what a report did, which `grainpress demo` shares. */
#ifndef GP_CLI_REPORT_H
#define GP_CLI_REPORT_H

#include "report/outcome.h"

/* `grainpress report`, argv[0] = "report".  Returns the exit status:
 * 0 written (figures that lack data are listed as not drawn), 1 gnuplot
 * could not draw a figure, 2 bad usage or nothing to report (unknown or
 * empty job or sweep: nothing written), 3 database error, 4 the report
 * folder cannot be written. */
int gp_cmd_report(int argc, char **argv);

/* Tell what a report did (report/outcome.h): each event on stderr in the
 * order it happened ("grainpress report: fig1 (CAPTION) not drawn: WHY",
 * notes, errors), each report drawn inside it where it was drawn, then for
 * a job's or a sweep's report the path of its index.html on stdout (when
 * written) and "N of M figure(s) drawn in DIR" on stderr.  Returns the exit
 * status: the worst of its errors' (2 nothing to report, 3 database, 4 a
 * folder), else 1 when gnuplot could not draw a figure, else 0. */
int gp_report_tell(const gp_report_out *o);

#endif
