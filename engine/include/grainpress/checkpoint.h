/* grainpress/checkpoint.h: restartable HDF5 checkpoints of a whole gp_run
 * (H5MD layout, docs/formats.md), particle snapshots and their XDMF
 * companion for ParaView.
 *
 * Safety: a checkpoint is written to PATH.tmp, flushed, fsynced and renamed
 * over PATH, and the directory fsynced; the checkpoint it replaces is kept
 * as PATH.prev until the new one is complete.  Every dataset carries a
 * checksum verified on load. */
#ifndef GRAINPRESS_CHECKPOINT_H
#define GRAINPRESS_CHECKPOINT_H

#include "grainpress/error.h"
#include "grainpress/run.h"

/* Format version written to /grainpress@format_version; the loader refuses
 * others.  2: the parameter snapshot_s (a second string attribute). */
#define GP_CHECKPOINT_FORMAT 2

/* Provenance written with every file. */
typedef struct gp_provenance {
  const char *job;     /* free text (e.g. "job 12"), may be NULL */
} gp_provenance;

/* Save the whole primary state of r to path (atomically, keeping path.prev).
 * Does not perturb r. */
gp_rc gp_checkpoint_save(const gp_run *r, const char *path, const gp_provenance *prov,
                         gp_error *err);

/* Load path into a new run (threads for its force loop).  When path is
 * missing or refused and path.prev loads, that one is used and *used_prev
 * is set to 1 (used_prev may be NULL); err then still says why path was
 * refused.  On failure *out is NULL and err says what is wrong with each. */
gp_rc gp_checkpoint_load(const char *path, int threads, gp_run **out, int *used_prev,
                         gp_error *err);

/* Remove the checkpoint at path and the files its saves make beside it
 * (path.prev, path.tmp, its XDMF companion); a missing one is no error.
 * GP_ERR_IO (naming the file) when one is there and cannot be removed. */
gp_rc gp_checkpoint_remove(const char *path, gp_error *err);

/* Check a file without building a run: format, version, checksums, completeness. */
gp_rc gp_checkpoint_verify(const char *path, gp_error *err);

/* Append a snapshot (positions, radii, velocities, ids, time, piston x) of
 * r's sim to the H5MD snapshot file path (created when missing), and
 * rewrite path's XDMF companion (path with .xmf) to list every snapshot.
 * The frame is appended to a copy, path.tmp, which then replaces path
 * (fsynced, renamed, directory fsynced): killed at any point, path holds
 * all its earlier frames, complete.  A refused path is left as it is. */
gp_rc gp_snapshot_append(const gp_run *r, const char *path, gp_error *err);

/* The step of each frame of the snapshot file path, in file order, into
 * steps[0..*n-1] (at most max frames).  Refuses (with the reason, *n = 0)
 * a file that is not a complete grainpress snapshot file of this format
 * version or whose elements disagree on the number of frames. */
gp_rc gp_snapshot_frames(const char *path, int64_t *steps, size_t max, size_t *n,
                         gp_error *err);

/* Snapshots at chosen piston displacements (the paper's Figures 1 and 4):
 * the list snapshot_s is parsed by gp_params_resolve (grainpress/params.h,
 * gp_snapshot_list_parse) into gp_params.snapshot.
 *
 * The first step at which r's piston displacement is >= s (s >= 0).  To
 * take a snapshot there: gp_run_advance(r, step - current step, ...), then
 * gp_snapshot_append.  Splitting an advance this way does not change the
 * run (tests/engine/test_checkpoint_snapshot.c). */
int64_t gp_snapshot_step(const gp_run *r, double s);

/* One frame of a snapshot file, grains in id order (row k is grain k). */
typedef struct gp_snapshot_frame {
  size_t n;        /* grains */
  size_t nframes;  /* frames in the file */
  int64_t step;    /* the frame's step */
  double time;     /* t = step dt - t_settle */
  double piston;   /* piston displacement s: lab x of the piston face */
  double box[3];   /* X, W, D (cell length, width, gap) */
  double (*x)[3];  /* n positions, lab frame [d] (owned) */
  double *radius;  /* n radii [d] (owned) */
} gp_snapshot_frame;

/* Read frame k (0-based) of the snapshot file path into *out (zeroed
 * first; free with gp_snapshot_frame_free).  The file is checked as
 * gp_snapshot_frames does; GP_ERR_INVALID when k >= the frames it holds
 * (out->nframes then says how many).  For pictures (grainpress report). */
gp_rc gp_snapshot_read(const char *path, size_t k, gp_snapshot_frame *out, gp_error *err);
/* Free what gp_snapshot_read allocated; NULL or a zeroed frame is a no-op. */
void gp_snapshot_frame_free(gp_snapshot_frame *f);

#endif
