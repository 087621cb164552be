/* report/page.h: the files of one report (grainpress report: fig_job.c,
 * fig_sweep.c, walls.c): each figure as NAME.dat (the numbers it shows), NAME.gp (the gnuplot
 * script that reads NAME.dat and writes NAME.png and NAME.svg), the two
 * pictures, and index.html showing them with the tables.  What happens on
 * the way (notes, figures not drawn) goes into the report's outcome
 * (outcome.h), never to the terminal.  This module knows files, gnuplot
 * and HTML; what a figure shows is fig_job.c's, fig_sweep.c's and
 * walls.c's. */
#ifndef GP_RUNNER_REPORT_FIG_H
#define GP_RUNNER_REPORT_FIG_H

#include <sqlite3.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "grainpress/error.h"
#include "report/outcome.h"

#define GP_RFIG_MAX 24

/* One figure of a report. */
typedef struct gp_rfig {
  char name[32];   /* file stem, "fig3a" */
  char title[400]; /* caption in index.html (plain text) */
  char why[800];   /* why it is not drawn; "" while it is (or will be) */
  int w, h;        /* picture size in pixels */
  int ready;       /* NAME.dat and NAME.gp written */
  int drawn;       /* NAME.png and NAME.svg written by gnuplot */
  int no_svg;      /* set before gp_rfig_script: PNG only (a side view of
                      too many grains: gnuplot's SVG circles cost ~1.7 kB each) */
} gp_rfig;

/* A report being written into the folder out. */
typedef struct gp_rep {
  char out[2048];       /* the folder (exists once gp_report_begin succeeded) */
  const char *gnuplot;  /* the program, $GRAINPRESS_GNUPLOT or "gnuplot" */
  gp_rfig fig[GP_RFIG_MAX];
  size_t nfig;
  gp_report_out *res;   /* what the report did: its notes (index.html shows
                           them), figures not drawn, counts (the caller's) */
  char *tables;         /* HTML of the parameter and summary tables (owned) */
  size_t tables_len;
  FILE *html;           /* memstream onto tables */
} gp_rep;

/* Create out (mkdir -p) and start a report there, recording into res
 * (res->dir = out once the folder exists).  GP_ERR_IO naming the folder
 * when it cannot be created. */
gp_rc gp_report_begin(gp_rep *r, const char *out, gp_report_out *res, gp_error *err);
/* Free what the report holds (the files stay).  NULL is a no-op. */
void gp_report_free(gp_rep *r);

/* A new figure (name: the file stem; the caption printf-style). */
gp_rfig *gp_report_fig(gp_rep *r, const char *name, int w, int h, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
/* Mark f as not drawn, with the reason (an event of the outcome, shown in
 * index.html); its files from an earlier report are removed. */
void gp_rfig_missing(gp_rep *r, gp_rfig *f, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* A note: an event of the outcome, shown in index.html. */
void gp_report_note(gp_rep *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Open NAME.dat for writing (NULL with the figure marked missing). */
FILE *gp_rfig_dat(gp_rep *r, gp_rfig *f);
/* Open NAME.gp and write its head: a comment naming the data file, the
 * loop over the two terminals (pngcairo and svg, size w x h) and reset.
 * The caller writes the plot commands; gp_rfig_done closes the loop. */
FILE *gp_rfig_script(gp_rep *r, gp_rfig *f, const char *source);
/* Close dat and gp (either may be NULL) and mark f ready when both were
 * written; otherwise missing, naming the file. */
void gp_rfig_done(gp_rep *r, gp_rfig *f, FILE *dat, FILE *gp);
/* Both files of a figure: gp_rfig_dat and gp_rfig_script.  1 when both
 * are open; 0 when either failed (both closed and f marked missing). */
int gp_rfig_open(gp_rep *r, gp_rfig *f, const char *source, FILE **dat, FILE **gp);

/* A number for a data file: %.17g (reads back exactly), "NaN" when not finite. */
void gp_dat_num(FILE *f, double v);
/* src as the text of a gnuplot string in enhanced mode: ", \ and the
 * enhanced-text specials (^ _ { } @ & ~) escaped, so a sweep name prints
 * as it is. */
void gp_gnuplot_text(char *dst, size_t n, const char *src);
/* src with &, <, >, " escaped for HTML; putn: its first n bytes. */
void gp_html_put(FILE *f, const char *src);
void gp_html_putn(FILE *f, const char *src, size_t n);

/* The rows of sql (?1 bound to id, or to text when text != NULL) as an
 * HTML table with a heading, into the report's tables; vertical: one row
 * a line of name and value (a single record).  A statement that does not
 * prepare writes nothing. */
void gp_report_table(gp_rep *r, sqlite3 *d, const char *heading, const char *sql, int64_t id,
                     const char *text, int vertical);

/* Run gnuplot NAME.gp in the folder for each ready figure.  A figure whose
 * script fails is marked missing with gnuplot's message (a GNUPLOT event);
 * when gnuplot cannot be run at all, every ready figure is, and the note
 * says how to draw them later.  Sets the outcome's counts of figures
 * drawn, in all and failed; returns the number that failed. */
int gp_report_draw(gp_rep *r);

/* Write index.html (atomically): title, the tables, each drawn figure with
 * its caption and links to its SVG, script and data, the missing ones with
 * their reason, the notes.  References only files that exist.  Sets the
 * outcome's indexed when written. */
gp_rc gp_report_index(gp_rep *r, const char *title, gp_error *err);

#endif
