/* report/walls.c: the walls' page of a sweep report (walls.h).  Each
 * figure against the walls' sliding friction, mu_w = mu_t_wall for the
 * plates (the wall of the model, docs/physics.md "The model with a wall
 * friction") and mu_t_piston for the piston:
 *   walls1  the stress distribution: the e-fold length l of the piston
 *           stress, as l mu_w / D (1 / (2 K_z) in the model: constant if
 *           K_z does not depend on mu_w) and as l / D against the plug's
 *           10 D (past it the stress grows nearly linearly over the plug);
 *   walls2  K_z (measured and fitted) and K_y;
 *   walls3  the accumulation at the piston head: nu_m, the L(s) slope and
 *           theta against mu_t_wall and against mu_t_piston;
 *   walls4  sigma_T measured, predicted with mu_w and in the paper's form
 *           (mu_w = mu);
 *   walls5  the mobilised friction of the plates and of the piston.
 * Points: the sweep's done jobs and, as the rough reference, the done jobs
 * of any sweep in the same cell and numerics (D, W, phi0, I, mu_t, dt and
 * integrator of a job of the sweep) with both walls unset and L_stop >= 10 D
 * (or none).
 * Their class gives the symbol: plates = piston, smooth plates (rough
 * piston), smooth piston (rough plates), another D. */
#define _XOPEN_SOURCE 700
#include "report/walls.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "util/exit.h"
#include "grainpress/alloc.h"
#include "grainpress/observe.h"
#include "report/page.h"

/* Columns of a point (and of each figure's data file): the summary's, then
 * the ones derived here. */
enum {
  C_ID, C_CLS, C_MUW, C_MUP, C_D, C_NU, C_PHI0, C_TH, C_THS, C_LS, C_LSE, C_LSP, C_KZ, C_KZS,
  C_KY, C_KYS, C_KZF, C_KZFE, C_ST, C_STS, C_STP, C_MPL, C_MPLS, C_MPI, C_MPIS,
  C_EF, C_EFMU, C_HKZ, C_EFD, C_STPAPER, NCOL
};
static const char *const COLS[NCOL] = {
    "job_id", "class", "mu_t_wall", "mu_t_piston", "D", "nu_m", "phi0_measured", "theta_deg",
    "theta_std", "Ls_slope", "Ls_slope_err", "Ls_predicted", "Kz", "Kz_std", "Ky", "Ky_std",
    "Kz_fit", "Kz_fit_err", "sigmaT", "sigmaT_std", "sigmaT_pred", "mu_mob_plates",
    "mu_mob_plates_std", "mu_mob_piston", "mu_mob_piston_std", "efold", "efold_mu_w_over_D",
    "half_inv_Kz", "efold_over_D", "sigmaT_pred_paper"};

/* The points' jobs (?1 the sweep): its own, and the rough reference. */
#define WALL_JOBS                                                                                \
  "FROM summary m JOIN jobs k ON k.id = m.job_id WHERE m.sweep = ?1 OR (m.mu_t_wall = m.mu_t "  \
  "AND m.mu_t_piston = m.mu_t AND (k.L_stop = 0 OR k.L_stop >= 10 * k.D) AND "                \
  "EXISTS (SELECT 1 FROM jobs j WHERE j.sweep = ?1 AND j.D = k.D AND j.W = k.W AND j.phi0 = "  \
  "k.phi0 AND j.I = k.I AND j.mu_t = k.mu_t AND j.dt = k.dt AND j.integrator = k.integrator)) "
/* job_id, mu_t, then C_MUW, C_MUP, C_D .. C_MPIS */
#define WALL_SQL                                                                                 \
  "SELECT m.job_id, m.mu_t, m.mu_t_wall, m.mu_t_piston, m.D, m.nu_m, m.phi0_measured, "          \
  "m.theta_deg, m.theta_std, m.Ls_slope, m.Ls_slope_err, m.Ls_predicted, m.Kz, m.Kz_std, m.Ky, " \
  "m.Ky_std, m.Kz_fit, m.Kz_fit_err, m.sigmaT, m.sigmaT_std, m.sigmaT_pred, m.mu_mob_plates, "  \
  "m.mu_mob_plates_std, m.mu_mob_piston, m.mu_mob_piston_std, m.sweep = ?1 " WALL_JOBS          \
  "ORDER BY m.mu_t_wall, m.mu_t_piston, m.D, m.job_id"

typedef struct wpt {
  double c[NCOL];
  double mu_t;
} wpt;

/* The classes' symbols (filled; the open one is pt - 1) and colours. */
static const int CLS_PT[4] = {7, 5, 9, 13};
static const char *const CLS_COLOUR[4] = {"black", "#0050d0", "#d00000", "#009000"};
static const char *const CLS_TITLE[3] = {"plates = piston", "smooth plates, rough piston",
                                         "smooth piston, rough plates"};

static double col_d(sqlite3_stmt *st, int c) {
  return sqlite3_column_type(st, c) == SQLITE_NULL ? NAN : sqlite3_column_double(st, c);
}

/* The e-fold length of job id's piston stress: 1 / the slope of
 * ln(sigma_n^p + D rho_p nu_m g / (2 K_z)) against the plug length over the
 * window 2D <= L <= 10D, each sample's sigma_p paired with the plug length
 * at the middle of its interval as the K_z fits pair them (the model is
 * then a straight line).  NaN with fewer than 3 pairs or a slope <= 0. */
static double efold_length(sqlite3 *d, int64_t id, double D, double nu_m, double kz) {
  sqlite3_stmt *st = NULL;
  double *x = NULL, *y = NULL, Lp = NAN, ef = NAN;
  size_t n = 0, cap = 0;
  const double A = kz > 0 ? D * (6.0 / M_PI) * nu_m / (2.0 * kz) : 0.0;
  if (sqlite3_prepare_v2(d, "SELECT L_direct, sigma_p FROM sample_data WHERE job_id = ?1 "
                         "ORDER BY step", -1, &st, NULL) != SQLITE_OK)
    return NAN;
  sqlite3_bind_int64(st, 1, id);
  while (sqlite3_step(st) == SQLITE_ROW) {
    double L = col_d(st, 0), sg = col_d(st, 1), Lm = 0.5 * (Lp + L);
    Lp = L;
    if (!(Lm >= 2 * D && Lm <= 10 * D && sg > 0)) continue;
    if (n == cap) {
      cap = cap ? 2 * cap : 64;
      x = gp_realloc(x, cap * sizeof *x, "e-fold L");
      y = gp_realloc(y, cap * sizeof *y, "e-fold ln sigma");
    }
    x[n] = Lm;
    y[n++] = log(sg + (isfinite(A) ? A : 0.0));
  }
  sqlite3_finalize(st);
  double c0, c1, c00, c01, c11, ss;
  gp_gsl_quiet();
  if (n >= 3 && gsl_fit_linear(x, 1, y, 1, n, &c0, &c1, &c00, &c01, &c11, &ss) == GSL_SUCCESS &&
      c1 > 0)
    ef = 1.0 / c1;
  gp_free(x);
  gp_free(y);
  return ef;
}

/* The points and their derived columns; *base_D the most common gap. */
static gp_rc load_points(sqlite3 *d, const char *sweep, wpt **out, size_t *n, size_t *own,
                         double *base_D) {
  sqlite3_stmt *st = NULL;
  size_t cap = 0;
  *out = NULL;
  *n = *own = 0;
  /* a failed statement: the caller reports sqlite3_errmsg */
  if (sqlite3_prepare_v2(d, WALL_SQL, -1, &st, NULL) != SQLITE_OK) return GP_ERR_DB;
  sqlite3_bind_text(st, 1, sweep, -1, SQLITE_TRANSIENT);
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    if (*n == cap) {
      cap = cap ? 2 * cap : 16;
      *out = gp_realloc(*out, cap * sizeof **out, "walls points");
    }
    wpt *p = &(*out)[(*n)++];
    p->c[C_ID] = (double)sqlite3_column_int64(st, 0);
    p->mu_t = col_d(st, 1);
    for (int c = C_MUW; c <= C_MPIS; c++) p->c[c] = col_d(st, 2 + c - C_MUW);
    *own += sqlite3_column_int(st, 2 + C_MPIS - C_MUW + 1);
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) return GP_ERR_DB;
  size_t best = 0;
  *base_D = NAN;
  for (size_t i = 0; i < *n; i++) { /* the most common D */
    size_t k = 0;
    for (size_t j = 0; j < *n; j++) k += (*out)[j].c[C_D] == (*out)[i].c[C_D];
    if (k > best) best = k, *base_D = (*out)[i].c[C_D];
  }
  for (size_t i = 0; i < *n; i++) {
    double *c = (*out)[i].c, kz = isfinite(c[C_KZ]) ? c[C_KZ] : c[C_KZF];
    c[C_CLS] = c[C_D] != *base_D ? 3 : c[C_MUW] == c[C_MUP] ? 0 : c[C_MUW] < c[C_MUP] ? 1 : 2;
    c[C_EF] = efold_length(d, (int64_t)c[C_ID], c[C_D], c[C_NU], kz);
    c[C_EFMU] = c[C_EF] * c[C_MUW] / c[C_D];
    c[C_HKZ] = c[C_KZ] > 0 ? 0.5 / c[C_KZ] : NAN;
    c[C_EFD] = c[C_EF] / c[C_D];
    gp_params p; /* the paper's sigma_T: the plates as rough as the grains */
    gp_params_defaults(&p);
    p.D = c[C_D];
    p.mu_t = (*out)[i].mu_t;
    c[C_STPAPER] = gp_sigma_t_pred(&p, c[C_NU], c[C_PHI0], tan(c[C_TH] * M_PI / 180.0));
  }
  return GP_OK;
}

/* One figure's files under construction. */
typedef struct wfig {
  FILE *gp, *dat;
  const char *name;
  const wpt *pt;
  size_t n;
  int nplot;
  char other[64]; /* the title of class 3 ("D = 3, 8") */
} wfig;

static int has(const wfig *w, int cls, int ycol) {
  for (size_t i = 0; i < w->n; i++)
    if (w->pt[i].c[C_CLS] == cls && isfinite(w->pt[i].c[ycol])) return 1;
  return 0;
}

/* Start a panel; extra: more gnuplot settings ("" for none). */
static void panel(wfig *w, const char *title, const char *xlabel, const char *ylabel,
                  const char *extra) {
  fprintf(w->gp, "  unset logscale y\n  unset label 1\n  set autoscale y\n  set title \"%s\"\n"
          "  set xlabel \"%s\"\n  set ylabel \"%s\"\n  set offsets 0.02, 0.02, graph 0.45, 0\n"
          "  set key top right opaque\n%s", title, xlabel, ylabel, extra);
  w->nplot = 0;
}

/* The next item of the panel's plot command. */
static void item(wfig *w) { fputs(w->nplot++ ? ", \\\n    " : "  plot ", w->gp); }

/* Column ycol (error bars ecol, < 0: none) against xcol, for each class
 * that has it; open symbols when open (the panel's title says what the
 * open ones are), and the class in the key for the filled ones only. */
static void series(wfig *w, int xcol, int ycol, int ecol, int open) {
  for (int k = 0; k < 4; k++) {
    if (!has(w, k, ycol)) continue;
    item(w);
    fprintf(w->gp, "'%s.dat' using ($%d == %d ? $%d : NaN):%d", w->name, C_CLS + 1, k,
            xcol + 1, ycol + 1);
    if (ecol >= 0) /* an undefined spread draws the point without a bar */
      fprintf(w->gp, ":($%d == $%d ? $%d : 0) with yerrorbars", ecol + 1, ecol + 1, ecol + 1);
    else fputs(" with points", w->gp);
    fprintf(w->gp, " pt %d ps 1.4 lw 1.3 lc rgb \"%s\"", CLS_PT[k] - open, CLS_COLOUR[k]);
    if (open) fputs(" notitle", w->gp);
    else fprintf(w->gp, " title \"%s\"", k < 3 ? CLS_TITLE[k] : w->other);
  }
}

/* A curve, a gnuplot expression of x, into the panel (only with points). */
static void curve(wfig *w, const char *expr, const char *colour, const char *title) {
  if (!w->nplot) return;
  item(w);
  fprintf(w->gp, "%s with lines dt 2 lw 1.5 lc rgb \"%s\" title \"%s\"", expr, colour, title);
}

static void panel_end(wfig *w) {
  if (w->nplot) fputc('\n', w->gp);
  else fputs("  set yrange [0:1]\n  set label 1 \"no values for these jobs\" at graph 0.5,0.5 "
             "center\n  plot 2 notitle\n", w->gp);
}

/* Open figure f's files and write its data: every point, every column. */
static int fig_open(gp_rep *r, gp_rfig *f, const char *source, const wpt *pt, size_t n,
                    const char *other, wfig *w) {
  memset(w, 0, sizeof *w);
  if (!gp_rfig_open(r, f, source, &w->dat, &w->gp)) return 0;
  fprintf(w->dat, "# %s\n# class: 0 plates = piston, 1 smooth plates, 2 smooth piston, 3 %s\n"
          "# columns:", f->title, other);
  for (int c = 0; c < NCOL; c++) fprintf(w->dat, " %s", COLS[c]);
  fputc('\n', w->dat);
  for (size_t i = 0; i < n; i++)
    for (int c = 0; c < NCOL; c++) {
      gp_dat_num(w->dat, pt[i].c[c]);
      fputc(c + 1 < NCOL ? ' ' : '\n', w->dat);
    }
  w->name = f->name;
  w->pt = pt;
  w->n = n;
  snprintf(w->other, sizeof w->other, "%s", other);
  return 1;
}

static void multiplot(wfig *w, int rows, int cols, const char *title) {
  fprintf(w->gp, "  set multiplot layout %d,%d title \"%s\" font \",13\"\n", rows, cols, title);
}

#define MU_W "μ_w (plates)"
#define MU_P "μ_p (piston and far wall)"

/* walls1: the e-fold length of the piston stress. */
static void fig_efold(gp_rep *r, const char *source, const char *sw, const wpt *pt, size_t n,
                      const char *other, double kbar) {
  gp_rfig *f = gp_report_fig(r, "walls1", 1200, 520, "Stress distribution: the e-fold length l "
                             "of the piston stress (slope of ln(sigma_n^p + D rho_p nu_m g / "
                             "(2 K_z)) over 2D <= L <= 10D) against the plates' friction mu_w");
  wfig w;
  if (!fig_open(r, f, source, pt, n, other, &w)) return;
  char t[300], e[300];
  multiplot(&w, 1, 2, sw);
  panel(&w, "(A) l μ_w / D; open: 1 / (2 K_z), K_z measured (the model's l μ_w / D)", MU_W,
        "l μ_w / D", "");
  series(&w, C_MUW, C_EFMU, -1, 0);
  series(&w, C_MUW, C_HKZ, -1, 1);
  panel_end(&w);
  if (kbar > 0)
    snprintf(t, sizeof t, "(B) l / D; the model's passes 10 D below μ_w = %.3g (K_z = %.2f)",
             0.05 / kbar, kbar);
  else
    snprintf(t, sizeof t, "(B) l / D");
  panel(&w, t, MU_W, "l / D", "  set logscale y\n");
  series(&w, C_MUW, C_EFD, -1, 0);
  snprintf(e, sizeof e, "1 / (2 * x * %.6g)", kbar);
  if (kbar > 0) curve(&w, e, "#0050d0", "model D / (2 μ_w K_z)");
  curve(&w, "10", "#888888", "L = 10 D, the window's end");
  panel_end(&w);
  gp_rfig_done(r, f, w.dat, w.gp);
}

/* walls2: the Janssen coefficients. */
static void fig_janssen(gp_rep *r, const char *source, const char *sw, const wpt *pt, size_t n,
                        const char *other) {
  gp_rfig *f = gp_report_fig(r, "walls2", 1200, 520, "Janssen coefficients K_z (measured in "
                             "the plug, and fitted to sigma_n^p with mu_w) and K_y against the "
                             "plates' friction mu_w");
  wfig w;
  if (!fig_open(r, f, source, pt, n, other, &w)) return;
  multiplot(&w, 1, 2, sw);
  panel(&w, "(A) K_z measured; open: fitted to σ_n^p", MU_W, "K_z", "  set yrange [0:*]\n");
  series(&w, C_MUW, C_KZ, C_KZS, 0);
  series(&w, C_MUW, C_KZF, C_KZFE, 1);
  panel_end(&w);
  panel(&w, "(B) K_y, measured", MU_W, "K_y", "  set yrange [0:*]\n");
  series(&w, C_MUW, C_KY, C_KYS, 0);
  panel_end(&w);
  gp_rfig_done(r, f, w.dat, w.gp);
}

/* walls3: accumulation at the piston head, against each wall apart. */
static void fig_accumulation(gp_rep *r, const char *source, const char *sw, const wpt *pt,
                             size_t n, const char *other) {
  gp_rfig *f = gp_report_fig(r, "walls3", 1500, 900, "Accumulation near the piston head: nu_m, "
                             "the slope of L(s) (open: phi0/(1 - phi0)) and theta against the "
                             "plates' friction (top) and the piston's (bottom)");
  wfig w;
  if (!fig_open(r, f, source, pt, n, other, &w)) return;
  multiplot(&w, 2, 3, sw);
  for (int row = 0; row < 2; row++) {
    int x = row ? C_MUP : C_MUW;
    const char *xl = row ? MU_P : MU_W;
    panel(&w, "plug solid fraction ν_m", xl, "ν_m", "");
    series(&w, x, C_NU, -1, 0);
    panel_end(&w);
    panel(&w, "dL/ds; open: φ_0 / (1 − φ_0)", xl, "dL/ds", "  set yrange [0:*]\n");
    series(&w, x, C_LS, C_LSE, 0);
    series(&w, x, C_LSP, -1, 1);
    panel_end(&w);
    panel(&w, "front angle θ (mean ± sd)", xl, "θ (degrees)", "  set yrange [0:*]\n");
    series(&w, x, C_TH, C_THS, 0);
    panel_end(&w);
  }
  gp_rfig_done(r, f, w.dat, w.gp);
}

/* walls4: sigma_T measured and predicted two ways. */
static void fig_threshold(gp_rep *r, const char *source, const char *sw, const wpt *pt,
                          size_t n, const char *other) {
  gp_rfig *f = gp_report_fig(r, "walls4", 900, 600, "Threshold stress sigma_T: measured "
                             "(sigma_xx at x = L), predicted with the plates' mu_w at the "
                             "wedge's base (open) and in the paper's form with mu_w = mu (x)");
  wfig w;
  if (!fig_open(r, f, source, pt, n, other, &w)) return;
  multiplot(&w, 1, 1, sw);
  panel(&w, "σ_T measured; open: predicted with μ_w; ×: the paper's form (μ_w = μ)", MU_W, "σ_T",
        "  set yrange [0:*]\n");
  series(&w, C_MUW, C_ST, C_STS, 0);
  series(&w, C_MUW, C_STP, -1, 1);
  for (int k = 0; k < 4; k++) {
    if (!has(&w, k, C_STPAPER)) continue;
    item(&w);
    fprintf(w.gp, "'%s.dat' using ($%d == %d ? $%d : NaN):%d with points pt 2 ps 1.4 lw 1.3 "
            "lc rgb \"%s\" notitle", w.name, C_CLS + 1, k, C_MUW + 1, C_STPAPER + 1,
            CLS_COLOUR[k]);
  }
  panel_end(&w);
  gp_rfig_done(r, f, w.dat, w.gp);
}

/* walls5: the mobilised friction of the plates and of the piston. */
static void fig_mobilised(gp_rep *r, const char *source, const char *sw, const wpt *pt,
                          size_t n, const char *other) {
  gp_rfig *f = gp_report_fig(r, "walls5", 1200, 520, "Mobilised wall friction sum |F_t| / sum "
                             "|F_n| (mean ± sd over 2D <= L <= 10D): the plates' in the plug "
                             "zone against mu_t_wall, the piston's against mu_t_piston; full "
                             "mobilisation on the dashed line");
  wfig w;
  if (!fig_open(r, f, source, pt, n, other, &w)) return;
  multiplot(&w, 1, 2, sw);
  panel(&w, "(A) plates, plug zone", MU_W, "μ_{mob}", "  set yrange [0:*]\n");
  series(&w, C_MUW, C_MPL, C_MPLS, 0);
  curve(&w, "x", "#888888", "μ_{mob} = μ_w");
  panel_end(&w);
  panel(&w, "(B) piston face", MU_P, "μ_{mob}", "  set yrange [0:*]\n");
  series(&w, C_MUP, C_MPI, C_MPIS, 0);
  curve(&w, "x", "#888888", "μ_{mob} = μ_p");
  panel_end(&w);
  gp_rfig_done(r, f, w.dat, w.gp);
}

/* The title of class 3: the gaps other than base_D ("D = 3, 8"). */
static void other_title(const wpt *pt, size_t n, double base_D, char *buf, size_t len) {
  size_t at = (size_t)snprintf(buf, len, "D =");
  int k = 0;
  for (size_t i = 0; i < n && at < len; i++) {
    double D = pt[i].c[C_D];
    int seen = D == base_D;
    for (size_t j = 0; j < i && !seen; j++) seen = pt[j].c[C_D] == D;
    if (!seen) at += (size_t)snprintf(buf + at, len - at, "%s %g", k++ ? "," : "", D);
  }
  if (!k) snprintf(buf, len, "another D");
}

/* The mean measured K_z of the points at base_D (NaN when none). */
static double mean_kz(const wpt *pt, size_t n, double base_D) {
  double s = 0;
  int k = 0;
  for (size_t i = 0; i < n; i++)
    if (pt[i].c[C_D] == base_D && isfinite(pt[i].c[C_KZ])) s += pt[i].c[C_KZ], k++;
  return k ? s / k : NAN;
}

/* The page's figures and tables into r. */
static void walls_page(gp_rep *r, sqlite3 *d, const char *sweep, const char *source,
                       const wpt *pt, size_t n, size_t own, double base_D) {
  char esc[200], sw[300], other[64];
  gp_gnuplot_text(esc, sizeof esc, sweep);
  snprintf(sw, sizeof sw, "Smoother walls: sweep %s and its rough reference", esc);
  other_title(pt, n, base_D, other, sizeof other);
  if (!own) {
    gp_rfig *f = gp_report_fig(r, "walls1", 100, 100, "The walls' figures, sweep %s", sweep);
    gp_rfig_missing(r, f, "no job of sweep %s is done yet", sweep);
  } else {
    fig_efold(r, source, sw, pt, n, other, mean_kz(pt, n, base_D));
    fig_janssen(r, source, sw, pt, n, other);
    fig_accumulation(r, source, sw, pt, n, other);
    fig_threshold(r, source, sw, pt, n, other);
    fig_mobilised(r, source, sw, pt, n, other);
  }
  gp_report_table(r, d, "Jobs drawn (the sweep's and the rough reference; walls in force)",
                  "SELECT m.job_id, m.sweep, m.D, m.W, m.phi0, m.I, m.seed, m.mu_t, "
                  "m.mu_t_wall, m.mu_t_piston, m.nu_m, m.theta_deg, m.Ls_slope, m.Kz, m.Kz_fit, "
                  "m.Ky, m.sigmaT, m.sigmaT_pred, m.mu_mob_plates, m.mu_mob_piston, m.n_mob "
                  WALL_JOBS "ORDER BY m.mu_t_wall, m.mu_t_piston, m.D, m.job_id", 0, sweep, 0);
}

gp_rc gp_report_walls(sqlite3 *d, const char *sweep, const char *out, const char *source,
                      FILE *html, gp_report_out *res, gp_error *err) {
  sqlite3_stmt *st = NULL;
  int set = 0;
  gp_rc rc = GP_OK;
  if (sqlite3_prepare_v2(d, "SELECT count(*) FROM jobs WHERE sweep = ?1 AND (mu_t_wall IS NOT "
                         "NULL OR mu_t_piston IS NOT NULL)", -1, &st, NULL) == SQLITE_OK) {
    sqlite3_bind_text(st, 1, sweep, -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st) == SQLITE_ROW) set = sqlite3_column_int(st, 0);
  }
  sqlite3_finalize(st);
  if (!set) return GP_OK;
  gp_report_out *page = gp_report_out_part(res);
  gp_report_out_init(page, GP_REPORT_WALLS, 0, sweep);
  wpt *pt = NULL;
  size_t n, own;
  double base_D;
  gp_error e;
  gp_rep r;
  memset(&r, 0, sizeof r);
  if (load_points(d, sweep, &pt, &n, &own, &base_D) != GP_OK) {
    gp_error_set(&e, GP_ERR_DB, "walls' page: database: %s", sqlite3_errmsg(d));
    rc = gp_report_out_error(page, &e, err);
    goto end;
  }
  char dir[2100];
  snprintf(dir, sizeof dir, "%s/walls", out);
  if (gp_report_begin(&r, dir, page, &e) != GP_OK) {
    rc = gp_report_out_error(page, &e, err);
    goto end;
  }
  walls_page(&r, d, sweep, source, pt, n, own, base_D);
  gp_report_draw(&r);
  char title[300];
  snprintf(title, sizeof title, "grainpress report: sweep %s, smoother walls (%zu jobs of the "
           "sweep, %zu of the rough reference)", sweep, own, n - own);
  if (gp_report_index(&r, title, &e) != GP_OK)
    rc = gp_report_out_error(page, &e, err);
  else
    fputs("<div>\n<h2>Smoother walls</h2>\n<p><a href=\"walls/index.html\">The walls' page"
          "</a>: e-fold length, K_y and K_z, accumulation, sigma_T and the mobilised friction "
          "against the walls' sliding friction.</p>\n</div>\n", html);
end:
  gp_report_free(&r);
  gp_free(pt);
  return rc;
}
