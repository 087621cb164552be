/* test_checkpoint_util.h: shared by the checkpoint tests: a small, fast run
 * (a few tens of grains, the piston moving within a few hundred steps) and
 * a field-by-field bitwise comparison of two runs' whole primary state. */
#ifndef GP_TEST_CHECKPOINT_UTIL_H
#define GP_TEST_CHECKPOINT_UTIL_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "gp_test.h"
#include "grainpress/checkpoint.h"
#include "run_impl.h"
#include "state.h"

/* D = 3, W = 4, a 10 long cell, a short settle and a fast piston, so that
 * a few hundred steps span neighbour rebuilds, samples and piston motion. */
static inline void ck_small_params(gp_params *p) {
  gp_error err = {0};
  gp_params_defaults(p);
  p->D = 3;
  p->W = 4;
  p->phi0 = 0.4;
  p->X = 8;
  p->t_settle = 0.02;
  p->I = 1;
  p->sample_ds = 0.25;
  p->s_max = 2;
  snprintf(p->sweep, sizeof p->sweep, "checkpoint-test");
  if (gp_params_resolve(p, &err) != GP_OK) {
    fprintf(stderr, "test params do not resolve: %s\n", err.msg);
  }
}

static inline int ck_mem_eq(const char *what, const void *a, const void *b, size_t n) {
  if (n == 0 || memcmp(a, b, n) == 0) return 1;
  const unsigned char *x = a, *y = b;
  size_t k = 0;
  while (x[k] == y[k]) k++;
  fprintf(stderr, "  %s differs (first at byte %zu of %zu)\n", what, k, n);
  return 0;
}

/* 1 when a and b hold bitwise the same primary state (and observers). */
static inline int ck_runs_equal(const gp_run *ra, const gp_run *rb) {
  const gp_sim *a = ra->sim, *b = rb->sim;
  int ok = 1;
  if (a->n != b->n) {
    fprintf(stderr, "  n: %zu vs %zu\n", a->n, b->n);
    return 0;
  }
  size_t n = a->n;
#define SC(field)                                                                    \
  do {                                                                               \
    if (memcmp(&a->field, &b->field, sizeof a->field) != 0) {                        \
      fprintf(stderr, "  " #field " differs\n");                                     \
      ok = 0;                                                                        \
    }                                                                                \
  } while (0)
  SC(step);
  SC(dt);
  SC(settle_steps);
  SC(piston_fx);
  SC(max_overlap);
  SC(ncontacts);
  SC(pf_sum);
  SC(pf_count);
  SC(record);
  SC(nl.piston_ref);
  SC(nl.build_step);
  SC(nl.nbuilds);
  SC(nl.valid);
  SC(nl.npairs);
#undef SC
  if (ra->done != rb->done) {
    fprintf(stderr, "  done differs\n");
    ok = 0;
  }
  ok &= ck_mem_eq("params", &a->p, &b->p, sizeof a->p);
  ok &= ck_mem_eq("id", a->id, b->id, n * sizeof *a->id);
  ok &= ck_mem_eq("x", a->x, b->x, n * sizeof *a->x);
  ok &= ck_mem_eq("v", a->v, b->v, n * sizeof *a->v);
  ok &= ck_mem_eq("w", a->w, b->w, n * sizeof *a->w);
  ok &= ck_mem_eq("f", a->f, b->f, n * sizeof *a->f);
  ok &= ck_mem_eq("tq", a->tq, b->tq, n * sizeof *a->tq);
  ok &= ck_mem_eq("r", a->r, b->r, n * sizeof *a->r);
  ok &= ck_mem_eq("m", a->m, b->m, n * sizeof *a->m);
  ok &= ck_mem_eq("inv_m", a->inv_m, b->inv_m, n * sizeof *a->inv_m);
  ok &= ck_mem_eq("inv_I", a->inv_I, b->inv_I, n * sizeof *a->inv_I);
  ok &= ck_mem_eq("wall history", a->wall, b->wall, n * sizeof *a->wall);
  ok &= ck_mem_eq("wall touching", a->wall_touch, b->wall_touch, n * sizeof *a->wall_touch);
  ok &= ck_mem_eq("nlist xref", a->nl.xref, b->nl.xref, n * sizeof *a->nl.xref);
  if (a->nl.npairs == b->nl.npairs) {
    size_t m = a->nl.npairs;
    ok &= ck_mem_eq("pair list", a->nl.pair, b->nl.pair, m * sizeof *a->nl.pair);
    ok &= ck_mem_eq("pair history", a->nl.hist, b->nl.hist, m * sizeof *a->nl.hist);
    ok &= ck_mem_eq("pair touching", a->nl.touching, b->nl.touching, m);
  }
  size_t na = gp_observer_count(ra->obs), nb = gp_observer_count(rb->obs);
  if (na != nb) {
    fprintf(stderr, "  observer samples: %zu vs %zu\n", na, nb);
    return 0;
  }
  for (size_t k = 0; k < na; k++) {
    const gp_profile *pa = gp_observer_profile(ra->obs, k), *pb = gp_observer_profile(rb->obs, k);
    char what[64];
    snprintf(what, sizeof what, "sample %zu", k);
    ok &= ck_mem_eq(what, gp_observer_get(ra->obs, k), gp_observer_get(rb->obs, k),
                    sizeof(gp_sample));
    if (pa->nbins != pb->nbins || memcmp(&pa->dx, &pb->dx, sizeof pa->dx) != 0) {
      fprintf(stderr, "  profile %zu: %zu bins dx %.17g vs %zu bins dx %.17g\n", k, pa->nbins,
              pa->dx, pb->nbins, pb->dx);
      ok = 0;
    } else {
      snprintf(what, sizeof what, "profile %zu", k);
      ok &= ck_mem_eq(what, pa->v, pb->v, pa->nbins * GP_NFIELDS * sizeof(double));
    }
  }
  return ok;
}

/* Number of pairs whose contact is open (history that must survive). */
static inline size_t ck_open_contacts(const gp_sim *s) {
  size_t c = 0;
  for (size_t k = 0; k < s->nl.npairs; k++) c += s->nl.touching[k];
  return c;
}

static inline size_t ck_open_wall_contacts(const gp_sim *s) {
  size_t c = 0;
  for (size_t i = 0; i < s->n; i++)
    for (int k = 0; k < GP_NWALLS; k++) c += s->wall_touch[i][k];
  return c;
}

/* Copy src to dst (the first `keep` bytes when keep >= 0); 1 on success. */
static inline int ck_copy_file(const char *src, const char *dst, long keep) {
  FILE *in = fopen(src, "rb"), *out = fopen(dst, "wb");
  int ok = in && out;
  char buf[65536];
  long total = 0;
  size_t got;
  while (ok && (got = fread(buf, 1, sizeof buf, in)) > 0) {
    if (keep >= 0 && total + (long)got > keep) got = (size_t)(keep - total);
    if (got && fwrite(buf, 1, got, out) != got) ok = 0;
    total += (long)got;
    if (keep >= 0 && total >= keep) break;
  }
  if (in) fclose(in);
  if (out && fclose(out) != 0) ok = 0;
  return ok;
}

/* Size of file p in bytes, -1 when it cannot be read. */
static inline long ck_file_size(const char *p) {
  struct stat st;
  return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

/* The whole file at path, NUL-terminated (malloc'ed; NULL when unreadable);
 * its length in *n when n is not NULL. */
static inline char *ck_slurp(const char *path, long *n) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long len = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *s = len >= 0 ? malloc((size_t)len + 1) : NULL;
  if (s && fread(s, 1, (size_t)len, f) != (size_t)len) {
    free(s);
    s = NULL;
  }
  if (s) s[len] = '\0';
  if (n) *n = len;
  fclose(f);
  return s;
}

/* 1 when the checkpoint at path verifies; else prints why and returns 0. */
static inline int ck_verifies(const char *path) {
  gp_error err = {0};
  if (gp_checkpoint_verify(path, &err) == GP_OK) return 1;
  fprintf(stderr, "  verify %s: %s\n", path, err.msg);
  return 0;
}

/* The fixture of the kill and .prev tests: a small run advanced 1200 steps
 * and saved as file_a, 10 steps more and saved as file_b, 10 more (so *r
 * ends in a third state); both files loaded back into *ra and *rb.
 * Failures are counted as checks; returns 0 when any run is missing. */
static inline int ck_three_states(const char *file_a, const char *file_b, gp_run **r,
                                  gp_run **ra, gp_run **rb) {
  gp_params p;
  gp_error err = {0};
  int done = 0;
  ck_small_params(&p);
  CHECK_OK(gp_run_create(&p, 1, r, &err), &err);
  if (!*r) return 0;
  CHECK_OK(gp_run_advance(*r, 1200, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_checkpoint_save(*r, file_a, NULL, &err), &err);
  CHECK_OK(gp_run_advance(*r, 10, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_checkpoint_save(*r, file_b, NULL, &err), &err);
  CHECK_OK(gp_run_advance(*r, 10, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_checkpoint_load(file_a, 1, ra, NULL, &err), &err);
  CHECK_OK(gp_checkpoint_load(file_b, 1, rb, NULL, &err), &err);
  return *ra && *rb;
}

#endif
