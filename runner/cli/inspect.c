/* cli/inspect.c: the commands that read or nudge the queue without running
 * jobs: query (read-only SQL), status, show, cancel, retry and summarize
 * (done jobs' summaries again from their rows), and the table printer they
 * and the demo share.  Options through args.c; the
 * database only through queue.h's small functions. */
#define _XOPEN_SOURCE 700
#include "cli/inspect.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/args.h"
#include "grainpress/alloc.h"
#include "queue/queue.h"
#include "queue/store.h"

/* ---- query and table output -------------------------------------------- */

/* A cell as text: shortest %.Ng that reads back exactly (csv) or %.6g. */
static void cell_text(sqlite3_stmt *st, int c, int csv, char *buf, size_t n) {
  switch (sqlite3_column_type(st, c)) {
  case SQLITE_NULL: snprintf(buf, n, "%s", csv ? "" : "-"); break;
  case SQLITE_INTEGER: snprintf(buf, n, "%lld", (long long)sqlite3_column_int64(st, c)); break;
  case SQLITE_FLOAT: {
    double v = sqlite3_column_double(st, c);
    if (!csv) {
      snprintf(buf, n, "%.6g", v);
      break;
    }
    for (int prec = 15; prec <= 17; prec++) {
      snprintf(buf, n, "%.*g", prec, v);
      if (strtod(buf, NULL) == v) break;
    }
    break;
  }
  default: snprintf(buf, n, "%s", (const char *)sqlite3_column_text(st, c)); break;
  }
}

static void csv_field(FILE *f, const char *s) {
  if (!strpbrk(s, ",\"\n\r")) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"') fputc('"', f);
    fputc(*s, f);
  }
  fputc('"', f);
}

/* Run one prepared statement and print its rows (CSV with header or an
 * aligned table).  Returns GP_OK or a database error. */
static gp_rc print_rows(gp_queue *q, sqlite3_stmt *st, int csv, FILE *f, gp_error *err) {
  int nc = sqlite3_column_count(st);
  size_t nrows = 0, cap = 0;
  char **cells = NULL;
  size_t *width = gp_calloc((size_t)nc + 1, sizeof *width, "column widths");
  gp_rc rc = GP_OK;
  if (csv) {
    for (int c = 0; c < nc; c++) {
      if (c) fputc(',', f);
      csv_field(f, sqlite3_column_name(st, c));
    }
    fputc('\n', f);
  }
  for (int c = 0; c < nc; c++) width[c] = strlen(sqlite3_column_name(st, c));
  int r;
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    char buf[4096];
    for (int c = 0; c < nc; c++) {
      cell_text(st, c, csv, buf, sizeof buf);
      if (csv) {
        if (c) fputc(',', f);
        csv_field(f, buf);
        continue;
      }
      if (nrows * (size_t)nc + (size_t)c >= cap) {
        cap = cap ? 2 * cap : 256;
        cells = gp_realloc(cells, cap * sizeof *cells, "table cells");
      }
      cells[nrows * (size_t)nc + (size_t)c] = gp_strdup(buf, "table cell");
      if (strlen(buf) > width[c]) width[c] = strlen(buf);
    }
    if (csv) fputc('\n', f);
    else nrows++;
  }
  if (r != SQLITE_DONE) rc = gp_queue_error(q, err, "query");
  if (!csv && rc == GP_OK) {
    for (int c = 0; c < nc; c++)
      fprintf(f, "%s%-*s", c ? "  " : "", (int)width[c], sqlite3_column_name(st, c));
    fputc('\n', f);
    for (int c = 0; c < nc; c++) {
      fprintf(f, "%s", c ? "  " : "");
      for (size_t k = 0; k < width[c]; k++) fputc('-', f);
    }
    fputc('\n', f);
    for (size_t i = 0; i < nrows; i++) {
      for (int c = 0; c < nc; c++) {
        const char *s = cells[i * (size_t)nc + (size_t)c];
        int numeric = s[0] && strspn(s, "0123456789.-+eE") == strlen(s);
        fprintf(f, numeric ? "%s%*s" : "%s%-*s", c ? "  " : "", (int)width[c], s);
      }
      fputc('\n', f);
    }
    fprintf(f, "(%zu row%s)\n", nrows, nrows == 1 ? "" : "s");
  }
  if (!csv)
    for (size_t i = 0; i < nrows * (size_t)nc; i++) gp_free(cells[i]);
  gp_free(cells);
  gp_free(width);
  return rc;
}

static const char QUERY_HELP[] =
    "usage: grainpress query [--db PATH] [--csv | --table] \"SQL\"\n"
    "Run one read-only SQL statement (the database is opened read-only) and print\n"
    "its rows as an aligned table (default) or as CSV with a header line (--csv).\n"
    "Views: summary, samples, profiles, fig5_gap, fig6_phi0, fig7_inertial;\n"
    "tables: jobs, sample_data, profile_data, summaries, events (docs/cli.md).\n";

gp_rc gp_run_query(const char *db, const char *sql, int csv, gp_error *err) {
  gp_queue *q = NULL;
  sqlite3_stmt *st = NULL;
  gp_rc rc = gp_queue_open(db, 1, &q, err);
  if (rc == GP_OK && (rc = gp_queue_prepare_query(q, sql, &st, err)) == GP_OK)
    rc = print_rows(q, st, csv, stdout, err);
  sqlite3_finalize(st);
  gp_queue_close(q);
  return rc;
}

int gp_cmd_query(int argc, char **argv) {
  const char *db = DEFAULT_DB, *sql = NULL;
  int csv = 0, nsql = 0, code;
  const gp_opt opts[] = {
      {.name = "--db", .kind = GP_OPT_TEXT, .out = &db},
      {.name = "--csv", .kind = GP_OPT_FLAG, .out = &csv, .set_to = 1},
      {.name = "--table", .kind = GP_OPT_FLAG, .out = &csv, .set_to = 0},
  };
  gp_cmdline cl = {.cmd = "query", .help = QUERY_HELP, .opts = opts, .nopts = 3, .pos = &sql,
                   .max_pos = 1, .npos = &nsql,
                   .extra = "one SQL argument only (extra: %s); quote the statement"};
  if (gp_args_done(gp_args_parse(&cl, argc, argv), &code)) return code;
  if (!sql) return gp_usage_error("query", "%s", "give an SQL statement");
  gp_error e;
  int r = gp_db_missing(db);
  if (r) return r;
  if (gp_run_query(db, sql, csv, &e) != GP_OK) return gp_report(&e);
  return GP_EXIT_OK;
}

/* ---- status and show --------------------------------------------------- */

static const char STATUS_HELP[] =
    "usage: grainpress status [--db PATH]\n"
    "Counts of jobs by state, and the running jobs with their progress, worker and\n"
    "the age of their last heartbeat.\n";

/* --db and at most one positional argument (*pos, required when pos is
 * not NULL).  0 to go on, else the command ends with *code. */
static int simple_args(const char *cmd, const char *help, int argc, char **argv,
                       const char **db, const char **pos, int *code) {
  int npos = 0;
  const gp_opt opts[] = {{.name = "--db", .kind = GP_OPT_TEXT, .out = db}};
  gp_cmdline cl = {.cmd = cmd, .help = help, .opts = opts, .nopts = 1, .pos = pos,
                   .max_pos = pos ? 1 : 0, .npos = &npos};
  if (gp_args_done(gp_args_parse(&cl, argc, argv), code)) return 1;
  if (pos && !*pos) {
    *code = gp_usage_error(cmd, "%s", "give a job id");
    return 1;
  }
  return 0;
}

static int open_or_report(const char *db, int readonly, gp_queue **q) {
  gp_error e;
  int r = gp_db_missing(db);
  if (r) return r;
  if (gp_queue_open(db, readonly, q, &e) != GP_OK) return gp_report(&e);
  return 0;
}

int gp_cmd_status(int argc, char **argv) {
  const char *db = DEFAULT_DB;
  int r;
  if (simple_args("status", STATUS_HELP, argc, argv, &db, NULL, &r)) return r;
  gp_queue *q = NULL;
  if ((r = open_or_report(db, 0, &q))) return r;
  gp_error e;
  int code = GP_EXIT_OK;
  sqlite3_stmt *st = NULL;
  char sql[1024];
  printf("database %s\n", db);
  if (gp_queue_prepare(q,
                       "SELECT sum(state = 'queued'), sum(state = 'running'), "
                       "sum(state = 'done'), sum(state = 'failed'), sum(state = 'cancelled'), "
                       "count(*) FROM jobs", &st, "status", &e) != GP_OK) {
    code = gp_report(&e);
    goto end;
  }
  if (sqlite3_step(st) != SQLITE_ROW) {
    code = gp_report((gp_queue_error(q, &e, "status"), &e));
    goto end;
  }
  printf("jobs %d: queued %d  running %d  done %d  failed %d  cancelled %d\n",
         sqlite3_column_int(st, 5), sqlite3_column_int(st, 0), sqlite3_column_int(st, 1),
         sqlite3_column_int(st, 2), sqlite3_column_int(st, 3), sqlite3_column_int(st, 4));
  sqlite3_finalize(st);
  st = NULL;
  snprintf(sql, sizeof sql,
           "SELECT id AS job, sweep, worker, printf('%%.0f s', %.3f - heartbeat_at) AS heartbeat, "
           "printf('%%.0f s', lease_expires - %.3f) AS lease_left, attempts, "
           "printf('%%.2f / %%.2f', coalesce(progress_s, 0), s_max) AS \"s / s_max\", "
           "coalesce(printf('%%.2f', progress_L), '-') AS L, "
           "coalesce(printf('%%.2f', progress_L_direct), '-') AS L_direct, "
           "progress_sigma_p AS sigma_p, progress_rate AS \"particle-steps/s\" "
           "FROM jobs WHERE state = 'running' ORDER BY id", gp_now(), gp_now());
  if (gp_queue_prepare(q, sql, &st, "status", &e) != GP_OK) {
    code = gp_report(&e);
    goto end;
  }
  printf("\nrunning:\n");
  if (print_rows(q, st, 0, stdout, &e) != GP_OK) code = gp_report(&e);
  sqlite3_finalize(st);
  st = NULL;
  if (gp_queue_prepare(q,
                       "SELECT id AS job, sweep, attempts, last_error FROM jobs "
                       "WHERE state = 'failed' ORDER BY id", &st, "status", &e) == GP_OK) {
    printf("\nfailed:\n");
    if (print_rows(q, st, 0, stdout, &e) != GP_OK) code = gp_report(&e);
  }
end:
  sqlite3_finalize(st);
  gp_queue_close(q);
  return code;
}

/* Print the rows of sql (one bound integer ?1 = id) as "name: value" lines. */
static gp_rc print_record(gp_queue *q, const char *sql, int64_t id, gp_error *err) {
  sqlite3_stmt *st = NULL;
  gp_rc rc = gp_queue_prepare(q, sql, &st, "show", err);
  if (rc != GP_OK) goto end;
  sqlite3_bind_int64(st, 1, id);
  int r;
  while ((r = sqlite3_step(st)) == SQLITE_ROW) {
    for (int c = 0; c < sqlite3_column_count(st); c++) {
      char buf[4096];
      cell_text(st, c, 1, buf, sizeof buf);
      printf("  %-16s %s\n", sqlite3_column_name(st, c), buf);
    }
  }
  if (r != SQLITE_DONE) rc = gp_queue_error(q, err, "show");
end:
  sqlite3_finalize(st);
  return rc;
}

static const char SHOW_HELP[] =
    "usage: grainpress show [--db PATH] ID\n"
    "Everything about job ID: parameters, state, attempts, errors and events,\n"
    "the checkpoint file, the summary.\n";

int gp_show_job(const char *db, int64_t id, int with_events) {
  gp_queue *q = NULL;
  int r;
  if ((r = open_or_report(db, 1, &q))) return r;
  gp_error e;
  gp_job job;
  int found = 0, code = GP_EXIT_OK;
  if (gp_queue_get(q, id, &job, &found, &e) != GP_OK) { code = gp_report(&e); goto end; }
  if (!found) {
    fprintf(stderr, "grainpress show: job %lld: no such job in %s\n", (long long)id, db);
    code = GP_EXIT_USAGE;
    goto end;
  }
  char dir[4096];
  gp_queue_job_dir(q, id, dir, sizeof dir);
  printf("job %lld\n", (long long)id);
  if (print_record(q, "SELECT state, priority, attempts, max_attempts, worker, "
                   "datetime(created_at, 'unixepoch', 'localtime') AS created, "
                   "datetime(started_at, 'unixepoch', 'localtime') AS started, "
                   "datetime(finished_at, 'unixepoch', 'localtime') AS finished, "
                   "datetime(heartbeat_at, 'unixepoch', 'localtime') AS heartbeat, "
                   "datetime(lease_expires, 'unixepoch', 'localtime') AS lease_expires, "
                   "last_error, hash, checkpoint, snapshots, progress_step, progress_s, "
                   "progress_L, progress_L_direct, "
                   "(SELECT count(*) FROM sample_data WHERE job_id = ?1) AS sample_rows, "
                   "(SELECT count(*) FROM profile_data WHERE job_id = ?1) AS profile_rows "
                   "FROM jobs WHERE id = ?1", id, &e) != GP_OK) {
    code = gp_report(&e);
    goto end;
  }
  printf("  %-16s %s\n", "run_dir", dir);
  printf("parameters\n");
  size_t np;
  const gp_param_info *t = gp_params_table(&np);
  for (size_t i = 0; i < np; i++) {
    if (t[i].type == GP_PT_STRING)
      printf("  %-16s %s\n", t[i].name, (const char *)&job.p + t[i].offset);
    else if (gp_params_unset(&job.p, &t[i])) /* a number not set: its source's value */
      printf("  %-16s %.17g (not set: %s)\n", t[i].name, gp_params_value(&job.p, &t[i]),
             t[i].unset_is);
    else
      printf("  %-16s %.17g\n", t[i].name, gp_params_get(&job.p, &t[i]));
  }
  printf("summary%s\n", strcmp(job.state, "done") ? " (none: the job is not done)" : "");
  if (print_record(q, "SELECT * FROM summaries WHERE job_id = ?1", id, &e) != GP_OK) {
    code = gp_report(&e);
    goto end;
  }
  if (with_events) {
    sqlite3_stmt *st = NULL;
    printf("events\n");
    if (gp_queue_prepare(q, "SELECT datetime(at, 'unixepoch', 'localtime') AS at, worker, "
                         "event, detail FROM events WHERE job_id = ?1 ORDER BY id", &st,
                         "show", &e) == GP_OK) {
      sqlite3_bind_int64(st, 1, id);
      if (print_rows(q, st, 0, stdout, &e) != GP_OK) code = gp_report(&e);
    }
    sqlite3_finalize(st);
  }
end:
  gp_queue_close(q);
  return code;
}

static int parse_id(const char *cmd, const char *s, int64_t *id) {
  char *end;
  errno = 0;
  long long v = strtoll(s, &end, 10);
  if (errno || end == s || *end || v < 1)
    return gp_usage_error(cmd, "job id %s: must be an integer >= 1", s);
  *id = v;
  return 0;
}

int gp_cmd_show(int argc, char **argv) {
  const char *db = DEFAULT_DB, *pos = NULL;
  int64_t id = 0;
  int r;
  if (simple_args("show", SHOW_HELP, argc, argv, &db, &pos, &r)) return r;
  if ((r = parse_id("show", pos, &id))) return r;
  return gp_show_job(db, id, 1);
}

static const char CANCEL_HELP[] =
    "usage: grainpress cancel [--db PATH] ID\n"
    "Cancel a queued, running or failed job (a running job's worker drops it at its\n"
    "next heartbeat).  Done jobs cannot be cancelled.\n";
static const char RETRY_HELP[] =
    "usage: grainpress retry [--db PATH] ID\n"
    "Put a failed or cancelled job back in the queue with its attempts reset; it\n"
    "resumes from its checkpoint when it has one.\n";

static int transition(const char *cmd, const char *help, int argc, char **argv,
                      gp_rc (*fn)(gp_queue *, int64_t, gp_error *)) {
  const char *db = DEFAULT_DB, *pos = NULL;
  int64_t id = 0;
  int r;
  if (simple_args(cmd, help, argc, argv, &db, &pos, &r)) return r;
  if ((r = parse_id(cmd, pos, &id))) return r;
  gp_queue *q = NULL;
  if ((r = open_or_report(db, 0, &q))) return r;
  gp_error e;
  int code = GP_EXIT_OK;
  if (fn(q, id, &e) != GP_OK) code = gp_report(&e);
  else printf("job %lld %s\n", (long long)id, fn == gp_queue_cancel ? "cancelled" : "queued");
  gp_queue_close(q);
  return code;
}

int gp_cmd_cancel(int argc, char **argv) {
  return transition("cancel", CANCEL_HELP, argc, argv, gp_queue_cancel);
}

int gp_cmd_retry(int argc, char **argv) {
  return transition("retry", RETRY_HELP, argc, argv, gp_queue_retry);
}

/* ---- summarize ----------------------------------------------------------- */

static const char SUMMARIZE_HELP[] =
    "usage: grainpress summarize [--db PATH] (ID... | --all)\n"
    "Recompute the summary of each done job (or of every done job) from its stored\n"
    "samples and profiles with this build's analysis, and rewrite its summary row\n"
    "and the final fronts of its samples (one transaction per job; an event\n"
    "'summarized' names the build).  For databases made by an older grainpress: a\n"
    "summary recomputed by the build that ran the job is bitwise the same.\n"
    "Prints one line per job.  Exit status: 0 all done, 2 bad usage or a job that\n"
    "is unknown or not done (nothing written for it; the others are still done),\n"
    "3 database error.\n";

static int summarize_one(gp_queue *q, int64_t id) {
  gp_summary s;
  gp_error e;
  if (gp_store_resummarize(q, id, &s, &e) != GP_OK) return gp_report(&e);
  printf("job %lld: %d samples, nu_m %.4g, theta %.3g deg, L_direct(s) slope %.3g, K_y %.3g, "
         "K_z %.3g, K_z fit %.3g (measured sigma_T: %.3g)%s%s\n",
         (long long)id, s.n_samples, s.nu_m, s.theta_deg, s.Ls_slope, s.Ky, s.Kz, s.Kz_fit,
         s.Kz_fit_meas, s.note[0] ? "; note: " : "", s.note);
  return GP_EXIT_OK;
}

int gp_cmd_summarize(int argc, char **argv) {
  const char *db = DEFAULT_DB;
  int all = 0, npos = 0, nids = 0, code = GP_EXIT_OK;
  const char **pos = gp_calloc((size_t)argc + 1, sizeof *pos, "summarize args");
  int64_t *ids = gp_malloc((size_t)(argc > 0 ? argc : 1) * sizeof *ids, "summarize ids");
  const gp_opt opts[] = {
      {.name = "--db", .kind = GP_OPT_TEXT, .out = &db},
      {.name = "--all", .kind = GP_OPT_FLAG, .out = &all, .set_to = 1},
  };
  gp_cmdline cl = {.cmd = "summarize", .help = SUMMARIZE_HELP, .opts = opts, .nopts = 2,
                   .pos = pos, .max_pos = argc, .npos = &npos};
  gp_queue *q = NULL;
  if (gp_args_done(gp_args_parse(&cl, argc, argv), &code)) goto end;
  for (int i = 0; i < npos; i++)
    if ((code = parse_id("summarize", pos[i], &ids[nids++]))) goto end;
  if (all == (nids > 0)) {
    code = gp_usage_error("summarize", "%s", "give job ids or --all (not both)");
    goto end;
  }
  if ((code = open_or_report(db, 0, &q))) goto end;
  if (all) {
    sqlite3_stmt *st = NULL;
    gp_error e;
    if (gp_queue_prepare(q, "SELECT id FROM jobs WHERE state = 'done' ORDER BY id", &st,
                         "summarize", &e) != GP_OK) {
      code = gp_report(&e);
    } else {
      while (sqlite3_step(st) == SQLITE_ROW) {
        ids = gp_realloc(ids, (size_t)(nids + 1) * sizeof *ids, "summarize ids");
        ids[nids++] = sqlite3_column_int64(st, 0);
      }
    }
    sqlite3_finalize(st);
    if (code == GP_EXIT_OK && nids == 0) printf("no done jobs in %s\n", db);
  }
  for (int i = 0; i < nids && code != GP_EXIT_DB; i++) {
    int c = summarize_one(q, ids[i]);
    if (c != GP_EXIT_OK && (code == GP_EXIT_OK || c == GP_EXIT_DB)) code = c;
  }
end:
  gp_queue_close(q);
  gp_free(ids);
  gp_free(pos);
  return code;
}
