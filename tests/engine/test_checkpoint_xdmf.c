/* test_checkpoint_xdmf.c: the XDMF companions ParaView opens.  For a
 * checkpoint (one frame) and a snapshot series (three frames): the .xmf is
 * well-formed XML (a small checker below: one root, nested and closed tags,
 * quoted and unique attributes, valid entities; it is itself checked on
 * broken documents), and every HDF DataItem names the .h5 next to it and a
 * dataset that exists there, with the Dimensions, number type and precision
 * the dataset has; each frame's hyperslab selects that frame; the Time of
 * each frame is the time stored for it; the grid has n points. */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <hdf5.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_checkpoint_util.h"

/* ---- a small well-formedness checker -------------------------------- */

#define MAXDEPTH 32
#define MAXATTR 16

typedef struct xattr {
  char name[64];
  char value[256];
} xattr;

typedef struct xelem {
  char name[64];
  xattr attr[MAXATTR];
  int nattr;
  char text[512]; /* character data directly inside (trimmed) */
  int nchild;
} xelem;

/* Called for each element when it closes, with its ancestors (stack[0] is
 * the root, stack[depth] the element). */
typedef void (*xml_visit)(void *ctx, xelem *stack, int depth);

typedef struct xml {
  const char *s;
  size_t at;
  char err[256];
} xml;

static int xfail(xml *x, const char *what) {
  if (!x->err[0]) snprintf(x->err, sizeof x->err, "%s at byte %zu", what, x->at);
  return 0;
}

static int is_name0(int c) { return isalpha(c) || c == '_' || c == ':'; }
static int is_name(int c) { return isalnum(c) || c == '_' || c == ':' || c == '.' || c == '-'; }

static int parse_name(xml *x, char *out, size_t n) {
  size_t k = 0;
  if (!is_name0((unsigned char)x->s[x->at])) return xfail(x, "bad name");
  while (is_name((unsigned char)x->s[x->at])) {
    if (k + 1 >= n) return xfail(x, "name too long");
    out[k++] = x->s[x->at++];
  }
  out[k] = '\0';
  return 1;
}

static void skip_ws(xml *x) {
  while (isspace((unsigned char)x->s[x->at])) x->at++;
}

/* An entity reference starting at '&'. */
static int parse_entity(xml *x) {
  static const char *const named[] = {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"};
  for (int k = 0; k < 5; k++)
    if (strncmp(x->s + x->at, named[k], strlen(named[k])) == 0) {
      x->at += strlen(named[k]);
      return 1;
    }
  if (x->s[x->at + 1] == '#') {
    size_t k = x->at + 2, d = 0;
    if (x->s[k] == 'x') k++;
    while (isxdigit((unsigned char)x->s[k])) k++, d++;
    if (d > 0 && x->s[k] == ';') {
      x->at = k + 1;
      return 1;
    }
  }
  return xfail(x, "bad entity reference");
}

/* Comments, processing instructions, DOCTYPE (with an internal subset). */
static int parse_misc(xml *x, int allow_doctype) {
  const char *p = x->s + x->at;
  if (strncmp(p, "<!--", 4) == 0) {
    const char *e = strstr(p + 4, "-->");
    if (!e) return xfail(x, "unclosed comment");
    for (const char *q = p + 4; q < e; q++)
      if (q[0] == '-' && q[1] == '-') return xfail(x, "-- inside a comment");
    x->at += (size_t)(e + 3 - p);
    return 1;
  }
  if (strncmp(p, "<?", 2) == 0) {
    const char *e = strstr(p + 2, "?>");
    if (!e) return xfail(x, "unclosed processing instruction");
    x->at += (size_t)(e + 2 - p);
    return 1;
  }
  if (allow_doctype && strncmp(p, "<!DOCTYPE", 9) == 0) {
    int bracket = 0;
    for (size_t k = 9; p[k]; k++) {
      if (p[k] == '[') bracket++;
      else if (p[k] == ']') bracket--;
      else if (p[k] == '>' && bracket == 0) {
        x->at += k + 1;
        return 1;
      }
    }
    return xfail(x, "unclosed DOCTYPE");
  }
  return xfail(x, "unexpected markup");
}

static int parse_element(xml *x, xelem *stack, int depth, xml_visit visit, void *ctx) {
  if (depth >= MAXDEPTH) return xfail(x, "too deep");
  xelem *e = &stack[depth];
  memset(e, 0, sizeof *e);
  if (x->s[x->at] != '<') return xfail(x, "expected <");
  x->at++;
  if (!parse_name(x, e->name, sizeof e->name)) return 0;
  for (;;) {
    size_t before = x->at;
    skip_ws(x);
    char c = x->s[x->at];
    if (c == '/' && x->s[x->at + 1] == '>') {
      x->at += 2;
      visit(ctx, stack, depth);
      return 1;
    }
    if (c == '>') {
      x->at++;
      break;
    }
    if (x->at == before) return xfail(x, "no space before attribute");
    if (e->nattr >= MAXATTR) return xfail(x, "too many attributes");
    xattr *a = &e->attr[e->nattr];
    if (!parse_name(x, a->name, sizeof a->name)) return 0;
    for (int k = 0; k < e->nattr; k++)
      if (strcmp(e->attr[k].name, a->name) == 0) return xfail(x, "duplicate attribute");
    skip_ws(x);
    if (x->s[x->at] != '=') return xfail(x, "attribute without =");
    x->at++;
    skip_ws(x);
    char q = x->s[x->at];
    if (q != '"' && q != '\'') return xfail(x, "unquoted attribute value");
    x->at++;
    size_t k = 0;
    while (x->s[x->at] && x->s[x->at] != q) {
      if (x->s[x->at] == '<') return xfail(x, "< in attribute value");
      if (x->s[x->at] == '&') {
        if (!parse_entity(x)) return 0;
        continue;
      }
      if (k + 1 < sizeof a->value) a->value[k++] = x->s[x->at];
      x->at++;
    }
    if (!x->s[x->at]) return xfail(x, "unclosed attribute value");
    x->at++;
    a->value[k] = '\0';
    e->nattr++;
  }
  size_t tl = 0;
  for (;;) {
    char c = x->s[x->at];
    if (!c) return xfail(x, "unclosed element");
    if (c == '<' && x->s[x->at + 1] == '/') {
      char name[64];
      x->at += 2;
      if (!parse_name(x, name, sizeof name)) return 0;
      if (strcmp(name, e->name) != 0) return xfail(x, "mismatched end tag");
      skip_ws(x);
      if (x->s[x->at] != '>') return xfail(x, "bad end tag");
      x->at++;
      while (tl > 0 && isspace((unsigned char)e->text[tl - 1])) e->text[--tl] = '\0';
      visit(ctx, stack, depth);
      return 1;
    }
    if (c == '<' && (x->s[x->at + 1] == '!' || x->s[x->at + 1] == '?')) {
      if (!parse_misc(x, 0)) return 0;
      continue;
    }
    if (c == '<') {
      e->nchild++;
      if (!parse_element(x, stack, depth + 1, visit, ctx)) return 0;
      continue;
    }
    if (c == '&') {
      if (!parse_entity(x)) return 0;
      continue;
    }
    if (c == '>') return xfail(x, "stray >");
    if (tl == 0 && isspace((unsigned char)c)) {
      x->at++;
      continue;
    }
    if (tl + 1 < sizeof e->text) e->text[tl++] = c;
    x->at++;
  }
}

static void visit_none(void *ctx, xelem *stack, int depth) {
  (void)ctx, (void)stack, (void)depth;
}

/* 1 when s is a well-formed document; err says why not. */
static int xml_check(const char *s, xml_visit visit, void *ctx, char *err, size_t n) {
  xml x = {s, 0, ""};
  xelem stack[MAXDEPTH];
  int roots = 0, ok = 1;
  for (;;) {
    skip_ws(&x);
    if (!s[x.at]) break;
    if (s[x.at] != '<') {
      ok = xfail(&x, "text outside the root element");
      break;
    }
    if (s[x.at + 1] == '!' || s[x.at + 1] == '?') {
      if (!(ok = parse_misc(&x, roots == 0))) break;
      continue;
    }
    if (roots++) {
      ok = xfail(&x, "a second root element");
      break;
    }
    if (!(ok = parse_element(&x, stack, 0, visit, ctx))) break;
  }
  if (ok && roots == 0) ok = xfail(&x, "no root element");
  snprintf(err, n, "%s", x.err);
  return ok;
}

/* ---- what the .xmf must say about the .h5 ----------------------------- */

static const char *attr_of(const xelem *e, const char *name) {
  for (int k = 0; k < e->nattr; k++)
    if (strcmp(e->attr[k].name, name) == 0) return e->attr[k].value;
  return NULL;
}

typedef struct xmf_ctx {
  hid_t file;
  const char *h5name;
  size_t n, nframes;
  const double *times; /* nframes stored times */
  int hdf_items, bad, grids, times_ok, slabs_ok, topo_ok;
} xmf_ctx;

static int parse_dims(const char *s, hsize_t *d, int max) {
  int k = 0;
  char *end;
  while (s && *s && k < max) {
    unsigned long long v = strtoull(s, &end, 10);
    if (end == s) break;
    d[k++] = v;
    s = end;
  }
  return k;
}

/* Every intermediate link, then the object, exists; a dataset. */
static hid_t open_path(hid_t f, const char *path) {
  char buf[512];
  snprintf(buf, sizeof buf, "%s", path);
  for (char *p = buf + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    htri_t e = H5Lexists(f, buf, H5P_DEFAULT);
    *p = '/';
    if (e <= 0) return -1;
  }
  if (H5Lexists(f, buf, H5P_DEFAULT) <= 0) return -1;
  return H5Dopen2(f, buf, H5P_DEFAULT);
}

static void visit_xmf(void *ctxp, xelem *st, int depth) {
  xmf_ctx *c = ctxp;
  xelem *e = &st[depth];
  if (strcmp(e->name, "Time") == 0 && depth > 0) {
    const char *v = attr_of(e, "Value");
    size_t frame = (size_t)c->grids; /* the enclosing Grid has not closed yet */
    if (v && frame < c->nframes && strtod(v, NULL) == c->times[frame]) c->times_ok++;
    else {
      fprintf(stderr, "  Time %s of frame %zu is not the stored time\n", v ? v : "?", frame);
      c->bad++;
    }
  }
  if (strcmp(e->name, "Topology") == 0) {
    const char *ne = attr_of(e, "NumberOfElements"), *ty = attr_of(e, "TopologyType");
    if (ne && ty && strcmp(ty, "Polyvertex") == 0 && strtoull(ne, NULL, 10) == c->n) c->topo_ok++;
    else c->bad++;
  }
  if (strcmp(e->name, "Grid") == 0 && depth > 0 && strcmp(st[depth - 1].name, "Grid") == 0)
    c->grids++;
  if (strcmp(e->name, "DataItem") == 0 && attr_of(e, "Format") &&
      strcmp(attr_of(e, "Format"), "XML") == 0 && depth > 0 &&
      strcmp(st[depth - 1].name, "DataItem") == 0) {
    /* hyperslab start/stride/count: frame k, all n grains, 3 components */
    hsize_t v[9];
    size_t frame = (size_t)c->grids;
    if (parse_dims(e->text, v, 9) == 9 && v[0] == frame && v[1] == 0 && v[2] == 0 &&
        v[3] == 1 && v[4] == 1 && v[5] == 1 && v[6] == 1 && v[7] == c->n && v[8] == 3)
      c->slabs_ok++;
    else {
      fprintf(stderr, "  hyperslab \"%s\" does not select frame %zu\n", e->text, frame);
      c->bad++;
    }
  }
  if (strcmp(e->name, "DataItem") != 0 || !attr_of(e, "Format") ||
      strcmp(attr_of(e, "Format"), "HDF") != 0)
    return;
  c->hdf_items++;
  const char *colon = strchr(e->text, ':');
  if (!colon || strncmp(e->text, c->h5name, (size_t)(colon - e->text)) != 0 ||
      strlen(c->h5name) != (size_t)(colon - e->text)) {
    fprintf(stderr, "  DataItem \"%s\" does not name %s\n", e->text, c->h5name);
    c->bad++;
    return;
  }
  hid_t d = open_path(c->file, colon + 1);
  if (d < 0) {
    fprintf(stderr, "  DataItem \"%s\": no such dataset\n", e->text);
    c->bad++;
    return;
  }
  hsize_t want[8], got[8];
  int nw = parse_dims(attr_of(e, "Dimensions"), want, 8);
  hid_t sp = H5Dget_space(d), t = H5Dget_type(d);
  int ng = H5Sget_simple_extent_ndims(sp);
  H5Sget_simple_extent_dims(sp, got, NULL);
  int same = nw == ng;
  for (int k = 0; same && k < ng; k++) same = want[k] == got[k];
  const char *nt = attr_of(e, "NumberType"), *pr = attr_of(e, "Precision");
  size_t size = H5Tget_size(t);
  H5T_class_t cls = H5Tget_class(t);
  int type_ok = nt && pr && (size_t)atoi(pr) == size &&
                ((strcmp(nt, "Float") == 0 && cls == H5T_FLOAT) ||
                 (strcmp(nt, "UInt") == 0 && cls == H5T_INTEGER && H5Tget_sign(t) == H5T_SGN_NONE));
  if (!same || !type_ok) {
    fprintf(stderr, "  DataItem \"%s\": Dimensions %s / %s %s do not match the dataset\n",
            e->text, attr_of(e, "Dimensions"), nt ? nt : "?", pr ? pr : "?");
    c->bad++;
  }
  H5Tclose(t);
  H5Sclose(sp);
  H5Dclose(d);
}

/* The whole check of xmf against h5 (nframes frames of n grains). */
static void check_xmf(const char *xmf, const char *h5, size_t n, size_t nframes) {
  char *text = ck_slurp(xmf, NULL), err[256];
  CHECK(text != NULL);
  if (!text) return;
  double *times = calloc(nframes, sizeof *times);
  hid_t f = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT);
  CHECK(f >= 0);
  hid_t d = H5Dopen2(f, "/particles/grains/position/time", H5P_DEFAULT);
  hid_t sp = H5Dget_space(d);
  CHECK(H5Sget_simple_extent_npoints(sp) == (hssize_t)nframes);
  H5Sclose(sp);
  CHECK(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, times) >= 0);
  H5Dclose(d);
  const char *base = strrchr(h5, '/');
  xmf_ctx c = {f, base ? base + 1 : h5, n, nframes, times, 0, 0, 0, 0, 0, 0};
  int wf = xml_check(text, visit_xmf, &c, err, sizeof err);
  if (!wf) fprintf(stderr, "  %s is not well-formed: %s\n", xmf, err);
  CHECK(wf);
  fprintf(stderr, "%s: %s, %d frames, %d HDF items, %d mismatches\n", xmf,
          wf ? "well-formed" : "NOT well-formed", c.grids, c.hdf_items, c.bad);
  CHECK(c.bad == 0);
  CHECK(c.grids == (int)nframes);
  CHECK(c.hdf_items == 4 * (int)nframes); /* position, radius, id, velocity */
  CHECK(c.times_ok == (int)nframes);
  CHECK(c.topo_ok == (int)nframes);
  CHECK(c.slabs_ok == 2 * (int)nframes);
  H5Fclose(f);
  free(times);
  free(text);
}

int main(void) {
  gp_params p;
  gp_error err = {0};
  gp_run *r = NULL;
  int done = 0;
  char e[256];
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);

  /* the checker refuses what is not well-formed */
  static const char *const broken[] = {
      "<a><b></a></b>", "<a x=1/>",          "<a>&bogus;</a>", "<a></a><b/>", "<a>",
      "<a x=\"1\" x=\"2\"/>", "text<a/>",     "<a><!-- x -- y --></a>", "", "<a b=\"<\"/>",
  };
  for (size_t k = 0; k < sizeof broken / sizeof broken[0]; k++) {
    int wf = xml_check(broken[k], visit_none, NULL, e, sizeof e);
    if (wf) fprintf(stderr, "  checker accepted broken XML: %s\n", broken[k]);
    CHECK(!wf);
  }
  CHECK(xml_check("<?xml version=\"1.0\"?><!DOCTYPE a SYSTEM \"a.dtd\" []><!-- c --><a q='&amp;'>"
                  "t &#x41; <b/><c d=\"e\">f</c></a>\n",
                  visit_none, NULL, e, sizeof e));

  ck_small_params(&p);
  CHECK_OK(gp_run_create(&p, 1, &r, &err), &err);
  if (!r) TEST_END();
  CHECK_OK(gp_run_advance(r, 1200, NULL, NULL, &done, &err), &err);
  size_t n = r->sim->n;

  unlink("xdmf_ckpt.h5");
  CHECK_OK(gp_checkpoint_save(r, "xdmf_ckpt.h5", NULL, &err), &err);
  check_xmf("xdmf_ckpt.xmf", "xdmf_ckpt.h5", n, 1);

  unlink("xdmf_snaps.h5");
  for (int k = 0; k < 3; k++) {
    CHECK_OK(gp_snapshot_append(r, "xdmf_snaps.h5", &err), &err);
    CHECK_OK(gp_run_advance(r, 150, NULL, NULL, &done, &err), &err);
  }
  check_xmf("xdmf_snaps.xmf", "xdmf_snaps.h5", n, 3);

  /* the checks can fail: an .xmf naming a dataset that is not there */
  {
    fprintf(stderr, "a broken copy (mismatches expected):\n");
    char *t = ck_slurp("xdmf_snaps.xmf", NULL);
    char *hit = t ? strstr(t, "/particles/grains/radius") : NULL;
    CHECK(hit != NULL);
    if (hit) {
      memcpy(hit, "/particles/grains/radiux", 24);
      FILE *f = fopen("xdmf_bad.xmf", "w");
      fputs(t, f);
      fclose(f);
      hid_t h = H5Fopen("xdmf_snaps.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
      double times[3] = {0, 0, 0};
      xmf_ctx c = {h, "xdmf_snaps.h5", n, 3, times, 0, 0, 0, 0, 0, 0};
      char *bt = ck_slurp("xdmf_bad.xmf", NULL);
      CHECK(xml_check(bt, visit_xmf, &c, e, sizeof e));
      CHECK(c.bad > 0);
      free(bt);
      H5Fclose(h);
    }
    free(t);
  }

  gp_run_destroy(r);
  const char *junk[] = {"xdmf_ckpt.h5", "xdmf_ckpt.xmf", "xdmf_snaps.h5", "xdmf_snaps.xmf",
                        "xdmf_bad.xmf"};
  for (size_t k = 0; k < sizeof junk / sizeof junk[0]; k++) unlink(junk[k]);
  TEST_END();
}
