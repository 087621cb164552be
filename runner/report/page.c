/* report/page.c: the files of a report: data files, gnuplot scripts, the
 * pictures gnuplot draws from them, index.html (page.h).  A user can
 * restyle any figure by editing NAME.gp and running `gnuplot NAME.gp` in
 * the report's folder. */
#define _XOPEN_SOURCE 700
#include "report/page.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "util/files.h"
#include "grainpress/alloc.h"

static const char *const EXTS[] = {"png", "svg", "gp", "dat"};

static void path_of(const gp_rep *r, const char *name, const char *ext, char *buf, size_t n) {
  snprintf(buf, n, "%s/%s%s%s", r->out, name, ext[0] ? "." : "", ext);
}

static int exists(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size > 0;
}

gp_rc gp_report_begin(gp_rep *r, const char *out, gp_report_out *res, gp_error *err) {
  memset(r, 0, sizeof *r);
  snprintf(r->out, sizeof r->out, "%s", out);
  r->res = res;
  const char *g = getenv("GRAINPRESS_GNUPLOT");
  r->gnuplot = g && *g ? g : "gnuplot";
  gp_error e;
  if (gp_mkdir_p(out, &e) != GP_OK)
    return gp_error_set(err, GP_ERR_IO, "report folder %s: cannot create it: %s", out, e.msg);
  r->html = open_memstream(&r->tables, &r->tables_len);
  if (!r->html) return gp_error_set(err, GP_ERR_IO, "report: open_memstream: %s", strerror(errno));
  res->dir = gp_strdup(out, "report folder");
  return GP_OK;
}

void gp_report_free(gp_rep *r) {
  if (!r) return;
  if (r->html) fclose(r->html);
  r->html = NULL;
  free(r->tables); /* from open_memstream */
  r->tables = NULL;
}

gp_rfig *gp_report_fig(gp_rep *r, const char *name, int w, int h, const char *fmt, ...) {
  if (r->nfig >= GP_RFIG_MAX) abort(); /* a fixed set of figures: a bug */
  gp_rfig *f = &r->fig[r->nfig++];
  memset(f, 0, sizeof *f);
  snprintf(f->name, sizeof f->name, "%s", name);
  f->w = w;
  f->h = h;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(f->title, sizeof f->title, fmt, ap);
  va_end(ap);
  return f;
}

/* Remove f's files (an earlier report's, or a half-written one's). */
static void rfig_remove(const gp_rep *r, const gp_rfig *f, int from) {
  char p[2200];
  for (size_t k = (size_t)from; k < sizeof EXTS / sizeof EXTS[0]; k++) {
    path_of(r, f->name, EXTS[k], p, sizeof p);
    unlink(p);
  }
}

void gp_rfig_missing(gp_rep *r, gp_rfig *f, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(f->why, sizeof f->why, fmt, ap);
  va_end(ap);
  f->ready = f->drawn = 0;
  rfig_remove(r, f, 0);
  gp_report_out_add(r->res, GP_REV_MISSING, f->name, f->title, f->why);
}

void gp_report_note(gp_rep *r, const char *fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  gp_report_out_add(r->res, GP_REV_NOTE, NULL, NULL, buf);
}

FILE *gp_rfig_dat(gp_rep *r, gp_rfig *f) {
  char p[2200];
  path_of(r, f->name, "dat", p, sizeof p);
  FILE *d = fopen(p, "w");
  if (!d) gp_rfig_missing(r, f, "cannot write %s: %s", p, strerror(errno));
  return d;
}

int gp_rfig_open(gp_rep *r, gp_rfig *f, const char *source, FILE **dat, FILE **gp) {
  *dat = gp_rfig_dat(r, f);
  *gp = gp_rfig_script(r, f, source);
  if (*dat && *gp) return 1;
  gp_rfig_done(r, f, *dat, *gp);
  return 0;
}

FILE *gp_rfig_script(gp_rep *r, gp_rfig *f, const char *source) {
  char p[2200];
  path_of(r, f->name, "gp", p, sizeof p);
  FILE *g = fopen(p, "w");
  if (!g) {
    gp_rfig_missing(r, f, "cannot write %s: %s", p, strerror(errno));
    return NULL;
  }
  fprintf(g,
          "# %s.gp: %s\n"
          "# Written by grainpress report from %s; the numbers are in %s.dat.\n"
          "# Redraw (after editing): gnuplot %s.gp in this folder writes %s.png and %s.svg%s.\n"
          "do for [out in \"%s\"] {\n"
          "  if (out eq \"png\") {\n"
          "    set terminal pngcairo size %d,%d enhanced font \"DejaVu Sans,11\" linewidth 1.4\n"
          "  } else {\n"
          "    set terminal svg size %d,%d enhanced font \"DejaVu Sans,11\" linewidth 1.4 "
          "background \"white\"\n"
          "  }\n"
          "  set output \"%s.\".out\n"
          "  reset\n"
          "  set encoding utf8\n"
          "  set key top right spacing 1.1 samplen 2.5\n"
          "  set grid lc rgb \"#dddddd\"\n",
          f->name, f->title, source, f->name, f->name, f->name, f->name,
          f->no_svg ? " (the SVG only with \"png svg\" below: too many grains for a small one)"
                    : "",
          f->no_svg ? "png" : "png svg", f->w, f->h, f->w, f->h, f->name);
  return g;
}

void gp_rfig_done(gp_rep *r, gp_rfig *f, FILE *dat, FILE *gp) {
  int bad = 0;
  if (gp) fputs("  unset multiplot\n  unset output\n}\n", gp);
  if (dat && (ferror(dat) | fclose(dat))) bad = 1;
  if (gp && (ferror(gp) | fclose(gp))) bad = 1;
  if (f->why[0]) return; /* already missing */
  if (!dat || !gp || bad) {
    gp_rfig_missing(r, f, "cannot write its data file or script in %s", r->out);
    return;
  }
  f->ready = 1;
}

void gp_dat_num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fputs("NaN", f);
}

void gp_gnuplot_text(char *dst, size_t n, const char *src) {
  size_t k = 0;
  for (; *src && k + 4 < n; src++) {
    unsigned char c = (unsigned char)*src;
    if (c < 0x20) continue;
    if (c == '"' || c == '\\') {
      dst[k++] = '\\';
    } else if (strchr("^_{}@&~", c)) {
      dst[k++] = '\\'; /* "\\_" in a gnuplot string: a literal _ in enhanced text */
      dst[k++] = '\\';
    }
    dst[k++] = (char)c;
  }
  dst[k] = 0;
}

void gp_html_put(FILE *f, const char *s) { gp_html_putn(f, s, strlen(s)); }

void gp_html_putn(FILE *f, const char *s, size_t n) {
  for (const char *e = s + n; s < e; s++) {
    switch (*s) {
    case '&': fputs("&amp;", f); break;
    case '<': fputs("&lt;", f); break;
    case '>': fputs("&gt;", f); break;
    case '"': fputs("&quot;", f); break;
    default: fputc(*s, f);
    }
  }
}

/* Run gnuplot on NAME.gp in the report folder, its messages appended to
 * log.  Returns the exit status, 127 when gnuplot could not be started. */
static int run_gnuplot(const gp_rep *r, const gp_rfig *f, const char *log) {
  char script[64];
  snprintf(script, sizeof script, "%s.gp", f->name);
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDERR_FILENO);
      dup2(fd, STDOUT_FILENO);
      close(fd);
    }
    if (chdir(r->out) != 0) _exit(126);
    execlp(r->gnuplot, r->gnuplot, script, (char *)NULL);
    _exit(127);
  }
  int status;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

/* The last non-empty line of the file at path, into buf. */
static void last_line(const char *path, char *buf, size_t n) {
  FILE *f = fopen(path, "r");
  char line[512];
  buf[0] = 0;
  if (!f) return;
  while (fgets(line, sizeof line, f)) {
    line[strcspn(line, "\r\n")] = 0;
    if (line[strspn(line, " \t^")]) snprintf(buf, n, "%s", line + strspn(line, " \t"));
  }
  fclose(f);
}

int gp_report_draw(gp_rep *r) {
  int failed = 0, cannot = 0;
  char log[2200], png[2200], svg[2200], msg[512];
  snprintf(log, sizeof log, "%s/.gnuplot.log", r->out);
  for (size_t i = 0; i < r->nfig; i++) {
    gp_rfig *f = &r->fig[i];
    if (!f->ready) continue;
    char nm[sizeof f->name];
    snprintf(nm, sizeof nm, "%s", f->name);
    path_of(r, f->name, "png", png, sizeof png);
    path_of(r, f->name, "svg", svg, sizeof svg);
    unlink(png);
    unlink(svg);
    if (cannot) {
      snprintf(f->why, sizeof f->why, "gnuplot (%s) could not be run; its script %s.gp and "
               "data %s.dat are written: install gnuplot-nox and run gnuplot %s.gp there",
               r->gnuplot, nm, nm, nm);
      failed++;
      continue;
    }
    int st = run_gnuplot(r, f, log);
    if (st == 127 || st == 126) {
      cannot = 1;
      gp_report_note(r, "gnuplot (%s) could not be run (not installed? Debian: apt-get install "
                     "gnuplot-nox): no pictures drawn; every figure's script NAME.gp and data "
                     "NAME.dat are in %s, run gnuplot NAME.gp there once it is installed",
                     r->gnuplot, r->out);
      i--; /* this figure again, as missing */
      continue;
    }
    if (st != 0 || !exists(png) || (!f->no_svg && !exists(svg))) {
      last_line(log, msg, sizeof msg);
      unlink(png);
      unlink(svg);
      snprintf(f->why, sizeof f->why, "gnuplot failed on %s.gp (exit %d): %s", nm, st,
               msg[0] ? msg : "no message");
      gp_report_out_add(r->res, GP_REV_GNUPLOT, f->name, NULL, f->why);
      failed++;
      continue;
    }
    f->drawn = 1;
  }
  unlink(log);
  r->res->nfig = r->nfig;
  r->res->drawn = 0;
  for (size_t i = 0; i < r->nfig; i++) r->res->drawn += r->fig[i].drawn;
  r->res->failed = (size_t)failed;
  return failed;
}

void gp_report_table(gp_rep *r, sqlite3 *d, const char *heading, const char *sql, int64_t id,
                     const char *text, int vertical) {
  sqlite3_stmt *st = NULL;
  FILE *h = r->html;
  if (sqlite3_prepare_v2(d, sql, -1, &st, NULL) != SQLITE_OK) return;
  if (text) sqlite3_bind_text(st, 1, text, -1, SQLITE_TRANSIENT);
  else sqlite3_bind_int64(st, 1, id);
  int nc = sqlite3_column_count(st), rows = 0;
  fprintf(h, "<div>\n<h2>%s</h2>\n<table>\n", heading);
  if (!vertical) {
    fputs("<tr>", h);
    for (int c = 0; c < nc; c++) {
      fputs("<th>", h);
      gp_html_put(h, sqlite3_column_name(st, c));
      fputs("</th>", h);
    }
    fputs("</tr>\n", h);
  }
  while (sqlite3_step(st) == SQLITE_ROW) {
    rows++;
    if (!vertical) fputs("<tr>", h);
    for (int c = 0; c < nc; c++) {
      char buf[600];
      switch (sqlite3_column_type(st, c)) {
      case SQLITE_NULL: snprintf(buf, sizeof buf, "-"); break;
      case SQLITE_FLOAT: snprintf(buf, sizeof buf, "%.6g", sqlite3_column_double(st, c)); break;
      default: snprintf(buf, sizeof buf, "%.590s", (const char *)sqlite3_column_text(st, c));
      }
      if (vertical) {
        fputs("<tr><th>", h);
        gp_html_put(h, sqlite3_column_name(st, c));
        fputs("</th>", h);
      }
      fputs("<td>", h);
      gp_html_put(h, buf);
      fputs(vertical ? "</td></tr>\n" : "</td>", h);
    }
    if (!vertical) fputs("</tr>\n", h);
  }
  if (!rows) fprintf(h, "<tr><td>(none)</td></tr>\n");
  fputs("</table>\n</div>\n", h);
  sqlite3_finalize(st);
}

gp_rc gp_report_index(gp_rep *r, const char *title, gp_error *err) {
  char path[2200], tmp[2300];
  snprintf(path, sizeof path, "%s/index.html", r->out);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *h = fopen(tmp, "w");
  if (!h) return gp_error_set(err, GP_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
  fflush(r->html);
  fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>", h);
  gp_html_put(h, title);
  fputs("</title>\n<style>\n"
        "body { font-family: 'DejaVu Sans', sans-serif; margin: 1.5em; color: #222; }\n"
        "table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 90%; }\n"
        "td, th { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }\n"
        "th { background: #f0f0f0; }\n"
        ".figs, .tables { display: flex; flex-wrap: wrap; gap: 1em 2em;\n"
        "  align-items: flex-start; }\n"
        "figure { margin: 0 0 1em 0; max-width: 100%; }\n"
        "figcaption { max-width: 800px; font-size: 90%; }\n"
        "img { border: 1px solid #ddd; max-width: 100%; height: auto; }\n"
        ".missing { color: #a00; }\n"
        "</style>\n</head>\n<body>\n<h1>", h);
  gp_html_put(h, title);
  fputs("</h1>\n", h);
  int nnotes = 0;
  for (size_t i = 0; i < r->res->nev; i++) {
    const gp_rev *v = &r->res->ev[i];
    if (v->kind != GP_REV_NOTE) continue;
    fputs(nnotes++ ? "<li>" : "<ul class=\"notes\">\n<li>", h);
    gp_html_put(h, v->text);
    fputs("</li>\n", h);
  }
  if (nnotes) fputs("</ul>\n", h);
  fputs("<h2>Figures</h2>\n<div class=\"figs\">\n", h);
  for (size_t i = 0; i < r->nfig; i++) {
    const gp_rfig *f = &r->fig[i];
    char png[2200], svg[2200];
    path_of(r, f->name, "png", png, sizeof png);
    path_of(r, f->name, "svg", svg, sizeof svg);
    if (!f->drawn || !exists(png) || (!f->no_svg && !exists(svg))) continue;
    fprintf(h, "<figure id=\"%s\">\n<img src=\"%s.png\" width=\"%d\" height=\"%d\" alt=\"", f->name,
            f->name, f->w, f->h);
    gp_html_put(h, f->title);
    fputs("\">\n<figcaption>", h);
    gp_html_put(h, f->title);
    if (!f->no_svg) fprintf(h, " <a href=\"%s.svg\">SVG</a>,", f->name);
    else fputs(" (no SVG: too many grains; see the script)", h);
    fprintf(h, " <a href=\"%s.gp\">gnuplot script</a>, <a href=\"%s.dat\">data</a>"
            "</figcaption>\n</figure>\n", f->name, f->name);
  }
  fputs("</div>\n", h);
  int nmiss = 0;
  for (size_t i = 0; i < r->nfig; i++) nmiss += !r->fig[i].drawn;
  if (nmiss) {
    fputs("<h2>Not drawn</h2>\n<ul class=\"missing\">\n", h);
    for (size_t i = 0; i < r->nfig; i++) {
      const gp_rfig *f = &r->fig[i];
      if (f->drawn) continue;
      fprintf(h, "<li>%s: ", f->name);
      gp_html_put(h, f->title);
      fputs(": ", h);
      gp_html_put(h, f->why[0] ? f->why : "not drawn");
      fputs("</li>\n", h);
    }
    fputs("</ul>\n", h);
  }
  fputs("<div class=\"tables\">\n", h);
  fwrite(r->tables, 1, r->tables_len, h);
  fputs("</div>\n", h);
  fputs("<p>Written by <code>grainpress report</code>. Each figure's numbers are in NAME.dat, "
        "its gnuplot script in NAME.gp (<code>gnuplot NAME.gp</code> in this folder redraws "
        "NAME.png and NAME.svg).</p>\n</body>\n</html>\n", h);
  gp_rc rc = gp_file_commit(h, tmp, path, err);
  if (rc != GP_OK) return rc;
  r->res->indexed = 1;
  return GP_OK;
}
