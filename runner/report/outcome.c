/* report/outcome.c: the record of what a report did (outcome.h). */
#include "report/outcome.h"

#include <stdio.h>
#include <string.h>

#include "grainpress/alloc.h"

void gp_report_out_init(gp_report_out *o, gp_report_kind kind, int64_t job, const char *sweep) {
  memset(o, 0, sizeof *o);
  o->kind = kind;
  o->job = job;
  o->sweep = sweep ? gp_strdup(sweep, "report sweep") : NULL;
}

void gp_report_out_free(gp_report_out *o) {
  if (!o) return;
  for (size_t i = 0; i < o->nev; i++) {
    gp_free(o->ev[i].title);
    gp_free(o->ev[i].text);
    gp_report_out_free(o->ev[i].part);
    gp_free(o->ev[i].part);
  }
  gp_free(o->ev);
  gp_free(o->sweep);
  gp_free(o->dir);
  memset(o, 0, sizeof *o);
}

/* A new event at the end of o, zeroed but for its kind. */
static gp_rev *add(gp_report_out *o, gp_rev_kind kind) {
  o->ev = gp_realloc(o->ev, (o->nev + 1) * sizeof *o->ev, "report events");
  gp_rev *v = &o->ev[o->nev++];
  memset(v, 0, sizeof *v);
  v->kind = kind;
  return v;
}

void gp_report_out_add(gp_report_out *o, gp_rev_kind kind, const char *fig, const char *title,
                       const char *text) {
  gp_rev *v = add(o, kind);
  if (fig) snprintf(v->fig, sizeof v->fig, "%s", fig);
  v->title = title ? gp_strdup(title, "report event title") : NULL;
  v->text = text ? gp_strdup(text, "report event") : NULL;
}

gp_rc gp_report_out_error(gp_report_out *o, const gp_error *e, gp_error *err) {
  gp_report_out_add(o, GP_REV_ERROR, NULL, NULL, e->msg);
  o->ev[o->nev - 1].rc = e->rc;
  if (err && err != e) *err = *e;
  return e->rc;
}

gp_report_out *gp_report_out_part(gp_report_out *o) {
  gp_rev *v = add(o, GP_REV_PART);
  v->part = gp_calloc(1, sizeof *v->part, "report part");
  return v->part;
}
