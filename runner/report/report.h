/* report/report.h: `grainpress report`: the paper's figures drawn from the
 * database and the jobs' snapshot files (docs/cli.md "report").  A job's
 * report is Figure 3 (panels A-I) and Figure 1 (side views); a sweep's is
 * Figure 5, 6 or 7 (whichever of D, phi0, I its jobs vary) and Figure 4.
 * The database is opened read-only; nothing but the report folder is
 * written. */
#ifndef GP_RUNNER_REPORT_H
#define GP_RUNNER_REPORT_H

#include <stdint.h>

/* The report of sweep into out (as `report --sweep`, with a job report of
 * each done job in out/job-ID/ when with_jobs), for `grainpress demo`.
 * Returns the exit status: 0 written (figures that lack data are listed
 * as not drawn), 1 gnuplot could not draw a figure, 2 nothing to report
 * (unknown or empty sweep: nothing written), 3 database error, 4 the
 * report folder cannot be written. */
int gp_report_sweep(const char *db, const char *sweep, const char *out, int with_jobs);

/* The report of job id into out (as `report --job`): Figure 3 and Figure
 * 1.  Returns the exit status as gp_report_sweep does (2: unknown job). */
int gp_report_job(const char *db, int64_t id, const char *out);

#endif
