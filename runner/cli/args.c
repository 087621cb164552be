/* cli/args.c: the one option parser of the grainpress commands (args.h). */
#include "cli/args.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "queue/queue.h"

void gp_notice(void *ctx, const char *msg) {
  (void)ctx;
  fprintf(stderr, "grainpress: %s\n", msg);
}

int gp_report(const gp_error *e) {
  gp_notice(NULL, e->msg);
  return gp_exit_code(e->rc);
}

int gp_db_missing(const char *db) {
  struct stat sb;
  if (stat(db, &sb) == 0) return 0;
  fprintf(stderr, "grainpress: database %s: %s (enqueue jobs first)\n", db, strerror(errno));
  return GP_EXIT_DB;
}

int gp_usage_error(const char *cmd, const char *fmt, const char *arg) {
  fprintf(stderr, "grainpress %s: ", cmd);
  fprintf(stderr, fmt, arg);
  fprintf(stderr, "\n(see grainpress %s --help)\n", cmd);
  return GP_EXIT_USAGE;
}

int gp_args_done(int r, int *code) {
  *code = r < 0 ? GP_EXIT_OK : r;
  return r != 0;
}

/* The value of option o as given (argv text), checked and stored. */
static int take(const gp_cmdline *c, const gp_opt *o, const char *v) {
  char msg[256];
  snprintf(msg, sizeof msg, "%s %%s: %s", o->name, o->rule ? o->rule : "bad value");
  switch (o->kind) {
  case GP_OPT_FLAG: break;
  case GP_OPT_TEXT:
    if (o->max_len && (!v[0] || strlen(v) > o->max_len)) return gp_usage_error(c->cmd, msg, v);
    *(const char **)o->out = v;
    break;
  case GP_OPT_LIST: ((const char **)o->out)[(*o->count)++] = v; return 0;
  case GP_OPT_INT: {
    char *end;
    errno = 0;
    long long k = strtoll(v, &end, 10);
    if (errno || end == v || *end || k < o->ilo || k > o->ihi)
      return gp_usage_error(c->cmd, msg, v);
    *(long long *)o->out = k;
    break;
  }
  case GP_OPT_REAL: {
    char *end;
    errno = 0;
    double d = strtod(v, &end);
    if (errno || end == v || *end || !isfinite(d) || d > o->hi ||
        (o->lo_open ? !(d > o->lo) : !(d >= o->lo)))
      return gp_usage_error(c->cmd, msg, v);
    *(double *)o->out = d;
    break;
  }
  }
  if (o->count) *o->count = 1;
  return 0;
}

int gp_args_parse(const gp_cmdline *c, int argc, char **argv) {
  for (int i = 1; i < argc; i++) {
    const char *arg = argv[i];
    if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
      fputs(c->help, stdout);
      return -1;
    }
    const gp_opt *o = NULL;
    const char *v = NULL;
    for (size_t k = 0; k < c->nopts && !o; k++) {
      size_t n = strlen(c->opts[k].name);
      if (strncmp(arg, c->opts[k].name, n) != 0) continue;
      if (arg[n] == 0) o = &c->opts[k];
      else if (arg[n] == '=' && c->opts[k].kind != GP_OPT_FLAG) o = &c->opts[k], v = arg + n + 1;
    }
    if (o && o->kind == GP_OPT_FLAG) {
      *(int *)o->out = o->set_to;
      if (o->count) *o->count = 1;
      continue;
    }
    if (o) {
      if (!v) {
        if (i + 1 >= argc) {
          char m[128];
          snprintf(m, sizeof m, "%s %s", o->name, o->need ? o->need : "needs a value");
          return gp_usage_error(c->cmd, "%s", m);
        }
        v = argv[++i];
      }
      int r = take(c, o, v);
      if (r) return r;
      continue;
    }
    if (arg[0] == '-' && arg[1]) return gp_usage_error(c->cmd, "unknown option %s", arg);
    if (c->npos && *c->npos < c->max_pos) {
      c->pos[(*c->npos)++] = arg;
      continue;
    }
    return gp_usage_error(c->cmd, c->extra ? c->extra : "unexpected argument %s", arg);
  }
  return 0;
}
