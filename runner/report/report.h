/* report/report.h: `grainpress report`: the paper's figures drawn from the
 * database and the jobs' snapshot files (docs/cli.md "report").  A job's
 * report is Figure 3 (panels A-I) and Figure 1 (side views); a sweep's is
 * Figure 5, 6 or 7 (whichever of D, phi0, I its jobs vary) and Figure 4.
 * The database is opened read-only; nothing but the report folder is
 * written.  Nothing is printed: what a report did is its outcome
 * (outcome.h), which the command tells and turns into its exit status. */
#ifndef GP_RUNNER_REPORT_H
#define GP_RUNNER_REPORT_H

#include <stdint.h>

#include "grainpress/error.h"
#include "report/outcome.h"

/* The report of sweep into out (as `report --sweep`, with a job report of
 * each done job in out/job-ID/ when with_jobs, each a part of res), for
 * `grainpress report` and `grainpress demo`.  res is initialised here and
 * filled in any case (free it with gp_report_out_free).  Returns GP_OK when
 * every page was written; figures that lack data (GP_REV_MISSING) or that
 * gnuplot could not draw (res->failed and its parts') do not make it fail.
 * Else the last error, in err, also an event of res (or of a part) where it
 * happened: GP_ERR_INVALID nothing to report (unknown sweep, or none of its
 * jobs done: nothing written, res->dir NULL); GP_ERR_DB or GP_ERR_CORRUPT
 * the database; GP_ERR_IO a report folder or index.html cannot be written.
 * An error after res->dir was made leaves the rest of the report drawn. */
gp_rc gp_report_sweep(const char *db, const char *sweep, const char *out, int with_jobs,
                      gp_report_out *res, gp_error *err);

/* The report of job id into out (as `report --job`): Figure 3 and Figure
 * 1.  res and the return as gp_report_sweep's (GP_ERR_INVALID: unknown
 * job, or one without samples yet). */
gp_rc gp_report_job(const char *db, int64_t id, const char *out, gp_report_out *res,
                    gp_error *err);

#endif
