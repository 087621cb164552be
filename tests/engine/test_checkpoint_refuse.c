/* test_checkpoint_refuse.c: damaged, foreign and wrong-version files are
 * refused by gp_checkpoint_load and gp_checkpoint_verify, each with its own
 * message naming what is wrong, and nothing is loaded (run under ASan in the
 * asan preset: nothing crashes or leaks).  One good checkpoint is made and
 * copied; each copy is damaged one way:
 *   missing, empty, not HDF5, truncated, a flipped byte inside a dataset's
 *   data (Fletcher32 catches it; also in a dataset the loader does not need,
 *   which verify reads), a missing dataset, a dataset without checksum, a
 *   dataset of the wrong shape, a wrong format version, a foreign HDF5 file,
 *   a snapshot file, no end marker, a changed parameter attribute (digest). */
#define _POSIX_C_SOURCE 200809L

#include <hdf5.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "test_checkpoint_util.h"

#define GOOD "refuse_good.h5"
#define BAD "refuse_bad.h5"


/* The file offset and size of the first chunk of dataset name in path. */
static int chunk_where(const char *path, const char *name, haddr_t *addr, hsize_t *size) {
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return 0;
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hsize_t off[8];
  unsigned mask = 0;
  hid_t sp = d >= 0 ? H5Dget_space(d) : -1;
  herr_t st = sp >= 0 ? H5Dget_chunk_info(d, sp, 0, off, &mask, addr, size) : -1;
  if (sp >= 0) H5Sclose(sp);
  if (d >= 0) H5Dclose(d);
  H5Fclose(f);
  return st >= 0 && *addr != HADDR_UNDEF && *size > 8;
}

static int flip_byte(const char *path, long at) {
  FILE *f = fopen(path, "r+b");
  if (!f) return 0;
  int ok = fseek(f, at, SEEK_SET) == 0;
  int c = ok ? fgetc(f) : EOF;
  ok = ok && c != EOF && fseek(f, at, SEEK_SET) == 0 && fputc(c ^ 0x10, f) != EOF;
  return fclose(f) == 0 && ok;
}

/* A copy of GOOD with byte flipped in the middle of the data of dataset name. */
static int flip_in_dataset(const char *name) {
  haddr_t addr = 0;
  hsize_t size = 0;
  if (!ck_copy_file(GOOD, BAD, -1) || !chunk_where(BAD, name, &addr, &size)) return 0;
  return flip_byte(BAD, (long)(addr + size / 2));
}

/* Open a copy of GOOD read-write for a change made with plain HDF5. */
static hid_t edit_copy(void) {
  if (!ck_copy_file(GOOD, BAD, -1)) return -1;
  return H5Fopen(BAD, H5F_ACC_RDWR, H5P_DEFAULT);
}

/* Replace scalar attribute obj@name by one of type t holding *v (deleted
 * and created again: HDF5 1.10 cannot rewrite it in place here). */
static int set_attr(hid_t f, const char *obj, const char *name, hid_t t, const void *v) {
  if (H5Adelete_by_name(f, obj, name, H5P_DEFAULT) < 0) return 0;
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate_by_name(f, obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  int ok = a >= 0 && H5Awrite(a, t, v) >= 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  return ok;
}

static int set_attr_i64(hid_t f, const char *obj, const char *name, long long v) {
  return set_attr(f, obj, name, H5T_NATIVE_LLONG, &v);
}

static int set_attr_f64(hid_t f, const char *obj, const char *name, double v) {
  return set_attr(f, obj, name, H5T_NATIVE_DOUBLE, &v);
}

/* Replace dataset name by a plain one (no filters) of n doubles (rank 1)
 * or of the same shape (n == 0). */
static int replace_dataset(hid_t f, const char *name, hsize_t n) {
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  if (d < 0) return 0;
  hid_t sp = H5Dget_space(d);
  int rank = H5Sget_simple_extent_ndims(sp);
  hsize_t dims[8];
  H5Sget_simple_extent_dims(sp, dims, NULL);
  H5Sclose(sp);
  H5Dclose(d);
  if (n) {
    rank = 1;
    dims[0] = n;
  }
  size_t total = 1;
  for (int k = 0; k < rank; k++) total *= (size_t)dims[k];
  double *buf = calloc(total ? total : 1, sizeof *buf);
  if (H5Ldelete(f, name, H5P_DEFAULT) < 0) {
    free(buf);
    return 0;
  }
  sp = H5Screate_simple(rank, dims, NULL);
  d = H5Dcreate2(f, name, H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  int ok = d >= 0 && H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0;
  if (d >= 0) H5Dclose(d);
  H5Sclose(sp);
  free(buf);
  return ok;
}

#define NCASES 20
static char msgs[NCASES][1200];
static int ncases = 0;

/* BAD must be refused by load and by verify with a message containing want. */
static void expect_refused(const char *what, const char *path, const char *want) {
  gp_error e1 = {0}, e2 = {0};
  gp_run *q = (gp_run *)&q; /* must come back NULL */
  int used_prev = -1;
  gp_rc rc = gp_checkpoint_load(path, 1, &q, &used_prev, &e1);
  gp_rc rc2 = gp_checkpoint_verify(path, &e2);
  int ok = rc != GP_OK && q == NULL && used_prev == 0 && strstr(e1.msg, want) != NULL &&
           rc2 != GP_OK && strstr(e2.msg, want) != NULL;
  fprintf(stderr, "%-26s %s\n  load:   %s\n", what, ok ? "refused" : "NOT AS EXPECTED", e1.msg);
  if (!ok) fprintf(stderr, "  verify: %s\n  wanted: %s\n", e2.msg, want);
  CHECK(rc != GP_OK);
  CHECK(q == NULL);
  CHECK(used_prev == 0);
  CHECK(strstr(e1.msg, want) != NULL);
  CHECK(rc2 != GP_OK);
  CHECK(strstr(e2.msg, want) != NULL);
  if (rc == GP_OK && q) gp_run_destroy(q);
  if (ncases < NCASES) snprintf(msgs[ncases++], sizeof msgs[0], "%s", e1.msg);
}

/* Verify alone must refuse (damage in data the loader does not read). */
static void expect_verify_refused(const char *what, const char *want) {
  gp_error e = {0};
  gp_rc rc = gp_checkpoint_verify(BAD, &e);
  int ok = rc != GP_OK && strstr(e.msg, want) != NULL;
  fprintf(stderr, "%-26s %s\n  verify: %s\n", what, ok ? "refused" : "NOT AS EXPECTED", e.msg);
  CHECK(ok);
}

int main(void) {
  gp_params p;
  gp_error err = {0};
  gp_run *r = NULL;
  int done = 0;
  hid_t f;
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  ck_small_params(&p);
  unlink(BAD ".prev");
  CHECK_OK(gp_run_create(&p, 1, &r, &err), &err);
  if (!r) TEST_END();
  CHECK_OK(gp_run_advance(r, 1500, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_checkpoint_save(r, GOOD, NULL, &err), &err);
  CHECK_OK(gp_checkpoint_verify(GOOD, &err), &err);
  /* the copy is good before any damage (the harness itself is sound) */
  CHECK(ck_copy_file(GOOD, BAD, -1));
  CHECK_OK(gp_checkpoint_verify(BAD, &err), &err);

  unlink(BAD);
  expect_refused("missing file", BAD, "checkpoint " BAD ": cannot open: No such file");

  CHECK(ck_copy_file(GOOD, BAD, 0));
  expect_refused("empty file", BAD, "empty file (0 bytes)");

  {
    FILE *t = fopen(BAD, "w");
    CHECK(t != NULL);
    if (t) {
      fputs("D = 5\nW = 20\n# a job file, not a checkpoint\n", t);
      fclose(t);
    }
  }
  expect_refused("not HDF5", BAD, "not an HDF5 file (no HDF5 signature");

  CHECK(ck_copy_file(GOOD, BAD, ck_file_size(GOOD) * 2 / 3));
  expect_refused("truncated", BAD, "truncated file: eof = ");

  CHECK(flip_in_dataset("/particles/grains/position/value"));
  expect_refused("flipped byte (positions)", BAD,
                 "checksum mismatch in dataset /particles/grains/position/value");

  CHECK(flip_in_dataset("/grainpress/history/pair_spring_t"));
  expect_refused("flipped byte (history)", BAD,
                 "checksum mismatch in dataset /grainpress/history/pair_spring_t");

  /* the loader does not read the H5MD step of an element; verify does */
  CHECK(flip_in_dataset("/particles/grains/velocity/step"));
  expect_verify_refused("flipped byte (H5MD step)",
                        "checksum mismatch in dataset /particles/grains/velocity/step");

  CHECK((f = edit_copy()) >= 0);
  CHECK(H5Ldelete(f, "/grainpress/history/pair_spring_r", H5P_DEFAULT) >= 0);
  H5Fclose(f);
  expect_refused("missing dataset", BAD, "missing dataset /grainpress/history/pair_spring_r");

  CHECK((f = edit_copy()) >= 0);
  CHECK(replace_dataset(f, "/particles/grains/radius", 0));
  H5Fclose(f);
  expect_refused("dataset without checksum", BAD,
                 "dataset /particles/grains/radius carries no checksum");

  CHECK((f = edit_copy()) >= 0);
  CHECK(replace_dataset(f, "/particles/grains/mass", 7));
  H5Fclose(f);
  expect_refused("dataset of wrong shape", BAD, "dataset /particles/grains/mass has shape 7,");

  CHECK((f = edit_copy()) >= 0);
  CHECK(set_attr_i64(f, "/grainpress", "format_version", GP_CHECKPOINT_FORMAT + 1));
  H5Fclose(f);
  {
    char want[128];
    snprintf(want, sizeof want, "format version %d, this build of grainpress reads version %d",
             GP_CHECKPOINT_FORMAT + 1, GP_CHECKPOINT_FORMAT);
    expect_refused("wrong format version", BAD, want);
  }

  {
    hid_t ff = H5Fcreate(BAD, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t n = 4;
    double v[4] = {1, 2, 3, 4};
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(ff, "temperature", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(ff);
  }
  expect_refused("foreign HDF5 file", BAD, "not a grainpress file: no /grainpress group");

  unlink(BAD);
  unlink("refuse_bad.xmf");
  CHECK_OK(gp_snapshot_append(r, BAD, &err), &err);
  expect_refused("snapshot file", BAD, "a grainpress snapshots file, not a checkpoint");

  CHECK((f = edit_copy()) >= 0);
  CHECK(H5Adelete_by_name(f, "/grainpress", "complete", H5P_DEFAULT) >= 0);
  H5Fclose(f);
  expect_refused("no end marker", BAD, "incomplete: no end marker /grainpress@complete");

  CHECK((f = edit_copy()) >= 0);
  CHECK(set_attr_f64(f, "/grainpress/params", "mu_t", 0.5));
  H5Fclose(f);
  expect_refused("changed parameter", BAD, "attribute digest mismatch");

  /* every refusal says something different */
  int distinct = 1;
  for (int a = 0; a < ncases; a++)
    for (int b = a + 1; b < ncases; b++)
      if (strcmp(msgs[a], msgs[b]) == 0) distinct = 0;
  CHECK(distinct);
  CHECK(ncases == 14);

  /* and the good file still loads after all that */
  gp_run *q = NULL;
  CHECK_OK(gp_checkpoint_load(GOOD, 1, &q, NULL, &err), &err);
  if (q) CHECK(ck_runs_equal(r, q));
  gp_run_destroy(q);
  gp_run_destroy(r);
  unlink(GOOD);
  unlink(BAD);
  unlink("refuse_good.xmf");
  unlink("refuse_bad.xmf");
  TEST_END();
}
