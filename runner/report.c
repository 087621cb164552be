/* report.c: `grainpress report`: what each of the paper's figures shows,
 * read from the database (opened read-only) and the jobs' snapshot files.
 *   job:   Figure 3 A-I (fig3a..fig3i: phi, L(s), Z, sigma_n^p, stresses,
 *          mu, K_y, K_z, alpha) and Figure 1 (fig1: side views x-z at up to
 *          six piston displacements, from snapshots);
 *   sweep: Figure 5, 6 or 7 (fig5/fig6/fig7: nu_m, theta, K, sigma_T and
 *          for I the L(s) slope, against the parameter the sweep varies)
 *          and Figure 4 (fig4: side views at L = 4D, from snapshots), and
 *          for a sweep that sets the walls' friction the walls' page
 *          (report_walls.c).
 * Files, gnuplot and HTML are report_fig.c's.  A running job is drawn with
 * what the database holds so far (its samples; profiles and summary come
 * when it finishes), and the titles say so. */
#define _XOPEN_SOURCE 700
#include "report.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "commands.h"
#include "paper.h"
#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "grainpress/observe.h"
#include "queue.h"
#include "report_fig.h"
#include "report_walls.h"

#define NSEL 5 /* Figure 3's five plug lengths */
#define NSIDE 6 /* Figure 1's six displacements */
/* Side views with more grains than this (all panels together) get no SVG:
 * gnuplot's SVG circles are polygons of ~1.7 kB, so the demo's (~7,800
 * grains drawn, 14 MB) still get one, a paper-size run's (~100,000) not. */
#define SIDE_SVG_MAX 10000

static const char *const SEL_COLOUR[NSEL] = {"#d000d0", "#e00000", "#00a000", "#0000e0",
                                             "#000000"};
#define FIT_COLOUR "#00b0d8"

/* ---- what the database holds for a job ---------------------------------- */

typedef struct rsmp {
  int64_t step;
  int idx, ok;     /* ok: a fitted front with a finite L */
  double s, L, Lu, b, tt, sigma_p, L_direct;
  double P;        /* the plug length the summary rests on: L_direct when
                      > 0, else NaN (docs/physics.md "Plug length") */
} rsmp;

typedef struct rsum {
  int has;
  double nu_m, phi0, theta_deg, Kz_fit, Kz_fit_err, Ls_slope, sigmaT, Kz_fit_meas,
      Kz_fit_meas_err;
} rsum;

typedef struct rjob {
  gp_job job;
  double progress_s;
  char snapfile[4096]; /* "" when the job has none */
  rsmp *smp;
  size_t ns;
  rsum sum;
  size_t nprof; /* profile rows */
  char label[256];  /* "job 1 (D = 2, phi0 = 0.5, I = 0.1)" */
  char state[160];  /* "" when done; else " [running: ...]" */
} rjob;

static void rjob_free(rjob *j) {
  gp_free(j->smp);
  j->smp = NULL;
}

/* A failed statement of the report: GP_ERR_DB with SQLite's message. */
static gp_rc db_error(sqlite3 *d, gp_error *err, const char *what) {
  return gp_error_set(err, GP_ERR_DB, "database: %s: %s", what, sqlite3_errmsg(d));
}

static double col_d(sqlite3_stmt *st, int c) {
  return sqlite3_column_type(st, c) == SQLITE_NULL ? NAN : sqlite3_column_double(st, c);
}

/* Load job id: params, state, samples, summary.  *found 0 when unknown. */
static gp_rc rjob_load(gp_queue *q, int64_t id, rjob *j, int *found, gp_error *err) {
  sqlite3 *d = gp_queue_db(q);
  sqlite3_stmt *st = NULL;
  gp_rc rc;
  memset(j, 0, sizeof *j);
  if ((rc = gp_queue_get(q, id, &j->job, found, err)) != GP_OK || !*found) return rc;
  if (sqlite3_prepare_v2(d, "SELECT coalesce(snapshots, ''), coalesce(progress_s, 0), "
                         "(SELECT count(*) FROM profile_data WHERE job_id = ?1) "
                         "FROM jobs WHERE id = ?1", -1, &st, NULL) != SQLITE_OK)
    goto dberr;
  sqlite3_bind_int64(st, 1, id);
  if (sqlite3_step(st) != SQLITE_ROW) goto dberr;
  snprintf(j->snapfile, sizeof j->snapfile, "%s", (const char *)sqlite3_column_text(st, 0));
  j->progress_s = sqlite3_column_double(st, 1);
  j->nprof = (size_t)sqlite3_column_int64(st, 2);
  sqlite3_finalize(st);
  st = NULL;
  if (!j->snapfile[0] && j->job.p.snapshot_s[0]) {
    char dir[4096];
    gp_queue_job_dir(q, id, dir, sizeof dir);
    snprintf(j->snapfile, sizeof j->snapfile, "%.4000s/snapshots.h5", dir);
  }
  if (sqlite3_prepare_v2(d, "SELECT step, idx, coalesce(front_ok, 0), s, L, L_undisturbed, b, "
                         "tan_theta, sigma_p, L_direct FROM sample_data WHERE job_id = ?1 "
                         "ORDER BY step", -1, &st, NULL) != SQLITE_OK)
    goto dberr;
  sqlite3_bind_int64(st, 1, id);
  size_t cap = 0;
  int r;
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    if (j->ns == cap) {
      cap = cap ? 2 * cap : 64;
      j->smp = gp_realloc(j->smp, cap * sizeof *j->smp, "report samples");
    }
    rsmp *s = &j->smp[j->ns++];
    s->step = sqlite3_column_int64(st, 0);
    s->idx = sqlite3_column_int(st, 1);
    s->ok = sqlite3_column_int(st, 2);
    s->s = col_d(st, 3);
    s->L = col_d(st, 4);
    s->Lu = col_d(st, 5);
    s->b = col_d(st, 6);
    s->tt = col_d(st, 7);
    s->sigma_p = col_d(st, 8);
    s->L_direct = col_d(st, 9);
    if (!isfinite(s->L)) s->ok = 0;
    s->P = isfinite(s->L_direct) && s->L_direct > 0 ? s->L_direct : NAN;
  }
  if (r != SQLITE_DONE) goto dberr;
  sqlite3_finalize(st);
  st = NULL;
  if (sqlite3_prepare_v2(d, "SELECT nu_m, phi0_measured, theta_deg, Kz_fit, Kz_fit_err, "
                         "Ls_slope, sigmaT, Kz_fit_meas, Kz_fit_meas_err FROM summaries "
                         "WHERE job_id = ?1", -1, &st, NULL) != SQLITE_OK)
    goto dberr;
  sqlite3_bind_int64(st, 1, id);
  if ((r = sqlite3_step(st)) == SQLITE_ROW) {
    j->sum.has = 1;
    j->sum.nu_m = col_d(st, 0);
    j->sum.phi0 = col_d(st, 1);
    j->sum.theta_deg = col_d(st, 2);
    j->sum.Kz_fit = col_d(st, 3);
    j->sum.Kz_fit_err = col_d(st, 4);
    j->sum.Ls_slope = col_d(st, 5);
    j->sum.sigmaT = col_d(st, 6);
    j->sum.Kz_fit_meas = col_d(st, 7);
    j->sum.Kz_fit_meas_err = col_d(st, 8);
  } else if (r != SQLITE_DONE) {
    goto dberr;
  }
  sqlite3_finalize(st);
  const gp_params *p = &j->job.p;
  snprintf(j->label, sizeof j->label, "job %lld (D = %g, φ_0 = %g, I = %g)", (long long)id, p->D,
           p->phi0, p->I);
  if (strcmp(j->job.state, "done") != 0)
    snprintf(j->state, sizeof j->state, " [%s: s = %.3g of %g so far, drawn from what exists]",
             j->job.state, j->ns ? j->smp[j->ns - 1].s : 0.0, p->s_max);
  return GP_OK;
dberr:
  rc = db_error(d, err, "report");
  sqlite3_finalize(st);
  return rc;
}

/* One profile of job id at step: x and the fields Figure 3 shows. */
enum { PX, PNU, PSXX, PSYY, PSZZ, PZ, PKY, PKZ, PMU, PALPHA, PNCOL };
typedef struct rprof {
  double (*v)[PNCOL];
  size_t n;
} rprof;

static gp_rc rprof_load(sqlite3 *d, int64_t id, int64_t step, rprof *pr, gp_error *err) {
  sqlite3_stmt *st = NULL;
  size_t cap = 0;
  int r;
  pr->v = NULL;
  pr->n = 0;
  if (sqlite3_prepare_v2(d, "SELECT x, nu, sxx, syy, szz, Z, Ky, Kz, mu, alpha FROM "
                         "profile_data WHERE job_id = ?1 AND step = ?2 ORDER BY k", -1, &st,
                         NULL) != SQLITE_OK)
    return db_error(d, err, "report profiles");
  sqlite3_bind_int64(st, 1, id);
  sqlite3_bind_int64(st, 2, step);
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    if (pr->n == cap) {
      cap = cap ? 2 * cap : 256;
      pr->v = gp_realloc(pr->v, cap * sizeof *pr->v, "report profile");
    }
    for (int c = 0; c < PNCOL; c++) pr->v[pr->n][c] = col_d(st, c);
    pr->n++;
  }
  gp_rc rc = r == SQLITE_DONE ? GP_OK : db_error(d, err, "report profiles");
  sqlite3_finalize(st);
  return rc;
}

/* ---- side views (Figures 1 and 4) --------------------------------------- */

typedef struct rside {
  gp_snapshot_frame fr;
  double L;       /* plug length at the frame (nearest sample), NaN if none */
  double xmax;    /* right end of the view, piston frame */
  char title[200];
} rside;

static int by_y_desc(const void *a, const void *b, void *ctx) {
  const double (*x)[3] = ctx;
  double ya = x[*(const size_t *)a][1], yb = x[*(const size_t *)b][1];
  return (ya < yb) - (ya > yb);
}

/* qsort_r is not C11; a small insertion sort on indices is enough here. */
static void sort_by_y(size_t *ix, size_t n, const double (*x)[3]) {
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
static double L_at(const rjob *j, double s) {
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
static void side_views(gp_rep *r, gp_rfig *f, rside *v, size_t n, const double *D,
                       const char *title, const char *source) {
  FILE *dat = gp_rfig_dat(r, f);
  if (!dat) return;
  fprintf(dat, "# %s\n# one block per panel (gnuplot index k): x from the piston face, z, "
          "diameter, y\n", f->title);
  for (size_t k = 0; k < n; k++) {
    const gp_snapshot_frame *fr = &v[k].fr;
    size_t *ix = gp_malloc((fr->n ? fr->n : 1) * sizeof *ix, "side view order");
    for (size_t i = 0; i < fr->n; i++) ix[i] = i;
    sort_by_y(ix, fr->n, (const double (*)[3])fr->x);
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
static void side_size(size_t n, double xlen, double D, int *w, int *h) {
  *w = 1200;
  double ph = 1080.0 * D / xlen;
  if (ph < 24) ph = 24;
  *h = (int)(110 + n * (ph + 62));
}

/* Figure 1: up to six frames of job j's snapshot file. */
static void fig1(gp_rep *r, const rjob *j, const char *source) {
  gp_error e;
  const gp_params *p = &j->job.p;
  gp_snapshot_frame probe;
  size_t pick[NSIDE], n = 0;
  rside v[NSIDE];
  double D[NSIDE];
  char title[600];
  snprintf(title, sizeof title, "Figure 1: %s, side views%s", j->label, j->state);
  if (!j->snapfile[0]) {
    gp_rfig *f = gp_report_fig(r, "fig1", 100, 100, "Figure 1: side views of %s", j->label);
    gp_rfig_missing(r, f, "job %lld has no snapshots (its snapshot_s is empty; enqueue it with "
                    "--set \"snapshot_s=5, 10, 20\" to get them)", (long long)j->job.id);
    return;
  }
  if (gp_snapshot_read(j->snapfile, 0, &probe, &e) != GP_OK) {
    gp_rfig *f = gp_report_fig(r, "fig1", 100, 100, "Figure 1: side views of %s", j->label);
    gp_rfig_missing(r, f, "no snapshot frame readable: %s", e.msg);
    return;
  }
  size_t nf = probe.nframes;
  gp_snapshot_frame_free(&probe);
  for (size_t i = 0; i < NSIDE && i < nf; i++) {
    size_t k = nf <= NSIDE ? i : (size_t)llround((double)i * (double)(nf - 1) / (NSIDE - 1));
    if (n && pick[n - 1] == k) continue;
    pick[n++] = k;
  }
  size_t got = 0;
  double xmax = 0;
  for (size_t i = 0; i < n; i++) {
    if (gp_snapshot_read(j->snapfile, pick[i], &v[got].fr, &e) != GP_OK) {
      gp_report_note(r, "Figure 1: frame %zu of %s skipped: %s", pick[i] + 1, j->snapfile, e.msg);
      continue;
    }
    v[got].L = L_at(j, v[got].fr.piston);
    D[got] = p->D;
    if (isfinite(v[got].L) && v[got].L > 0)
      snprintf(v[got].title, sizeof v[got].title, "s = %.3g, L = %.3g", v[got].fr.piston,
               v[got].L);
    else
      snprintf(v[got].title, sizeof v[got].title, "s = %.3g", v[got].fr.piston);
    double far = v[got].fr.box[0] - v[got].fr.piston;
    if (far > xmax) xmax = far;
    got++;
  }
  int w, h;
  side_size(got ? got : 1, xmax + 2, p->D, &w, &h);
  gp_rfig *f = gp_report_fig(r, "fig1", w, h, "Figure 1: %s, side views (x-z) at %zu piston "
                             "displacements%s", j->label, got, j->state);
  if (!got) {
    gp_rfig_missing(r, f, "no frame of %s could be read", j->snapfile);
    return;
  }
  for (size_t i = 0; i < got; i++) v[i].xmax = xmax + 0.5;
  if (nf < NSIDE)
    gp_report_note(r, "Figure 1: the snapshot file holds %zu frame(s), the paper shows 6", nf);
  side_views(r, f, v, got, D, title, source);
  for (size_t i = 0; i < got; i++) gp_snapshot_frame_free(&v[i].fr);
}

/* ---- Figure 3 ------------------------------------------------------------- */

/* The samples Figure 3 shows: the first (t = 0) and those whose L is nearest
 * to 1/4, 1/2, 3/4 and all of the largest L. */
static size_t fig3_select(const rjob *j, size_t *sel) {
  size_t n = 0;
  double Lmax = 0;
  if (!j->ns) return 0;
  sel[n++] = 0;
  for (size_t i = 0; i < j->ns; i++)
    if (j->smp[i].P > Lmax) Lmax = j->smp[i].P;
  if (!(Lmax > 0)) return n;
  for (int q = 1; q <= 4; q++) {
    double target = Lmax * q / 4.0, best = INFINITY;
    size_t bi = 0;
    for (size_t i = 1; i < j->ns; i++) {
      double dd = fabs(j->smp[i].P - target);
      if (j->smp[i].P > 0 && dd < best) {
        best = dd;
        bi = i;
      }
    }
    if (bi && bi != sel[n - 1]) sel[n++] = bi;
  }
  return n;
}

static void sel_title(const rsmp *s, char *buf, size_t n) {
  if (s->P > 0) snprintf(buf, n, "L = %.3g (s = %.3g)", s->P, s->s);
  else snprintf(buf, n, "s = %.3g", s->s);
}

/* Panels A and C-I share the five profiles. */
typedef struct fig3ctx {
  gp_rep *r;
  const rjob *j;
  const char *source;
  size_t sel[NSEL], nsel;
  rprof pr[NSEL];
  double xmax; /* right end of the profile panels */
  char why[400]; /* why the profile panels cannot be drawn ("" when they can) */
} fig3ctx;

/* The title of a Figure 3 panel (what: enhanced-text markup, no user text). */
static void panel_head(FILE *gp, const char *panel, const char *what, const rjob *j) {
  fprintf(gp, "  set title \"Figure 3%s: %s\\n{/*0.85 %s%s}\"\n", panel, what, j->label,
          j->state);
}

/* A profile panel: field col (or sxx/syy/szz for E) of each selected sample
 * against x (or x / L for C). */
static void fig3_profiles(fig3ctx *c, const char *name, const char *panel, const char *what,
                          const char *ylabel, int col, const char *yrange, int over_L) {
  gp_rep *r = c->r;
  const rjob *j = c->j;
  gp_rfig *f = gp_report_fig(r, name, 720, 540, "Figure 3%s: %s, %s%s", panel, what, j->label,
                             j->state);
  if (c->why[0]) {
    gp_rfig_missing(r, f, "%s", c->why);
    return;
  }
  int stress = col == PSXX;
  size_t used = 0;
  double ymax = 0;
  for (size_t k = 0; k < c->nsel; k++) {
    const rsmp *s = &j->smp[c->sel[k]];
    if (over_L && !(s->P > 0.5)) continue;
    for (size_t i = 0; i < c->pr[k].n; i++)
      for (int q = 0; q < (stress ? 3 : 1); q++) {
        double v = c->pr[k].v[i][col + q];
        if (isfinite(v) && v > ymax && (over_L || c->pr[k].v[i][PX] <= c->xmax)) ymax = v;
      }
    used++;
  }
  if (!used || !(ymax > 0)) {
    gp_rfig_missing(r, f, over_L ? "no sample with a plug (L > 0.5) to scale x by"
                                 : "no positive values to draw");
    return;
  }
  FILE *dat = gp_rfig_dat(r, f);
  if (!dat) return;
  fprintf(dat, "# %s\n# one block per sample (gnuplot index k): %s %s\n", f->title,
          over_L ? "x/L" : "x", stress ? "sxx syy szz" : ylabel);
  FILE *gp = gp_rfig_script(r, f, c->source);
  if (!gp) {
    gp_rfig_done(r, f, dat, NULL);
    return;
  }
  panel_head(gp, panel, what, j);
  fprintf(gp, "  set xlabel \"%s\"\n  set ylabel \"%s\"\n", over_L ? "x / L" : "x", ylabel);
  if (stress) fprintf(gp, "  set logscale y\n  set format y \"10^{%%L}\"\n"
                      "  set yrange [%.6g:%.6g]\n", ymax * 1e-4, ymax * 3);
  else fprintf(gp, "  set yrange %s\n", yrange);
  fprintf(gp, "  set xrange [0:%.6g]\n", over_L ? 3.0 : c->xmax);
  fputs("  plot \\\n", gp);
  size_t block = 0;
  for (size_t k = 0; k < c->nsel; k++) {
    const rsmp *s = &j->smp[c->sel[k]];
    if (over_L && !(s->P > 0.5)) continue;
    char t[128];
    sel_title(s, t, sizeof t);
    fprintf(dat, "# sample %d (step %lld): %s\n", s->idx, (long long)s->step, t);
    for (size_t i = 0; i < c->pr[k].n; i++) {
      gp_dat_num(dat, over_L ? c->pr[k].v[i][PX] / s->P : c->pr[k].v[i][PX]);
      for (int q = 0; q < (stress ? 3 : 1); q++) {
        fputc(' ', dat);
        gp_dat_num(dat, c->pr[k].v[i][col + q]);
      }
      fputc('\n', dat);
    }
    fputs("\n\n", dat);
    const char *lc = SEL_COLOUR[k];
    fprintf(gp, "    '%s.dat' index %zu using 1:2 with lines lw 2 lc rgb \"%s\" title \"%s\", \\\n",
            name, block, lc, t);
    if (stress)
      fprintf(gp, "    '' index %zu using 1:3 with lines lw 2 dt 2 lc rgb \"%s\" notitle, \\\n"
              "    '' index %zu using 1:4 with lines lw 2 dt 3 lc rgb \"%s\" notitle, \\\n",
              block, lc, block, lc);
    block++;
  }
  if (stress)
    fputs("    keyentry with lines lw 2 dt 1 lc rgb \"#555555\" title \"σ_{xx}\", \\\n"
          "    keyentry with lines lw 2 dt 2 lc rgb \"#555555\" title \"σ_{yy}\", \\\n"
          "    keyentry with lines lw 2 dt 3 lc rgb \"#555555\" title \"σ_{zz}\", \\\n", gp);
  fputs("    NaN notitle\n", gp);
  gp_rfig_done(r, f, dat, gp);
}

/* Panel A: phi(x) of the five samples, their front fits and L. */
static void fig3a(fig3ctx *c) {
  gp_rep *r = c->r;
  const rjob *j = c->j;
  const gp_params *p = &j->job.p;
  gp_rfig *f = gp_report_fig(r, "fig3a", 720, 540, "Figure 3A: normalised packing fraction φ(x) "
                             "at five plug lengths, front fits and L, %s%s", j->label, j->state);
  if (c->why[0]) {
    gp_rfig_missing(r, f, "%s", c->why);
    return;
  }
  FILE *dat, *gp;
  if (!gp_rfig_open(r, f, c->source, &dat, &gp)) return;
  double nu_m = j->sum.nu_m, phi0 = j->sum.phi0;
  fprintf(dat, "# %s\n# phi = nu / nu_m, nu_m = %.17g; per sample three blocks (gnuplot index "
          "3k, 3k+1, 3k+2): x phi; the front fit phi = (b - x tan(theta)) / D; the point "
          "(L_direct, 0.9)\n",
          f->title, nu_m);
  panel_head(gp, "A", "normalised packing fraction φ = ν / ν_m", j);
  fprintf(gp, "  set xlabel \"x\"\n  set ylabel \"φ\"\n  set yrange [0:1.25]\n"
          "  set xrange [0:%.6g]\n  set key bottom left\n  plot \\\n", c->xmax);
  for (size_t k = 0; k < c->nsel; k++) {
    const rsmp *s = &j->smp[c->sel[k]];
    char t[128];
    sel_title(s, t, sizeof t);
    fprintf(dat, "# sample %d (step %lld): %s\n", s->idx, (long long)s->step, t);
    for (size_t i = 0; i < c->pr[k].n; i++) {
      gp_dat_num(dat, c->pr[k].v[i][PX]);
      fputc(' ', dat);
      gp_dat_num(dat, c->pr[k].v[i][PNU] / nu_m);
      fputc('\n', dat);
    }
    fputs("\n\n", dat);
    /* the regression line from phi = 1 to phi = phi0 (x >= 0), and L_direct */
    double x1 = isfinite(s->b) && s->tt > 0 ? fmax((s->b - p->D) / s->tt, 0) : NAN;
    double x0 = isfinite(x1) ? (s->b - phi0 * p->D) / s->tt : NAN;
    int fit = k > 0 && isfinite(x0) && x0 > x1 && s->P > 0;
    if (fit) {
      double a = fmax(x1 - 0.15 * (x0 - x1), 0), b = x0 + 0.15 * (x0 - x1);
      for (int q = 0; q < 2; q++) {
        double x = q ? b : a;
        gp_dat_num(dat, x);
        fputc(' ', dat);
        gp_dat_num(dat, (s->b - x * s->tt) / p->D);
        fputc('\n', dat);
      }
      fputs("\n\n", dat);
      gp_dat_num(dat, s->P);
      fputs(" 0.9\n\n\n", dat);
    } else {
      fputs("NaN NaN\n\n\nNaN NaN\n\n\n", dat);
    }
    fprintf(gp, "    'fig3a.dat' index %zu using 1:2 with lines lw 2 lc rgb \"%s\" "
            "title \"%s\", \\\n",
            3 * k, SEL_COLOUR[k], t);
    if (fit)
      fprintf(gp, "    '' index %zu using 1:2 with lines lw 2 dt 2 lc rgb \"" FIT_COLOUR "\" "
              "%s, \\\n    '' index %zu using 1:2 with points pt 7 ps 1.4 lc rgb \"%s\" "
              "notitle, \\\n",
              3 * k + 1, k == 1 ? "title \"front fit\"" : "notitle", 3 * k + 2, SEL_COLOUR[k]);
    if (fit && k == 1)
      fputs("    keyentry with points pt 7 ps 1.4 lc rgb \"#555555\" "
            "title \"L (φ last ≥ 0.9)\", \\\n", gp);
  }
  fprintf(gp, "    %.6g with lines dt 3 lc rgb \"#888888\" title \"φ_0 = %.3g\"\n", phi0, phi0);
  gp_rfig_done(r, f, dat, gp);
}

/* Least squares line L = a + b s over the samples with 2D <= L_direct <=
 * 10D (the summary's window and plug length: its Ls_slope); 0 when fewer
 * than 3. */
static int ls_fit(const rjob *j, double *a, double *b, double *s0, double *s1) {
  double D = j->job.p.D, ms = 0, mL = 0, sxx = 0, sxy = 0;
  size_t n = 0;
  *s0 = INFINITY;
  *s1 = -INFINITY;
  for (size_t i = 0; i < j->ns; i++) {
    const rsmp *s = &j->smp[i];
    if (!(s->P >= 2 * D && s->P <= 10 * D)) continue;
    ms += s->s;
    mL += s->P;
    n++;
    if (s->s < *s0) *s0 = s->s;
    if (s->s > *s1) *s1 = s->s;
  }
  if (n < 3) return 0;
  ms /= (double)n;
  mL /= (double)n;
  for (size_t i = 0; i < j->ns; i++) {
    const rsmp *s = &j->smp[i];
    if (!(s->P >= 2 * D && s->P <= 10 * D)) continue;
    sxx += (s->s - ms) * (s->s - ms);
    sxy += (s->s - ms) * (s->P - mL);
  }
  if (!(sxx > 0)) return 0;
  *b = sxy / sxx;
  *a = mL - *b * ms;
  return 1;
}

/* Panel B: L(s) (L_direct, the summary's plug length; the straight-line
 * front's L beside it), the fit and the mass-conservation line. */
static void fig3b(const fig3ctx *c) {
  gp_rep *r = c->r;
  const rjob *j = c->j;
  gp_rfig *f = gp_report_fig(r, "fig3b", 720, 540, "Figure 3B: plug length L against piston "
                             "displacement s, %s%s", j->label, j->state);
  size_t nP = 0, nfit = 0;
  double smax = 0, Lmax = 0;
  for (size_t i = 0; i < j->ns; i++) {
    const rsmp *q = &j->smp[i];
    if (q->s > smax) smax = q->s;
    if (q->P > 0) nP++;
    if (q->ok && q->L > 0) nfit++;
    if (q->P > Lmax) Lmax = q->P;
    if (q->ok && q->L > Lmax) Lmax = q->L;
  }
  if (!nP) {
    gp_rfig_missing(r, f, "no sample has a plug yet (L_direct > 0; %zu samples)", j->ns);
    return;
  }
  FILE *dat, *gp;
  if (!gp_rfig_open(r, f, c->source, &dat, &gp)) return;
  double phi0 = j->sum.has && isfinite(j->sum.phi0) ? j->sum.phi0 : j->job.p.phi0;
  double pred = phi0 / (1 - phi0), a, b, s0, s1;
  int fit = ls_fit(j, &a, &b, &s0, &s1);
  fprintf(dat, "# %s\n# block 0: s L_direct (samples with a plug: where phi last falls below "
          "0.9, from the piston)\n", f->title);
  for (size_t i = 0; i < j->ns; i++) {
    if (!(j->smp[i].P > 0)) continue;
    gp_dat_num(dat, j->smp[i].s);
    fputc(' ', dat);
    gp_dat_num(dat, j->smp[i].P);
    fputc('\n', dat);
  }
  fprintf(dat, "\n\n# block 1: least-squares line over 2D <= L_direct <= 10D: L = %.17g + "
          "%.17g s\n", fit ? a : NAN, fit ? b : NAN);
  if (fit) fprintf(dat, "%.17g %.17g\n%.17g %.17g\n", s0, a + b * s0, s1, a + b * s1);
  else fputs("NaN NaN\n", dat);
  fprintf(dat, "\n\n# block 2: mass conservation L = s phi0 / (1 - phi0), phi0 = %.17g\n"
          "0 0\n%.17g %.17g\n", phi0, smax, pred * smax);
  fputs("\n\n# block 3: s L (the straight-line front fit's, where defined)\n", dat);
  for (size_t i = 0; i < j->ns; i++) {
    if (!(j->smp[i].ok && j->smp[i].L > 0)) continue;
    fprintf(dat, "%.17g %.17g\n", j->smp[i].s, j->smp[i].L);
  }
  if (!nfit) fputs("NaN NaN\n", dat);
  panel_head(gp, "B", "plug length L(s)", j);
  fprintf(gp, "  set xlabel \"s\"\n  set ylabel \"L\"\n  set key top left\n"
          "  set xrange [0:%.6g]\n  set yrange [0:%.6g]\n", smax * 1.02, Lmax * 1.3);
  fputs("  plot 'fig3b.dat' index 0 using 1:2 with points pt 7 ps 1 lc rgb \"black\" "
        "title \"L (φ last ≥ 0.9)\", \\\n", gp);
  if (fit)
    fprintf(gp, "    '' index 1 using 1:2 with lines lw 2 lc rgb \"" FIT_COLOUR "\" "
            "title \"fit over 2D ≤ L ≤ 10D, slope %.3g\", \\\n", b);
  fprintf(gp, "    '' index 2 using 1:2 with lines lw 2 dt 2 lc rgb \"#555555\" "
          "title \"φ_0/(1 − φ_0) = %.3g\"%s\n", pred, nfit ? ", \\" : "");
  if (nfit)
    fputs("    '' index 3 using 1:2 with points pt 6 ps 0.8 lc rgb \"#888888\" "
          "title \"L of the straight-line front fit\"\n", gp);
  gp_rfig_done(r, f, dat, gp);
}

/* Panel D: sigma_n^p(s) on a log axis with the fitted model. */
static void fig3d(const fig3ctx *c) {
  gp_rep *r = c->r;
  const rjob *j = c->j;
  const gp_params *p = &j->job.p;
  gp_rfig *f = gp_report_fig(r, "fig3d", 720, 540, "Figure 3D: normal stress on the piston "
                             "σ_n^p(s), log axis, with the fitted model, %s%s", j->label,
                             j->state);
  size_t npos = 0;
  double ymax = 0, ymin = INFINITY, smax = 0;
  for (size_t i = 0; i < j->ns; i++) {
    double v = j->smp[i].sigma_p;
    if (!(v > 0) || !isfinite(v)) continue;
    npos++;
    if (v > ymax) ymax = v;
    if (v < ymin) ymin = v;
    if (j->smp[i].s > smax) smax = j->smp[i].s;
  }
  if (!npos) {
    gp_rfig_missing(r, f, "no sample with a positive piston stress yet (%zu samples)", j->ns);
    return;
  }
  FILE *dat, *gp;
  if (!gp_rfig_open(r, f, c->source, &dat, &gp)) return;
  int model = j->sum.has && isfinite(j->sum.Kz_fit) && isfinite(j->sum.nu_m) &&
              isfinite(j->sum.phi0) && isfinite(j->sum.theta_deg);
  double tt = model ? tan(j->sum.theta_deg * GP_PI / 180.0) : NAN;
  fprintf(dat, "# %s\n# block 0: s sigma_p L_direct (every sample with sigma_p > 0)\n", f->title);
  for (size_t i = 0; i < j->ns; i++) {
    double v = j->smp[i].sigma_p;
    if (!(v > 0) || !isfinite(v)) continue;
    gp_dat_num(dat, j->smp[i].s);
    fputc(' ', dat);
    gp_dat_num(dat, v);
    fputc(' ', dat);
    gp_dat_num(dat, j->smp[i].P);
    fputc('\n', dat);
  }
  fprintf(dat, "\n\n# block 1: s model(L) L, the model of sigma_xx(x = 0) with K_z = %.17g, "
          "nu_m = %.17g, phi0 = %.17g, theta = %.17g deg (samples with a front, L > 0)\n",
          model ? j->sum.Kz_fit : NAN, j->sum.nu_m, j->sum.phi0, j->sum.theta_deg);
  /* the fits pair sigma_p with the plug length at the middle of the
   * sample interval (docs/physics.md "Pairing sigma_n^p with L") */
  size_t nmod = 0;
  if (model)
    for (size_t i = 1; i < j->ns; i++) {
      double L = 0.5 * (j->smp[i - 1].P + j->smp[i].P);
      if (!(L > 0)) continue;
      double m = gp_model_sigma_p(p, j->sum.nu_m, j->sum.phi0, tt, j->sum.Kz_fit, L);
      if (!(m > 0) || !isfinite(m)) continue;
      fprintf(dat, "%.17g %.17g %.17g\n", j->smp[i].s, m, L);
      nmod++;
    }
  if (!nmod) fputs("NaN NaN NaN\n", dat);
  int meas = j->sum.has && isfinite(j->sum.Kz_fit_meas) && isfinite(j->sum.sigmaT) &&
             isfinite(j->sum.nu_m);
  fprintf(dat, "\n\n# block 2: s model(L) L with the measured sigma_T = %.17g, K_z = %.17g "
          "(the paper's recipe for I >= 0.1)\n", j->sum.sigmaT, meas ? j->sum.Kz_fit_meas : NAN);
  size_t nmeas = 0;
  if (meas)
    for (size_t i = 1; i < j->ns; i++) {
      double L = 0.5 * (j->smp[i - 1].P + j->smp[i].P);
      if (!(L > 0)) continue;
      double m = gp_model_sigma_p_T(p, j->sum.nu_m, j->sum.sigmaT, j->sum.Kz_fit_meas, L);
      if (!(m > 0) || !isfinite(m)) continue;
      fprintf(dat, "%.17g %.17g %.17g\n", j->smp[i].s, m, L);
      nmeas++;
    }
  if (!nmeas) fputs("NaN NaN NaN\n", dat);
  panel_head(gp, "D", "normal stress on the piston σ_n^p", j);
  fprintf(gp, "  set xlabel \"s\"\n  set ylabel \"σ_n^p\"\n  set logscale y\n"
          "  set format y \"10^{%%L}\"\n  set key top left\n  set xrange [0:%.6g]\n"
          "  set yrange [%.6g:%.6g]\n", smax * 1.02, fmax(ymin * 0.5, ymax * 1e-5), ymax * 3);
  fputs("  plot 'fig3d.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 lw 1.5 lc rgb "
        "\"black\" title \"measured\"", gp);
  if (nmod)
    fprintf(gp, ", \\\n    '' index 1 using 1:2 with lines lw 2 dt 2 lc rgb \"" FIT_COLOUR "\" "
            "title \"model, K_z = %.3g ± %.2g (fit for L ≥ 2D)\"", j->sum.Kz_fit,
            j->sum.Kz_fit_err);
  if (nmeas && p->I >= 0.1)
    fprintf(gp, ", \\\n    '' index 2 using 1:2 with lines lw 1.5 dt 3 lc rgb \"#d06000\" "
            "title \"with measured σ_T, K_z = %.3g ± %.2g\"", j->sum.Kz_fit_meas,
            j->sum.Kz_fit_meas_err);
  fputc('\n', gp);
  if (!nmod)
    gp_report_note(r, "Figure 3D: no model line: %s", !j->sum.has ? "the job has no summary yet"
                   : "the summary has no K_z fit (see grainpress show)");
  gp_rfig_done(r, f, dat, gp);
}

/* The job report: Figures 3 A-I and 1. */
static gp_rc job_figures(gp_rep *r, sqlite3 *d, const rjob *j, const char *source,
                         gp_error *err) {
  fig3ctx c;
  memset(&c, 0, sizeof c);
  c.r = r;
  c.j = j;
  c.source = source;
  c.nsel = fig3_select(j, c.sel);
  gp_rc rc = GP_OK;
  if (!j->nprof)
    snprintf(c.why, sizeof c.why, "%s", strcmp(j->job.state, "done")
             ? "the job is not done: its profiles are stored when it finishes"
             : "the job has no profile rows");
  else if (!j->sum.has || !(j->sum.nu_m > 0))
    snprintf(c.why, sizeof c.why, "the job has no summary (nu_m) to normalise by");
  for (size_t k = 0; k < c.nsel && !c.why[0]; k++) {
    if ((rc = rprof_load(d, j->job.id, j->smp[c.sel[k]].step, &c.pr[k], err)) != GP_OK) goto end;
    if (!c.pr[k].n) snprintf(c.why, sizeof c.why, "no profile rows for sample %d (step %lld)",
                             j->smp[c.sel[k]].idx, (long long)j->smp[c.sel[k]].step);
  }
  if (!c.why[0]) {
    double xend = 0, lu = 0;
    for (size_t k = 0; k < c.nsel; k++) {
      if (c.pr[k].n && c.pr[k].v[c.pr[k].n - 1][PX] > xend) xend = c.pr[k].v[c.pr[k].n - 1][PX];
      const rsmp *s = &j->smp[c.sel[k]];
      if (s->ok && isfinite(s->Lu) && s->Lu > lu) lu = s->Lu;
      if (s->P > lu) lu = s->P;
    }
    c.xmax = lu > 0 ? fmin(xend, lu + 4 * j->job.p.D) : xend;
  }
  fig3a(&c);
  fig3b(&c);
  fig3_profiles(&c, "fig3c", "C", "coordination number Z against x / L", "Z", PZ, "[0:*]", 1);
  fig3d(&c);
  fig3_profiles(&c, "fig3e", "E", "normal stresses σ_{xx} (solid), σ_{yy} (dashed), σ_{zz} "
                "(dotted), log axis", "σ", PSXX, "", 0);
  fig3_profiles(&c, "fig3f", "F", "apparent friction μ = |σ_{xz}| / σ_{zz}", "μ", PMU,
                "[0:1.2]", 0);
  fig3_profiles(&c, "fig3g", "G", "K_y = σ_{yy} / σ_{xx}", "K_y", PKY, "[0:1.6]", 0);
  fig3_profiles(&c, "fig3h", "H", "K_z = (σ_{zz} − ρ_p ν g D / 2) / σ_{xx}", "K_z", PKZ,
                "[0:1.6]", 0);
  fig3_profiles(&c, "fig3i", "I", "α: |x component| of the major principal stress direction",
                "α", PALPHA, "[0:1.05]", 0);
  if (c.why[0])
    gp_report_note(r, "Figure 3 A, C, E-I not drawn: %s; B and D show the %zu samples so far",
                   c.why, j->ns);
  fig1(r, j, source);
end:
  for (size_t k = 0; k < NSEL; k++) gp_free(c.pr[k].v);
  return rc;
}

/* ---- sweeps: Figures 5, 6, 7 and 4 ---------------------------------------- */

typedef struct rpoint {
  int64_t id;
  double D, phi0, I, phi0m, x;
  double v[24]; /* the summary columns of SWEEP_COLS (SNCOL of them) */
  double band_lo, band_hi;
} rpoint;

#define SWEEP_COLS "nu_m, theta_deg, theta_std, Kz_fit, Kz_fit_err, Kz, Kz_std, Ky, Ky_std, " \
                   "sigmaT, sigmaT_std, sigmaT_pred, Ls_slope, Ls_slope_err, Ls_predicted, " \
                   "Kz_fit_meas, Kz_fit_meas_err"
enum {
  SNU, STH, STHS, SKZF, SKZFE, SKZ, SKZS, SKY, SKYS, SST, SSTS, SSTP, SLS, SLSE, SLSP, SKZM,
  SKZME, SNCOL
};
_Static_assert(SNCOL <= 24, "rpoint.v holds the SWEEP_COLS");

/* The spread of phi over 5D..10D at t = 0, for Figure 7's prediction band. */
static double phi0_spread(sqlite3 *d, int64_t id, double D, double nu_m) {
  sqlite3_stmt *st = NULL;
  double sd = NAN;
  if (sqlite3_prepare_v2(d, "SELECT avg(p.nu), avg(p.nu * p.nu), count(*) FROM profile_data p "
                         "JOIN sample_data s ON s.job_id = p.job_id AND s.step = p.step "
                         "WHERE p.job_id = ?1 AND s.idx = 0 AND p.x BETWEEN ?2 AND ?3", -1, &st,
                         NULL) == SQLITE_OK) {
    sqlite3_bind_int64(st, 1, id);
    sqlite3_bind_double(st, 2, 5 * D);
    sqlite3_bind_double(st, 3, 10 * D);
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_int(st, 2) > 1) {
      double m = sqlite3_column_double(st, 0), m2 = sqlite3_column_double(st, 1);
      sd = sqrt(fmax(m2 - m * m, 0)) / nu_m;
    }
  }
  sqlite3_finalize(st);
  return sd;
}

static int cmp_x(const void *a, const void *b) {
  const rpoint *p = a, *q = b;
  return (p->x > q->x) - (p->x < q->x);
}

/* The series of one panel of Figures 5-7, each drawn only when it has a
 * value (gnuplot refuses a plot whose every point is undefined). */
typedef struct spanel {
  FILE *gp;
  const char *name;
  const rpoint *pt;
  size_t n;
  int nplotted;
} spanel;

static int has_value(const spanel *p, int k) {
  for (size_t i = 0; i < p->n; i++)
    if (isfinite(p->pt[i].v[k])) return 1;
  return 0;
}

/* Start a panel: title, y label, y range ("" for autoscale). */
static void panel_begin(spanel *p, char letter, const char *title, const char *ylabel,
                        const char *yrange) {
  /* headroom above the points for the key */
  fprintf(p->gp, "  set autoscale y\n  unset label 1\n  set title \"(%c) %s\"\n"
          "  set ylabel \"%s\"\n  set offsets 0, 0, graph 0.35, 0\n"
          "  set key top left opaque\n", letter, title, ylabel);
  if (yrange[0]) fprintf(p->gp, "  set yrange %s\n", yrange);
  p->nplotted = 0;
}

/* Value k (data column k + 3), with error bars from value kerr (< 0: none). */
static void panel_series(spanel *p, int k, int kerr, int pt, const char *colour,
                         const char *title) {
  if (!has_value(p, k)) return;
  if (!p->nplotted++) fprintf(p->gp, "  plot '%s.dat'", p->name);
  else fputs(", \\\n    ''", p->gp);
  if (kerr >= 0 && has_value(p, kerr))
    fprintf(p->gp, " using 1:%d:%d with yerrorbars", k + 3, kerr + 3);
  else fprintf(p->gp, " using 1:%d with points", k + 3);
  fprintf(p->gp, " pt %d ps 1.5 lw 1.5 lc rgb \"%s\" title \"%s\"", pt, colour, title);
}

/* End a panel; an empty one says why it is empty. */
static void panel_end(spanel *p, const char *empty) {
  if (p->nplotted) {
    fputc('\n', p->gp);
    return;
  }
  fprintf(p->gp, "  set yrange [0:1]\n  set label 1 \"%s\" at graph 0.5,0.5 center noenhanced\n"
          "  plot 2 notitle\n", empty);
}

static void sweep_figure(gp_rep *r, sqlite3 *d, const char *sweep, rpoint *pt, size_t n,
                         int which, size_t njobs, const char *source) {
  static const char *const NAMES[3] = {"fig5", "fig6", "fig7"};
  static const char *const XLAB[3] = {"D", "φ_0", "I"};
  static const char *const WHAT[3] = {"gap spacing D", "initial packing fraction φ_0",
                                      "inertial number I"};
  const char *name = NAMES[which];
  char sw[200];
  gp_gnuplot_text(sw, sizeof sw, sweep);
  char state[120] = "";
  if (n < njobs) snprintf(state, sizeof state, " [%zu of %zu jobs done, drawn from those]", n,
                          njobs);
  int seven = which == 2;
  gp_rfig *f = gp_report_fig(r, name, seven ? 1500 : 1100, 880, "Figure %d: descriptors against "
                             "the %s, sweep %s%s", 5 + which, WHAT[which], sweep, state);
  for (size_t i = 0; i < n; i++) {
    pt[i].x = which == 0 ? pt[i].D : which == 1 ? (isfinite(pt[i].phi0m) ? pt[i].phi0m : pt[i].phi0)
                                                : pt[i].I;
    if (seven) {
      double sd = phi0_spread(d, pt[i].id, pt[i].D, pt[i].v[SNU]);
      double p0 = pt[i].phi0m, lo = p0 - sd, hi = p0 + sd;
      pt[i].band_lo = isfinite(sd) && lo < 1 ? lo / (1 - lo) : pt[i].v[SLSP];
      pt[i].band_hi = isfinite(sd) && hi < 1 ? hi / (1 - hi) : pt[i].v[SLSP];
    } else {
      pt[i].band_lo = pt[i].band_hi = NAN;
    }
  }
  qsort(pt, n, sizeof *pt, cmp_x);
  FILE *dat, *gp;
  if (!gp_rfig_open(r, f, source, &dat, &gp)) return;
  fprintf(dat, "# %s\n# columns: x(%s) job_id " SWEEP_COLS " Ls_band_lo Ls_band_hi\n", f->title,
          which == 1 ? "phi0_measured" : which == 0 ? "D" : "I");
  double xmin = INFINITY, xmax = -INFINITY;
  for (size_t i = 0; i < n; i++) {
    gp_dat_num(dat, pt[i].x);
    fprintf(dat, " %lld", (long long)pt[i].id);
    for (int c = 0; c < SNCOL; c++) {
      fputc(' ', dat);
      gp_dat_num(dat, pt[i].v[c]);
    }
    fputc(' ', dat);
    gp_dat_num(dat, pt[i].band_lo);
    fputc(' ', dat);
    gp_dat_num(dat, pt[i].band_hi);
    fputc('\n', dat);
    if (pt[i].x < xmin) xmin = pt[i].x;
    if (pt[i].x > xmax) xmax = pt[i].x;
  }
  double span = xmax - xmin;
  fprintf(gp, "  set multiplot layout 2,%d title \"Figure %d: sweep %s, against the %s%s\" "
          "font \",13\"\n", seven ? 3 : 2, 5 + which, sw, WHAT[which], state);
  if (seven) fprintf(gp, "  set logscale x\n  set xrange [%.6g:%.6g]\n", xmin / 2, xmax * 2);
  else fprintf(gp, "  set xrange [%.6g:%.6g]\n", xmin - 0.12 * span, xmax + 0.12 * span);
  fprintf(gp, "  set xlabel \"%s\"\n  set key top left\n", XLAB[which]);
  spanel P = {gp, name, pt, n, 0};
  const char *none = "no values for these jobs: see the counts n_theta, n_K, n_fit in the "
                     "summary";
  char letter = 'A';
  panel_begin(&P, letter++, "plug solid fraction ν_m", "ν_m", "");
  panel_series(&P, SNU, -1, 7, "black", "");
  panel_end(&P, none);
  panel_begin(&P, letter++, "front angle θ (mean ± sd over 2D ≤ L ≤ 10D)", "θ (degrees)",
              "[0:*]");
  panel_series(&P, STH, STHS, 7, "black", "");
  panel_end(&P, none);
  if (seven) {
    panel_begin(&P, letter++, "slope of L(s) against incompressibility", "dL/ds", "[0:*]");
    if (has_value(&P, SLSP)) {
      fprintf(gp, "  plot '%s.dat' using 1:%d:%d with filledcurves fc rgb \"#99ccee\" "
              "fs transparent solid 0.5 title \"φ_0/(1 − φ_0) ± sd\", \\\n"
              "    '' using 1:%d with lines lc rgb \"#3388bb\" notitle", name, SNCOL + 3,
              SNCOL + 4, SLSP + 3);
      P.nplotted = 1;
    }
    panel_series(&P, SLS, SLSE, 7, "black", "measured slope");
    panel_end(&P, none);
  }
  panel_begin(&P, letter++, "Janssen coefficients", "K", "[0:*]");
  panel_series(&P, SKZF, SKZFE, 2, "#0000d0", "K_z fitted (σ_n^p)");
  if (seven) panel_series(&P, SKZM, SKZME, 1, "#d06000", "K_z fitted, measured σ_T");
  panel_series(&P, SKZ, SKZS, 7, "black", "K_z measured");
  panel_series(&P, SKY, SKYS, 9, "#d00000", "K_y measured");
  panel_end(&P, none);
  panel_begin(&P, letter++, "threshold stress σ_T", "σ_T", "");
  panel_series(&P, SST, SSTS, 7, "black", "measured σ_{xx}(L)");
  panel_series(&P, SSTP, -1, 2, "#0000d0", "predicted");
  panel_end(&P, none);
  gp_rfig_done(r, f, dat, gp);
}

/* Figure 4: the frame nearest to L = 4D of each job with snapshots. */
static void fig4(gp_rep *r, rjob *jobs, size_t nj, const char *sweep, const char *source) {
  rside *v = gp_calloc(nj ? nj : 1, sizeof *v, "fig4 views");
  double *D = gp_calloc(nj ? nj : 1, sizeof *D, "fig4 gaps");
  size_t n = 0, nsnap = 0;
  gp_error e;
  double wmax = 0;
  for (size_t i = 0; i < nj; i++) {
    rjob *j = &jobs[i];
    if (!j->snapfile[0]) continue;
    nsnap++;
    double D4 = 4 * j->job.p.D, s4 = NAN, best = INFINITY;
    for (size_t k = 0; k < j->ns; k++) /* the first sample past L = 4D, else the largest L */
      if (j->smp[k].P > 0) {
        double dd = j->smp[k].P >= D4 ? 0 : D4 - j->smp[k].P;
        if (dd < best) {
          best = dd;
          s4 = j->smp[k].s;
        }
        if (dd == 0) break;
      }
    gp_snapshot_frame probe;
    if (gp_snapshot_read(j->snapfile, 0, &probe, &e) != GP_OK) {
      gp_report_note(r, "Figure 4: job %lld: %s", (long long)j->job.id, e.msg);
      continue;
    }
    size_t nf = probe.nframes, pick = 0;
    double bd = INFINITY;
    gp_snapshot_frame_free(&probe);
    for (size_t k = 0; k < nf && isfinite(s4); k++) { /* nearest frame to s4 */
      gp_snapshot_frame fr;
      if (gp_snapshot_read(j->snapfile, k, &fr, &e) != GP_OK) continue;
      if (fabs(fr.piston - s4) < bd) {
        bd = fabs(fr.piston - s4);
        pick = k;
      }
      gp_snapshot_frame_free(&fr);
    }
    if (!isfinite(s4)) pick = nf - 1;
    if (gp_snapshot_read(j->snapfile, pick, &v[n].fr, &e) != GP_OK) {
      gp_report_note(r, "Figure 4: job %lld: %s", (long long)j->job.id, e.msg);
      continue;
    }
    v[n].L = L_at(j, v[n].fr.piston);
    D[n] = j->job.p.D;
    snprintf(v[n].title, sizeof v[n].title, "job %lld, D = %g: s = %.3g, L = %.3g = %.2g D%s",
             (long long)j->job.id, D[n], v[n].fr.piston, v[n].L, v[n].L / D[n],
             strcmp(j->job.state, "done") ? " (running)" : "");
    v[n].xmax = fmin(v[n].fr.box[0] - v[n].fr.piston + 0.5, 12 * D[n]);
    if (v[n].xmax / D[n] > wmax) wmax = v[n].xmax / D[n];
    n++;
  }
  int w, h;
  side_size(n ? n : 1, wmax + 1.5, 1, &w, &h);
  gp_rfig *f = gp_report_fig(r, "fig4", w, h, "Figure 4: side views at L = 4D (or the nearest "
                             "frame) for each gap, sweep %s", sweep);
  if (!nsnap)
    gp_rfig_missing(r, f, "no job of sweep %s has snapshots (enqueue with --set "
                    "\"snapshot_s=...\" to get them)", sweep);
  else if (!n)
    gp_rfig_missing(r, f, "no snapshot file of sweep %s could be read", sweep);
  else {
    char title[300], sw[200];
    gp_gnuplot_text(sw, sizeof sw, sweep);
    snprintf(title, sizeof title, "Figure 4: sweep %s, side views near L = 4D", sw);
    side_views(r, f, v, n, D, title, source);
  }
  for (size_t i = 0; i < n; i++) gp_snapshot_frame_free(&v[i].fr);
  gp_free(v);
  gp_free(D);
}

static int job_report(const char *db, int64_t id, const char *out);

/* The sweep report (report --sweep). */
int gp_report_sweep(const char *db, const char *sweep, const char *out, int with_jobs) {
  gp_queue *q = NULL;
  gp_error e;
  gp_rep rep;
  int code = GP_EXIT_OK, began = 0;
  rpoint *pt = NULL;
  rjob *jobs = NULL;
  int64_t *ids = NULL;
  size_t nj = 0, np = 0;
  sqlite3_stmt *st = NULL;
  memset(&rep, 0, sizeof rep);
  if (gp_queue_open(db, 1, &q, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    return gp_exit_code(e.rc);
  }
  sqlite3 *d = gp_queue_db(q);
  if (sqlite3_prepare_v2(d, "SELECT id FROM jobs WHERE sweep = ?1 ORDER BY id", -1, &st, NULL) !=
      SQLITE_OK)
    goto dberr;
  sqlite3_bind_text(st, 1, sweep, -1, SQLITE_TRANSIENT);
  while (sqlite3_step(st) == SQLITE_ROW) {
    ids = gp_realloc(ids, (nj + 1) * sizeof *ids, "sweep ids");
    ids[nj++] = sqlite3_column_int64(st, 0);
  }
  sqlite3_finalize(st);
  st = NULL;
  if (!nj) {
    fprintf(stderr, "grainpress report: sweep '%s': no such sweep in %s (no job has that sweep "
            "label; see grainpress query \"SELECT DISTINCT sweep FROM jobs\"); nothing written\n",
            sweep, db);
    code = GP_EXIT_USAGE;
    goto end;
  }
  if (sqlite3_prepare_v2(d, "SELECT job_id, D, phi0, I, phi0_measured, " SWEEP_COLS
                         " FROM summary WHERE sweep = ?1 ORDER BY job_id", -1, &st, NULL) !=
      SQLITE_OK)
    goto dberr;
  sqlite3_bind_text(st, 1, sweep, -1, SQLITE_TRANSIENT);
  pt = gp_calloc(nj, sizeof *pt, "sweep points");
  while (sqlite3_step(st) == SQLITE_ROW && np < nj) {
    rpoint *p = &pt[np++];
    p->id = sqlite3_column_int64(st, 0);
    p->D = col_d(st, 1);
    p->phi0 = col_d(st, 2);
    p->I = col_d(st, 3);
    p->phi0m = col_d(st, 4);
    for (int c = 0; c < SNCOL; c++) p->v[c] = col_d(st, 5 + c);
  }
  sqlite3_finalize(st);
  st = NULL;
  if (!np) {
    fprintf(stderr, "grainpress report: sweep '%s': none of its %zu job(s) is done yet: nothing "
            "to report (grainpress status); nothing written\n", sweep, nj);
    code = GP_EXIT_USAGE;
    goto end;
  }
  jobs = gp_calloc(nj, sizeof *jobs, "sweep jobs");
  for (size_t i = 0; i < nj; i++) {
    int found;
    if (rjob_load(q, ids[i], &jobs[i], &found, &e) != GP_OK) {
      fprintf(stderr, "grainpress report: %s\n", e.msg);
      code = gp_exit_code(e.rc);
      goto end;
    }
  }
  if (gp_report_begin(&rep, out, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    code = GP_EXIT_IO;
    goto end;
  }
  began = 1;
  char source[4200];
  snprintf(source, sizeof source, "sweep %.100s of %.4000s", sweep, db);
  /* which parameter varies: the one with the most distinct values (D, phi0, I) */
  size_t ndist[3] = {0, 0, 0};
  for (int w = 0; w < 3; w++)
    for (size_t i = 0; i < np; i++) {
      double xi = w == 0 ? pt[i].D : w == 1 ? pt[i].phi0 : pt[i].I;
      int seen = 0;
      for (size_t k = 0; k < i && !seen; k++)
        seen = (w == 0 ? pt[k].D : w == 1 ? pt[k].phi0 : pt[k].I) == xi;
      if (!seen) ndist[w]++;
    }
  int which = 0;
  for (int w = 1; w < 3; w++)
    if (ndist[w] > ndist[which]) which = w;
  static const char *const PN[3] = {"D", "phi0", "I"};
  if (ndist[which] < 2) {
    gp_rfig *f = gp_report_fig(&rep, "fig5", 100, 100, "Figures 5-7: descriptors against D, "
                               "phi0 or I, sweep %s", sweep);
    gp_rfig_missing(&rep, f, "the %zu done job(s) of sweep %s do not vary D, phi0 or I (a sweep "
                    "with one job, or seeds only): Figures 5-7 need two values or more", np,
                    sweep);
  } else {
    for (int w = 0; w < 3; w++)
      if (w != which && ndist[w] > 1)
        gp_report_note(&rep, "%s varies too in sweep %s (%zu values); the figure is drawn "
                       "against %s", PN[w], sweep, ndist[w], PN[which]);
    sweep_figure(&rep, d, sweep, pt, np, which, nj, source);
  }
  fig4(&rep, jobs, nj, sweep, source);
  /* tables */
  gp_report_table(&rep, d, "Jobs of the sweep", "SELECT id, state, D, W, phi0, I, seed, s_max, "
                  "coalesce(mu_t_wall, mu_t) AS mu_t_wall, coalesce(mu_t_piston, mu_t) AS "
                  "mu_t_piston, snapshot_s, (SELECT count(*) FROM sample_data s WHERE s.job_id "
                  "= jobs.id) AS samples FROM jobs WHERE sweep = ?1 ORDER BY id", 0, sweep, 0);
  gp_report_table(&rep, d, "Summary (view summary)", "SELECT job_id, D, W, phi0, I, nu_m, "
                  "phi0_measured, theta_deg, theta_std, Ls_slope, Ls_predicted, Ky, Ky_std, Kz, "
                  "Kz_std, Kz_fit, Kz_fit_err, sigmaT, sigmaT_std, sigmaT_pred, alpha, Z, "
                  "max_overlap, n_samples FROM summary WHERE sweep = ?1 ORDER BY D, phi0, I, "
                  "job_id", 0, sweep, 0);
  /* the walls' page, when the sweep's jobs set their friction */
  int wc = gp_report_walls(d, sweep, out, source, rep.html);
  if (wc > code) code = wc;
  if (with_jobs) {
    fputs("<div>\n<h2>Job reports</h2>\n<ul>\n", rep.html);
    for (size_t i = 0; i < np; i++) {
      char sub[2300], idx[2400];
      snprintf(sub, sizeof sub, "%s/job-%lld", out, (long long)pt[i].id);
      int c = job_report(db, pt[i].id, sub);
      if (c > code) code = c;
      snprintf(idx, sizeof idx, "%s/index.html", sub);
      struct stat sb;
      if (stat(idx, &sb) == 0)
        fprintf(rep.html, "<li><a href=\"job-%lld/index.html\">job %lld</a>: Figures 3 and 1"
                "</li>\n", (long long)pt[i].id, (long long)pt[i].id);
    }
    fputs("</ul>\n</div>\n", rep.html);
  }
  if (gp_report_draw(&rep)) code = code > GP_EXIT_FAIL ? code : GP_EXIT_FAIL;
  char title[300];
  snprintf(title, sizeof title, "grainpress report: sweep %s (%zu of %zu jobs done)", sweep, np,
           nj);
  if (gp_report_index(&rep, title, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    code = GP_EXIT_IO;
  }
  goto end;
dberr:
  code = (db_error(d, &e, "report"), fprintf(stderr, "grainpress report: %s\n", e.msg),
          GP_EXIT_DB);
end:
  if (began) {
    size_t nd = 0;
    for (size_t i = 0; i < rep.nfig; i++) nd += rep.fig[i].drawn;
    if (code != GP_EXIT_IO)
      printf("%s/index.html\n", out);
    fprintf(stderr, "grainpress report: sweep %s: %zu of %zu figure(s) drawn in %s\n", sweep, nd,
            rep.nfig, out);
  }
  sqlite3_finalize(st);
  if (jobs)
    for (size_t i = 0; i < nj; i++) rjob_free(&jobs[i]);
  gp_free(jobs);
  gp_free(pt);
  gp_free(ids);
  gp_report_free(&rep);
  gp_queue_close(q);
  return code;
}

/* The job report (report --job). */
static int job_report(const char *db, int64_t id, const char *out) {
  gp_queue *q = NULL;
  gp_error e;
  gp_rep rep;
  rjob j;
  int found = 0, code = GP_EXIT_OK, began = 0;
  memset(&rep, 0, sizeof rep);
  memset(&j, 0, sizeof j);
  if (gp_queue_open(db, 1, &q, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    return gp_exit_code(e.rc);
  }
  if (rjob_load(q, id, &j, &found, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    code = gp_exit_code(e.rc);
    goto end;
  }
  if (!found) {
    fprintf(stderr, "grainpress report: job %lld: no such job in %s; nothing written\n",
            (long long)id, db);
    code = GP_EXIT_USAGE;
    goto end;
  }
  if (!j.ns) {
    fprintf(stderr, "grainpress report: job %lld is %s and has no samples yet: nothing to "
            "report; nothing written\n", (long long)id, j.job.state);
    code = GP_EXIT_USAGE;
    goto end;
  }
  if (gp_report_begin(&rep, out, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    code = GP_EXIT_IO;
    goto end;
  }
  began = 1;
  if (j.state[0])
    gp_report_note(&rep, "job %lld is %s: drawn from the %zu samples so far (s = %.3g of %g); "
                   "run the report again later for more", (long long)id, j.job.state, j.ns,
                   j.smp[j.ns - 1].s, j.job.p.s_max);
  char source[4200];
  snprintf(source, sizeof source, "job %lld of %.4000s", (long long)id, db);
  sqlite3 *d = gp_queue_db(q);
  if (job_figures(&rep, d, &j, source, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    code = gp_exit_code(e.rc);
  }
  gp_report_table(&rep, d, "Job", "SELECT id, state, sweep, D, W, X, phi0, I, seed, dt, "
                  "t_settle, s_max, L_stop, sample_ds, cg_width, cg_dx, d_min, nu_ref, k_n, "
                  "gamma_n, k_t, mu_t, coalesce(mu_t_wall, mu_t) AS mu_t_wall, "
                  "coalesce(mu_t_piston, mu_t) AS mu_t_piston, k_r, mu_r, mu_r_wall, "
                  "integrator, snapshot_s, snapshots, progress_s, (SELECT count(*) FROM "
                  "sample_data WHERE job_id = ?1) AS samples FROM jobs WHERE id = ?1", id, NULL, 1);
  gp_report_table(&rep, d, "Summary", "SELECT * FROM summary WHERE job_id = ?1", id, NULL, 1);
  if (gp_report_draw(&rep) && code == GP_EXIT_OK) code = GP_EXIT_FAIL;
  char title[600];
  snprintf(title, sizeof title, "grainpress report: %s%s", j.label, j.state);
  if (gp_report_index(&rep, title, &e) != GP_OK) {
    fprintf(stderr, "grainpress report: %s\n", e.msg);
    code = GP_EXIT_IO;
  }
end:
  if (began) {
    size_t nd = 0;
    for (size_t i = 0; i < rep.nfig; i++) nd += rep.fig[i].drawn;
    if (code != GP_EXIT_IO) printf("%s/index.html\n", out);
    fprintf(stderr, "grainpress report: job %lld: %zu of %zu figure(s) drawn in %s\n",
            (long long)id, nd, rep.nfig, out);
  }
  rjob_free(&j);
  gp_report_free(&rep);
  gp_queue_close(q);
  return code;
}

/* ---- the command ------------------------------------------------------------ */

static const char REPORT_HELP[] =
    "usage: grainpress report [--db PATH] --job ID --out DIR\n"
    "       grainpress report [--db PATH] --sweep NAME [--with-jobs] --out DIR\n"
    "       grainpress report [--db PATH] --paper [--min-plug F] [--out DIR]\n"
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
       .rule = "must be a plug length in units of D, in [0, 1e5]", .count = &has_min_plug}};
  gp_cmdline cl = {.cmd = "report", .help = REPORT_HELP, .opts = opts,
                   .nopts = sizeof opts / sizeof opts[0]};
  if (gp_args_done(gp_args_parse(&cl, argc, argv), &code)) return code;
  if (paper && (has_job || sweep || with_jobs))
    return gp_usage_error("report", "%s", "--paper goes without --job, --sweep and --with-jobs");
  if (has_min_plug && !paper)
    return gp_usage_error("report", "%s", "--min-plug goes with --paper");
  if (paper) {
    struct stat pb;
    if (stat(db, &pb) != 0) {
      gp_error e;
      gp_error_set(&e, GP_ERR_DB, "report: database %s: %s; nothing written", db,
                   strerror(errno));
      return gp_report(&e);
    }
    return gp_report_paper(db, out && *out ? out : NULL, min_plug);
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
  if (sweep) return gp_report_sweep(db, sweep, out, with_jobs);
  return job_report(db, (int64_t)id, out);
}
