/* io/h5.h: the small HDF5 and POSIX toolkit shared by the checkpoint
 * writer/loader (checkpoint.c), the snapshot writer (snapshot.c)
 * and the XDMF companion (xdmf.c).  Not installed, not for the runner.
 *
 * What it adds to raw HDF5: datasets are always chunked with the Fletcher32
 * checksum filter and read back with their shape and checksum checked;
 * attributes that matter for a resume are folded into a digest of our own
 * (attributes carry no HDF5 checksum); HDF5's error stack is turned into one
 * line of text for our own messages; files are replaced atomically. */
#ifndef GP_CHECKPOINT_H5_H
#define GP_CHECKPOINT_H5_H

#include <stddef.h>
#include <stdint.h>

#include <hdf5.h>

#include "grainpress/error.h"
#include "grainpress/hash.h"

/* One open file being written or read. */
typedef struct gp_h5 {
  hid_t file;
  const char *path;  /* the name used in messages */
  uint64_t digest;   /* FNV-1a 64 over the hashed attributes, in call order */
  gp_error *err;
} gp_h5;

#define GP_H5_FNV_OFFSET GP_FNV1A_OFFSET /* grainpress/hash.h */

/* Fault injection for tests (SQLite's test6.c idea), compiled only into
 * the test build of the engine (GP_FAULT_INJECTION, the library
 * grainpress_engine_fault that the tests link); in the library users get
 * the hook is the constant NULL and every fault point compiles away.
 * When set, called at each named point of a write, e.g. "create
 * /path/x.h5.tmp", "dataset /particles/grains/position/value", "fsynced
 * /path/x.h5.tmp", "removed prev", "linked prev", "renamed".  A non-zero
 * return makes the write fail there (GP_ERR_IO "injected failure at
 * POINT"); the hook may also kill the process, to leave the files as a
 * crash at that point would.  NULL (the default) in every program but the
 * fault tests; not thread-safe. */
#ifdef GP_FAULT_INJECTION
extern int (*gp_h5_fault_hook)(const char *point);
/* GP_OK, or the injected failure at point (err set). */
gp_rc gp_h5_fault(gp_error *err, const char *point);
#else
#define gp_h5_fault_hook ((int (*)(const char *))0)
static inline gp_rc gp_h5_fault(gp_error *err, const char *point) {
  (void)err;
  (void)point;
  return GP_OK;
}
#endif

/* Silence HDF5's automatic error printing (we write our own messages). */
void gp_h5_quiet(void);
/* One line from HDF5's error stack (innermost messages first) into buf, and
 * clear the stack.  buf is "" when the stack is empty.  Returns 1 when the
 * stack mentions a failed checksum (Fletcher32 or a metadata checksum).
 * Call it right after the failing HDF5 call: any other call clears the stack. */
int gp_h5_stack_text(char *buf, size_t n);

/* File access with the HDF5 1.10 format (every metadata block checksummed). */
hid_t gp_h5_fapl(void);

/* Create group path (parents must exist); negative on failure with err set. */
hid_t gp_h5_group_create(gp_h5 *h, hid_t loc, const char *name);
hid_t gp_h5_group_open(gp_h5 *h, hid_t loc, const char *name);

/* Write a chunked, Fletcher32-checksummed dataset of rank dims of memtype
 * (stored as the same type).  When max0_unlimited the first dimension may
 * grow later (snapshot series); chunk0 is then the chunk length along it.
 * buf may be NULL when the dataset is empty. */
gp_rc gp_h5_write(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                  const hsize_t *dims, const void *buf);
gp_rc gp_h5_write_ext(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                      const hsize_t *dims, int max0_unlimited, hsize_t chunk0,
                      const void *buf);
/* Append one record (dims[1..rank-1] elements) to an extendible dataset. */
gp_rc gp_h5_append(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                   const hsize_t *rec_dims, const void *buf);

/* Shape of dataset name: its rank must be rank; dims receives the sizes.
 * GP_ERR_CORRUPT naming the dataset when it is missing or of another rank. */
gp_rc gp_h5_shape(gp_h5 *h, hid_t loc, const char *name, int rank, hsize_t *dims);
/* Read dataset name whole into buf, after checking that it has exactly the
 * shape dims and (when not empty) a Fletcher32 checksum; a checksum failure
 * is reported as "checksum mismatch in dataset ...". */
gp_rc gp_h5_read(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                 const hsize_t *dims, void *buf);
/* Read every dataset below loc (checksums verified by HDF5 on the way). */
gp_rc gp_h5_read_all(gp_h5 *h, hid_t loc);

/* Attributes.  hashed != 0 folds name and value into h->digest. */
gp_rc gp_h5_attr_put_f64(gp_h5 *h, hid_t loc, const char *name, double v, int hashed);
gp_rc gp_h5_attr_put_i64(gp_h5 *h, hid_t loc, const char *name, int64_t v, int hashed);
gp_rc gp_h5_attr_put_u64(gp_h5 *h, hid_t loc, const char *name, uint64_t v, int hashed);
gp_rc gp_h5_attr_put_str(gp_h5 *h, hid_t loc, const char *name, const char *v, int hashed);
/* A scalar native int (H5MD box dimension). */
gp_rc gp_h5_attr_put_int(gp_h5 *h, hid_t loc, const char *name, int v);
/* A 1-D attribute of n ints or n fixed strings. */
gp_rc gp_h5_attr_put_ints(gp_h5 *h, hid_t loc, const char *name, const int *v, size_t n);
gp_rc gp_h5_attr_put_strs(gp_h5 *h, hid_t loc, const char *name, const char *const *v,
                          size_t n);
gp_rc gp_h5_attr_put_f64s(gp_h5 *h, hid_t loc, const char *name, const double *v, size_t n);

/* Readers fail with GP_ERR_CORRUPT "missing attribute X" when absent. */
gp_rc gp_h5_attr_get_f64(gp_h5 *h, hid_t loc, const char *name, double *v, int hashed);
gp_rc gp_h5_attr_get_i64(gp_h5 *h, hid_t loc, const char *name, int64_t *v, int hashed);
gp_rc gp_h5_attr_get_u64(gp_h5 *h, hid_t loc, const char *name, uint64_t *v, int hashed);
/* String into buf (size n); too long is GP_ERR_CORRUPT. */
gp_rc gp_h5_attr_get_str(gp_h5 *h, hid_t loc, const char *name, char *buf, size_t n,
                         int hashed);
int gp_h5_attr_exists(hid_t loc, const char *name);

/* Full HDF5 path of an object (for messages), into buf. */
void gp_h5_name(hid_t loc, const char *name, char *buf, size_t n);

/* POSIX durability.  fsync a file or directory by path. */
gp_rc gp_fsync_path(const char *path, int is_dir, gp_error *err);
/* fsync the directory that holds path. */
gp_rc gp_fsync_parent(const char *path, gp_error *err);
/* Make tmp (complete, fsynced) the file at path; when keep_prev, the file
 * path held before stays as prev (hard link, or rename when links are not
 * supported).  The directory is fsynced. */
gp_rc gp_file_replace(const char *tmp, const char *path, const char *prev, gp_error *err);

/* "path" + suffix, heap (gp_free). */
char *gp_path_cat(const char *path, const char *suffix);
/* The companion XDMF name: path with a trailing ".h5" replaced by ".xmf",
 * otherwise path + ".xmf".  Heap (gp_free). */
char *gp_xdmf_path(const char *h5path);

/* The XDMF companion of an H5MD file (xdmf.c).  One grid per frame:
 * frames of /particles/grains/position/value (and velocity) with the time of
 * each; radius from /particles/grains/radius.  Written atomically. */
typedef struct gp_xdmf_desc {
  const char *h5name;   /* the .h5 file as the .xmf refers to it (basename) */
  size_t n;             /* grains */
  size_t nframes;
  const double *time;   /* nframes times */
} gp_xdmf_desc;
gp_rc gp_xdmf_write(const char *xmf_path, const gp_xdmf_desc *d, gp_error *err);

/* Open path (read-only, or read-write when rdwr) and check, in this order,
 * that it exists, is not empty, is HDF5, opens (not truncated), has a
 * /grainpress group with format_version GP_CHECKPOINT_FORMAT, is of the
 * given kind ("checkpoint", "snapshots") and carries the end marker
 * /grainpress@complete = 1.  Each failure has its own message.  On success
 * h->file is open and *gp_out is the /grainpress group (caller closes both). */
gp_rc gp_h5_open_checked(gp_h5 *h, const char *path, const char *kind, int rdwr, hid_t *gp_out);

/* Provenance attributes (version, git revision, build type, threads,
 * creation time, host, job) on loc. */
gp_rc gp_h5_put_provenance(gp_h5 *h, hid_t loc, int threads, const char *job);
/* The H5MD root group /h5md (version 1.1, author, creator). */
gp_rc gp_h5_put_h5md(gp_h5 *h);

#endif
