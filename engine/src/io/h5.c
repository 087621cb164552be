/* io/h5.c: HDF5 helpers (checksummed datasets, digested attributes,
 * error-stack text) and POSIX durability (fsync, atomic replace) for the
 * checkpoint and snapshot writers.  No knowledge of gp_sim here: this file
 * moves arrays and scalars, checkpoint.c decides which. */
#define _POSIX_C_SOURCE 200809L

#include "io/h5.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "grainpress/hash.h"
#include "gp_revision.h" /* GP_GIT_REVISION, written at build time */

#ifndef GP_VERSION
#define GP_VERSION "unknown"
#endif
#ifndef GP_BUILD_TYPE
#define GP_BUILD_TYPE "unknown"
#endif

/* Largest chunk we write, in bytes: big enough that a 20,000-grain array is
 * one chunk (one checksum, one I/O), small enough for any chunk cache. */
#define GP_H5_CHUNK_BYTES (4u << 20)

#ifdef GP_FAULT_INJECTION
int (*gp_h5_fault_hook)(const char *point) = NULL;

gp_rc gp_h5_fault(gp_error *err, const char *point) {
  if (gp_h5_fault_hook && gp_h5_fault_hook(point))
    return gp_error_set(err, GP_ERR_IO, "injected failure at %s", point);
  return GP_OK;
}
#endif

void gp_h5_quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

/* No HDF5 clean-up at exit.  A checkpoint write that fails for a full disk
 * inside H5Fflush can leave HDF5 1.10 holding the file half-closed even after
 * the space is given back (write_file in checkpoint.c truncates before
 * closing); its atexit handler then crashes on it (SIGSEGV in
 * H5F__close_cb), and the worker that gave the job back cleanly would exit
 * 139 instead of 4 (tests/runner/stress_disk.sh).  Every file grainpress
 * opens is closed by the code that opened it, so the handler has nothing
 * else to do; H5dont_atexit must run before the library initialises, hence
 * a constructor. */
#if defined(__GNUC__)
__attribute__((constructor)) static void gp_h5_no_atexit(void) { H5dont_atexit(); }
#endif

typedef struct stack_acc {
  char *buf;
  size_t n, len;
  int count;
  int checksum;
} stack_acc;

static int contains_ci(const char *s, const char *word) {
  size_t lw = strlen(word);
  for (; *s; s++) {
    size_t k = 0;
    while (k < lw && s[k] && (s[k] | 0x20) == (word[k] | 0x20)) k++;
    if (k == lw) return 1;
  }
  return 0;
}

static herr_t stack_walk(unsigned n, const H5E_error2_t *e, void *data) {
  stack_acc *a = data;
  (void)n;
  if (e->desc && (contains_ci(e->desc, "checksum") || contains_ci(e->desc, "fletcher")))
    a->checksum = 1;
  if (a->count < 3 && e->desc && e->desc[0] && a->len + 4 < a->n) {
    int w = snprintf(a->buf + a->len, a->n - a->len, "%s%s", a->count ? "; " : "", e->desc);
    if (w > 0) a->len += (size_t)w < a->n - a->len ? (size_t)w : a->n - a->len - 1;
    a->count++;
  }
  return 0;
}

int gp_h5_stack_text(char *buf, size_t n) {
  stack_acc a = {buf, n, 0, 0, 0};
  if (n) buf[0] = '\0';
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, stack_walk, &a);
  H5Eclear2(H5E_DEFAULT);
  return a.checksum;
}

hid_t gp_h5_fapl(void) {
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  if (fapl < 0) return fapl;
  /* The 1.10 format checksums every metadata block (superblock, object
   * headers, chunk indices), so a flipped byte in metadata is caught too. */
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  return fapl;
}

void gp_h5_name(hid_t loc, const char *name, char *buf, size_t n) {
  char base[512];
  ssize_t len = H5Iget_name(loc, base, sizeof base);
  if (len <= 0) snprintf(base, sizeof base, "?");
  if (!name || !name[0]) snprintf(buf, n, "%s", base);
  else if (strcmp(base, "/") == 0) snprintf(buf, n, "/%s", name);
  else snprintf(buf, n, "%s/%s", base, name);
}

hid_t gp_h5_group_create(gp_h5 *h, hid_t loc, const char *name) {
  hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) {
    char hs[256], full[600];
    gp_h5_stack_text(hs, sizeof hs);
    gp_h5_name(loc, name, full, sizeof full);
    gp_error_set(h->err, GP_ERR_IO, "%s: cannot create group %s: %s", h->path, full, hs);
  }
  return g;
}

hid_t gp_h5_group_open(gp_h5 *h, hid_t loc, const char *name) {
  char full[600];
  gp_h5_name(loc, name, full, sizeof full);
  htri_t ex = H5Lexists(loc, name, H5P_DEFAULT);
  if (ex <= 0) {
    H5Eclear2(H5E_DEFAULT);
    gp_error_set(h->err, GP_ERR_CORRUPT, "%s: missing group %s", h->path, full);
    return -1;
  }
  hid_t g = H5Gopen2(loc, name, H5P_DEFAULT);
  if (g < 0) {
    char hs[256];
    int ck = gp_h5_stack_text(hs, sizeof hs);
    gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s group %s: %s", h->path,
                 ck ? "checksum mismatch in" : "cannot open", full, hs);
  }
  return g;
}

/* ---- datasets -------------------------------------------------------- */

gp_rc gp_h5_write_ext(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                      const hsize_t *dims, int max0_unlimited, hsize_t chunk0,
                      const void *buf) {
  gp_rc rc = GP_OK;
  hid_t space = -1, dcpl = -1, dset = -1;
  hsize_t maxdims[8], chunk[8];
  size_t elem = H5Tget_size(memtype), row = elem;
  char full[600];
  gp_h5_name(loc, name, full, sizeof full);
  if (rank < 1 || rank > 8) {
    rc = gp_error_set(h->err, GP_ERR_INTERNAL, "%s: dataset %s of rank %d", h->path, full, rank);
    goto end;
  }
  for (int k = 0; k < rank; k++) {
    maxdims[k] = dims[k];
    chunk[k] = dims[k] ? dims[k] : 1;
    if (k > 0) row *= chunk[k];
  }
  /* An empty dataset still needs a chunk of 1, which only fits an
   * extendible first dimension. */
  if (max0_unlimited || dims[0] == 0) maxdims[0] = H5S_UNLIMITED;
  if (max0_unlimited && chunk0 > 0) chunk[0] = chunk0;
  if (row * chunk[0] > GP_H5_CHUNK_BYTES) {
    hsize_t c = GP_H5_CHUNK_BYTES / (row ? row : 1);
    chunk[0] = c ? c : 1;
  }
  space = H5Screate_simple(rank, dims, maxdims);
  dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (space < 0 || dcpl < 0 || H5Pset_chunk(dcpl, rank, chunk) < 0 ||
      H5Pset_fletcher32(dcpl) < 0) {
    char hs[256];
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(h->err, GP_ERR_IO, "%s: cannot set up dataset %s: %s", h->path, full, hs);
    goto end;
  }
  dset = H5Dcreate2(loc, name, memtype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (dset < 0) {
    char hs[256];
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(h->err, GP_ERR_IO, "%s: cannot create dataset %s: %s", h->path, full, hs);
    goto end;
  }
  size_t total = 1;
  for (int k = 0; k < rank; k++) total *= (size_t)dims[k];
  if (total > 0 && H5Dwrite(dset, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
    char hs[256];
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(h->err, GP_ERR_IO, "%s: cannot write dataset %s: %s", h->path, full, hs);
    goto end;
  }
  if (gp_h5_fault_hook) {
    char point[640];
    snprintf(point, sizeof point, "dataset %s", full);
    rc = gp_h5_fault(h->err, point);
  }
end:
  if (dset >= 0 && H5Dclose(dset) < 0 && rc == GP_OK) {
    char hs[256];
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(h->err, GP_ERR_IO, "%s: cannot write dataset %s: %s", h->path, full, hs);
  }
  if (dcpl >= 0) H5Pclose(dcpl);
  if (space >= 0) H5Sclose(space);
  return rc;
}

gp_rc gp_h5_write(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                  const hsize_t *dims, const void *buf) {
  return gp_h5_write_ext(h, loc, name, memtype, rank, dims, 0, 0, buf);
}

gp_rc gp_h5_append(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                   const hsize_t *rec_dims, const void *buf) {
  gp_rc rc = GP_OK;
  hid_t dset = -1, fspace = -1, mspace = -1;
  hsize_t dims[8], start[8], count[8];
  char full[600], hs[256];
  gp_h5_name(loc, name, full, sizeof full);
  if ((rc = gp_h5_shape(h, loc, name, rank, dims)) != GP_OK) goto end;
  for (int k = 1; k < rank; k++) {
    if (dims[k] != rec_dims[k]) {
      rc = gp_error_set(h->err, GP_ERR_INVALID,
                        "%s: dataset %s has %llu entries along dimension %d, this record %llu",
                        h->path, full, (unsigned long long)dims[k], k,
                        (unsigned long long)rec_dims[k]);
      goto end;
    }
  }
  dset = H5Dopen2(loc, name, H5P_DEFAULT);
  for (int k = 0; k < rank; k++) {
    start[k] = k == 0 ? dims[0] : 0;
    count[k] = k == 0 ? 1 : dims[k];
  }
  dims[0] += 1;
  if (dset < 0 || H5Dset_extent(dset, dims) < 0 || (fspace = H5Dget_space(dset)) < 0 ||
      H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
      (mspace = H5Screate_simple(rank, count, NULL)) < 0 ||
      H5Dwrite(dset, memtype, mspace, fspace, H5P_DEFAULT, buf) < 0) {
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(h->err, GP_ERR_IO, "%s: cannot append to dataset %s: %s", h->path, full,
                      hs);
    goto end;
  }
end:
  if (mspace >= 0) H5Sclose(mspace);
  if (fspace >= 0) H5Sclose(fspace);
  if (dset >= 0) H5Dclose(dset);
  return rc;
}

gp_rc gp_h5_shape(gp_h5 *h, hid_t loc, const char *name, int rank, hsize_t *dims) {
  gp_rc rc = GP_OK;
  hid_t dset = -1, space = -1;
  char full[600], hs[256];
  gp_h5_name(loc, name, full, sizeof full);
  htri_t ex = H5Lexists(loc, name, H5P_DEFAULT);
  if (ex <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return gp_error_set(h->err, GP_ERR_CORRUPT, "%s: missing dataset %s", h->path, full);
  }
  dset = H5Dopen2(loc, name, H5P_DEFAULT);
  if (dset < 0 || (space = H5Dget_space(dset)) < 0) {
    int ck = gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s dataset %s: %s", h->path,
                      ck ? "checksum mismatch in" : "cannot open", full, hs);
    goto end;
  }
  int r = H5Sget_simple_extent_ndims(space);
  if (r != rank) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: dataset %s has rank %d, expected %d",
                      h->path, full, r, rank);
    goto end;
  }
  H5Sget_simple_extent_dims(space, dims, NULL);
end:
  if (space >= 0) H5Sclose(space);
  if (dset >= 0) H5Dclose(dset);
  return rc;
}

static int has_fletcher32(hid_t dset) {
  hid_t dcpl = H5Dget_create_plist(dset);
  if (dcpl < 0) return 0;
  int found = 0, nf = H5Pget_nfilters(dcpl);
  for (int k = 0; k < nf; k++) {
    unsigned flags, cd[8];
    size_t ncd = 8;
    char fname[64];
    if (H5Pget_filter2(dcpl, (unsigned)k, &flags, &ncd, cd, sizeof fname, fname, NULL) ==
        H5Z_FILTER_FLETCHER32)
      found = 1;
  }
  H5Pclose(dcpl);
  return found;
}

gp_rc gp_h5_read(gp_h5 *h, hid_t loc, const char *name, hid_t memtype, int rank,
                 const hsize_t *dims, void *buf) {
  gp_rc rc;
  hid_t dset = -1;
  hsize_t got[8];
  char full[600], hs[256];
  gp_h5_name(loc, name, full, sizeof full);
  if ((rc = gp_h5_shape(h, loc, name, rank, got)) != GP_OK) return rc;
  size_t total = 1;
  for (int k = 0; k < rank; k++) {
    if (got[k] != dims[k]) {
      char a[128] = "", b[128] = "";
      for (int q = 0; q < rank; q++) {
        size_t la = strlen(a), lb = strlen(b);
        snprintf(a + la, sizeof a - la, "%s%llu", q ? " x " : "", (unsigned long long)got[q]);
        snprintf(b + lb, sizeof b - lb, "%s%llu", q ? " x " : "", (unsigned long long)dims[q]);
      }
      return gp_error_set(h->err, GP_ERR_CORRUPT, "%s: dataset %s has shape %s, expected %s",
                          h->path, full, a, b);
    }
    total *= (size_t)dims[k];
  }
  dset = H5Dopen2(loc, name, H5P_DEFAULT);
  if (dset < 0) {
    gp_h5_stack_text(hs, sizeof hs);
    return gp_error_set(h->err, GP_ERR_CORRUPT, "%s: cannot open dataset %s: %s", h->path,
                        full, hs);
  }
  if (total > 0 && !has_fletcher32(dset)) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: dataset %s carries no checksum", h->path,
                      full);
    goto end;
  }
  if (total > 0 && H5Dread(dset, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
    int ck = gp_h5_stack_text(hs, sizeof hs);
    if (ck)
      rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: checksum mismatch in dataset %s (%s)",
                        h->path, full, hs);
    else
      rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: cannot read dataset %s: %s", h->path,
                        full, hs);
    goto end;
  }
end:
  H5Dclose(dset);
  return rc;
}

typedef struct visit_ctx {
  gp_h5 *h;
  gp_rc rc;
} visit_ctx;

static herr_t visit_one(hid_t g, const char *name, const H5L_info_t *info, void *data) {
  visit_ctx *c = data;
  gp_h5 *h = c->h;
  char full[600], hs[256];
  (void)info;
  H5O_info_t oi;
  gp_h5_name(g, name, full, sizeof full);
  if (H5Oget_info_by_name(g, name, &oi, H5P_DEFAULT) < 0) {
    int ck = gp_h5_stack_text(hs, sizeof hs);
    c->rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s object %s: %s", h->path,
                         ck ? "checksum mismatch in" : "cannot read", full, hs);
    return -1;
  }
  if (oi.type != H5O_TYPE_DATASET) return 0;
  hid_t d = H5Dopen2(g, name, H5P_DEFAULT), sp = -1, ft = -1, mt = -1;
  void *buf = NULL;
  int fail = 0;
  if (d < 0 || (sp = H5Dget_space(d)) < 0 || (ft = H5Dget_type(d)) < 0 ||
      (mt = H5Tget_native_type(ft, H5T_DIR_ASCEND)) < 0) {
    fail = 1;
  } else {
    hssize_t np = H5Sget_simple_extent_npoints(sp);
    if (np > 0) {
      if (!has_fletcher32(d)) {
        c->rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: dataset %s carries no checksum",
                             h->path, full);
        goto out;
      }
      buf = gp_malloc((size_t)np * H5Tget_size(mt), "checkpoint verify buffer");
      if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) fail = 1;
    }
  }
  if (fail) {
    int ck = gp_h5_stack_text(hs, sizeof hs);
    c->rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s dataset %s (%s)", h->path,
                         ck ? "checksum mismatch in" : "cannot read", full, hs);
  }
out:
  gp_free(buf);
  if (mt >= 0) H5Tclose(mt);
  if (ft >= 0) H5Tclose(ft);
  if (sp >= 0) H5Sclose(sp);
  if (d >= 0) H5Dclose(d);
  return c->rc == GP_OK ? 0 : -1;
}

gp_rc gp_h5_read_all(gp_h5 *h, hid_t loc) {
  visit_ctx c = {h, GP_OK};
  herr_t st = H5Lvisit(loc, H5_INDEX_NAME, H5_ITER_INC, visit_one, &c);
  if (c.rc != GP_OK) return c.rc;
  if (st < 0) {
    char hs[256];
    int ck = gp_h5_stack_text(hs, sizeof hs);
    return gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s while listing objects: %s", h->path,
                        ck ? "checksum mismatch" : "damaged file", hs);
  }
  return GP_OK;
}

/* ---- attributes ------------------------------------------------------ */

static void digest_bytes(uint64_t *d, const void *p, size_t n) { *d = gp_fnv1a(*d, p, n); }

/* Name, a separator, then the value as 8 little-endian bytes (portable). */
static void digest_u64(gp_h5 *h, const char *name, uint64_t bits) {
  unsigned char le[8];
  for (int k = 0; k < 8; k++) le[k] = (unsigned char)(bits >> (8 * k));
  digest_bytes(&h->digest, name, strlen(name) + 1);
  digest_bytes(&h->digest, le, 8);
}

static uint64_t f64_bits(double v) {
  uint64_t b;
  memcpy(&b, &v, sizeof b);
  return b;
}

static gp_rc attr_put(gp_h5 *h, hid_t loc, const char *name, hid_t type, hid_t space,
                      const void *v) {
  hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0 || H5Awrite(a, type, v) < 0) {
    char hs[256], full[600];
    gp_h5_stack_text(hs, sizeof hs);
    gp_h5_name(loc, NULL, full, sizeof full);
    if (a >= 0) H5Aclose(a);
    return gp_error_set(h->err, GP_ERR_IO, "%s: cannot write attribute %s@%s: %s", h->path,
                        full, name, hs);
  }
  H5Aclose(a);
  return GP_OK;
}

static gp_rc attr_put_scalar(gp_h5 *h, hid_t loc, const char *name, hid_t type, const void *v) {
  hid_t sp = H5Screate(H5S_SCALAR);
  gp_rc rc = attr_put(h, loc, name, type, sp, v);
  H5Sclose(sp);
  return rc;
}

gp_rc gp_h5_attr_put_f64(gp_h5 *h, hid_t loc, const char *name, double v, int hashed) {
  if (hashed) digest_u64(h, name, f64_bits(v));
  return attr_put_scalar(h, loc, name, H5T_NATIVE_DOUBLE, &v);
}

gp_rc gp_h5_attr_put_i64(gp_h5 *h, hid_t loc, const char *name, int64_t v, int hashed) {
  if (hashed) digest_u64(h, name, (uint64_t)v);
  return attr_put_scalar(h, loc, name, H5T_NATIVE_INT64, &v);
}

gp_rc gp_h5_attr_put_u64(gp_h5 *h, hid_t loc, const char *name, uint64_t v, int hashed) {
  if (hashed) digest_u64(h, name, v);
  return attr_put_scalar(h, loc, name, H5T_NATIVE_UINT64, &v);
}

gp_rc gp_h5_attr_put_int(gp_h5 *h, hid_t loc, const char *name, int v) {
  return attr_put_scalar(h, loc, name, H5T_NATIVE_INT, &v);
}

static hid_t str_type(size_t len) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, len ? len : 1);
  H5Tset_strpad(t, H5T_STR_NULLTERM);
  return t;
}

gp_rc gp_h5_attr_put_str(gp_h5 *h, hid_t loc, const char *name, const char *v, int hashed) {
  if (!v) v = "";
  size_t len = strlen(v) + 1;
  if (hashed) {
    digest_bytes(&h->digest, name, strlen(name) + 1);
    digest_bytes(&h->digest, v, len);
  }
  hid_t t = str_type(len);
  gp_rc rc = attr_put_scalar(h, loc, name, t, v);
  H5Tclose(t);
  return rc;
}

gp_rc gp_h5_attr_put_ints(gp_h5 *h, hid_t loc, const char *name, const int *v, size_t n) {
  hsize_t d = n;
  hid_t sp = H5Screate_simple(1, &d, NULL);
  gp_rc rc = attr_put(h, loc, name, H5T_NATIVE_INT, sp, v);
  H5Sclose(sp);
  return rc;
}

gp_rc gp_h5_attr_put_f64s(gp_h5 *h, hid_t loc, const char *name, const double *v, size_t n) {
  hsize_t d = n;
  hid_t sp = H5Screate_simple(1, &d, NULL);
  gp_rc rc = attr_put(h, loc, name, H5T_NATIVE_DOUBLE, sp, v);
  H5Sclose(sp);
  return rc;
}

gp_rc gp_h5_attr_put_strs(gp_h5 *h, hid_t loc, const char *name, const char *const *v,
                          size_t n) {
  size_t w = 1;
  for (size_t k = 0; k < n; k++)
    if (strlen(v[k]) + 1 > w) w = strlen(v[k]) + 1;
  char *buf = gp_calloc(n ? n : 1, w, "string attribute");
  for (size_t k = 0; k < n; k++) memcpy(buf + k * w, v[k], strlen(v[k]));
  hsize_t d = n;
  hid_t sp = H5Screate_simple(1, &d, NULL), t = str_type(w);
  gp_rc rc = attr_put(h, loc, name, t, sp, buf);
  H5Tclose(t);
  H5Sclose(sp);
  gp_free(buf);
  return rc;
}

int gp_h5_attr_exists(hid_t loc, const char *name) {
  htri_t e = H5Aexists(loc, name);
  if (e < 0) H5Eclear2(H5E_DEFAULT);
  return e > 0;
}

/* Open a scalar attribute of the given class; names what is wrong. */
static hid_t attr_open(gp_h5 *h, hid_t loc, const char *name, H5T_class_t cls, hid_t *type) {
  char full[600], hs[256];
  gp_h5_name(loc, NULL, full, sizeof full);
  if (!gp_h5_attr_exists(loc, name)) {
    gp_error_set(h->err, GP_ERR_CORRUPT, "%s: missing attribute %s@%s", h->path, full, name);
    return -1;
  }
  hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0) {
    int ck = gp_h5_stack_text(hs, sizeof hs);
    gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s attribute %s@%s: %s", h->path,
                 ck ? "checksum mismatch in" : "cannot open", full, name, hs);
    return -1;
  }
  hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
  hssize_t np = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
  if (sp >= 0) H5Sclose(sp);
  if (t < 0 || H5Tget_class(t) != cls || np != 1) {
    gp_error_set(h->err, GP_ERR_CORRUPT, "%s: attribute %s@%s has the wrong type or shape",
                 h->path, full, name);
    if (t >= 0) H5Tclose(t);
    H5Aclose(a);
    return -1;
  }
  *type = t;
  return a;
}

static gp_rc attr_read(gp_h5 *h, hid_t loc, const char *name, hid_t a, hid_t memtype,
                       void *v) {
  if (H5Aread(a, memtype, v) < 0) {
    char hs[256], full[600];
    gp_h5_stack_text(hs, sizeof hs);
    gp_h5_name(loc, NULL, full, sizeof full);
    return gp_error_set(h->err, GP_ERR_CORRUPT, "%s: cannot read attribute %s@%s: %s",
                        h->path, full, name, hs);
  }
  return GP_OK;
}

gp_rc gp_h5_attr_get_f64(gp_h5 *h, hid_t loc, const char *name, double *v, int hashed) {
  hid_t t, a = attr_open(h, loc, name, H5T_FLOAT, &t);
  if (a < 0) return h->err ? h->err->rc : GP_ERR_CORRUPT;
  gp_rc rc = attr_read(h, loc, name, a, H5T_NATIVE_DOUBLE, v);
  H5Tclose(t);
  H5Aclose(a);
  if (rc == GP_OK && hashed) digest_u64(h, name, f64_bits(*v));
  return rc;
}

gp_rc gp_h5_attr_get_i64(gp_h5 *h, hid_t loc, const char *name, int64_t *v, int hashed) {
  hid_t t, a = attr_open(h, loc, name, H5T_INTEGER, &t);
  if (a < 0) return h->err ? h->err->rc : GP_ERR_CORRUPT;
  gp_rc rc = attr_read(h, loc, name, a, H5T_NATIVE_INT64, v);
  H5Tclose(t);
  H5Aclose(a);
  if (rc == GP_OK && hashed) digest_u64(h, name, (uint64_t)*v);
  return rc;
}

gp_rc gp_h5_attr_get_u64(gp_h5 *h, hid_t loc, const char *name, uint64_t *v, int hashed) {
  hid_t t, a = attr_open(h, loc, name, H5T_INTEGER, &t);
  if (a < 0) return h->err ? h->err->rc : GP_ERR_CORRUPT;
  gp_rc rc = attr_read(h, loc, name, a, H5T_NATIVE_UINT64, v);
  H5Tclose(t);
  H5Aclose(a);
  if (rc == GP_OK && hashed) digest_u64(h, name, *v);
  return rc;
}

gp_rc gp_h5_attr_get_str(gp_h5 *h, hid_t loc, const char *name, char *buf, size_t n,
                         int hashed) {
  hid_t t, a = attr_open(h, loc, name, H5T_STRING, &t);
  gp_rc rc = GP_OK;
  char full[600];
  if (a < 0) return h->err ? h->err->rc : GP_ERR_CORRUPT;
  gp_h5_name(loc, NULL, full, sizeof full);
  size_t len = H5Tget_size(t);
  if (H5Tis_variable_str(t) > 0 || len == 0) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT,
                      "%s: attribute %s@%s is not a fixed-length string", h->path, full, name);
    goto end;
  }
  if (len + 1 > n) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT,
                      "%s: attribute %s@%s is %zu bytes long, at most %zu allowed", h->path,
                      full, name, len, n - 1);
    goto end;
  }
  hid_t mt = str_type(len);
  memset(buf, 0, n);
  rc = attr_read(h, loc, name, a, mt, buf);
  H5Tclose(mt);
  if (rc == GP_OK && hashed) {
    digest_bytes(&h->digest, name, strlen(name) + 1);
    digest_bytes(&h->digest, buf, strlen(buf) + 1);
  }
end:
  H5Tclose(t);
  H5Aclose(a);
  return rc;
}

/* ---- opening our own files ------------------------------------------- */

gp_rc gp_h5_open_checked(gp_h5 *h, const char *path, const char *kind, int rdwr, hid_t *gp_out) {
  struct stat st;
  char hs[256], got[64];
  hid_t fapl = -1, gp = -1;
  gp_rc rc = GP_OK;
  int64_t ver = 0, complete = 0;
  *gp_out = -1;
  if (stat(path, &st) != 0)
    return gp_error_set(h->err, GP_ERR_IO, "%s: cannot open: %s", h->path, strerror(errno));
  if (st.st_size == 0)
    return gp_error_set(h->err, GP_ERR_CORRUPT, "%s: empty file (0 bytes)", h->path);
  htri_t is = H5Fis_hdf5(path);
  if (is <= 0) {
    gp_h5_stack_text(hs, sizeof hs);
    return gp_error_set(h->err, GP_ERR_CORRUPT,
                        "%s: not an HDF5 file (no HDF5 signature in %lld bytes)", h->path,
                        (long long)st.st_size);
  }
  fapl = gp_h5_fapl();
  h->file = H5Fopen(path, rdwr ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl);
  if (h->file < 0) {
    /* before any other HDF5 call: each one clears the error stack */
    int ck = gp_h5_stack_text(hs, sizeof hs);
    H5Pclose(fapl);
    return gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s (%lld bytes): %s", h->path,
                        ck ? "checksum mismatch in the file's metadata"
                           : "truncated or damaged HDF5 file",
                        (long long)st.st_size, hs);
  }
  H5Pclose(fapl);
  htri_t ex = H5Lexists(h->file, "grainpress", H5P_DEFAULT);
  if (ex <= 0) {
    int ck = gp_h5_stack_text(hs, sizeof hs);
    if (ex < 0)
      rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: %s: %s", h->path,
                        ck ? "checksum mismatch in the root group" : "damaged root group", hs);
    else
      rc = gp_error_set(h->err, GP_ERR_CORRUPT,
                        "%s: not a grainpress file: no /grainpress group (an HDF5 file "
                        "written by another program?)",
                        h->path);
    goto end;
  }
  if ((gp = gp_h5_group_open(h, h->file, "grainpress")) < 0) {
    rc = h->err->rc;
    goto end;
  }
  if (!gp_h5_attr_exists(gp, "format_version")) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT,
                      "%s: not a grainpress file: /grainpress has no format_version", h->path);
    goto end;
  }
  if ((rc = gp_h5_attr_get_i64(h, gp, "format_version", &ver, 0))) goto end;
  if (ver != GP_CHECKPOINT_FORMAT) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT,
                      "%s: format version %lld, this build of grainpress reads version %d",
                      h->path, (long long)ver, GP_CHECKPOINT_FORMAT);
    goto end;
  }
  if ((rc = gp_h5_attr_get_str(h, gp, "kind", got, sizeof got, 0))) goto end;
  if (strcmp(got, kind) != 0) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT, "%s: a grainpress %s file, not a %s", h->path, got,
                      kind);
    goto end;
  }
  if (!gp_h5_attr_exists(gp, "complete") ||
      gp_h5_attr_get_i64(h, gp, "complete", &complete, 0) != GP_OK || complete != 1) {
    rc = gp_error_set(h->err, GP_ERR_CORRUPT,
                      "%s: incomplete: no end marker /grainpress@complete (the write was "
                      "interrupted)",
                      h->path);
    goto end;
  }
  *gp_out = gp;
  return GP_OK;
end:
  if (gp >= 0) H5Gclose(gp);
  H5Fclose(h->file);
  h->file = -1;
  return rc;
}

/* ---- provenance and H5MD root ----------------------------------------- */

gp_rc gp_h5_put_provenance(gp_h5 *h, hid_t loc, int threads, const char *job) {
  gp_rc rc;
  char when[64], host[256];
  time_t now = time(NULL);
  struct tm tmv;
  gmtime_r(&now, &tmv);
  strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tmv);
  if (gethostname(host, sizeof host) != 0) snprintf(host, sizeof host, "unknown");
  host[sizeof host - 1] = '\0';
  if ((rc = gp_h5_attr_put_str(h, loc, "version", GP_VERSION, 0)) != GP_OK) return rc;
  if ((rc = gp_h5_attr_put_str(h, loc, "git_revision", GP_GIT_REVISION, 0)) != GP_OK) return rc;
  if ((rc = gp_h5_attr_put_str(h, loc, "build_type", GP_BUILD_TYPE, 0)) != GP_OK) return rc;
  if ((rc = gp_h5_attr_put_i64(h, loc, "threads", threads, 0)) != GP_OK) return rc;
  if ((rc = gp_h5_attr_put_str(h, loc, "created", when, 0)) != GP_OK) return rc;
  if ((rc = gp_h5_attr_put_str(h, loc, "host", host, 0)) != GP_OK) return rc;
  if ((rc = gp_h5_attr_put_str(h, loc, "hdf5", H5_VERS_INFO, 0)) != GP_OK) return rc;
  return gp_h5_attr_put_str(h, loc, "job", job ? job : "", 0);
}

gp_rc gp_h5_put_h5md(gp_h5 *h) {
  gp_rc rc = GP_OK;
  hid_t g = -1, a = -1, c = -1;
  static const int version[2] = {1, 1};
  const char *user = getenv("USER");
  if ((g = gp_h5_group_create(h, h->file, "h5md")) < 0) return h->err->rc;
  if ((rc = gp_h5_attr_put_ints(h, g, "version", version, 2)) != GP_OK) goto end;
  if ((a = gp_h5_group_create(h, g, "author")) < 0) { rc = h->err->rc; goto end; }
  if ((rc = gp_h5_attr_put_str(h, a, "name", user && user[0] ? user : "grainpress user", 0)))
    goto end;
  if ((c = gp_h5_group_create(h, g, "creator")) < 0) { rc = h->err->rc; goto end; }
  if ((rc = gp_h5_attr_put_str(h, c, "name", "grainpress", 0)) != GP_OK) goto end;
  rc = gp_h5_attr_put_str(h, c, "version", GP_VERSION " (" GP_GIT_REVISION ")", 0);
end:
  if (c >= 0) H5Gclose(c);
  if (a >= 0) H5Gclose(a);
  H5Gclose(g);
  return rc;
}

/* ---- POSIX durability -------------------------------------------------- */

gp_rc gp_fsync_path(const char *path, int is_dir, gp_error *err) {
  int fd = open(path, is_dir ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0)
    return gp_error_set(err, GP_ERR_IO, "cannot open %s to fsync it: %s", path, strerror(errno));
  if (fsync(fd) != 0) {
    int e = errno;
    close(fd);
    /* Some file systems refuse fsync on directories; the data is safe anyway. */
    if (is_dir && (e == EINVAL || e == EBADF)) return GP_OK;
    return gp_error_set(err, GP_ERR_IO, "fsync %s failed: %s", path, strerror(e));
  }
  close(fd);
  return GP_OK;
}

gp_rc gp_fsync_parent(const char *path, gp_error *err) {
  char *dir = gp_strdup(path, "directory name");
  char *slash = strrchr(dir, '/');
  gp_rc rc;
  if (!slash) rc = gp_fsync_path(".", 1, err);
  else {
    if (slash == dir) slash[1] = '\0';
    else *slash = '\0';
    rc = gp_fsync_path(dir, 1, err);
  }
  gp_free(dir);
  return rc;
}

gp_rc gp_file_replace(const char *tmp, const char *path, const char *prev, gp_error *err) {
  struct stat st;
  if (prev && stat(path, &st) == 0) {
    /* Keep the file path holds now as prev: a hard link keeps path itself
     * in place, so at every instant path or prev is a complete file. */
    gp_rc rc;
    if (unlink(prev) != 0 && errno != ENOENT)
      return gp_error_set(err, GP_ERR_IO, "cannot remove old %s: %s", prev, strerror(errno));
    if ((rc = gp_h5_fault(err, "removed prev"))) return rc;
    if (link(path, prev) != 0 && rename(path, prev) != 0)
      return gp_error_set(err, GP_ERR_IO, "cannot keep %s as %s: %s", path, prev,
                          strerror(errno));
    if ((rc = gp_h5_fault(err, "linked prev"))) return rc;
  }
  if (rename(tmp, path) != 0)
    return gp_error_set(err, GP_ERR_IO, "cannot rename %s to %s: %s", tmp, path,
                        strerror(errno));
  if (gp_h5_fault_hook) {
    char point[1100];
    snprintf(point, sizeof point, "renamed %s", path);
    gp_rc rc = gp_h5_fault(err, point);
    if (rc) return rc;
  }
  return gp_fsync_parent(path, err);
}

char *gp_path_cat(const char *path, const char *suffix) {
  size_t a = strlen(path), b = strlen(suffix);
  char *s = gp_malloc(a + b + 1, "path");
  memcpy(s, path, a);
  memcpy(s + a, suffix, b + 1);
  return s;
}

char *gp_xdmf_path(const char *h5path) {
  size_t a = strlen(h5path);
  if (a > 3 && strcmp(h5path + a - 3, ".h5") == 0) {
    char *s = gp_malloc(a + 2, "xdmf path");
    memcpy(s, h5path, a - 3);
    memcpy(s + a - 3, ".xmf", 5);
    return s;
  }
  return gp_path_cat(h5path, ".xmf");
}
