/* test_checkpoint_snapshot.c: particle snapshots at chosen piston
 * displacements, as the runner takes them for the paper's Figures 1 and 4.
 * A run advanced to gp_snapshot_step of each displacement in a parsed list
 * appends a snapshot there; read back with plain HDF5, each frame holds the
 * positions, velocities (rows by grain id), step, time and piston position
 * of that moment, bit for bit; radii and ids once.  The checkpoint saved
 * before is not touched (same bytes), and the run ends bitwise as a run
 * that took no snapshots.  The list parser refuses bad lists by name. */
#define _POSIX_C_SOURCE 200809L

#include <hdf5.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_checkpoint_util.h"

#define TOTAL 2200
#define SNAP "snap_series.h5"
#define CKPT "snap_ckpt.h5"

static void read_all(hid_t f, const char *name, hid_t type, void *buf, hsize_t *dims, int rank) {
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  CHECK(d >= 0);
  if (d < 0) return;
  hid_t sp = H5Dget_space(d);
  hsize_t got[4] = {0, 0, 0, 0};
  CHECK(H5Sget_simple_extent_ndims(sp) == rank);
  H5Sget_simple_extent_dims(sp, got, NULL);
  for (int k = 0; k < rank; k++) {
    if (got[k] != dims[k])
      fprintf(stderr, "  %s: dimension %d is %llu, want %llu\n", name, k,
              (unsigned long long)got[k], (unsigned long long)dims[k]);
    CHECK(got[k] == dims[k]);
  }
  H5Sclose(sp);
  CHECK(H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
  H5Dclose(d);
}

static void check_parse(void) {
  double s[8];
  size_t n = 99;
  gp_error e = {0};
  CHECK_OK(gp_snapshot_list_parse("5, 10,20", 30, s, 8, &n, &e), &e);
  CHECK(n == 3 && s[0] == 5 && s[1] == 10 && s[2] == 20);
  CHECK_OK(gp_snapshot_list_parse("", 30, s, 8, &n, &e), &e);
  CHECK(n == 0);
  static const struct {
    const char *text, *want;
  } bad[] = {
      {"5,abc", "\"abc\" is not a number"},
      {"5,,10", "\"\" is not a number"},
      {"5 6", "\"5 6\" is not a number"},
      {"0,5", "0 is outside (0, s_max = 30]"},
      {"5,31", "31 is outside (0, s_max = 30]"},
      {"10,5", "5 after 10, they must increase"},
      {"nan", "is not a number"},
      {"1,2,3,4,5,6,7,8,9", "more than 8 entries"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    n = 99;
    gp_rc rc = gp_snapshot_list_parse(bad[k].text, 30, s, 8, &n, &e);
    int ok = rc == GP_ERR_INVALID && n == 0 && strstr(e.msg, bad[k].want) != NULL &&
             strstr(e.msg, "snapshot displacements") != NULL;
    if (!ok) fprintf(stderr, "  list \"%s\": rc %d, \"%s\"\n", bad[k].text, rc, e.msg);
    CHECK(ok);
  }
}

int main(void) {
  gp_params p;
  gp_error err = {0};
  gp_run *r = NULL, *ref = NULL;
  int done = 0;
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
  check_parse();

  ck_small_params(&p);
  unlink(SNAP);
  unlink(CKPT);
  CHECK_OK(gp_run_create(&p, 1, &r, &err), &err);
  CHECK_OK(gp_run_create(&p, 1, &ref, &err), &err);
  if (!r || !ref) TEST_END();
  CHECK_OK(gp_run_advance(ref, TOTAL, NULL, NULL, &done, &err), &err);

  double s[2];
  size_t ns = 0;
  CHECK_OK(gp_snapshot_list_parse("0.3, 0.6", p.s_max, s, 2, &ns, &err), &err);
  CHECK(ns == 2);

  CHECK_OK(gp_run_advance(r, 300, NULL, NULL, &done, &err), &err);
  CHECK_OK(gp_checkpoint_save(r, CKPT, NULL, &err), &err);
  long n0 = 0, n1 = 0;
  char *before = ck_slurp(CKPT, &n0);

  size_t n = r->sim->n;
  double(*x)[n][3] = calloc(2, sizeof *x), (*v)[n][3] = calloc(2, sizeof *v);
  double *rad = calloc(n, sizeof *rad);
  int64_t steps[2];
  double times[2], px[2];
  for (size_t k = 0; k < ns; k++) {
    int64_t at = gp_snapshot_step(r, s[k]);
    CHECK(at > r->sim->step && at < TOTAL);
    CHECK(gp_sim_piston_at(r->sim, at) >= s[k] && gp_sim_piston_at(r->sim, at - 1) < s[k]);
    CHECK_OK(gp_run_advance(r, at - r->sim->step, NULL, NULL, &done, &err), &err);
    CHECK(r->sim->step == at);
    CHECK_OK(gp_snapshot_append(r, SNAP, &err), &err);
    for (size_t i = 0; i < n; i++) {
      uint32_t id = r->sim->id[i];
      memcpy(x[k][id], r->sim->x[i], sizeof x[k][id]);
      memcpy(v[k][id], r->sim->v[i], sizeof v[k][id]);
      rad[id] = r->sim->r[i];
    }
    steps[k] = at;
    times[k] = gp_sim_time(r->sim);
    px[k] = gp_sim_piston_x(r->sim);
  }
  CHECK_OK(gp_run_advance(r, TOTAL - r->sim->step, NULL, NULL, &done, &err), &err);
  fprintf(stderr, "snapshots at s = %g, %g: steps %lld, %lld\n", s[0], s[1],
          (long long)steps[0], (long long)steps[1]);

  /* the run that took snapshots is the run that did not */
  CHECK(ck_runs_equal(ref, r));
  /* the checkpoint is untouched */
  char *after = ck_slurp(CKPT, &n1);
  CHECK(before && after && n0 == n1 && memcmp(before, after, (size_t)n0) == 0);

  /* read back with plain HDF5 */
  hid_t f = H5Fopen(SNAP, H5F_ACC_RDONLY, H5P_DEFAULT);
  CHECK(f >= 0);
  if (f >= 0) {
    double(*fx)[n][3] = calloc(2, sizeof *fx), (*fv)[n][3] = calloc(2, sizeof *fv);
    double *fr = calloc(n, sizeof *fr), ft[2] = {0, 0}, fp[2] = {0, 0};
    uint32_t *fid = calloc(n, sizeof *fid);
    long long fs[2] = {0, 0};
    hsize_t d3[3] = {2, n, 3}, d1 = n, two = 2;
    read_all(f, "/particles/grains/position/value", H5T_NATIVE_DOUBLE, fx, d3, 3);
    read_all(f, "/particles/grains/velocity/value", H5T_NATIVE_DOUBLE, fv, d3, 3);
    read_all(f, "/particles/grains/radius", H5T_NATIVE_DOUBLE, fr, &d1, 1);
    read_all(f, "/particles/grains/id", H5T_NATIVE_UINT32, fid, &d1, 1);
    read_all(f, "/particles/grains/position/step", H5T_NATIVE_LLONG, fs, &two, 1);
    read_all(f, "/particles/grains/position/time", H5T_NATIVE_DOUBLE, ft, &two, 1);
    read_all(f, "/observables/piston_position/value", H5T_NATIVE_DOUBLE, fp, &two, 1);
    CHECK(memcmp(fx, x, 2 * sizeof *x) == 0);
    CHECK(memcmp(fv, v, 2 * sizeof *v) == 0);
    CHECK(memcmp(fr, rad, n * sizeof *rad) == 0);
    int ids_ok = 1;
    for (size_t i = 0; i < n; i++) ids_ok &= fid[i] == i;
    CHECK(ids_ok);
    for (int k = 0; k < 2; k++) {
      CHECK(fs[k] == steps[k]);
      CHECK(ft[k] == times[k]);
      CHECK(fp[k] == px[k]);
      CHECK(fp[k] >= s[k]);
    }
    /* the frames differ: the grains moved in between */
    CHECK(memcmp(fx[0], fx[1], sizeof fx[0]) != 0);
    hid_t g = H5Gopen2(f, "/grainpress", H5P_DEFAULT);
    CHECK(g >= 0 && H5Aexists(g, "format_version") > 0 && H5Aexists(g, "complete") > 0);
    if (g >= 0) H5Gclose(g);
    H5Fclose(f);
    free(fx);
    free(fv);
    free(fr);
    free(fid);
  }

  /* a snapshot file of another run's size is refused, by name */
  {
    gp_params q = p;
    gp_run *other = NULL;
    q.W = 6;
    CHECK_OK(gp_params_resolve(&q, &err), &err);
    CHECK_OK(gp_run_create(&q, 1, &other, &err), &err);
    if (other) {
      gp_rc rc = gp_snapshot_append(other, SNAP, &err);
      CHECK(rc == GP_ERR_INVALID && strstr(err.msg, "grains, this run has") != NULL);
      fprintf(stderr, "other run: %s\n", err.msg);
    }
    gp_run_destroy(other);
  }

  free(before);
  free(after);
  free(x);
  free(v);
  free(rad);
  gp_run_destroy(r);
  gp_run_destroy(ref);
  const char *junk[] = {SNAP, "snap_series.xmf", CKPT, "snap_ckpt.xmf"};
  for (size_t k = 0; k < sizeof junk / sizeof junk[0]; k++) unlink(junk[k]);
  TEST_END();
}
