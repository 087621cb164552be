/* snapshot_read.c: reading one frame of a snapshot file back (positions,
 * radii, piston position, box), for pictures of a job (the paper's
 * Figures 1 and 4, drawn by `grainpress report`).  Not a checkpoint loader:
 * it builds no run.  The file is checked as gp_snapshot_frames checks it
 * (format, version, kind, end marker, frame counts), and every read goes
 * through HDF5's Fletcher32 check of the chunks it touches. */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "io/h5.h"

void gp_snapshot_frame_free(gp_snapshot_frame *f) {
  if (!f) return;
  gp_free(f->x);
  gp_free(f->radius);
  f->x = NULL;
  f->radius = NULL;
}

/* Read count elements of dataset name starting at start (a hyperslab of
 * rank rank) into buf as memtype. */
static gp_rc read_slab(gp_h5 *h, const char *name, hid_t memtype, int rank,
                       const hsize_t *start, const hsize_t *count, void *buf) {
  gp_rc rc = GP_OK;
  char hs[256];
  hid_t dset = H5Dopen2(h->file, name, H5P_DEFAULT), fspace = -1, mspace = -1;
  if (dset < 0 || (fspace = H5Dget_space(dset)) < 0 ||
      H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
      (mspace = H5Screate_simple(rank, count, NULL)) < 0 ||
      H5Dread(dset, memtype, mspace, fspace, H5P_DEFAULT, buf) < 0) {
    int ck = gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(h->err, ck ? GP_ERR_CORRUPT : GP_ERR_IO, "%s: %s dataset /%s: %s",
                      h->path, ck ? "checksum mismatch in" : "cannot read", name, hs);
  }
  if (mspace >= 0) H5Sclose(mspace);
  if (fspace >= 0) H5Sclose(fspace);
  if (dset >= 0) H5Dclose(dset);
  return rc;
}

gp_rc gp_snapshot_read(const char *path, size_t k, gp_snapshot_frame *out, gp_error *err) {
  gp_rc rc = GP_OK;
  char label[600];
  gp_h5 h = {-1, label, GP_H5_FNV_OFFSET, err};
  hid_t gp = -1;
  hsize_t dims[3], three = 3;
  memset(out, 0, sizeof *out);
  size_t nf = 0;
  int64_t *steps = NULL;
  /* the frame count and the consistency of every element, checked once */
  {
    hsize_t shape[3];
    gp_h5_quiet();
    snprintf(label, sizeof label, "snapshot file %s", path);
    if ((rc = gp_h5_open_checked(&h, path, "snapshots", 0, &gp))) goto end;
    if ((rc = gp_h5_shape(&h, h.file, "particles/grains/position/value", 3, shape))) goto end;
    H5Gclose(gp);
    gp = -1;
    H5Fclose(h.file);
    h.file = -1;
    steps = gp_malloc((shape[0] ? shape[0] : 1) * sizeof *steps, "snapshot steps");
    if ((rc = gp_snapshot_frames(path, steps, (size_t)shape[0], &nf, err))) goto end;
  }
  out->nframes = nf;
  if (k >= nf) {
    rc = gp_error_set(err, GP_ERR_INVALID, "%s: no frame %zu (it holds %zu)", label, k + 1, nf);
    goto end;
  }
  if ((rc = gp_h5_open_checked(&h, path, "snapshots", 0, &gp))) goto end;
  if ((rc = gp_h5_shape(&h, h.file, "particles/grains/position/value", 3, dims))) goto end;
  size_t n = (size_t)dims[1];
  hsize_t n1 = n;
  if (dims[2] != 3) {
    rc = gp_error_set(err, GP_ERR_CORRUPT, "%s: positions have %llu components, expected 3",
                      label, (unsigned long long)dims[2]);
    goto end;
  }
  out->n = n;
  out->step = steps[k];
  out->x = gp_malloc((n ? n : 1) * sizeof *out->x, "snapshot positions");
  out->radius = gp_malloc((n ? n : 1) * sizeof *out->radius, "snapshot radii");
  hsize_t st3[3] = {k, 0, 0}, ct3[3] = {1, n, 3}, st1 = k, ct1 = 1;
  if (n && (rc = read_slab(&h, "particles/grains/position/value", H5T_NATIVE_DOUBLE, 3, st3,
                           ct3, out->x)))
    goto end;
  if ((rc = gp_h5_read(&h, h.file, "particles/grains/radius", H5T_NATIVE_DOUBLE, 1, &n1,
                       out->radius)))
    goto end;
  if ((rc = gp_h5_read(&h, h.file, "particles/grains/box/edges", H5T_NATIVE_DOUBLE, 1, &three,
                       out->box)))
    goto end;
  if ((rc = read_slab(&h, "particles/grains/position/time", H5T_NATIVE_DOUBLE, 1, &st1, &ct1,
                      &out->time)))
    goto end;
  if ((rc = read_slab(&h, "observables/piston_position/value", H5T_NATIVE_DOUBLE, 1, &st1,
                      &ct1, &out->piston)))
    goto end;
end:
  if (rc != GP_OK) {
    gp_snapshot_frame_free(out);
    out->n = 0;
  }
  gp_free(steps);
  if (gp >= 0) H5Gclose(gp);
  if (h.file >= 0) H5Fclose(h.file);
  return rc;
}
