/* report/fig_sweep.c: a sweep's report (`grainpress report --sweep`):
 * Figure 5, 6 or 7 (fig5/fig6/fig7: nu_m, theta, K, sigma_T and for I the
 * L(s) slope, against the parameter the sweep varies), Figure 4 (fig4:
 * side views at L = 4D, from snapshots), for a sweep that sets the walls'
 * friction the walls' page (walls.c), and with_jobs each job's report
 * (fig_job.c).  Data from load.c; files, gnuplot and HTML are page.c's. */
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
#include "report/walls.h"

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
    v[n].L = gp_rjob_L_at(j, v[n].fr.piston);
    D[n] = j->job.p.D;
    snprintf(v[n].title, sizeof v[n].title, "job %lld, D = %g: s = %.3g, L = %.3g = %.2g D%s",
             (long long)j->job.id, D[n], v[n].fr.piston, v[n].L, v[n].L / D[n],
             strcmp(j->job.state, "done") ? " (running)" : "");
    v[n].xmax = fmin(v[n].fr.box[0] - v[n].fr.piston + 0.5, 12 * D[n]);
    if (v[n].xmax / D[n] > wmax) wmax = v[n].xmax / D[n];
    n++;
  }
  int w, h;
  gp_side_size(n ? n : 1, wmax + 1.5, 1, &w, &h);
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
    gp_side_views(r, f, v, n, D, title, source);
  }
  for (size_t i = 0; i < n; i++) gp_snapshot_frame_free(&v[i].fr);
  gp_free(v);
  gp_free(D);
}

/* Figures 5-7: the sweep's descriptors against the parameter it varies
 * (the one of D, phi0, I with the most distinct values), or why not. */
static void sweep_descriptors(gp_rep *rep, sqlite3 *d, const char *sweep, rpoint *pt, size_t np,
                              size_t nj, const char *source) {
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
    gp_rfig *f = gp_report_fig(rep, "fig5", 100, 100, "Figures 5-7: descriptors against D, "
                               "phi0 or I, sweep %s", sweep);
    gp_rfig_missing(rep, f, "the %zu done job(s) of sweep %s do not vary D, phi0 or I (a sweep "
                    "with one job, or seeds only): Figures 5-7 need two values or more", np,
                    sweep);
  } else {
    for (int w = 0; w < 3; w++)
      if (w != which && ndist[w] > 1)
        gp_report_note(rep, "%s varies too in sweep %s (%zu values); the figure is drawn "
                       "against %s", PN[w], sweep, ndist[w], PN[which]);
    sweep_figure(rep, d, sweep, pt, np, which, nj, source);
  }
}

/* The sweep's tables: its jobs and their summary rows. */
static void sweep_tables(gp_rep *rep, sqlite3 *d, const char *sweep) {
  gp_report_table(rep, d, "Jobs of the sweep", "SELECT id, state, D, W, phi0, I, seed, s_max, "
                  "coalesce(mu_t_wall, mu_t) AS mu_t_wall, coalesce(mu_t_piston, mu_t) AS "
                  "mu_t_piston, snapshot_s, (SELECT count(*) FROM sample_data s WHERE s.job_id "
                  "= jobs.id) AS samples FROM jobs WHERE sweep = ?1 ORDER BY id", 0, sweep, 0);
  gp_report_table(rep, d, "Summary (view summary)", "SELECT job_id, D, W, phi0, I, nu_m, "
                  "phi0_measured, theta_deg, theta_std, Ls_slope, Ls_predicted, Ky, Ky_std, Kz, "
                  "Kz_std, Kz_fit, Kz_fit_err, sigmaT, sigmaT_std, sigmaT_pred, alpha, Z, "
                  "max_overlap, n_samples FROM summary WHERE sweep = ?1 ORDER BY D, phi0, I, "
                  "job_id", 0, sweep, 0);
}

/* With --with-jobs: each done job's report in out/job-ID/, a part of
 * res, and a link to it.  Returns the last of their errors (in err), or rc
 * when none failed. */
static gp_rc sweep_job_reports(gp_rep *rep, const char *db, const char *out, const rpoint *pt,
                               size_t np, gp_report_out *res, gp_rc rc, gp_error *err) {
  fputs("<div>\n<h2>Job reports</h2>\n<ul>\n", rep->html);
  for (size_t i = 0; i < np; i++) {
    char sub[2300], idx[2400];
    snprintf(sub, sizeof sub, "%s/job-%lld", out, (long long)pt[i].id);
    gp_error e;
    if (gp_report_job(db, pt[i].id, sub, gp_report_out_part(res), &e) != GP_OK) {
      rc = e.rc;
      if (err) *err = e;
    }
    snprintf(idx, sizeof idx, "%s/index.html", sub);
    struct stat sb;
    if (stat(idx, &sb) == 0)
      fprintf(rep->html, "<li><a href=\"job-%lld/index.html\">job %lld</a>: Figures 3 and 1"
              "</li>\n", (long long)pt[i].id, (long long)pt[i].id);
  }
  fputs("</ul>\n</div>\n", rep->html);
  return rc;
}

/* The sweep report (report --sweep). */
gp_rc gp_report_sweep(const char *db, const char *sweep, const char *out, int with_jobs,
                      gp_report_out *res, gp_error *err) {
  gp_queue *q = NULL;
  gp_error e;
  gp_rep rep;
  gp_rc rc = GP_OK;
  rpoint *pt = NULL;
  rjob *jobs = NULL;
  int64_t *ids = NULL;
  size_t nj = 0, np = 0;
  sqlite3_stmt *st = NULL;
  memset(&rep, 0, sizeof rep);
  gp_report_out_init(res, GP_REPORT_SWEEP, 0, sweep);
  if (gp_queue_open(db, 1, &q, &e) != GP_OK) {
    rc = gp_report_out_error(res, &e, err);
    goto end;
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
    gp_error_set(&e, GP_ERR_INVALID, "sweep '%s': no such sweep in %s (no job has that sweep "
                 "label; see grainpress query \"SELECT DISTINCT sweep FROM jobs\"); nothing "
                 "written", sweep, db);
    rc = gp_report_out_error(res, &e, err);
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
    p->D = gp_rcol_d(st, 1);
    p->phi0 = gp_rcol_d(st, 2);
    p->I = gp_rcol_d(st, 3);
    p->phi0m = gp_rcol_d(st, 4);
    for (int c = 0; c < SNCOL; c++) p->v[c] = gp_rcol_d(st, 5 + c);
  }
  sqlite3_finalize(st);
  st = NULL;
  if (!np) {
    gp_error_set(&e, GP_ERR_INVALID, "sweep '%s': none of its %zu job(s) is done yet: nothing "
                 "to report (grainpress status); nothing written", sweep, nj);
    rc = gp_report_out_error(res, &e, err);
    goto end;
  }
  jobs = gp_calloc(nj, sizeof *jobs, "sweep jobs");
  for (size_t i = 0; i < nj; i++) {
    int found;
    if (gp_rjob_load(q, ids[i], &jobs[i], &found, &e) != GP_OK) {
      rc = gp_report_out_error(res, &e, err);
      goto end;
    }
  }
  if (gp_report_begin(&rep, out, res, &e) != GP_OK) {
    rc = gp_report_out_error(res, &e, err);
    goto end;
  }
  char source[4200];
  snprintf(source, sizeof source, "sweep %.100s of %.4000s", sweep, db);
  sweep_descriptors(&rep, d, sweep, pt, np, nj, source);
  fig4(&rep, jobs, nj, sweep, source);
  sweep_tables(&rep, d, sweep);
  /* the walls' page, when the sweep's jobs set their friction */
  if (gp_report_walls(d, sweep, out, source, rep.html, res, &e) != GP_OK) {
    rc = e.rc;
    if (err) *err = e;
  }
  if (with_jobs) rc = sweep_job_reports(&rep, db, out, pt, np, res, rc, err);
  gp_report_draw(&rep);
  char title[300];
  snprintf(title, sizeof title, "grainpress report: sweep %s (%zu of %zu jobs done)", sweep, np,
           nj);
  if (gp_report_index(&rep, title, &e) != GP_OK) rc = gp_report_out_error(res, &e, err);
  goto end;
dberr:
  gp_rdb_error(d, &e, "report");
  rc = gp_report_out_error(res, &e, err);
end:
  sqlite3_finalize(st);
  if (jobs)
    for (size_t i = 0; i < nj; i++) gp_rjob_free(&jobs[i]);
  gp_free(jobs);
  gp_free(pt);
  gp_free(ids);
  gp_report_free(&rep);
  gp_queue_close(q);
  return rc;
}
