/* report/fig_job.c: a job's report (`grainpress report --job`): Figure 3
 * A-I (fig3a..fig3i: phi, L(s), Z, sigma_n^p, stresses, mu, K_y, K_z,
 * alpha) and Figure 1 (fig1: side views x-z at up to six piston
 * displacements, from snapshots).  A running job is drawn with what the
 * database holds so far (its samples; profiles and summary come when it
 * finishes), and the titles say so.  Data from load.c; files, gnuplot and
 * HTML are page.c's. */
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
    v[got].L = gp_rjob_L_at(j, v[got].fr.piston);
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
  gp_side_size(got ? got : 1, xmax + 2, p->D, &w, &h);
  gp_rfig *f = gp_report_fig(r, "fig1", w, h, "Figure 1: %s, side views (x-z) at %zu piston "
                             "displacements%s", j->label, got, j->state);
  if (!got) {
    gp_rfig_missing(r, f, "no frame of %s could be read", j->snapfile);
    return;
  }
  for (size_t i = 0; i < got; i++) v[i].xmax = xmax + 0.5;
  if (nf < NSIDE)
    gp_report_note(r, "Figure 1: the snapshot file holds %zu frame(s), the paper shows 6", nf);
  gp_side_views(r, f, v, got, D, title, source);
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
    if ((rc = gp_rprof_load(d, j->job.id, j->smp[c.sel[k]].step, &c.pr[k], err)) != GP_OK) goto end;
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

/* The job report (report --job). */
gp_rc gp_report_job(const char *db, int64_t id, const char *out, gp_report_out *res,
                    gp_error *err) {
  gp_queue *q = NULL;
  gp_error e;
  gp_rep rep;
  rjob j;
  int found = 0;
  gp_rc rc = GP_OK;
  memset(&rep, 0, sizeof rep);
  memset(&j, 0, sizeof j);
  gp_report_out_init(res, GP_REPORT_JOB, id, NULL);
  if (gp_queue_open(db, 1, &q, &e) != GP_OK || gp_rjob_load(q, id, &j, &found, &e) != GP_OK) {
    rc = gp_report_out_error(res, &e, err);
    goto end;
  }
  if (!found) {
    gp_error_set(&e, GP_ERR_INVALID, "job %lld: no such job in %s; nothing written",
                 (long long)id, db);
    rc = gp_report_out_error(res, &e, err);
    goto end;
  }
  if (!j.ns) {
    gp_error_set(&e, GP_ERR_INVALID, "job %lld is %s and has no samples yet: nothing to report; "
                 "nothing written", (long long)id, j.job.state);
    rc = gp_report_out_error(res, &e, err);
    goto end;
  }
  if (gp_report_begin(&rep, out, res, &e) != GP_OK) {
    rc = gp_report_out_error(res, &e, err);
    goto end;
  }
  if (j.state[0])
    gp_report_note(&rep, "job %lld is %s: drawn from the %zu samples so far (s = %.3g of %g); "
                   "run the report again later for more", (long long)id, j.job.state, j.ns,
                   j.smp[j.ns - 1].s, j.job.p.s_max);
  char source[4200];
  snprintf(source, sizeof source, "job %lld of %.4000s", (long long)id, db);
  sqlite3 *d = gp_queue_db(q);
  if (job_figures(&rep, d, &j, source, &e) != GP_OK) rc = gp_report_out_error(res, &e, err);
  gp_report_table(&rep, d, "Job", "SELECT id, state, sweep, D, W, X, phi0, I, seed, dt, "
                  "t_settle, s_max, L_stop, sample_ds, cg_width, cg_dx, d_min, nu_ref, k_n, "
                  "gamma_n, k_t, mu_t, coalesce(mu_t_wall, mu_t) AS mu_t_wall, "
                  "coalesce(mu_t_piston, mu_t) AS mu_t_piston, k_r, mu_r, mu_r_wall, "
                  "integrator, snapshot_s, snapshots, progress_s, (SELECT count(*) FROM "
                  "sample_data WHERE job_id = ?1) AS samples FROM jobs WHERE id = ?1", id, NULL, 1);
  gp_report_table(&rep, d, "Summary", "SELECT * FROM summary WHERE job_id = ?1", id, NULL, 1);
  gp_report_draw(&rep);
  char title[600];
  snprintf(title, sizeof title, "grainpress report: %s%s", j.label, j.state);
  if (gp_report_index(&rep, title, &e) != GP_OK) rc = gp_report_out_error(res, &e, err);
end:
  gp_rjob_free(&j);
  gp_report_free(&rep);
  gp_queue_close(q);
  return rc;
}
