/* io/checkpoint.c: save and load the whole primary state of a gp_run to one
 * HDF5 file in the H5MD layout (docs/formats.md), and verify such a file.
 *
 * What is saved is exactly what the next step reads (model/state.h "Primary
 * state"), in the current array order, so that a loaded run continues
 * bitwise as the run that never stopped: grain arrays including the forces
 * and torques of the last evaluation (the next half kick uses them), wall
 * and pair contact history (pairs keyed by grain ids), the neighbour list's
 * reference positions and build counters (the loader rebuilds the same pair
 * list in the same order and the same rebuild schedule follows), the
 * piston-force running sum and the observer's samples and profiles.
 * Cells and the pair list itself are derived and rebuilt on load.
 *
 * Not here: snapshots for pictures (io/snapshot.c), the XDMF text
 * (io/xdmf.c), HDF5 plumbing (io/h5.c). */
#define _POSIX_C_SOURCE 200809L

#include "grainpress/checkpoint.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "grainpress/alloc.h"
#include "io/h5.h"
#include "model/neighbors.h"
#include "model/sim_impl.h"
#include "model/state.h"
#include "run_impl.h"

_Static_assert(sizeof(gp_hist) == 6 * sizeof(double), "gp_hist must be 6 packed doubles");

/* Scalars of gp_sim that are primary state (besides params and arrays).
 * A scalar added after the format's first version is optional: a
 * checkpoint without it loads it as 0, its value before it existed. */
typedef enum { S_F64, S_I64, S_SIZE, S_INT } scalar_type;
typedef struct sim_scalar {
  const char *name;
  scalar_type type;
  size_t off;
  int optional;
} sim_scalar;

static const sim_scalar SIM_SCALARS[] = {
    {"step", S_I64, offsetof(struct gp_sim, step), 0},
    {"dt", S_F64, offsetof(struct gp_sim, dt), 0},
    {"piston_force", S_F64, offsetof(struct gp_sim, piston_fx), 0},
    {"max_overlap", S_F64, offsetof(struct gp_sim, max_overlap), 0},
    {"n_contacts", S_SIZE, offsetof(struct gp_sim, ncontacts), 0},
    {"piston_force_sum", S_F64, offsetof(struct gp_sim, pf_sum), 0},
    {"piston_force_count", S_I64, offsetof(struct gp_sim, pf_count), 0},
    {"record_contacts", S_INT, offsetof(struct gp_sim, record), 0},
    {"nlist_piston_ref", S_F64, offsetof(struct gp_sim, nl.piston_ref), 0},
    {"nlist_build_step", S_I64, offsetof(struct gp_sim, nl.build_step), 0},
    {"nlist_builds", S_I64, offsetof(struct gp_sim, nl.nbuilds), 0},
    {"overlap_peak", S_F64, offsetof(struct gp_sim, ov_peak), 1},
    {"outside_peak", S_I64, offsetof(struct gp_sim, out_peak), 1},
};
#define N_SIM_SCALARS (sizeof SIM_SCALARS / sizeof SIM_SCALARS[0])

/* The per-grain vectors in /particles/grains, as H5MD time-dependent
 * elements of one frame. */
typedef struct grain_vec {
  const char *name;
  size_t off; /* offset of the double (*)[3] pointer in gp_sim */
} grain_vec;

static const grain_vec GRAIN_VECS[] = {
    {"position", offsetof(struct gp_sim, x)},
    {"velocity", offsetof(struct gp_sim, v)},
    {"angular_velocity", offsetof(struct gp_sim, w)},
    {"force", offsetof(struct gp_sim, f)},
    {"torque", offsetof(struct gp_sim, tq)},
};
#define N_GRAIN_VECS (sizeof GRAIN_VECS / sizeof GRAIN_VECS[0])

static double (*vec_of(const gp_sim *s, const grain_vec *g))[3] {
  return *(double (*const *)[3])((const char *)s + g->off);
}

static hid_t sample_type(void) {
  hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(gp_sample));
#define GP_DBL(field) H5Tinsert(t, #field, offsetof(gp_sample, field), H5T_NATIVE_DOUBLE)
#define GP_FDBL(field) \
  H5Tinsert(t, "front_" #field, offsetof(gp_sample, front.field), H5T_NATIVE_DOUBLE)
  H5Tinsert(t, "step", offsetof(gp_sample, step), H5T_NATIVE_INT64);
  GP_DBL(t);
  GP_DBL(s);
  GP_DBL(sigma_p);
  GP_DBL(sigma_p_now);
  GP_DBL(max_overlap);
  GP_DBL(ekin);
  GP_DBL(n_contacts);
  GP_DBL(top_contact_x);
  GP_DBL(overlap_peak);
  GP_DBL(n_outside);
  GP_DBL(mu_mob_plates);
  GP_DBL(mu_mob_piston);
  H5Tinsert(t, "front_ok", offsetof(gp_sample, front.ok), H5T_NATIVE_INT);
  H5Tinsert(t, "front_npoints", offsetof(gp_sample, front.npoints), H5T_NATIVE_INT);
  GP_FDBL(b);
  GP_FDBL(tan_theta);
  GP_FDBL(theta_deg);
  GP_FDBL(L);
  GP_FDBL(L_undisturbed);
  GP_FDBL(resid);
  GP_FDBL(L_direct);
  GP_FDBL(L_top);
#undef GP_DBL
#undef GP_FDBL
  return t;
}

/* ---- writing ----------------------------------------------------------- */

static gp_rc put_params(gp_h5 *h, hid_t loc, const gp_params *p) {
  size_t np;
  const gp_param_info *tab = gp_params_table(&np);
  gp_rc rc = GP_OK;
  for (size_t k = 0; k < np && rc == GP_OK; k++) {
    const char *base = (const char *)p + tab[k].offset;
    switch (tab[k].type) {
    case GP_PT_DOUBLE: rc = gp_h5_attr_put_f64(h, loc, tab[k].name, *(const double *)base, 1); break;
    case GP_PT_U64: rc = gp_h5_attr_put_u64(h, loc, tab[k].name, *(const uint64_t *)base, 1); break;
    case GP_PT_STRING: rc = gp_h5_attr_put_str(h, loc, tab[k].name, base, 1); break;
    }
  }
  return rc;
}

static gp_rc put_state_attrs(gp_h5 *h, hid_t st, const gp_run *r) {
  const gp_sim *s = r->sim;
  gp_rc rc;
  if ((rc = gp_h5_attr_put_u64(h, st, "n", s->n, 1))) return rc;
  if ((rc = gp_h5_attr_put_u64(h, st, "nlist_pairs", s->nl.npairs, 1))) return rc;
  if ((rc = gp_h5_attr_put_i64(h, st, "done", r->done, 1))) return rc;
  for (size_t k = 0; k < N_SIM_SCALARS; k++) {
    const sim_scalar *q = &SIM_SCALARS[k];
    const char *base = (const char *)s + q->off;
    switch (q->type) {
    case S_F64: rc = gp_h5_attr_put_f64(h, st, q->name, *(const double *)base, 1); break;
    case S_I64: rc = gp_h5_attr_put_i64(h, st, q->name, *(const int64_t *)base, 1); break;
    case S_SIZE: rc = gp_h5_attr_put_i64(h, st, q->name, (int64_t) * (const size_t *)base, 1); break;
    case S_INT: rc = gp_h5_attr_put_i64(h, st, q->name, *(const int *)base, 1); break;
    }
    if (rc) return rc;
  }
  /* Derived, written for readers and checked on load. */
  if ((rc = gp_h5_attr_put_i64(h, st, "settle_steps", s->settle_steps, 1))) return rc;
  if ((rc = gp_h5_attr_put_f64(h, st, "time", gp_sim_time(s), 1))) return rc;
  if ((rc = gp_h5_attr_put_f64(h, st, "piston_x", gp_sim_piston_x(s), 1))) return rc;
  return gp_h5_attr_put_f64(h, st, "gravity", gp_sim_gravity(s), 1);
}

static gp_rc put_particles(gp_h5 *h, const gp_sim *s) {
  gp_rc rc = GP_OK;
  hid_t pg = -1, gg = -1, box = -1, el = -1;
  hsize_t one = 1, n1 = s->n, v3[3] = {1, s->n, 3}, three = 3;
  int64_t step = s->step;
  double t = gp_sim_time(s);
  static const char *const boundary[3] = {"none", "periodic", "none"};
  if ((pg = gp_h5_group_create(h, h->file, "particles")) < 0) goto fail;
  if ((gg = gp_h5_group_create(h, pg, "grains")) < 0) goto fail;
  if ((box = gp_h5_group_create(h, gg, "box")) < 0) goto fail;
  if ((rc = gp_h5_attr_put_int(h, box, "dimension", 3))) goto end;
  if ((rc = gp_h5_attr_put_strs(h, box, "boundary", boundary, 3))) goto end;
  if ((rc = gp_h5_write(h, box, "edges", H5T_NATIVE_DOUBLE, 1, &three, s->box))) goto end;
  for (size_t k = 0; k < N_GRAIN_VECS; k++) {
    if ((el = gp_h5_group_create(h, gg, GRAIN_VECS[k].name)) < 0) goto fail;
    if ((rc = gp_h5_write(h, el, "step", H5T_NATIVE_INT64, 1, &one, &step))) goto end;
    if ((rc = gp_h5_write(h, el, "time", H5T_NATIVE_DOUBLE, 1, &one, &t))) goto end;
    if ((rc = gp_h5_write(h, el, "value", H5T_NATIVE_DOUBLE, 3, v3, vec_of(s, &GRAIN_VECS[k]))))
      goto end;
    H5Gclose(el);
    el = -1;
  }
  if ((rc = gp_h5_write(h, gg, "id", H5T_NATIVE_UINT32, 1, &n1, s->id))) goto end;
  if ((rc = gp_h5_write(h, gg, "radius", H5T_NATIVE_DOUBLE, 1, &n1, s->r))) goto end;
  if ((rc = gp_h5_write(h, gg, "mass", H5T_NATIVE_DOUBLE, 1, &n1, s->m))) goto end;
  goto end;
fail:
  rc = h->err ? h->err->rc : GP_ERR_IO;
end:
  if (el >= 0) H5Gclose(el);
  if (box >= 0) H5Gclose(box);
  if (gg >= 0) H5Gclose(gg);
  if (pg >= 0) H5Gclose(pg);
  return rc;
}

static int hist_nonzero(const gp_hist *q) {
  for (int k = 0; k < 3; k++)
    if (q->t[k] != 0.0 || q->r[k] != 0.0) return 1;
  return 0;
}

static gp_rc put_history(gp_h5 *h, hid_t loc, const gp_sim *s) {
  gp_rc rc;
  size_t m = 0;
  const gp_nlist *nl = &s->nl;
  for (size_t k = 0; k < nl->npairs; k++)
    if (nl->touching[k] || hist_nonzero(&nl->hist[k])) m++;
  uint32_t (*ids)[2] = gp_malloc((m ? m : 1) * sizeof *ids, "checkpoint pair ids");
  double (*ht)[3] = gp_malloc((m ? m : 1) * sizeof *ht, "checkpoint pair springs");
  double (*hr)[3] = gp_malloc((m ? m : 1) * sizeof *hr, "checkpoint pair springs");
  unsigned char *tc = gp_malloc(m ? m : 1, "checkpoint pair flags");
  size_t q = 0;
  for (size_t k = 0; k < nl->npairs; k++) {
    if (!(nl->touching[k] || hist_nonzero(&nl->hist[k]))) continue;
    ids[q][0] = s->id[nl->pair[k][0]];
    ids[q][1] = s->id[nl->pair[k][1]];
    memcpy(ht[q], nl->hist[k].t, sizeof ht[q]);
    memcpy(hr[q], nl->hist[k].r, sizeof hr[q]);
    tc[q] = nl->touching[k];
    q++;
  }
  hsize_t d2[2] = {m, 2}, d3[2] = {m, 3}, d1 = m, w3[3] = {s->n, GP_NWALLS, 6},
          w2[2] = {s->n, GP_NWALLS};
  if ((rc = gp_h5_write(h, loc, "pair_ids", H5T_NATIVE_UINT32, 2, d2, ids))) goto end;
  if ((rc = gp_h5_write(h, loc, "pair_spring_t", H5T_NATIVE_DOUBLE, 2, d3, ht))) goto end;
  if ((rc = gp_h5_write(h, loc, "pair_spring_r", H5T_NATIVE_DOUBLE, 2, d3, hr))) goto end;
  if ((rc = gp_h5_write(h, loc, "pair_touching", H5T_NATIVE_UCHAR, 1, &d1, tc))) goto end;
  if ((rc = gp_h5_write(h, loc, "wall_history", H5T_NATIVE_DOUBLE, 3, w3, s->wall))) goto end;
  rc = gp_h5_write(h, loc, "wall_touching", H5T_NATIVE_UCHAR, 2, w2, s->wall_touch);
end:
  gp_free(ids);
  gp_free(ht);
  gp_free(hr);
  gp_free(tc);
  return rc;
}

static gp_rc put_observer(gp_h5 *h, hid_t loc, const gp_observer *o) {
  gp_rc rc;
  size_t ns = o ? gp_observer_count(o) : 0, total = 0;
  for (size_t k = 0; k < ns; k++) total += gp_observer_profile(o, k)->nbins;
  gp_sample *smp = gp_calloc(ns ? ns : 1, sizeof *smp, "checkpoint samples");
  uint64_t *nb = gp_calloc(ns ? ns : 1, sizeof *nb, "checkpoint profile sizes");
  double *dx = gp_calloc(ns ? ns : 1, sizeof *dx, "checkpoint profile dx");
  double *val = gp_malloc((total ? total : 1) * GP_NFIELDS * sizeof *val, "checkpoint profiles");
  size_t at = 0;
  for (size_t k = 0; k < ns; k++) {
    const gp_profile *pr = gp_observer_profile(o, k);
    smp[k] = *gp_observer_get(o, k);
    nb[k] = pr->nbins;
    dx[k] = pr->dx;
    if (pr->nbins) memcpy(val + at * GP_NFIELDS, pr->v, pr->nbins * GP_NFIELDS * sizeof *val);
    at += pr->nbins;
  }
  hsize_t d1 = ns, dv[2] = {total, GP_NFIELDS};
  hid_t st = sample_type();
  rc = gp_h5_write(h, loc, "samples", st, 1, &d1, smp);
  H5Tclose(st);
  if (rc) goto end;
  if ((rc = gp_h5_write(h, loc, "profile_nbins", H5T_NATIVE_UINT64, 1, &d1, nb))) goto end;
  if ((rc = gp_h5_write(h, loc, "profile_dx", H5T_NATIVE_DOUBLE, 1, &d1, dx))) goto end;
  if ((rc = gp_h5_write(h, loc, "profile_values", H5T_NATIVE_DOUBLE, 2, dv, val))) goto end;
  {
    const char *names[GP_NFIELDS];
    for (int f = 0; f < GP_NFIELDS; f++) names[f] = gp_field_name((gp_field)f);
    rc = gp_h5_attr_put_strs(h, loc, "profile_fields", names, GP_NFIELDS);
  }
end:
  gp_free(smp);
  gp_free(nb);
  gp_free(dx);
  gp_free(val);
  return rc;
}

/* Write the whole file at fname (the temporary name); label for messages. */
static gp_rc write_file(const gp_run *r, const char *fname, const char *label,
                        const gp_provenance *prov, gp_error *err) {
  gp_rc rc = GP_OK;
  const gp_sim *s = r->sim;
  gp_h5 h = {-1, label, GP_H5_FNV_OFFSET, err};
  hid_t fapl = gp_h5_fapl(), gp = -1, g = -1;
  char hs[256];
  h.file = H5Fcreate(fname, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (h.file < 0) {
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot create %s: %s (%s)", label, fname, hs,
                      strerror(errno));
    goto end;
  }
  if (gp_h5_fault_hook) {
    char point[640];
    snprintf(point, sizeof point, "create %s", fname);
    if ((rc = gp_h5_fault(err, point))) goto end;
  }
  if ((rc = gp_h5_put_h5md(&h))) goto end;
  if ((rc = put_particles(&h, s))) goto end;
  if ((gp = gp_h5_group_create(&h, h.file, "grainpress")) < 0) goto fail;
  if ((rc = gp_h5_attr_put_i64(&h, gp, "format_version", GP_CHECKPOINT_FORMAT, 0))) goto end;
  if ((rc = gp_h5_attr_put_str(&h, gp, "kind", "checkpoint", 0))) goto end;

  if ((g = gp_h5_group_create(&h, gp, "provenance")) < 0) goto fail;
  if ((rc = gp_h5_put_provenance(&h, g, gp_sim_threads(s), prov ? prov->job : NULL))) goto end;
  H5Gclose(g);
  if ((g = gp_h5_group_create(&h, gp, "params")) < 0) goto fail;
  if ((rc = put_params(&h, g, &s->p))) goto end;
  {
    char hex[17];
    gp_params_hash(&s->p, hex);
    if ((rc = gp_h5_attr_put_str(&h, g, "job_hash", hex, 0))) goto end;
  }
  H5Gclose(g);
  if ((g = gp_h5_group_create(&h, gp, "state")) < 0) goto fail;
  if ((rc = put_state_attrs(&h, g, r))) goto end;
  {
    hsize_t n1 = s->n, n3[2] = {s->n, 3};
    if ((rc = gp_h5_write(&h, g, "inverse_mass", H5T_NATIVE_DOUBLE, 1, &n1, s->inv_m))) goto end;
    if ((rc = gp_h5_write(&h, g, "inverse_inertia", H5T_NATIVE_DOUBLE, 1, &n1, s->inv_I)))
      goto end;
    if ((rc = gp_h5_write(&h, g, "nlist_xref", H5T_NATIVE_DOUBLE, 2, n3, s->nl.xref))) goto end;
  }
  H5Gclose(g);
  if ((g = gp_h5_group_create(&h, gp, "history")) < 0) goto fail;
  if ((rc = put_history(&h, g, s))) goto end;
  H5Gclose(g);
  if ((g = gp_h5_group_create(&h, gp, "observer")) < 0) goto fail;
  if ((rc = put_observer(&h, g, r->obs))) goto end;
  H5Gclose(g);
  g = -1;
  /* The end marker and the digest last: a file without them is incomplete. */
  if ((rc = gp_h5_attr_put_u64(&h, gp, "attribute_digest", h.digest, 0))) goto end;
  if ((rc = gp_h5_attr_put_i64(&h, gp, "complete", 1, 0))) goto end;
  H5Gclose(gp);
  gp = -1;
  if (H5Fflush(h.file, H5F_SCOPE_GLOBAL) < 0) {
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot flush %s: %s", label, fname, hs);
    goto end;
  }
  goto end;
fail:
  rc = err ? err->rc : GP_ERR_IO;
end:
  if (g >= 0) H5Gclose(g);
  if (gp >= 0) H5Gclose(gp);
  /* A failed write (a full disk): the file is discarded anyway, so give its
   * space back before closing.  H5Fclose flushes the metadata cache; when
   * that fails too, HDF5 1.10 keeps the file half-closed and crashes on it
   * later (H5F__close at a second close, H5F__close_cb at exit). */
  if (rc != GP_OK && h.file >= 0 && truncate(fname, 0) != 0) { /* nothing more to do */ }
  if (h.file >= 0 && H5Fclose(h.file) < 0 && rc == GP_OK) {
    gp_h5_stack_text(hs, sizeof hs);
    rc = gp_error_set(err, GP_ERR_IO, "%s: cannot close %s: %s", label, fname, hs);
  }
  H5Pclose(fapl);
  return rc;
}

static const char *base_name(const char *path) {
  const char *b = strrchr(path, '/');
  return b ? b + 1 : path;
}

gp_rc gp_checkpoint_remove(const char *path, gp_error *err) {
  char *files[4] = {gp_path_cat(path, ".prev"), gp_path_cat(path, ".tmp"), gp_xdmf_path(path),
                    gp_path_cat(path, "")};
  gp_rc rc = GP_OK;
  for (int k = 0; k < 4; k++) {
    if (rc == GP_OK && unlink(files[k]) != 0 && errno != ENOENT)
      rc = gp_error_set(err, GP_ERR_IO, "removing %s: %s", files[k], strerror(errno));
    gp_free(files[k]);
  }
  return rc;
}

gp_rc gp_checkpoint_save(const gp_run *r, const char *path, const gp_provenance *prov,
                         gp_error *err) {
  gp_rc rc;
  char label[600];
  char *tmp = gp_path_cat(path, ".tmp"), *prev = gp_path_cat(path, ".prev");
  char *xmf = gp_xdmf_path(path);
  gp_h5_quiet();
  snprintf(label, sizeof label, "checkpoint %s", path);
  if (!r || !r->sim) {
    rc = gp_error_set(err, GP_ERR_INVALID, "%s: no run to save", label);
    goto end;
  }
  if ((rc = write_file(r, tmp, label, prov, err))) goto end;
  if ((rc = gp_fsync_path(tmp, 0, err))) goto end;
  if (gp_h5_fault_hook) {
    char point[640];
    snprintf(point, sizeof point, "fsynced %s", tmp);
    if ((rc = gp_h5_fault(err, point))) goto end;
  }
  /* The .prev rule (docs/formats.md): the last checkpoint that verified is
   * never deleted or overwritten until a newer one has verified.  So the
   * new file must verify before anything is rotated, and PATH becomes
   * PATH.prev only when PATH itself verifies now: a PATH damaged on disk
   * since it was written is replaced, and the PATH.prev that verified stays. */
  {
    gp_error ve = {GP_OK, ""};
    if (gp_checkpoint_verify(tmp, &ve) != GP_OK) {
      rc = gp_error_set(err, GP_ERR_IO, "the new file does not verify, nothing replaced: %s",
                        ve.msg);
      goto end;
    }
  }
  {
    double t = gp_sim_time(r->sim);
    gp_xdmf_desc d = {base_name(path), r->sim->n, 1, &t};
    if ((rc = gp_xdmf_write(xmf, &d, err))) goto end;
  }
  {
    struct stat sb;
    gp_error ve = {GP_OK, ""};
    int keep_prev = stat(path, &sb) == 0 && gp_checkpoint_verify(path, &ve) != GP_OK;
    rc = gp_file_replace(tmp, path, keep_prev ? NULL : prev, err);
  }
end:
  if (rc != GP_OK) {
    unlink(tmp);
    gp_error_prefix(err, "saving %s: ", path);
  }
  gp_free(tmp);
  gp_free(prev);
  gp_free(xmf);
  return rc;
}

/* ---- reading ----------------------------------------------------------- */

static gp_rc get_params(gp_h5 *h, hid_t loc, gp_params *p) {
  size_t np;
  const gp_param_info *tab = gp_params_table(&np);
  gp_rc rc = GP_OK;
  gp_params_defaults(p);
  for (size_t k = 0; k < np && rc == GP_OK; k++) {
    char *base = (char *)p + tab[k].offset;
    /* a checkpoint written before a parameter that is part of the job only
     * when set (integrator, mu_t_wall, ...) existed ran it unset */
    if (tab[k].in_hash == GP_HASH_IF_SET && !gp_h5_attr_exists(loc, tab[k].name)) continue;
    switch (tab[k].type) {
    case GP_PT_DOUBLE: rc = gp_h5_attr_get_f64(h, loc, tab[k].name, (double *)base, 1); break;
    case GP_PT_U64: rc = gp_h5_attr_get_u64(h, loc, tab[k].name, (uint64_t *)base, 1); break;
    case GP_PT_STRING: rc = gp_h5_attr_get_str(h, loc, tab[k].name, base, tab[k].size, 1); break;
    }
  }
  return rc;
}

typedef struct state_attrs {
  uint64_t n, npairs;
  int64_t done, settle_steps;
  double time, piston_x, gravity;
  union {
    double f;
    int64_t i;
  } v[N_SIM_SCALARS];
} state_attrs;

static gp_rc get_state_attrs(gp_h5 *h, hid_t st, state_attrs *a) {
  gp_rc rc;
  if ((rc = gp_h5_attr_get_u64(h, st, "n", &a->n, 1))) return rc;
  if ((rc = gp_h5_attr_get_u64(h, st, "nlist_pairs", &a->npairs, 1))) return rc;
  if ((rc = gp_h5_attr_get_i64(h, st, "done", &a->done, 1))) return rc;
  for (size_t k = 0; k < N_SIM_SCALARS; k++) {
    if (SIM_SCALARS[k].optional && !gp_h5_attr_exists(st, SIM_SCALARS[k].name)) {
      if (SIM_SCALARS[k].type == S_F64) a->v[k].f = 0;
      else a->v[k].i = 0;
      continue;
    }
    if (SIM_SCALARS[k].type == S_F64) rc = gp_h5_attr_get_f64(h, st, SIM_SCALARS[k].name, &a->v[k].f, 1);
    else rc = gp_h5_attr_get_i64(h, st, SIM_SCALARS[k].name, &a->v[k].i, 1);
    if (rc) return rc;
  }
  if ((rc = gp_h5_attr_get_i64(h, st, "settle_steps", &a->settle_steps, 1))) return rc;
  if ((rc = gp_h5_attr_get_f64(h, st, "time", &a->time, 1))) return rc;
  if ((rc = gp_h5_attr_get_f64(h, st, "piston_x", &a->piston_x, 1))) return rc;
  return gp_h5_attr_get_f64(h, st, "gravity", &a->gravity, 1);
}

static void set_scalars(gp_sim *s, const state_attrs *a) {
  for (size_t k = 0; k < N_SIM_SCALARS; k++) {
    char *base = (char *)s + SIM_SCALARS[k].off;
    switch (SIM_SCALARS[k].type) {
    case S_F64: *(double *)base = a->v[k].f; break;
    case S_I64: *(int64_t *)base = a->v[k].i; break;
    case S_SIZE: *(size_t *)base = (size_t)a->v[k].i; break;
    case S_INT: *(int *)base = (int)a->v[k].i; break;
    }
  }
}

static int cmp_u64(const void *a, const void *b) {
  uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
  return x < y ? -1 : x > y;
}

/* Put the saved pair history back into the rebuilt list (found by ids). */
static gp_rc restore_pairs(gp_h5 *h, hid_t hg, gp_sim *s) {
  gp_rc rc;
  hsize_t dims[2];
  gp_nlist *nl = &s->nl;
  uint64_t *keys = NULL;
  uint32_t (*ids)[2] = NULL;
  double (*ht)[3] = NULL, (*hr)[3] = NULL;
  unsigned char *tc = NULL;
  if ((rc = gp_h5_shape(h, hg, "pair_ids", 2, dims))) return rc;
  size_t m = (size_t)dims[0];
  hsize_t d2[2] = {m, 2}, d3[2] = {m, 3}, d1 = m;
  ids = gp_malloc((m ? m : 1) * sizeof *ids, "loaded pair ids");
  ht = gp_malloc((m ? m : 1) * sizeof *ht, "loaded pair springs");
  hr = gp_malloc((m ? m : 1) * sizeof *hr, "loaded pair springs");
  tc = gp_malloc(m ? m : 1, "loaded pair flags");
  if ((rc = gp_h5_read(h, hg, "pair_ids", H5T_NATIVE_UINT32, 2, d2, ids))) goto end;
  if ((rc = gp_h5_read(h, hg, "pair_spring_t", H5T_NATIVE_DOUBLE, 2, d3, ht))) goto end;
  if ((rc = gp_h5_read(h, hg, "pair_spring_r", H5T_NATIVE_DOUBLE, 2, d3, hr))) goto end;
  if ((rc = gp_h5_read(h, hg, "pair_touching", H5T_NATIVE_UCHAR, 1, &d1, tc))) goto end;
  /* An index of the rebuilt list: (id_a << 32 | id_b, list position)
   * pairs sorted by the key, searched for each saved contact. */
  size_t np = nl->npairs;
  keys = gp_malloc((np ? np : 1) * 2 * sizeof *keys, "pair key index");
  for (size_t k = 0; k < np; k++) {
    keys[2 * k] = (uint64_t)s->id[nl->pair[k][0]] << 32 | s->id[nl->pair[k][1]];
    keys[2 * k + 1] = k;
  }
  qsort(keys, np, 2 * sizeof *keys, cmp_u64);
  for (size_t q = 0; q < m; q++) {
    uint64_t key[2] = {(uint64_t)ids[q][0] << 32 | ids[q][1], 0};
    const uint64_t *hit = bsearch(key, keys, np, 2 * sizeof *keys, cmp_u64);
    if (!hit) {
      rc = gp_error_set(h->err, GP_ERR_CORRUPT,
                        "%s: contact of grains %u and %u is not in the rebuilt pair list",
                        h->path, ids[q][0], ids[q][1]);
      goto end;
    }
    size_t k = (size_t)hit[1];
    memcpy(nl->hist[k].t, ht[q], sizeof ht[q]);
    memcpy(nl->hist[k].r, hr[q], sizeof hr[q]);
    nl->touching[k] = tc[q];
  }
end:
  gp_free(keys);
  gp_free(ids);
  gp_free(ht);
  gp_free(hr);
  gp_free(tc);
  return rc;
}

static gp_rc restore_observer(gp_h5 *h, hid_t og, gp_observer *o) {
  gp_rc rc;
  hsize_t d1, dv[2];
  gp_sample *smp = NULL;
  uint64_t *nb = NULL;
  double *dx = NULL, *val = NULL;
  hid_t st = sample_type();
  if ((rc = gp_h5_shape(h, og, "samples", 1, &d1))) goto end;
  size_t ns = (size_t)d1, total = 0;
  smp = gp_calloc(ns ? ns : 1, sizeof *smp, "loaded samples");
  nb = gp_calloc(ns ? ns : 1, sizeof *nb, "loaded profile sizes");
  dx = gp_calloc(ns ? ns : 1, sizeof *dx, "loaded profile dx");
  /* HDF5 matches compound members by name and leaves the others as they
   * are: a file from before the mobilised friction existed loads it NaN */
  for (size_t k = 0; k < ns; k++) smp[k].mu_mob_plates = smp[k].mu_mob_piston = NAN;
  if ((rc = gp_h5_read(h, og, "samples", st, 1, &d1, smp))) goto end;
  if ((rc = gp_h5_read(h, og, "profile_nbins", H5T_NATIVE_UINT64, 1, &d1, nb))) goto end;
  if ((rc = gp_h5_read(h, og, "profile_dx", H5T_NATIVE_DOUBLE, 1, &d1, dx))) goto end;
  for (size_t k = 0; k < ns; k++) total += nb[k];
  dv[0] = total;
  dv[1] = GP_NFIELDS;
  val = gp_malloc((total ? total : 1) * GP_NFIELDS * sizeof *val, "loaded profiles");
  if ((rc = gp_h5_read(h, og, "profile_values", H5T_NATIVE_DOUBLE, 2, dv, val))) goto end;
  size_t at = 0;
  for (size_t k = 0; k < ns; k++) {
    gp_profile pr = {nb[k], dx[k], val + at * GP_NFIELDS};
    at += nb[k];
    if ((rc = gp_observer_restore(o, &smp[k], &pr, h->err))) {
      gp_error_prefix(h->err, "%s: sample %zu: ", h->path, k);
      goto end;
    }
  }
end:
  H5Tclose(st);
  gp_free(smp);
  gp_free(nb);
  gp_free(dx);
  gp_free(val);
  return rc;
}

static int same_double(double a, double b) {
  return a == b || (isnan(a) && isnan(b)) || fabs(a - b) <= 1e-12 * fmax(fabs(a), fabs(b));
}

/* Load one file (no fallback). */
/* The parameters as the sim resolved them are those of the file, and so
 * are dt and the settle steps derived from them. */
static gp_rc check_resolved(const char *label, const gp_params *p, const gp_sim *s,
                            const state_attrs *a, gp_error *err) {
  size_t np;
  const gp_param_info *tab = gp_params_table(&np);
  for (size_t k = 0; k < np; k++) {
    if (tab[k].type == GP_PT_STRING) continue;
    double x = gp_params_get(&s->p, &tab[k]), y = gp_params_get(p, &tab[k]);
    if (!(x == y) && !(isnan(x) && isnan(y))) /* NaN: a number not set */
      return gp_error_set(err, GP_ERR_CORRUPT,
                          "%s: parameter %s = %.17g became %.17g when resolved", label,
                          tab[k].name, y, x);
  }
  size_t kdt = 1; /* SIM_SCALARS[1] is dt */
  if (s->dt != a->v[kdt].f || s->settle_steps != a->settle_steps)
    return gp_error_set(err, GP_ERR_CORRUPT,
                        "%s: dt %.17g and settle steps %lld in the file, the parameters give "
                        "%.17g and %lld",
                        label, a->v[kdt].f, (long long)a->settle_steps, s->dt,
                        (long long)s->settle_steps);
  return GP_OK;
}

/* Rebuild the pair list from the saved reference positions: the same
 * list, in the same order, as the run that was saved held; then give its
 * pairs their saved history (group g: /grainpress/history). */
static gp_rc rebuild_pairs(gp_h5 *h, hid_t g, gp_sim *s, const state_attrs *a) {
  int64_t bstep = s->nl.build_step, nb = s->nl.nbuilds;
  double pref = s->nl.piston_ref;
  gp_nlist_build(s);
  s->nl.build_step = bstep;
  s->nl.nbuilds = nb;
  s->nl.piston_ref = pref;
  if (s->nl.npairs != a->npairs)
    return gp_error_set(h->err, GP_ERR_CORRUPT,
                        "%s: the pair list rebuilt with %zu pairs, the saved run had %llu",
                        h->path, s->nl.npairs, (unsigned long long)a->npairs);
  gp_rc rc = restore_pairs(h, g, s);
  if (rc) return rc;
  s->nl.valid = 1;
  return GP_OK;
}

static gp_rc load_one(const char *path, int threads, gp_run **out, gp_error *err) {
  gp_rc rc;
  char label[600];
  gp_h5 h = {-1, label, GP_H5_FNV_OFFSET, err};
  hid_t gp = -1, g = -1, pg = -1;
  gp_params p;
  state_attrs a;
  gp_sim *s = NULL;
  gp_observer *o = NULL;
  uint64_t digest = 0, want;
  *out = NULL;
  snprintf(label, sizeof label, "checkpoint %s", path);
  if ((rc = gp_h5_open_checked(&h, path, "checkpoint", 0, &gp))) return rc;

  if ((g = gp_h5_group_open(&h, gp, "params")) < 0) goto fail;
  if ((rc = get_params(&h, g, &p))) goto end;
  H5Gclose(g);
  if ((g = gp_h5_group_open(&h, gp, "state")) < 0) goto fail;
  if ((rc = get_state_attrs(&h, g, &a))) goto end;
  want = h.digest;
  if ((rc = gp_h5_attr_get_u64(&h, gp, "attribute_digest", &digest, 0))) goto end;
  if (digest != want) {
    rc = gp_error_set(err, GP_ERR_CORRUPT,
                      "%s: attribute digest mismatch: an attribute of /grainpress/params or "
                      "/grainpress/state was changed or damaged (stored %016llx, computed %016llx)",
                      label, (unsigned long long)digest, (unsigned long long)want);
    goto end;
  }

  if ((rc = gp_sim_create_empty(&p, &s, err))) {
    gp_error_prefix(err, "%s: parameters: ", label);
    goto end;
  }
  if ((rc = check_resolved(label, &p, s, &a, err))) goto end;
  gp_sim_alloc_grains(s, (size_t)a.n);
  set_scalars(s, &a);
  {
    hsize_t n1 = a.n, n3[2] = {a.n, 3}, v3[3] = {1, a.n, 3}, w3[3] = {a.n, GP_NWALLS, 6},
            w2[2] = {a.n, GP_NWALLS};
    if ((pg = gp_h5_group_open(&h, h.file, "particles/grains")) < 0) goto fail;
    for (size_t k = 0; k < N_GRAIN_VECS; k++) {
      char name[80];
      snprintf(name, sizeof name, "%s/value", GRAIN_VECS[k].name);
      if ((rc = gp_h5_read(&h, pg, name, H5T_NATIVE_DOUBLE, 3, v3, vec_of(s, &GRAIN_VECS[k]))))
        goto end;
    }
    if ((rc = gp_h5_read(&h, pg, "id", H5T_NATIVE_UINT32, 1, &n1, s->id))) goto end;
    if ((rc = gp_h5_read(&h, pg, "radius", H5T_NATIVE_DOUBLE, 1, &n1, s->r))) goto end;
    if ((rc = gp_h5_read(&h, pg, "mass", H5T_NATIVE_DOUBLE, 1, &n1, s->m))) goto end;
    if ((rc = gp_h5_read(&h, g, "inverse_mass", H5T_NATIVE_DOUBLE, 1, &n1, s->inv_m))) goto end;
    if ((rc = gp_h5_read(&h, g, "inverse_inertia", H5T_NATIVE_DOUBLE, 1, &n1, s->inv_I))) goto end;
    if (!s->nl.xref) s->nl.xref = gp_calloc(a.n ? a.n : 1, sizeof *s->nl.xref, "nlist xref");
    if ((rc = gp_h5_read(&h, g, "nlist_xref", H5T_NATIVE_DOUBLE, 2, n3, s->nl.xref))) goto end;
    H5Gclose(g);
    if ((g = gp_h5_group_open(&h, gp, "history")) < 0) goto fail;
    if ((rc = gp_h5_read(&h, g, "wall_history", H5T_NATIVE_DOUBLE, 3, w3, s->wall))) goto end;
    if ((rc = gp_h5_read(&h, g, "wall_touching", H5T_NATIVE_UCHAR, 2, w2, s->wall_touch)))
      goto end;
  }
  if (!same_double(gp_sim_piston_x(s), a.piston_x) || !same_double(gp_sim_gravity(s), a.gravity)) {
    rc = gp_error_set(err, GP_ERR_CORRUPT,
                      "%s: piston at %.17g and gravity %.17g in the file, the step counter gives "
                      "%.17g and %.17g",
                      label, a.piston_x, a.gravity, gp_sim_piston_x(s), gp_sim_gravity(s));
    goto end;
  }
  if ((rc = rebuild_pairs(&h, g, s, &a))) goto end;
  H5Gclose(g);
  o = gp_observer_create(&s->p);
  if ((g = gp_h5_group_open(&h, gp, "observer")) < 0) goto fail;
  if ((rc = restore_observer(&h, g, o))) goto end;
  gp_sim_set_threads(s, threads);
  *out = gp_run_wrap(s, o, (int)a.done);
  s = NULL;
  o = NULL;
  goto end;
fail:
  rc = err ? err->rc : GP_ERR_CORRUPT;
end:
  if (g >= 0) H5Gclose(g);
  if (pg >= 0) H5Gclose(pg);
  if (gp >= 0) H5Gclose(gp);
  if (h.file >= 0) H5Fclose(h.file);
  gp_observer_destroy(o);
  gp_sim_destroy(s);
  return rc;
}

static int file_exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

gp_rc gp_checkpoint_load(const char *path, int threads, gp_run **out, int *used_prev,
                         gp_error *err) {
  gp_error e1 = {GP_OK, ""}, e2 = {GP_OK, ""};
  char *prev = gp_path_cat(path, ".prev");
  gp_rc rc;
  gp_h5_quiet();
  if (used_prev) *used_prev = 0;
  *out = NULL;
  rc = load_one(path, threads, out, &e1);
  if (rc == GP_OK) goto end;
  if (!file_exists(prev)) {
    gp_error_set(err, rc, "%s; no previous checkpoint %s to fall back to", e1.msg, prev);
    goto end;
  }
  gp_rc rc2 = load_one(prev, threads, out, &e2);
  if (rc2 == GP_OK) {
    if (used_prev) *used_prev = 1;
    gp_error_set(err, rc, "%s; loaded the previous checkpoint %s instead", e1.msg, prev);
    rc = GP_OK;
  } else {
    gp_error_set(err, rc, "%s; and the previous one: %s", e1.msg, e2.msg);
  }
end:
  gp_free(prev);
  return rc;
}

gp_rc gp_checkpoint_verify(const char *path, gp_error *err) {
  gp_run *r = NULL;
  char label[600];
  gp_h5 h = {-1, label, GP_H5_FNV_OFFSET, err};
  hid_t gp = -1;
  gp_h5_quiet();
  gp_rc rc = load_one(path, 1, &r, err);
  gp_run_destroy(r);
  if (rc) return rc;
  /* Every dataset, also those the loader does not need (H5MD step/time). */
  snprintf(label, sizeof label, "checkpoint %s", path);
  if ((rc = gp_h5_open_checked(&h, path, "checkpoint", 0, &gp))) return rc;
  rc = gp_h5_read_all(&h, h.file);
  H5Gclose(gp);
  H5Fclose(h.file);
  return rc;
}
