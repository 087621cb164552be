/* io/snapshot.c: particle snapshots for pictures and ParaView (the
 * paper's Figures 1 and 4): an H5MD time series of positions and velocities
 * with radii and ids, one frame per call, and the XDMF companion listing
 * every frame.  Frames are stored in id order (row k is grain id k), so a
 * grain keeps its row across frames whatever the engine's re-sorting does.
 *
 * Snapshots are not checkpoints: they hold no contact history and the
 * engine never resumes from one.  A frame is appended to a copy (PATH.tmp)
 * that then replaces PATH, so PATH always holds every frame appended before
 * (a process killed mid-append costs that frame only); gp_snapshot_frames
 * lists the frames a file holds, for a runner that replays a stretch of a
 * run and must not take a frame twice. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "io/h5.h"
#include "model/state.h"
#include "run_impl.h"

static const char *const SNAP_SERIES[2] = {"position", "velocity"};

/* A new, empty series file for s's grains. */
static gp_rc snap_create(gp_h5 *h, const gp_sim *s, const double *r_by_id,
                         const double *m_by_id) {
  gp_rc rc = GP_OK;
  hid_t gp = -1, g = -1, pg = -1, gg = -1, el = -1, ob = -1;
  size_t n = s->n, np;
  hsize_t n1 = n, z1 = 0, z3[3] = {0, n, 3}, three = 3;
  static const char *const boundary[3] = {"none", "periodic", "none"};
  const gp_param_info *tab = gp_params_table(&np);
  uint32_t *ids = gp_malloc((n ? n : 1) * sizeof *ids, "snapshot ids");
  for (size_t k = 0; k < n; k++) ids[k] = (uint32_t)k;

  if ((rc = gp_h5_put_h5md(h))) goto end;
  if ((pg = gp_h5_group_create(h, h->file, "particles")) < 0) goto fail;
  if ((gg = gp_h5_group_create(h, pg, "grains")) < 0) goto fail;
  if ((g = gp_h5_group_create(h, gg, "box")) < 0) goto fail;
  if ((rc = gp_h5_attr_put_int(h, g, "dimension", 3))) goto end;
  if ((rc = gp_h5_attr_put_strs(h, g, "boundary", boundary, 3))) goto end;
  if ((rc = gp_h5_write(h, g, "edges", H5T_NATIVE_DOUBLE, 1, &three, s->box))) goto end;
  H5Gclose(g);
  g = -1;
  for (int k = 0; k < 2; k++) {
    if ((el = gp_h5_group_create(h, gg, SNAP_SERIES[k])) < 0) goto fail;
    if ((rc = gp_h5_write_ext(h, el, "step", H5T_NATIVE_INT64, 1, &z1, 1, 64, NULL))) goto end;
    if ((rc = gp_h5_write_ext(h, el, "time", H5T_NATIVE_DOUBLE, 1, &z1, 1, 64, NULL))) goto end;
    if ((rc = gp_h5_write_ext(h, el, "value", H5T_NATIVE_DOUBLE, 3, z3, 1, 1, NULL))) goto end;
    H5Gclose(el);
    el = -1;
  }
  if ((rc = gp_h5_write(h, gg, "id", H5T_NATIVE_UINT32, 1, &n1, ids))) goto end;
  if ((rc = gp_h5_write(h, gg, "radius", H5T_NATIVE_DOUBLE, 1, &n1, r_by_id))) goto end;
  if ((rc = gp_h5_write(h, gg, "mass", H5T_NATIVE_DOUBLE, 1, &n1, m_by_id))) goto end;
  if ((ob = gp_h5_group_create(h, h->file, "observables")) < 0) goto fail;
  if ((el = gp_h5_group_create(h, ob, "piston_position")) < 0) goto fail;
  if ((rc = gp_h5_write_ext(h, el, "step", H5T_NATIVE_INT64, 1, &z1, 1, 64, NULL))) goto end;
  if ((rc = gp_h5_write_ext(h, el, "time", H5T_NATIVE_DOUBLE, 1, &z1, 1, 64, NULL))) goto end;
  if ((rc = gp_h5_write_ext(h, el, "value", H5T_NATIVE_DOUBLE, 1, &z1, 1, 64, NULL))) goto end;

  if ((gp = gp_h5_group_create(h, h->file, "grainpress")) < 0) goto fail;
  if ((rc = gp_h5_attr_put_i64(h, gp, "format_version", GP_CHECKPOINT_FORMAT, 0))) goto end;
  if ((rc = gp_h5_attr_put_str(h, gp, "kind", "snapshots", 0))) goto end;
  if ((g = gp_h5_group_create(h, gp, "provenance")) < 0) goto fail;
  if ((rc = gp_h5_put_provenance(h, g, gp_sim_threads(s), NULL))) goto end;
  H5Gclose(g);
  if ((g = gp_h5_group_create(h, gp, "params")) < 0) goto fail;
  for (size_t k = 0; k < np && rc == GP_OK; k++) {
    const char *base = (const char *)&s->p + tab[k].offset;
    if (tab[k].type == GP_PT_DOUBLE)
      rc = gp_h5_attr_put_f64(h, g, tab[k].name, *(const double *)base, 0);
    else if (tab[k].type == GP_PT_U64)
      rc = gp_h5_attr_put_u64(h, g, tab[k].name, *(const uint64_t *)base, 0);
    else
      rc = gp_h5_attr_put_str(h, g, tab[k].name, base, 0);
  }
  if (rc) goto end;
  rc = gp_h5_attr_put_i64(h, gp, "complete", 1, 0);
  goto end;
fail:
  rc = h->err ? h->err->rc : GP_ERR_IO;
end:
  gp_free(ids);
  if (el >= 0) H5Gclose(el);
  if (ob >= 0) H5Gclose(ob);
  if (g >= 0) H5Gclose(g);
  if (gg >= 0) H5Gclose(gg);
  if (pg >= 0) H5Gclose(pg);
  if (gp >= 0) H5Gclose(gp);
  return rc;
}

/* Copy the file from to the file to (created or truncated), for the
 * copy-append-rename of gp_snapshot_append.  Not fsynced here. */
static gp_rc copy_file(const char *from, const char *to, const char *label, gp_error *err) {
  gp_rc rc = GP_OK;
  FILE *in = fopen(from, "rb"), *out = NULL;
  char *buf = NULL;
  if (!in) {
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot read: %s", label, strerror(errno));
    goto end;
  }
  if (!(out = fopen(to, "wb"))) {
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot create %s: %s", label, to, strerror(errno));
    goto end;
  }
  buf = gp_malloc(1 << 20, "snapshot copy buffer");
  size_t got;
  while ((got = fread(buf, 1, 1 << 20, in)) > 0)
    if (fwrite(buf, 1, got, out) != got) {
      rc = gp_error_set(err, GP_ERR_IO, "%s: cannot write %s: %s", label, to, strerror(errno));
      goto end;
    }
  if (ferror(in)) rc = gp_error_set(err, GP_ERR_IO, "%s: read error", label);
end:
  if (in) fclose(in);
  if (out && fclose(out) != 0 && rc == GP_OK)
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot write %s: %s", label, to, strerror(errno));
  gp_free(buf);
  return rc;
}

/* Grain k's position, velocity, radius and mass at row id[k] of x, v, rad,
 * mass (the file's rows are in id order); GP_ERR_INTERNAL when the ids are
 * not a permutation of 0..n-1. */
static gp_rc snap_by_id(const gp_sim *s, double (*x)[3], double (*v)[3], double *rad,
                        double *mass, const char *label, gp_error *err) {
  const size_t n = s->n;
  unsigned char *seen = gp_calloc(n ? n : 1, 1, "snapshot id check");
  for (size_t k = 0; k < n; k++) {
    uint32_t id = s->id[k];
    if (id >= n || seen[id]) {
      gp_free(seen);
      return gp_error_set(err, GP_ERR_INTERNAL,
                          "%s: grain ids are not a permutation of 0..%zu (id %u at row %zu)",
                          label, n - 1, id, k);
    }
    seen[id] = 1;
    memcpy(x[id], s->x[k], sizeof x[id]);
    memcpy(v[id], s->v[k], sizeof v[id]);
    rad[id] = s->r[k];
    mass[id] = s->m[k];
  }
  gp_free(seen);
  return GP_OK;
}

/* h->file: tmp, open for writing, either new (no file at path yet) with
 * the grains' constant data, or a copy of path once path is found to be a
 * snapshot file of this run's n grains. */
static gp_rc snap_open_tmp(gp_h5 *h, const char *path, const char *tmp, const gp_sim *s,
                           const double *rad, const double *mass) {
  gp_error *err = h->err;
  const char *label = h->path;
  struct stat st;
  hid_t gp = -1;
  gp_rc rc = GP_OK;
  if (stat(path, &st) != 0) {
    hid_t fapl = gp_h5_fapl();
    h->file = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (h->file < 0) {
      char hs[256];
      gp_h5_stack_text(hs, sizeof hs); /* before H5Pclose clears the stack */
      H5Pclose(fapl);
      return gp_error_set(err, GP_ERR_IO, "%s: cannot create: %s", label, hs);
    }
    H5Pclose(fapl);
    return snap_create(h, s, rad, mass);
  }
  hsize_t dims[1];
  if ((rc = gp_h5_open_checked(h, path, "snapshots", 0, &gp))) goto end; /* refuse first */
  H5Gclose(gp);
  gp = -1;
  H5Fclose(h->file);
  h->file = -1;
  if ((rc = copy_file(path, tmp, label, err))) goto end;
  if ((rc = gp_h5_open_checked(h, tmp, "snapshots", 1, &gp))) goto end;
  H5Gclose(gp);
  gp = -1;
  if ((rc = gp_h5_shape(h, h->file, "particles/grains/id", 1, dims))) goto end;
  if (dims[0] != s->n)
    rc = gp_error_set(err, GP_ERR_INVALID, "%s: holds %llu grains, this run has %zu", label,
                      (unsigned long long)dims[0], s->n);
end:
  if (gp >= 0) H5Gclose(gp);
  return rc;
}

/* Append the frame (step, time, positions and velocities in id order x,
 * v) to the position and velocity series and the piston's position to
 * its own; *gg is left open on particles/grains for the caller. */
static gp_rc snap_append_frame(gp_h5 *h, const gp_sim *s, double (*x)[3], double (*v)[3],
                               hid_t *gg) {
  gp_error *err = h->err;
  gp_rc rc = GP_OK;
  hid_t el = -1;
  int64_t step = s->step;
  double t = gp_sim_time(s), px = gp_sim_piston_x(s);
  hsize_t rec1[1] = {1}, rec3[3] = {1, s->n, 3};
  if ((*gg = gp_h5_group_open(h, h->file, "particles/grains")) < 0) goto fail;
  for (int k = 0; k < 2; k++) {
    if ((el = gp_h5_group_open(h, *gg, SNAP_SERIES[k])) < 0) goto fail;
    if ((rc = gp_h5_append(h, el, "step", H5T_NATIVE_INT64, 1, rec1, &step))) goto end;
    if ((rc = gp_h5_append(h, el, "time", H5T_NATIVE_DOUBLE, 1, rec1, &t))) goto end;
    if ((rc = gp_h5_append(h, el, "value", H5T_NATIVE_DOUBLE, 3, rec3, k ? (void *)v : (void *)x)))
      goto end;
    H5Gclose(el);
    el = -1;
  }
  if ((el = gp_h5_group_open(h, h->file, "observables/piston_position")) < 0) goto fail;
  if ((rc = gp_h5_append(h, el, "step", H5T_NATIVE_INT64, 1, rec1, &step))) goto end;
  if ((rc = gp_h5_append(h, el, "time", H5T_NATIVE_DOUBLE, 1, rec1, &t))) goto end;
  if ((rc = gp_h5_append(h, el, "value", H5T_NATIVE_DOUBLE, 1, rec1, &px))) goto end;
  goto end;
fail:
  rc = err ? err->rc : GP_ERR_IO;
end:
  if (el >= 0) H5Gclose(el);
  return rc;
}

gp_rc gp_snapshot_append(const gp_run *r, const char *path, gp_error *err) {
  gp_rc rc = GP_OK;
  char label[600];
  gp_h5 h = {-1, label, GP_H5_FNV_OFFSET, err};
  hid_t gg = -1;
  double (*x)[3] = NULL, (*v)[3] = NULL, *rad = NULL, *mass = NULL, *times = NULL;
  char *xmf = gp_xdmf_path(path), *tmp = gp_path_cat(path, ".tmp");
  gp_h5_quiet();
  snprintf(label, sizeof label, "snapshot file %s", path);
  if (!r || !r->sim) {
    rc = gp_error_set(err, GP_ERR_INVALID, "%s: no run to snapshot", label);
    goto end;
  }
  const gp_sim *s = r->sim;
  size_t n = s->n;
  x = gp_malloc((n ? n : 1) * sizeof *x, "snapshot positions");
  v = gp_malloc((n ? n : 1) * sizeof *v, "snapshot velocities");
  rad = gp_malloc((n ? n : 1) * sizeof *rad, "snapshot radii");
  mass = gp_malloc((n ? n : 1) * sizeof *mass, "snapshot masses");
  if ((rc = snap_by_id(s, x, v, rad, mass, label, err))) goto end;

  /* The frame goes into tmp, a copy of path (or a new file), which
   * replaces path once complete: path never holds a half-written frame. */
  if ((rc = snap_open_tmp(&h, path, tmp, s, rad, mass))) goto end;
  if ((rc = snap_append_frame(&h, s, x, v, &gg))) goto end;
  hsize_t nf;
  if ((rc = gp_h5_shape(&h, gg, "position/time", 1, &nf))) goto end;
  times = gp_malloc((nf ? nf : 1) * sizeof *times, "snapshot times");
  if ((rc = gp_h5_read(&h, gg, "position/time", H5T_NATIVE_DOUBLE, 1, &nf, times))) goto end;
  if (H5Fflush(h.file, H5F_SCOPE_GLOBAL) < 0) {
    char hs[256];
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot flush: %s", label, hs);
    goto end;
  }
  H5Gclose(gg);
  gg = -1;
  if (H5Fclose(h.file) < 0) {
    char hs[256];
    h.file = -1;
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot close: %s", label, hs);
    goto end;
  }
  h.file = -1;
  if ((rc = gp_fsync_path(tmp, 0, err))) goto end;
  {
    /* The XDMF first: killed between the two renames, the .xmf lists one
     * frame the .h5 lacks, and a runner replaying the stretch appends that
     * frame again (the other order would leave the .xmf a frame short). */
    const char *b = strrchr(path, '/');
    gp_xdmf_desc d = {b ? b + 1 : path, n, (size_t)nf, times};
    if ((rc = gp_xdmf_write(xmf, &d, err))) goto end;
  }
  rc = gp_file_replace(tmp, path, NULL, err);
end:
  if (gg >= 0) H5Gclose(gg);
  if (h.file >= 0) H5Fclose(h.file);
  if (rc != GP_OK) unlink(tmp);
  gp_free(tmp);
  gp_free(x);
  gp_free(v);
  gp_free(rad);
  gp_free(mass);
  gp_free(times);
  gp_free(xmf);
  return rc;
}

int64_t gp_snapshot_step(const gp_run *r, double s) {
  const gp_sim *sim = r->sim;
  int64_t k0 = sim->settle_steps;
  if (!(s > 0)) return k0;
  if (!isfinite(s)) return INT64_MAX;
  /* the estimate, then the exact first step by the piston's own formula */
  int64_t k = k0 + (int64_t)ceil(s / (sim->u * sim->dt));
  while (k > k0 && gp_sim_piston_at(sim, k - 1) >= s) k--;
  while (gp_sim_piston_at(sim, k) < s) k++;
  return k;
}

gp_rc gp_snapshot_frames(const char *path, int64_t *steps, size_t max, size_t *n,
                         gp_error *err) {
  gp_rc rc = GP_OK;
  char label[600];
  gp_h5 h = {-1, label, GP_H5_FNV_OFFSET, err};
  hid_t gp = -1;
  hsize_t nf = 0, dims[3];
  *n = 0;
  gp_h5_quiet();
  snprintf(label, sizeof label, "snapshot file %s", path);
  if ((rc = gp_h5_open_checked(&h, path, "snapshots", 0, &gp))) goto end;
  if ((rc = gp_h5_shape(&h, h.file, "particles/grains/position/step", 1, &nf))) goto end;
  /* every element holds the same frames (one append writes them all) */
  static const char *const same[] = {
      "particles/grains/position/time",     "particles/grains/velocity/step",
      "particles/grains/velocity/time",     "observables/piston_position/step",
      "observables/piston_position/time",   "observables/piston_position/value"};
  for (size_t k = 0; k < sizeof same / sizeof same[0]; k++) {
    if ((rc = gp_h5_shape(&h, h.file, same[k], 1, dims))) goto end;
    if (dims[0] != nf) {
      rc = gp_error_set(err, GP_ERR_CORRUPT, "%s: /%s holds %llu frames, position/step %llu",
                        label, same[k], (unsigned long long)dims[0], (unsigned long long)nf);
      goto end;
    }
  }
  for (int k = 0; k < 2; k++) {
    const char *v = k ? "particles/grains/velocity/value" : "particles/grains/position/value";
    if ((rc = gp_h5_shape(&h, h.file, v, 3, dims))) goto end;
    if (dims[0] != nf) {
      rc = gp_error_set(err, GP_ERR_CORRUPT, "%s: /%s holds %llu frames, position/step %llu",
                        label, v, (unsigned long long)dims[0], (unsigned long long)nf);
      goto end;
    }
  }
  if (nf > max) {
    rc = gp_error_set(err, GP_ERR_INVALID, "%s: holds %llu frames, more than the %zu expected",
                      label, (unsigned long long)nf, max);
    goto end;
  }
  if (nf && (rc = gp_h5_read(&h, h.file, "particles/grains/position/step", H5T_NATIVE_INT64, 1,
                             &nf, steps)))
    goto end;
  *n = (size_t)nf;
end:
  if (gp >= 0) H5Gclose(gp);
  if (h.file >= 0) H5Fclose(h.file);
  return rc;
}
