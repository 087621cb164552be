/* test_checkpoint_roundtrip.c: save a run in mid-push, load it, and compare
 * every array and scalar of the primary state, the observer's samples and
 * profiles, and the attributes (parameters, provenance, H5MD metadata) read
 * back with plain HDF5 calls, independently of the loader.  Also: a second
 * save keeps the first as PATH.prev; the file leaves no PATH.tmp behind. */
#include <hdf5.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "test_checkpoint_util.h"

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

static double attr_f64(hid_t loc, const char *name) {
  double v = NAN;
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0 || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) fprintf(stderr, "  no attribute %s\n", name);
  if (a >= 0) H5Aclose(a);
  return v;
}

static long long attr_i64(hid_t loc, const char *name) {
  long long v = -12345;
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0 || H5Aread(a, H5T_NATIVE_LLONG, &v) < 0) fprintf(stderr, "  no attribute %s\n", name);
  if (a >= 0) H5Aclose(a);
  return v;
}

static void attr_str(hid_t loc, const char *name, char *buf, size_t n) {
  buf[0] = '\0';
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0) {
    fprintf(stderr, "  no attribute %s\n", name);
    return;
  }
  hid_t t = H5Aget_type(a);
  size_t len = H5Tget_size(t);
  if (len < n) {
    hid_t mt = H5Tcopy(H5T_C_S1);
    H5Tset_size(mt, len);
    H5Aread(a, mt, buf);
    buf[len] = '\0';
    H5Tclose(mt);
  }
  H5Tclose(t);
  H5Aclose(a);
}

/* The attributes, read with plain HDF5, against what the run holds. */
static void check_attributes(const char *path, const gp_run *r) {
  const gp_sim *s = r->sim;
  char buf[256];
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  CHECK(f >= 0);
  if (f < 0) return;
  hid_t g = H5Gopen2(f, "/h5md", H5P_DEFAULT);
  int ver[2] = {0, 0};
  hid_t a = H5Aopen(g, "version", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT, ver);
  H5Aclose(a);
  CHECK(ver[0] == 1 && ver[1] == 1);
  H5Gclose(g);
  g = H5Gopen2(f, "/h5md/creator", H5P_DEFAULT);
  attr_str(g, "name", buf, sizeof buf);
  CHECK(strcmp(buf, "grainpress") == 0);
  H5Gclose(g);
  g = H5Gopen2(f, "/h5md/author", H5P_DEFAULT);
  attr_str(g, "name", buf, sizeof buf);
  CHECK(buf[0] != '\0');
  H5Gclose(g);

  g = H5Gopen2(f, "/grainpress", H5P_DEFAULT);
  CHECK(attr_i64(g, "format_version") == GP_CHECKPOINT_FORMAT);
  CHECK(attr_i64(g, "complete") == 1);
  attr_str(g, "kind", buf, sizeof buf);
  CHECK(strcmp(buf, "checkpoint") == 0);
  H5Gclose(g);

  /* every parameter, exactly */
  g = H5Gopen2(f, "/grainpress/params", H5P_DEFAULT);
  size_t np;
  const gp_param_info *tab = gp_params_table(&np);
  for (size_t k = 0; k < np; k++) {
    const char *base = (const char *)&s->p + tab[k].offset;
    if (tab[k].type == GP_PT_DOUBLE) {
      double v = attr_f64(g, tab[k].name);
      if (memcmp(&v, base, sizeof v) != 0) {
        fprintf(stderr, "  param %s: file %.17g, run %.17g\n", tab[k].name, v, *(const double *)base);
        CHECK(0);
      }
    } else if (tab[k].type == GP_PT_U64) {
      unsigned long long v = 0;
      hid_t at = H5Aopen(g, tab[k].name, H5P_DEFAULT);
      H5Aread(at, H5T_NATIVE_ULLONG, &v);
      H5Aclose(at);
      CHECK(v == *(const uint64_t *)base);
    } else {
      attr_str(g, tab[k].name, buf, sizeof buf);
      CHECK(strcmp(buf, base) == 0);
    }
  }
  H5Gclose(g);

  g = H5Gopen2(f, "/grainpress/provenance", H5P_DEFAULT);
  attr_str(g, "version", buf, sizeof buf);
  CHECK(buf[0] != '\0');
  attr_str(g, "git_revision", buf, sizeof buf);
  CHECK(buf[0] != '\0');
  attr_str(g, "build_type", buf, sizeof buf);
  CHECK(buf[0] != '\0');
  CHECK(attr_i64(g, "threads") == gp_sim_threads(s));
  attr_str(g, "job", buf, sizeof buf);
  CHECK(strcmp(buf, "job 12") == 0);
  attr_str(g, "created", buf, sizeof buf);
  /* ISO 8601 UTC: 2026-01-02T03:04:05Z */
  CHECK(strlen(buf) == 20 && buf[4] == '-' && buf[10] == 'T' && buf[19] == 'Z');
  H5Gclose(g);

  g = H5Gopen2(f, "/grainpress/state", H5P_DEFAULT);
  CHECK(attr_i64(g, "step") == s->step);
  CHECK(attr_f64(g, "dt") == s->dt);
  CHECK(attr_f64(g, "piston_x") == gp_sim_piston_x(s));
  CHECK(attr_f64(g, "gravity") == gp_sim_gravity(s));
  CHECK(attr_i64(g, "n") == (long long)s->n);
  H5Gclose(g);

  /* H5MD box and one time-dependent element */
  g = H5Gopen2(f, "/particles/grains/box", H5P_DEFAULT);
  CHECK(attr_i64(g, "dimension") == 3);
  {
    char bnd[3][16];
    hid_t at = H5Aopen(g, "boundary", H5P_DEFAULT), t = H5Aget_type(at);
    size_t w = H5Tget_size(t);
    CHECK(w <= 16);
    if (w <= 16) {
      char raw[48] = {0};
      H5Aread(at, t, raw);
      for (int k = 0; k < 3; k++) {
        memcpy(bnd[k], raw + k * w, w);
        bnd[k][w < 16 ? w : 15] = '\0';
      }
      CHECK(strcmp(bnd[0], "none") == 0 && strcmp(bnd[1], "periodic") == 0 &&
            strcmp(bnd[2], "none") == 0);
    }
    H5Tclose(t);
    H5Aclose(at);
    double e[3] = {0, 0, 0};
    hid_t d = H5Dopen2(g, "edges", H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, e);
    H5Dclose(d);
    CHECK(e[0] == s->p.X && e[1] == s->p.W && e[2] == s->p.D);
  }
  H5Gclose(g);
  {
    long long st = -1;
    double t = NAN;
    hid_t d = H5Dopen2(f, "/particles/grains/position/step", H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &st);
    H5Dclose(d);
    d = H5Dopen2(f, "/particles/grains/position/time", H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &t);
    H5Dclose(d);
    CHECK(st == s->step);
    CHECK(t == gp_sim_time(s));
    /* positions as stored, against the run's array order */
    double(*x)[3] = malloc(s->n * sizeof *x);
    d = H5Dopen2(f, "/particles/grains/position/value", H5P_DEFAULT);
    hid_t sp = H5Dget_space(d);
    hsize_t dims[3] = {0, 0, 0};
    CHECK(H5Sget_simple_extent_ndims(sp) == 3);
    H5Sget_simple_extent_dims(sp, dims, NULL);
    CHECK(dims[0] == 1 && dims[1] == s->n && dims[2] == 3);
    H5Sclose(sp);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x);
    H5Dclose(d);
    CHECK(memcmp(x, s->x, s->n * sizeof *x) == 0);
    free(x);
  }
  H5Fclose(f);
}

int main(void) {
  gp_params p;
  gp_error err = {0};
  gp_run *r = NULL, *q = NULL, *q2 = NULL;
  int done = 0, used_prev = -1;
  const char *path = "ckpt_roundtrip.h5";
  ck_small_params(&p);
  unlink(path);
  unlink("ckpt_roundtrip.h5.prev");

  CHECK_OK(gp_run_create(&p, 1, &r, &err), &err);
  if (!r) TEST_END();
  CHECK_OK(gp_run_advance(r, 3000, NULL, NULL, &done, &err), &err);
  /* the state worth saving: samples taken, contacts open, the piston moving */
  CHECK(gp_observer_count(r->obs) >= 2);
  CHECK(ck_open_contacts(r->sim) > 0);
  CHECK(ck_open_wall_contacts(r->sim) > 0);
  CHECK(r->sim->nl.nbuilds > 1);
  CHECK(gp_sim_piston_x(r->sim) > 0);
  fprintf(stderr, "state: %zu grains, %zu pairs (%zu open), %zu wall contacts, %zu samples, "
                  "%lld builds, step %lld\n",
          r->sim->n, r->sim->nl.npairs, ck_open_contacts(r->sim), ck_open_wall_contacts(r->sim),
          gp_observer_count(r->obs), (long long)r->sim->nl.nbuilds, (long long)r->sim->step);

  gp_provenance prov = {"job 12"};
  CHECK_OK(gp_checkpoint_save(r, path, &prov, &err), &err);
  CHECK(exists(path));
  CHECK(!exists("ckpt_roundtrip.h5.tmp"));
  CHECK(!exists("ckpt_roundtrip.h5.prev")); /* nothing to keep the first time */
  CHECK(exists("ckpt_roundtrip.xmf"));

  CHECK_OK(gp_checkpoint_load(path, 1, &q, &used_prev, &err), &err);
  CHECK(used_prev == 0);
  CHECK(q != NULL);
  if (q) CHECK(ck_runs_equal(r, q));
  CHECK_OK(gp_checkpoint_verify(path, &err), &err);
  check_attributes(path, r);

  /* saving a loaded run gives back the same state */
  if (q) {
    CHECK_OK(gp_checkpoint_save(q, "ckpt_roundtrip2.h5", NULL, &err), &err);
    CHECK_OK(gp_checkpoint_load("ckpt_roundtrip2.h5", 1, &q2, NULL, &err), &err);
    if (q2) CHECK(ck_runs_equal(r, q2));
    gp_run_destroy(q2);
    q2 = NULL;
  }

  /* a second save keeps the first one as .prev */
  int64_t first_step = r->sim->step;
  CHECK_OK(gp_run_advance(r, 7, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_checkpoint_save(r, path, &prov, &err), &err);
  CHECK(exists("ckpt_roundtrip.h5.prev"));
  CHECK_OK(gp_checkpoint_load("ckpt_roundtrip.h5.prev", 1, &q2, NULL, &err), &err);
  if (q2) {
    CHECK(q2->sim->step == first_step);
    if (q) CHECK(ck_runs_equal(q, q2));
  }
  gp_run_destroy(q2);
  q2 = NULL;
  CHECK_OK(gp_checkpoint_load(path, 2, &q2, NULL, &err), &err);
  if (q2) {
    CHECK(q2->sim->step == first_step + 7);
    CHECK(gp_sim_threads(q2->sim) == 2);
    CHECK(ck_runs_equal(r, q2));
  }

  gp_run_destroy(q2);
  gp_run_destroy(q);
  gp_run_destroy(r);
  /* ckpt_roundtrip.h5 stays for the h5dump test (checkpoint.cmake) */
  unlink("ckpt_roundtrip2.h5");
  unlink("ckpt_roundtrip2.xmf");
  TEST_END();
}
