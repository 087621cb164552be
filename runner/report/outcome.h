/* report/outcome.h: what a report did, for the command that asked for it
 * to tell (cli/report.c prints it and picks the exit status from it): the
 * folder, the figures drawn, and in order what happened on the way -- the
 * notes, the figures not drawn and why, the figures gnuplot failed on, the
 * errors, and the reports drawn inside this one (a sweep's walls' page,
 * its jobs' reports).  report/ fills it and prints nothing. */
#ifndef GP_REPORT_OUTCOME_H
#define GP_REPORT_OUTCOME_H

#include <stddef.h>
#include <stdint.h>

#include "grainpress/error.h"

typedef struct gp_report_out gp_report_out;

/* One thing that happened while a report was drawn. */
typedef enum gp_rev_kind {
  GP_REV_NOTE,    /* text: a note (index.html shows it too) */
  GP_REV_MISSING, /* fig, title, text: a figure not drawn and why (its data is
                     missing, or its files could not be written) */
  GP_REV_GNUPLOT, /* fig, text: a figure whose script gnuplot failed on, and
                     gnuplot's message */
  GP_REV_ERROR,   /* rc, text: an error (the report stopped there when it has
                     no folder yet; else it went on past it) */
  GP_REV_PART     /* part: a report drawn inside this one */
} gp_rev_kind;

typedef struct gp_rev {
  gp_rev_kind kind;
  gp_rc rc;            /* ERROR */
  char fig[32];        /* MISSING, GNUPLOT: the figure's file stem ("fig3a") */
  char *title;         /* MISSING: the figure's caption (owned) */
  char *text;          /* NOTE, MISSING, GNUPLOT, ERROR (owned) */
  gp_report_out *part; /* PART (owned) */
} gp_rev;

/* Whose report. */
typedef enum gp_report_kind {
  GP_REPORT_JOB,   /* report --job: index.html in dir */
  GP_REPORT_SWEEP, /* report --sweep: index.html in dir */
  GP_REPORT_WALLS  /* a sweep's walls' page, dir = the sweep's folder/walls,
                      linked from the sweep's index.html */
} gp_report_kind;

struct gp_report_out {
  gp_report_kind kind;
  int64_t job;   /* JOB: the job's id */
  char *sweep;   /* SWEEP, WALLS: the sweep's name (owned) */
  char *dir;     /* the report's folder once it was created; NULL: nothing
                    was written (owned) */
  int indexed;   /* dir/index.html was written */
  size_t drawn;  /* figures gnuplot drew */
  size_t nfig;   /* figures of the report, drawn or not */
  size_t failed; /* figures gnuplot could not draw (not run, or failed) */
  gp_rev *ev;    /* what happened, in order (owned) */
  size_t nev;
};

/* An empty outcome of kind (job: the id of a job report; sweep: the name
 * of a sweep's or walls' report, copied; NULL for a job). */
void gp_report_out_init(gp_report_out *o, gp_report_kind kind, int64_t job, const char *sweep);
/* Free what o holds, its parts too (o itself is the caller's).  NULL is a
 * no-op. */
void gp_report_out_free(gp_report_out *o);

/* Append an event (fig, title: NULL when the kind has none; text copied). */
void gp_report_out_add(gp_report_out *o, gp_rev_kind kind, const char *fig, const char *title,
                       const char *text);
/* Append the error e as an event, copy it to err (may be NULL) and return
 * e->rc: where a report meets an error it records it so, in its place. */
gp_rc gp_report_out_error(gp_report_out *o, const gp_error *e, gp_error *err);
/* Append a report drawn inside o and return it, zeroed, for the function
 * that draws it to init and fill (it stays o's). */
gp_report_out *gp_report_out_part(gp_report_out *o);

#endif
