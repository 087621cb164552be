/* report/side.c: the side views x-z of a job's snapshots, shared by
 * Figure 1 (fig_job.c) and Figure 4 (fig_sweep.c). */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "grainpress/observe.h"
#include "queue/queue.h"
#include "report/figs.h"
#include "report/page.h"
#include "report/report.h"
#include "util/exit.h"

/* ---- side views (Figures 1 and 4) --------------------------------------- */

static int by_y_desc(const void *a, const void *b, void *ctx) {
  const double (*x)[3] = ctx;
  double ya = x[*(const size_t *)a][1], yb = x[*(const size_t *)b][1];
  return (ya < yb) - (ya > yb);
}

/* qsort_r is not C11; a small insertion sort on indices is enough here. */
static void gp_sort_by_y(size_t *ix, size_t n, const double (*x)[3]) {
  for (size_t i = 1; i < n; i++) {
    size_t v = ix[i], k = i;
    while (k > 0 && by_y_desc(&ix[k - 1], &v, (void *)x) > 0) {
      ix[k] = ix[k - 1];
      k--;
    }
    ix[k] = v;
  }
}

/* The plug length of job j nearest to piston displacement s. */
double gp_rjob_L_at(const rjob *j, double s) {
  double best = INFINITY, L = NAN;
  for (size_t i = 0; i < j->ns; i++) {
    double dd = fabs(j->smp[i].s - s);
    if (dd < best) {
      best = dd;
      L = j->smp[i].P;
    }
  }
  return L;
}

/* Write the side views v[0..n-1] (frames of jobs, one panel each) as
 * figure f: dat blocks of x - s, z, diameter (drawn far grains first). */
void gp_side_views(gp_rep *r, gp_rfig *f, rside *v, size_t n, const double *D,
                       const char *title, const char *source) {
  FILE *dat = gp_rfig_dat(r, f);
  if (!dat) return;
  fprintf(dat, "# %s\n# one block per panel (gnuplot index k): x from the piston face, z, "
          "diameter, y\n", f->title);
  for (size_t k = 0; k < n; k++) {
    const gp_snapshot_frame *fr = &v[k].fr;
    size_t *ix = gp_malloc((fr->n ? fr->n : 1) * sizeof *ix, "side view order");
    for (size_t i = 0; i < fr->n; i++) ix[i] = i;
    gp_sort_by_y(ix, fr->n, (const double (*)[3])fr->x);
    fprintf(dat, "# panel %zu: %s (step %lld, piston at s = %.17g)\n", k, v[k].title,
            (long long)fr->step, fr->piston);
    for (size_t i = 0; i < fr->n; i++) {
      size_t g = ix[i];
      gp_dat_num(dat, fr->x[g][0] - fr->piston);
      fputc(' ', dat);
      gp_dat_num(dat, fr->x[g][2]);
      fputc(' ', dat);
      gp_dat_num(dat, 2 * fr->radius[g]);
      fputc(' ', dat);
      gp_dat_num(dat, fr->x[g][1]);
      fputc('\n', dat);
    }
    fputs("\n\n", dat);
    gp_free(ix);
  }
  size_t ncircles = 0;
  for (size_t k = 0; k < n; k++) ncircles += v[k].fr.n;
  if (ncircles > SIDE_SVG_MAX) {
    f->no_svg = 1;
    gp_report_note(r, "%s: PNG only, no SVG: %zu grains drawn would make an SVG of about %zu MB "
                   "(gnuplot draws each circle as a polygon); %s.gp writes one with \"png svg\" "
                   "in its loop", f->name, ncircles, ncircles * 1700 / 1000000, f->name);
  }
  FILE *gp = gp_rfig_script(r, f, source);
  if (gp) {
    const char *t = title; /* enhanced-text markup, user text escaped by the caller */
    fprintf(gp, "  set palette defined (0 \"#3a2410\", 0.5 \"#a0622a\", 1 \"#f6d6a0\")\n"
            "  set cbrange [0.5:1]\n  unset colorbox\n  unset key\n  unset grid\n"
            "  set size ratio -1\n  set ytics 1\n  set xtics out nomirror\n"
            "  set multiplot layout %zu,1 title \"%s\\n{/*0.85 x from the piston face (left) "
            "against z; grains coloured by diameter, darker smaller; red line: L}\" "
            "margins 0.06,0.98,%.4f,%.4f spacing 0,%.4f\n", n, t, 55.0 / f->h,
            1 - 70.0 / f->h, 62.0 / f->h);
    for (size_t k = 0; k < n; k++) {
      const char *pt = v[k].title; /* numbers only */
      double far = v[k].fr.box[0] - v[k].fr.piston;
      fprintf(gp, "  unset object\n  unset arrow\n  set title \"%s\" offset 0,-0.6\n"
              "  set xrange [-1.5:%.6g]\n  set yrange [0:%.6g]\n"
              "  set object 1 rect from -1.5,0 to 0,%.6g fc rgb \"#777777\" fs solid 1 behind\n",
              pt, v[k].xmax, D[k], D[k]);
      if (far < v[k].xmax)
        fprintf(gp, "  set object 2 rect from %.6g,0 to %.6g,%.6g fc rgb \"#777777\" fs solid 1 "
                "behind\n", far, v[k].xmax, D[k]);
      if (isfinite(v[k].L) && v[k].L > 0)
        fprintf(gp, "  set arrow 1 from %.6g,0 to %.6g,%.6g nohead lw 3 lc rgb \"#e00000\" "
                "front\n", v[k].L, v[k].L, D[k]);
      fprintf(gp, "  set xlabel %s\n", k + 1 == n ? "\"x\"" : "\"\"");
      fprintf(gp, "  plot '%s.dat' index %zu using 1:2:($3/2):3 with circles lc palette "
              "fs solid 1.0 noborder\n", f->name, k);
    }
  }
  gp_rfig_done(r, f, dat, gp);
}

/* Pixel size of a stack of n side-view panels spanning xlen x D (each). */
void gp_side_size(size_t n, double xlen, double D, int *w, int *h) {
  *w = 1200;
  double ph = 1080.0 * D / xlen;
  if (ph < 24) ph = 24;
  *h = (int)(110 + n * (ph + 62));
}
