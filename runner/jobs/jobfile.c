/* jobfile.c: job files and --set arguments to validated parameter sets.
 * The INI syntax is libinih's (comments start with ; or #, "key = value",
 * [section]); this file adds line numbers (through a counting reader),
 * duplicate detection, the section kinds and the sweep expansion.  Every
 * value is checked by the engine's gp_params_set when read and every
 * expanded job by gp_params_resolve, so the rules live in one place. */
#include "jobs/jobfile.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "grainpress/alloc.h"

typedef struct jf_key {
  char name[64];
  int line;
  size_t nvals;
  char **vals;
} jf_key;

typedef struct jf_section {
  char name[128]; /* as written between the brackets */
  char label[GP_SWEEP_MAX]; /* NAME of [sweep NAME] / [job NAME], or "" */
  int is_sweep;
  int line;       /* line of its first key */
  int has_priority, priority, priority_line; /* the key priority, not a parameter */
  size_t nkeys, cap;
  jf_key *keys;
} jf_section;

typedef struct jf_ctx {
  const char *src;  /* file name, or "--set" */
  int is_args;
  FILE *f;
  int line, at_bol;
  size_t nsec, cap;
  jf_section *secs;
  gp_error *err;
  int failed;
} jf_ctx;

void gp_joblist_init(gp_joblist *l) { memset(l, 0, sizeof *l); }

void gp_joblist_free(gp_joblist *l) {
  if (!l) return;
  gp_free(l->v);
  memset(l, 0, sizeof *l);
}

static void joblist_push(gp_joblist *l, const gp_jobspec *js) {
  if (l->n == l->cap) {
    l->cap = l->cap ? 2 * l->cap : 16;
    l->v = gp_realloc(l->v, l->cap * sizeof *l->v, "joblist");
  }
  l->v[l->n++] = *js;
}

/* "FILE line N" or "--set #N". */
static void where(const jf_ctx *c, int line, char *buf, size_t n) {
  if (c->is_args && line == 0)
    snprintf(buf, n, "--set");
  else if (c->is_args)
    snprintf(buf, n, "--set #%d", line);
  else
    snprintf(buf, n, "%s line %d", c->src, line);
}

static int fail(jf_ctx *c, int line, const char *msg) {
  if (!c->failed) {
    char w[300];
    where(c, line, w, sizeof w);
    gp_error_set(c->err, GP_ERR_INVALID, "%s: %s", w, msg);
    c->failed = 1;
  }
  return 0;
}

/* fgets with a line count, so the handler knows which line it is on. */
static char *counting_reader(char *str, int num, void *stream) {
  jf_ctx *c = stream;
  if (c->at_bol) c->line++;
  char *r = fgets(str, num, c->f);
  if (r) {
    size_t len = strlen(r);
    c->at_bol = len > 0 && r[len - 1] == '\n';
  }
  return r;
}

static void section_free(jf_section *s) {
  for (size_t k = 0; k < s->nkeys; k++) {
    for (size_t v = 0; v < s->keys[k].nvals; v++) gp_free(s->keys[k].vals[v]);
    gp_free(s->keys[k].vals);
  }
  gp_free(s->keys);
}

static void ctx_free(jf_ctx *c) {
  for (size_t i = 0; i < c->nsec; i++) section_free(&c->secs[i]);
  gp_free(c->secs);
}

/* The section named name: the current one, or a new one (a name seen
 * before and left is an error). */
static jf_section *section_get(jf_ctx *c, const char *name, int line) {
  char msg[400];
  if (c->nsec && strcmp(c->secs[c->nsec - 1].name, name) == 0) return &c->secs[c->nsec - 1];
  for (size_t i = 0; i < c->nsec; i++)
    if (strcmp(c->secs[i].name, name) == 0) {
      snprintf(msg, sizeof msg, "section [%s] appears twice (first at line %d); give each "
               "section its own name, e.g. [sweep a] and [sweep b]", name, c->secs[i].line);
      fail(c, line, msg);
      return NULL;
    }
  jf_section s;
  memset(&s, 0, sizeof s);
  if (strlen(name) >= sizeof s.name) {
    fail(c, line, "section name too long");
    return NULL;
  }
  snprintf(s.name, sizeof s.name, "%s", name);
  const char *rest = NULL;
  if (strncmp(name, "sweep", 5) == 0 && (name[5] == 0 || name[5] == ' ' || name[5] == '\t')) {
    s.is_sweep = 1;
    rest = name + 5;
  } else if (strncmp(name, "job", 3) == 0 && (name[3] == 0 || name[3] == ' ' || name[3] == '\t')) {
    rest = name + 3;
  } else {
    snprintf(msg, sizeof msg, "unknown section [%s]: sections are [job], [job NAME], [sweep] "
             "or [sweep NAME]", name);
    fail(c, line, msg);
    return NULL;
  }
  while (*rest == ' ' || *rest == '\t') rest++;
  if (strlen(rest) >= sizeof s.label) {
    snprintf(msg, sizeof msg, "section [%s]: name longer than %d characters", name,
             GP_SWEEP_MAX - 1);
    fail(c, line, msg);
    return NULL;
  }
  snprintf(s.label, sizeof s.label, "%s", rest);
  s.line = line;
  if (c->nsec == c->cap) {
    c->cap = c->cap ? 2 * c->cap : 4;
    c->secs = gp_realloc(c->secs, c->cap * sizeof *c->secs, "job file sections");
  }
  c->secs[c->nsec++] = s;
  return &c->secs[c->nsec - 1];
}

/* priority = N: one integer for every job of the section, in
 * [GP_PRIORITY_MIN, GP_PRIORITY_MAX]; a list is refused, in sweeps too. */
static int add_priority(jf_ctx *c, jf_section *s, const char *value, int line) {
  char msg[400];
  if (s->has_priority) {
    snprintf(msg, sizeof msg, "duplicate key priority in [%s] (first set at line %d)", s->name,
             s->priority_line);
    return fail(c, line, msg);
  }
  char *end;
  errno = 0;
  long long v = strtoll(value, &end, 10);
  if (errno || end == value || *end || v < GP_PRIORITY_MIN || v > GP_PRIORITY_MAX) {
    snprintf(msg, sizeof msg, "priority = %.100s: must be one integer in [%d, %d] (higher "
             "runs first; it applies to every job of [%.100s])", value, GP_PRIORITY_MIN,
             GP_PRIORITY_MAX, s->name);
    return fail(c, line, msg);
  }
  s->has_priority = 1;
  s->priority = (int)v;
  s->priority_line = line;
  return 1;
}

/* Add key = value (a list in sweeps) to the current section. */
static int add_key(jf_ctx *c, const char *section, const char *name, const char *value,
                   int line) {
  char msg[1400];
  if (c->failed) return 0;
  if (!section || !section[0]) {
    snprintf(msg, sizeof msg, "%s = %s outside a section: start the file with [job] or [sweep]",
             name, value);
    return fail(c, line, msg);
  }
  jf_section *s = section_get(c, section, line);
  if (!s) return 0;
  if (strcmp(name, "priority") == 0) return add_priority(c, s, value, line);
  const gp_param_info *info = gp_params_find(name);
  if (!info) {
    size_t n, len = 0;
    const gp_param_info *t = gp_params_table(&n);
    char known[900] = "";
    for (size_t i = 0; i < n && len + 70 < sizeof known; i++)
      len += (size_t)snprintf(known + len, sizeof known - len, "%s%s", i ? " " : "", t[i].name);
    snprintf(msg, sizeof msg, "unknown parameter '%s' (parameters: %s)", name, known);
    return fail(c, line, msg);
  }
  for (size_t k = 0; k < s->nkeys; k++)
    if (strcmp(s->keys[k].name, name) == 0) {
      snprintf(msg, sizeof msg, "duplicate key %s in [%s] (first set at line %d)", name,
               s->name, s->keys[k].line);
      return fail(c, line, msg);
    }
  jf_key key;
  memset(&key, 0, sizeof key);
  snprintf(key.name, sizeof key.name, "%s", name);
  key.line = line;
  /* Split: strings are one value, numbers a comma/space separated list. */
  char *copy = gp_strdup(value, "job file value");
  size_t cap = 0;
  if (info->type == GP_PT_STRING) {
    key.vals = gp_malloc(sizeof *key.vals, "job file values");
    key.vals[0] = gp_strdup(value, "job file value");
    key.nvals = 1;
  } else {
    for (char *tok = strtok(copy, ", \t"); tok; tok = strtok(NULL, ", \t")) {
      if (key.nvals == cap) {
        cap = cap ? 2 * cap : 4;
        key.vals = gp_realloc(key.vals, cap * sizeof *key.vals, "job file values");
      }
      key.vals[key.nvals++] = gp_strdup(tok, "job file value");
    }
  }
  gp_free(copy);
  int ok = 1;
  if (key.nvals == 0) {
    snprintf(msg, sizeof msg, "%s has no value", name);
    ok = fail(c, line, msg);
  } else if (key.nvals > 1 && !s->is_sweep) {
    snprintf(msg, sizeof msg, "%s = %s: a list of values is allowed in [sweep] sections only",
             name, value);
    ok = fail(c, line, msg);
  }
  /* Each value on its own: type and range, with the engine's message. */
  for (size_t v = 0; ok && v < key.nvals; v++) {
    gp_params p;
    gp_error e;
    gp_params_defaults(&p);
    if (gp_params_set(&p, name, key.vals[v], &e) != GP_OK) ok = fail(c, line, e.msg);
  }
  if (!ok) {
    for (size_t v = 0; v < key.nvals; v++) gp_free(key.vals[v]);
    gp_free(key.vals);
    return 0;
  }
  if (s->nkeys == s->cap) {
    s->cap = s->cap ? 2 * s->cap : 8;
    s->keys = gp_realloc(s->keys, s->cap * sizeof *s->keys, "job file keys");
  }
  s->keys[s->nkeys++] = key;
  return 1;
}

static int ini_handler_cb(void *user, const char *section, const char *name,
                          const char *value) {
  jf_ctx *c = user;
  return add_key(c, section, name, value, c->line);
}

/* Expand every section of c into out (all or nothing). */
static gp_rc expand(jf_ctx *c, gp_joblist *out, gp_error *err) {
  gp_joblist tmp;
  gp_joblist_init(&tmp);
  gp_rc rc = GP_OK;
  char w[300];
  for (size_t si = 0; si < c->nsec; si++) {
    const jf_section *s = &c->secs[si];
    size_t total = 1;
    for (size_t k = 0; k < s->nkeys; k++) {
      total *= s->keys[k].nvals;
      if (total > GP_SWEEP_MAX_JOBS) {
        where(c, c->is_args ? 0 : s->line, w, sizeof w);
        rc = gp_error_set(err, GP_ERR_INVALID, "%s: [%s] expands to more than %d jobs", w,
                          s->name, GP_SWEEP_MAX_JOBS);
        goto end;
      }
    }
    for (size_t j = 0; j < total; j++) {
      gp_jobspec js;
      gp_error e;
      char combo[700] = "";
      size_t clen = 0;
      gp_params_defaults(&js.p);
      js.priority = s->priority;
      js.has_priority = s->has_priority;
      if (s->label[0] && gp_params_set(&js.p, "sweep", s->label, &e) != GP_OK) {
        where(c, c->is_args ? 0 : s->line, w, sizeof w);
        rc = gp_error_set(err, GP_ERR_INVALID, "%s: [%s]: %s", w, s->name, e.msg);
        goto end;
      }
      /* Mixed radix, the last key varying fastest. */
      size_t rem = j;
      size_t *pick = gp_malloc((s->nkeys + 1) * sizeof *pick, "sweep index");
      for (size_t k = s->nkeys; k-- > 0;) {
        pick[k] = rem % s->keys[k].nvals;
        rem /= s->keys[k].nvals;
      }
      for (size_t k = 0; k < s->nkeys; k++) {
        const char *val = s->keys[k].vals[pick[k]];
        gp_params_set(&js.p, s->keys[k].name, val, &e); /* checked when read */
        if (s->keys[k].nvals > 1 && clen + 80 < sizeof combo)
          clen += (size_t)snprintf(combo + clen, sizeof combo - clen, " %s=%s",
                                   s->keys[k].name, val);
      }
      gp_free(pick);
      if (gp_params_resolve(&js.p, &e) != GP_OK) {
        /* The engine's message starts "NAME = VALUE:" when one parameter is
         * at fault (dt above the bound, phi0 out of reach): point at its line. */
        int line = s->line;
        for (size_t k = 0; k < s->nkeys; k++) {
          size_t kl = strlen(s->keys[k].name);
          if (!strncmp(e.msg, s->keys[k].name, kl) && !strncmp(e.msg + kl, " = ", 3))
            line = s->keys[k].line;
        }
        where(c, c->is_args ? 0 : line, w, sizeof w);
        if (c->is_args)
          rc = gp_error_set(err, GP_ERR_INVALID, "%s:%s%s %s", w, clen ? " job" : "", combo,
                            e.msg);
        else
          rc = gp_error_set(err, GP_ERR_INVALID, "%s: [%s]%s%s: %s", w, s->name,
                            clen ? " job" : "", combo, e.msg);
        goto end;
      }
      where(c, c->is_args ? 0 : s->line, w, sizeof w);
      snprintf(js.origin, sizeof js.origin, "%.200s [%.40s]", w, s->name);
      joblist_push(&tmp, &js);
    }
  }
  for (size_t i = 0; i < tmp.n; i++) joblist_push(out, &tmp.v[i]);
end:
  gp_joblist_free(&tmp);
  return rc;
}

gp_rc gp_jobfile_parse(const char *path, gp_joblist *out, gp_error *err) {
  jf_ctx c;
  memset(&c, 0, sizeof c);
  c.src = path;
  c.err = err;
  c.at_bol = 1;
  gp_rc rc = GP_OK;
  c.f = fopen(path, "r");
  if (!c.f) {
    rc = gp_error_set(err, GP_ERR_IO, "job file %s: cannot open: %s", path, strerror(errno));
    goto end;
  }
  int r = ini_parse_stream(counting_reader, &c, ini_handler_cb, &c);
  if (c.failed) {
    rc = GP_ERR_INVALID;
    goto end;
  }
  if (r == -1 || ferror(c.f)) {
    rc = gp_error_set(err, GP_ERR_IO, "job file %s: read error", path);
    goto end;
  }
  if (r != 0) {
    rc = gp_error_set(err, GP_ERR_INVALID,
                      "%s line %d: syntax error (expected [section], key = value or a "
                      "comment)", path, r);
    goto end;
  }
  if (c.nsec == 0) {
    rc = gp_error_set(err, GP_ERR_INVALID,
                      "job file %s: no jobs (empty file? it needs a [job] or [sweep] section "
                      "with parameters)", path);
    goto end;
  }
  rc = expand(&c, out, err);
end:
  if (c.f) fclose(c.f);
  ctx_free(&c);
  return rc;
}

gp_rc gp_jobfile_parse_sets(const char *const *sets, size_t n, gp_joblist *out,
                            gp_error *err) {
  jf_ctx c;
  memset(&c, 0, sizeof c);
  c.src = "--set";
  c.is_args = 1;
  c.err = err;
  gp_rc rc = GP_OK;
  for (size_t i = 0; i < n && !c.failed; i++) {
    const char *eq = strchr(sets[i], '=');
    if (!eq || eq == sets[i]) {
      char msg[300];
      snprintf(msg, sizeof msg, "'%.200s': expected NAME=VALUE", sets[i]);
      fail(&c, (int)i + 1, msg);
      break;
    }
    char name[64];
    size_t len = (size_t)(eq - sets[i]);
    if (len >= sizeof name) len = sizeof name - 1;
    memcpy(name, sets[i], len);
    name[len] = 0;
    add_key(&c, "sweep", name, eq + 1, (int)i + 1);
  }
  if (c.failed) {
    rc = GP_ERR_INVALID;
    goto end;
  }
  if (c.nsec == 0) section_get(&c, "sweep", 1); /* all defaults */
  rc = expand(&c, out, err);
end:
  ctx_free(&c);
  return rc;
}
