/* report/paper.c: the paper's table from a results database (`grainpress report
 * --paper`): for each of the paper's results, its value, this database's
 * value over the jobs that measure it (mean +- std across jobs, which are
 * seeds where the parameters repeat), the jobs' own within-run scatter, and
 * whether the two agree.  Only jobs of the reference model count: every
 * contact and coarse-graining parameter at its default, the explicit
 * integrator at its default dt, free wall spin (the probes of the model
 * are left out), and a plug that reached the paper's window.  Not here: the
 * figures (fig_job.c, fig_sweep.c), the SQL views (schema/). */
#define _POSIX_C_SOURCE 200809L /* open_memstream, fsync */
#include "report/paper.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "util/files.h"
#include "grainpress/alloc.h"
#include "grainpress/params.h"
#include "queue/queue.h"
#include "report/page.h"

/* How a row is judged. */
typedef enum {
  ROW_VALUE,   /* the paper's pv +- pe: |mean - pv| <= 2 sqrt(pe^2 + se^2) */
  ROW_RANGE,   /* every job's value in [pv, pe] */
  ROW_TREND,   /* slope of value against level: sign > 0 grows, 0 flat, < 0 falls */
  ROW_DIFFERS  /* mean differs from pv by more than 2 se, on the side of sign */
} row_kind;

typedef struct paper_row {
  const char *quantity;
  const char *paper; /* the paper's words or numbers */
  row_kind kind;
  double pv, pe;
  int sign;            /* ROW_TREND, ROW_DIFFERS */
  const char *value;   /* SQL expression over summary s (and jobs j) */
  const char *scatter; /* within-run standard deviation or error, or NULL */
  const char *level;   /* ROW_TREND: the varied parameter */
  const char *where;   /* the jobs that measure it */
} paper_row;

#define QS "abs(s.I - 0.01) < 1e-9"
#define GAP QS " AND abs(s.phi0 - 0.5) < 1e-9"
#define BASE GAP " AND s.D = 5"
#define FAST "abs(s.D - 5) < 1e-9 AND abs(s.phi0 - 0.5) < 1e-9"

static const paper_row ROWS[] = {
    {"K_y, D >= 2", "0.67 +- 0.04", ROW_VALUE, 0.67, 0.04, 0, "s.Ky", "s.Ky_std", NULL,
     GAP " AND s.D >= 2"},
    {"K_z measured, D >= 2", "0.58 +- 0.05", ROW_VALUE, 0.58, 0.05, 0, "s.Kz", "s.Kz_std", NULL,
     GAP " AND s.D >= 2"},
    {"K_z fitted to sigma_n^p(L), D >= 2", "0.56 +- 0.07", ROW_VALUE, 0.56, 0.07, 0,
     "s.Kz_fit_Lfit", "s.Kz_fit_Lfit_err", NULL, GAP " AND s.D >= 2"},
    {"K_y independent of D (D >= 2)", "flat", ROW_TREND, NAN, NAN, 0, "s.Ky", "s.Ky_std", "s.D",
     GAP " AND s.D >= 2"},
    {"K_z independent of D (D >= 2)", "flat", ROW_TREND, NAN, NAN, 0, "s.Kz", "s.Kz_std", "s.D",
     GAP " AND s.D >= 2"},
    {"sigma_T measured, D = 5", "near 10.7", ROW_VALUE, 10.7, 1.07, 0, "s.sigmaT_Lfit",
     "s.sigmaT_Lfit_std", NULL, BASE},
    {"sigma_T measured / predicted, D >= 3, I < 0.1", "agree (1; +- 0.15 taken here)", ROW_VALUE,
     1.0, 0.15, 0, "s.sigmaT_Lfit / s.sigmaT_pred", NULL, NULL,
     "s.I < 0.1 AND abs(s.phi0 - 0.5) < 1e-9 AND s.D >= 3"},
    {"theta (deg), quasi-static", "2 - 18", ROW_RANGE, 2, 18, 0, "s.theta_deg", "s.theta_std",
     NULL, QS},
    {"nu_m grows with D", "grows", ROW_TREND, NAN, NAN, 1, "s.nu_m", NULL, "s.D",
     QS " AND (abs(s.phi0 - 0.5) < 1e-9 OR s.D = 1)"},
    {"theta grows with D", "grows", ROW_TREND, NAN, NAN, 1, "s.theta_deg", "s.theta_std", "s.D",
     QS " AND (abs(s.phi0 - 0.5) < 1e-9 OR s.D = 1)"},
    {"nu_m independent of phi0", "flat", ROW_TREND, NAN, NAN, 0, "s.nu_m", NULL, "s.phi0",
     QS " AND s.D = 5"},
    {"theta independent of phi0", "flat", ROW_TREND, NAN, NAN, 0, "s.theta_deg", "s.theta_std",
     "s.phi0", QS " AND s.D = 5"},
    {"L/s over phi0/(1 - phi0), quasi-static", "1", ROW_VALUE, 1.0, 0.0, 0,
     "s.Ls_slope / s.Ls_predicted", "s.Ls_slope_err / s.Ls_predicted", NULL, QS},
    {"theta rises above I ~ 0.1", "rises", ROW_TREND, NAN, NAN, 1, "s.theta_deg", "s.theta_std",
     "s.I", FAST " AND s.I >= 0.1"},
    {"nu_m jumps above I ~ 0.1 (I > 0.1 against I < 0.1)", "jumps", ROW_TREND, NAN, NAN, 1,
     "s.nu_m", NULL, "(s.I > 0.1)", FAST},
    {"L/s over phi0/(1 - phi0), I >= 0.3", "below 1 (slip)", ROW_DIFFERS, 1.0, 0.0, -1,
     "s.Ls_slope / s.Ls_predicted", "s.Ls_slope_err / s.Ls_predicted", NULL,
     FAST " AND s.I >= 0.3"},
    {"sigma_T measured / predicted, I >= 0.3", "leaves 1", ROW_DIFFERS, 1.0, 0.0, 0,
     "s.sigmaT_Lfit / s.sigmaT_pred", NULL, NULL, FAST " AND s.I >= 0.3"},
    {"K_y, I >= 1", "0.56 +- 0.02", ROW_VALUE, 0.56, 0.02, 0, "s.Ky", "s.Ky_std", NULL,
     FAST " AND s.I >= 1"},
    {"K_z, I >= 1", "0.56 +- 0.02", ROW_VALUE, 0.56, 0.02, 0, "s.Kz", "s.Kz_std", NULL,
     FAST " AND s.I >= 1"},
    {"alpha in the plug, quasi-static", "~1 (+- 0.1 taken here)", ROW_VALUE, 1.0, 0.1, 0,
     "s.alpha", NULL, NULL, QS},
    {"largest overlap, quasi-static", "about 1% (+- 0.5% taken here)", ROW_VALUE, 0.01, 0.005, 0,
     "s.max_overlap", NULL, NULL, QS},
};
#define N_ROWS (sizeof ROWS / sizeof ROWS[0])

/* One row's numbers, over its jobs. */
typedef struct row_stats {
  size_t n;
  double mean, sd, se;     /* across jobs */
  double within;           /* mean within-run scatter (NaN without one) */
  double lo, hi;           /* smallest and largest job value */
  double slope, slope_se;  /* ROW_TREND: least squares of value on level */
  char levels[512];        /* ROW_TREND: "D 2: 0.70 +- 0.03 (3); ..." */
} row_stats;

/* The reference model's selection into buf: every hashed number that is
 * not a study variable at its default, the choices at their defaults
 * (health may warn: it changes no force) but the integrator, the one named,
 * and the dt that integrator's default resolves to.
 * GP_ERR_INVALID (from resolve, as for a job) when the name is none. */
static gp_rc reference_where(const char *integrator, char *buf, size_t n, gp_error *err) {
  static const char *const study[] = {"D", "W", "X", "phi0", "I", "seed", "dt", "t_settle",
                                      "L_stop", "s_max", "sample_ds", "nu_ref", "overlap_max"};
  gp_params d, r;
  gp_params_defaults(&d);
  const gp_param_info *ii = gp_params_find("integrator");
  gp_rc rc = gp_params_set(&d, "integrator", integrator, err);
  r = d; /* resolved: the default dt of that integrator (the contact law and d_min default) */
  if (rc == GP_OK) rc = gp_params_resolve(&r, err);
  if (rc != GP_OK) return rc;
  size_t len = 0, nt;
  const gp_param_info *t = gp_params_table(&nt);
  len += (size_t)snprintf(buf + len, n - len, "1");
  for (size_t i = 0; i < nt && len < n; i++) {
    if (!t[i].in_hash) continue;
    int skip = 0;
    for (size_t k = 0; k < sizeof study / sizeof study[0]; k++) skip |= !strcmp(t[i].name, study[k]);
    if (skip || !strcmp(t[i].name, "health")) continue;
    if (&t[i] == ii)
      len += (size_t)snprintf(buf + len, n - len, " AND j.integrator = '%s'", d.integrator);
    else if (t[i].type == GP_PT_STRING) /* a choice at its default text, the row's unset_is */
      len += (size_t)snprintf(buf + len, n - len, " AND j.%s = '%s'", t[i].name, t[i].unset_is);
    else if (t[i].type == GP_PT_DOUBLE && t[i].in_hash == GP_HASH_IF_SET) /* NULL: not set */
      len += (size_t)snprintf(buf + len, n - len, " AND j.%s IS NULL", t[i].name);
    else if (t[i].type == GP_PT_DOUBLE)
      len += (size_t)snprintf(buf + len, n - len, " AND j.%s = %.17g", t[i].name,
                              gp_params_get(&d, &t[i]));
  }
  if (len < n) snprintf(buf + len, n - len, " AND abs(j.dt - %.17g) <= 1e-9 * %.17g", r.dt, r.dt);
  return GP_OK;
}

static void levels_add(row_stats *r, double level, size_t k, double sum, double sum2) {
  size_t len = strlen(r->levels);
  double m = sum / (double)k, sd = k > 1 ? sqrt(fmax(0, (sum2 - k * m * m) / (double)(k - 1))) : NAN;
  char sdt[32] = "";
  if (isfinite(sd)) snprintf(sdt, sizeof sdt, " +- %.2g", sd);
  snprintf(r->levels + len, sizeof r->levels - len, "%s%.3g: %.3g%s (%zu)", len ? "; " : "",
           level, m, sdt, k);
}

/* Query the row's jobs and fill st.  Returns an SQLite result code. */
static int row_compute(sqlite3 *db, const paper_row *row, const char *ref, double min_plug,
                       row_stats *st) {
  char sql[4096];
  snprintf(sql, sizeof sql,
           "SELECT %s, %s, %s FROM summary s JOIN jobs j ON j.id = s.job_id "
           "WHERE %s AND (%s) AND s.L_direct_max >= %.17g * s.D AND (%s) IS NOT NULL "
           "ORDER BY 3, s.job_id",
           row->value, row->scatter ? row->scatter : "NULL", row->level ? row->level : "0", ref,
           row->where, min_plug, row->value);
  sqlite3_stmt *q = NULL;
  int rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
  if (rc != SQLITE_OK) return rc;
  memset(st, 0, sizeof *st);
  st->lo = INFINITY;
  st->hi = -INFINITY;
  double s1 = 0, s2 = 0, w = 0, sx = 0, sxx = 0, sxy = 0, lv = NAN, ls = 0, ls2 = 0;
  size_t nw = 0, nl = 0;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    double v = sqlite3_column_double(q, 0), x = sqlite3_column_double(q, 2);
    if (sqlite3_column_type(q, 1) != SQLITE_NULL) {
      w += sqlite3_column_double(q, 1);
      nw++;
    }
    if (nl && x != lv) {
      levels_add(st, lv, nl, ls, ls2);
      nl = 0;
      ls = ls2 = 0;
    }
    lv = x;
    nl++;
    ls += v;
    ls2 += v * v;
    st->n++;
    s1 += v;
    s2 += v * v;
    sx += x;
    sxx += x * x;
    sxy += x * v;
    st->lo = fmin(st->lo, v);
    st->hi = fmax(st->hi, v);
  }
  sqlite3_finalize(q);
  if (rc != SQLITE_DONE) return rc;
  if (nl) levels_add(st, lv, nl, ls, ls2);
  double n = (double)st->n;
  st->mean = st->n ? s1 / n : NAN;
  st->sd = st->n > 1 ? sqrt(fmax(0, (s2 - n * st->mean * st->mean) / (n - 1))) : NAN;
  st->se = st->n > 1 ? st->sd / sqrt(n) : NAN;
  st->within = nw ? w / (double)nw : NAN;
  st->slope = st->slope_se = NAN;
  double dxx = sxx - sx * sx / n;
  if (st->n > 2 && dxx > 0) {
    st->slope = (sxy - sx * s1 / n) / dxx;
    double b0 = st->mean - st->slope * sx / n, rss = 0;
    /* residuals: sum (v - b0 - b x)^2 = s2 - b0 s1 - b sxy, from the sums */
    rss = s2 - b0 * s1 - st->slope * sxy;
    st->slope_se = sqrt(fmax(0, rss / (n - 2)) / dxx);
  }
  return SQLITE_OK;
}

/* The verdict: "yes", "no", or why there is none. */
static const char *row_verdict(const paper_row *row, const row_stats *st) {
  if (st->n == 0) return "no jobs";
  double se = isfinite(st->se) ? st->se : st->within;
  switch (row->kind) {
  case ROW_VALUE: {
    if (!isfinite(se)) se = 0;
    double u = sqrt(row->pe * row->pe + se * se);
    return fabs(st->mean - row->pv) <= 2 * u ? "yes" : "no";
  }
  case ROW_RANGE: return st->lo >= row->pv && st->hi <= row->pe ? "yes" : "no";
  case ROW_TREND:
    if (!isfinite(st->slope_se)) return "too few levels";
    if (row->sign == 0) return fabs(st->slope) <= 2 * st->slope_se ? "yes" : "no";
    return st->slope * row->sign > 2 * st->slope_se ? "yes" : "no";
  case ROW_DIFFERS:
    if (!isfinite(se)) return "one job";
    if (row->sign == 0) return fabs(st->mean - row->pv) > 2 * se ? "yes" : "no";
    return (st->mean - row->pv) * row->sign > 2 * se ? "yes" : "no";
  }
  return "?";
}

/* "*" where the spread across jobs and the within-run scatter differ by
 * more than a factor 2 (either way). */
static const char *row_mark(const row_stats *st) {
  if (!(st->n > 1) || !isfinite(st->within) || !(st->within > 0) || !isfinite(st->sd)) return "";
  double r = st->sd / st->within;
  return (r > 2 || r < 0.5) ? "*" : "";
}

static void row_put(FILE *f, const paper_row *row, const row_stats *st) {
  char val[640], win[32] = "-";
  if (st->n == 0) snprintf(val, sizeof val, "-");
  else if (row->kind == ROW_TREND && isfinite(st->slope_se))
    snprintf(val, sizeof val, "%s; slope %.3g +- %.2g", st->levels, st->slope, st->slope_se);
  else if (row->kind == ROW_TREND) snprintf(val, sizeof val, "%s", st->levels);
  else if (row->kind == ROW_RANGE)
    snprintf(val, sizeof val, "%.3g - %.3g, mean %.3g (%zu)", st->lo, st->hi, st->mean, st->n);
  else if (st->n > 1) snprintf(val, sizeof val, "%.3g +- %.2g (%zu)", st->mean, st->sd, st->n);
  else snprintf(val, sizeof val, "%.3g (1)", st->mean);
  if (isfinite(st->within)) snprintf(win, sizeof win, "%.2g", st->within);
  fprintf(f, "| %s | %s | %s | %s%s | %s |\n", row->quantity, row->paper, val, win, row_mark(st),
          row_verdict(row, st));
}

/* The whole table as markdown into a memory buffer (*buf, *len, freed by
 * the caller). */
static gp_rc paper_table(sqlite3 *db, double min_plug, const char *ref, const char *integrator,
                         char **buf, size_t *len, gp_error *err) {
  FILE *f = open_memstream(buf, len);
  if (!f) return gp_error_set(err, GP_ERR_IO, "paper table: %s", strerror(errno));
  fprintf(f, "| quantity | paper | this database: mean +- std across jobs (n) | within-run "
             "scatter | agree |\n|---|---|---|---|---|\n");
  gp_rc rc = GP_OK;
  for (size_t i = 0; i < N_ROWS && rc == GP_OK; i++) {
    row_stats st;
    int src = row_compute(db, &ROWS[i], ref, min_plug, &st);
    if (src != SQLITE_OK)
      rc = gp_error_set(err, GP_ERR_DB, "paper table, row '%s': %s", ROWS[i].quantity,
                        sqlite3_errmsg(db));
    else row_put(f, &ROWS[i], &st);
  }
  fprintf(f, "\nJobs of the reference model (every contact and coarse-graining parameter at its "
             "default, %s integration at its default dt, free wall spin) whose plug reached "
             "L_direct >= %g D. Across jobs: the spread of the jobs' values (seeds where the "
             "parameters repeat); within-run: the mean of their own scatter over the samples of "
             "the window. * marks rows where the two differ by more than a factor 2. Agree: "
             "|mean - paper| <= 2 sqrt(paper's +-^2 + std err^2); a trend by its fitted slope "
             "against 2 standard errors.\n",
          integrator, min_plug);
  if (fclose(f) != 0 && rc == GP_OK) rc = gp_error_set(err, GP_ERR_IO, "paper table: write");
  return rc;
}

/* Write text to dir/name through a temporary file and a rename. */
static gp_rc write_atomic(const char *dir, const char *name, const char *text, size_t len,
                          gp_error *err) {
  char path[4096], tmp[4200];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  if (!f) return gp_error_set(err, GP_ERR_IO, "cannot create %s: %s", tmp, strerror(errno));
  fwrite(text, 1, len, f); /* a short write sets the error flag gp_file_commit checks */
  return gp_file_commit(f, tmp, path, err);
}

/* The markdown table as an HTML page. */
static char *table_html(const char *md, const char *db, size_t *len) {
  char *h = NULL;
  FILE *f = open_memstream(&h, len);
  if (!f) return NULL;
  fprintf(f, "<!DOCTYPE html>\n<html>\n<head><meta charset=\"utf-8\"><title>The paper's table"
             "</title>\n<style>td,th{border:1px solid #999;padding:2px 6px}table{border-collapse:"
             "collapse}</style></head>\n<body>\n<h1>The paper's results against %s</h1>\n<table>\n",
          db);
  const char *line = md;
  int row = 0;
  while (*line == '|') {
    const char *end = strchr(line, '\n');
    if (!end) break;
    if (row != 1) { /* row 1 is the markdown rule */
      fputs("<tr>", f);
      const char *c = line + 1;
      while (c < end) {
        const char *bar = memchr(c, '|', (size_t)(end - c));
        if (!bar) break;
        fprintf(f, row ? "<td>" : "<th>");
        const char *a = c, *b = bar;
        while (a < b && *a == ' ') a++;
        while (b > a && b[-1] == ' ') b--;
        gp_html_putn(f, a, (size_t)(b - a));
        fprintf(f, row ? "</td>" : "</th>");
        c = bar + 1;
      }
      fputs("</tr>\n", f);
    }
    row++;
    line = end + 1;
  }
  fprintf(f, "</table>\n<p>");
  for (const char *p = line, *nl; *p; p = *nl ? nl + 1 : nl) { /* its lines, joined */
    nl = p + strcspn(p, "\n");
    gp_html_putn(f, p, (size_t)(nl - p));
  }
  fprintf(f, "</p>\n<p>Written by <code>grainpress report --paper</code>.</p>\n</body>\n</html>\n");
  if (fclose(f) != 0) {
    free(h);
    return NULL;
  }
  return h;
}

gp_rc gp_report_paper(const char *db, const char *out, double min_plug, const char *integrator,
                      char **table, gp_error *err) {
  gp_queue *q = NULL;
  gp_error e;
  char *md = NULL, *html = NULL;
  *table = NULL;
  size_t len = 0, hlen = 0;
  char ref[2048];
  if (!integrator) integrator = gp_params_find("integrator")->unset_is; /* its default */
  gp_rc rc = reference_where(integrator, ref, sizeof ref, &e);
  if (rc != GP_OK) {
    gp_error_prefix(&e, "report --paper --integrator: ");
    *err = e;
    return rc;
  }
  rc = gp_queue_open(db, 1, &q, &e);
  if (rc == GP_OK)
    rc = paper_table(gp_queue_db(q), min_plug, ref, integrator, &md, &len, &e);
  gp_queue_close(q);
  if (rc == GP_OK && out) {
    gp_error me;
    rc = gp_mkdir_p(out, &me);
    if (rc != GP_OK) gp_error_set(&e, GP_ERR_IO, "report folder %s: %s", out, me.msg);
    if (rc == GP_OK) rc = write_atomic(out, "paper.md", md, len, &e);
    if (rc == GP_OK && !(html = table_html(md, db, &hlen)))
      rc = gp_error_set(&e, GP_ERR_IO, "paper table: cannot format the page");
    if (rc == GP_OK) rc = write_atomic(out, "paper.html", html, hlen, &e);
  }
  if (rc == GP_OK) {
    *table = md;
    md = NULL;
  }
  free(md);
  free(html);
  if (rc != GP_OK) *err = e;
  return rc;
}
