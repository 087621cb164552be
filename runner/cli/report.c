/* cli/report.c: the `grainpress report` command: its options, help and
 * usage errors, the call of the report library below (report/: a job's, a
 * sweep's or the paper's table), and the telling of what a report did
 * (its outcome: stderr, the index.html path on stdout, the exit status). */
#define _XOPEN_SOURCE 700
#include "cli/report.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/args.h"
#include "queue/queue.h"
#include "report/paper.h"
#include "report/report.h"

/* ---- what a report did -------------------------------------------------------- */

static int worse(int code, int c) { return c > code ? c : code; }

int gp_report_tell(const gp_report_out *o) {
  int code = GP_EXIT_OK;
  for (size_t i = 0; i < o->nev; i++) {
    const gp_rev *v = &o->ev[i];
    switch (v->kind) {
    case GP_REV_NOTE: fprintf(stderr, "grainpress report: %s\n", v->text); break;
    case GP_REV_MISSING:
      fprintf(stderr, "grainpress report: %s (%s) not drawn: %s\n", v->fig, v->title, v->text);
      break;
    case GP_REV_GNUPLOT:
      fprintf(stderr, "grainpress report: %s not drawn: %s\n", v->fig, v->text);
      break;
    case GP_REV_ERROR:
      fprintf(stderr, "grainpress report: %s\n", v->text);
      code = worse(code, gp_exit_code(v->rc));
      break;
    case GP_REV_PART: code = worse(code, gp_report_tell(v->part)); break;
    }
  }
  if (o->failed) code = worse(code, GP_EXIT_FAIL);
  if (!o->dir) return code;
  if (o->indexed && o->kind != GP_REPORT_WALLS) printf("%s/index.html\n", o->dir);
  if (o->kind == GP_REPORT_JOB)
    fprintf(stderr, "grainpress report: job %lld: %zu of %zu figure(s) drawn in %s\n",
            (long long)o->job, o->drawn, o->nfig, o->dir);
  else
    fprintf(stderr, "grainpress report: sweep %s: %s%zu of %zu figure(s) drawn in %s\n", o->sweep,
            o->kind == GP_REPORT_WALLS ? "walls' page: " : "", o->drawn, o->nfig, o->dir);
  return code;
}

/* ---- the command ------------------------------------------------------------ */

static const char REPORT_HELP[] =
    "usage: grainpress report [--db PATH] --job ID --out DIR\n"
    "       grainpress report [--db PATH] --sweep NAME [--with-jobs] --out DIR\n"
    "       grainpress report [--db PATH] --paper [--min-plug F] [--integrator NAME]\n"
    "                [--out DIR]\n"
    "Draw the paper's figures from the database (opened read-only) and the jobs'\n"
    "snapshot files, with gnuplot, into DIR (created when missing):\n"
    "  --job ID      Figure 3, panels A-I (fig3a..fig3i: phi(x), L(s), Z, piston\n"
    "                stress on a log axis with the fitted model, stresses, mu, K_y,\n"
    "                K_z, alpha) and Figure 1 (fig1: side views from snapshots)\n"
    "  --sweep NAME  the jobs with that sweep label: Figure 5, 6 or 7 (against D,\n"
    "                phi0 or I, whichever the jobs vary) and Figure 4 (side views\n"
    "                at L = 4D, where the jobs have snapshots)\n"
    "  --with-jobs   with --sweep: also a job report of each done job in DIR/job-ID\n"
    "  --paper       the paper's table: each of its results against this database's\n"
    "                jobs of the reference model (mean +- std across jobs, n), their\n"
    "                within-run scatter and the agreement, printed as markdown (and\n"
    "                DIR/paper.md, DIR/paper.html with --out)\n"
    "  --min-plug F  with --paper: only jobs whose plug reached F D (default 10, the\n"
    "                paper's window; 0 takes every job)\n"
    "  --integrator NAME  with --paper: the reference model's integrator, explicit\n"
    "                or implicit_damping (default explicit), each at its own\n"
    "                default dt\n"
    "Each figure is NAME.png and NAME.svg with the gnuplot script NAME.gp and the\n"
    "data NAME.dat it reads (edit NAME.gp, run gnuplot NAME.gp in DIR to restyle);\n"
    "DIR/index.html shows them with the parameters and the summary table.  A job\n"
    "still running is drawn from what exists so far, and the titles say so.  A\n"
    "figure whose data is missing (no snapshots, one job in a sweep) is listed\n"
    "with the reason; the others are drawn.  gnuplot: $GRAINPRESS_GNUPLOT, else\n"
    "gnuplot on PATH (Debian: gnuplot-nox).  Prints the path of index.html.\n"
    "Exit status: 0 written, 1 gnuplot could not draw a figure, 2 bad usage or\n"
    "nothing to report (unknown or empty job or sweep; nothing written),\n"
    "3 database error, 4 DIR cannot be written.\n";

int gp_cmd_report(int argc, char **argv) {
  const char *db = DEFAULT_DB, *sweep = NULL, *out = NULL;
  long long id = 0;
  const char *integrator = NULL;
  int with_jobs = 0, has_job = 0, paper = 0, has_min_plug = 0, code;
  double min_plug = 10;
  const gp_opt opts[] = {
      {.name = "--db", .kind = GP_OPT_TEXT, .out = &db},
      {.name = "--job", .kind = GP_OPT_INT, .out = &id, .ilo = 1, .ihi = INT64_MAX,
       .rule = "must be a job id, an integer >= 1", .count = &has_job},
      {.name = "--sweep", .kind = GP_OPT_TEXT, .out = &sweep},
      {.name = "--out", .kind = GP_OPT_TEXT, .out = &out},
      {.name = "--with-jobs", .kind = GP_OPT_FLAG, .out = &with_jobs, .set_to = 1},
      {.name = "--paper", .kind = GP_OPT_FLAG, .out = &paper, .set_to = 1},
      {.name = "--min-plug", .kind = GP_OPT_REAL, .out = &min_plug, .lo = 0, .hi = 1e5,
       .rule = "must be a plug length in units of D, in [0, 1e5]", .count = &has_min_plug},
      {.name = "--integrator", .kind = GP_OPT_TEXT, .out = &integrator}};
  gp_cmdline cl = {.cmd = "report", .help = REPORT_HELP, .opts = opts,
                   .nopts = sizeof opts / sizeof opts[0]};
  if (gp_args_done(gp_args_parse(&cl, argc, argv), &code)) return code;
  if (paper && (has_job || sweep || with_jobs))
    return gp_usage_error("report", "%s", "--paper goes without --job, --sweep and --with-jobs");
  if (has_min_plug && !paper)
    return gp_usage_error("report", "%s", "--min-plug goes with --paper");
  if (integrator && !paper)
    return gp_usage_error("report", "%s", "--integrator goes with --paper");
  if (paper) {
    struct stat pb;
    if (stat(db, &pb) != 0) {
      gp_error e;
      gp_error_set(&e, GP_ERR_DB, "report: database %s: %s; nothing written", db,
                   strerror(errno));
      return gp_report(&e);
    }
    gp_error e;
    char *table;
    if (gp_report_paper(db, out && *out ? out : NULL, min_plug, integrator, &table, &e) !=
        GP_OK)
      return gp_report(&e);
    fputs(table, stdout);
    free(table); /* from open_memstream */
    return GP_EXIT_OK;
  }
  if (has_job == !!sweep)
    return gp_usage_error("report", "%s", "give --job ID or --sweep NAME (one of them)");
  if (!out || !*out)
    return gp_usage_error("report", "%s", "give --out DIR (the folder for the report)");
  if (with_jobs && !sweep) return gp_usage_error("report", "%s", "--with-jobs goes with --sweep");
  struct stat sb;
  if (stat(db, &sb) != 0) {
    fprintf(stderr, "grainpress report: database %s: %s; nothing written\n", db, strerror(errno));
    return GP_EXIT_DB;
  }
  gp_report_out res;
  gp_error e;
  if (sweep) gp_report_sweep(db, sweep, out, with_jobs, &res, &e);
  else gp_report_job(db, (int64_t)id, out, &res, &e);
  code = gp_report_tell(&res); /* its errors are events of res */
  gp_report_out_free(&res);
  return code;
}
