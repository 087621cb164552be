/* model/sim.c: the simulation handle: creation, the velocity-Verlet step loop
 * with its health checks, and the accessors.
 *
 * One step (docs/physics.md "Integration"): half kick with the last forces, drift,
 * step counter + 1, neighbour list update, forces at the new positions with
 * the half-step velocities (so dashpots and spring rates see v(n + 1/2)),
 * half kick.  The piston is kinematic: x = u max(t, 0) (model/state.c).
 * sim owns the simulation's life (create, the threads' buffers, free) and
 * drives the other parts of model/: fill.c, neighbors.c, forces.c,
 * implicit.c. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "model/fill.h"
#include "model/forces.h"
#include "model/implicit.h"
#include "model/lattice.h"
#include "model/neighbors.h"
#include "model/pairs_avx512.h"
#include "model/sim_impl.h"
#include "model/state.h"

gp_rc gp_sim_create_empty(const gp_params *p, gp_sim **out, gp_error *err) {
  *out = NULL;
  gp_gsl_quiet();
  gp_params q = *p;
  gp_rc rc = gp_params_resolve(&q, err);
  if (rc) return rc;
  gp_sim *s = gp_calloc(1, sizeof *s, "sim");
  s->p = q;
  s->dt = q.dt;
  s->u = gp_params_piston_speed(&q);
  s->settle_steps = (int64_t)llround(q.t_settle / q.dt);
  if (s->settle_steps < 1) s->settle_steps = 1; /* the t = 0 sample follows a step */
  s->fill_a = gp_fill_spacing(&q);
  s->grow_steps = gp_fill_grow_steps(&q, s->fill_a);
  s->box[0] = q.X;
  s->box[1] = q.W;
  s->box[2] = q.D;
  s->threads = 1;
  s->implicit = gp_params_implicit(&q);
  s->health_warn = gp_params_health_warn(&q);
  s->spin_lock = gp_params_wall_spin_locked(&q);
  s->bad = -1;
  gp_nlist_init(&s->nl);
  *out = s;
  return GP_OK;
}

/* ---- the threads' buffers, one evaluation, freeing ---- */

/* The threads' lists and the array of their buffers. */
static void free_tbufs(gp_sim *s) {
  for (int t = 0; t < s->ntb; t++) {
    gp_free(s->tb[t].pist);
    gp_free(s->tb[t].rec);
    gp_free(s->tb[t].dp);
  }
  gp_free(s->tb);
}

void gp_sim_prepare_threads(gp_sim *s) {
  gp_pair_test8_init();
  if (s->implicit) gp_implicit_prepare(s);
  if (s->sf_n != s->n) {
    gp_free(s->sf);
    gp_free(s->stq);
    s->sf = gp_calloc(s->n ? s->n : 1, sizeof *s->sf, "grain force sums");
    s->stq = gp_calloc(s->n ? s->n : 1, sizeof *s->stq, "grain torque sums");
    s->sf_n = s->n;
  }
  /* pruned for this thread count's cut (the prune cuts the list first) */
  const gp_nlist *nl = &s->nl;
  if (nl->valid && (!gp_nlist_pruned(s) || nl->cut_version != nl->version ||
                    nl->cut_nr != s->threads || nl->act_gen != nl->cut_gen))
    gp_nlist_prune(s, s->threads);
  if (s->ntb == s->threads && s->tb) return;
  free_tbufs(s);
  s->ntb = s->threads;
  s->tb = gp_calloc_lines((size_t)s->ntb, sizeof *s->tb, "thread buffers");
}

void gp_forces_compute(gp_sim *s) {
  gp_sim_prepare_threads(s);
  gp_sums_zero(s); /* as the step loop's drift leaves them */
#pragma omp parallel num_threads(s->threads)
  gp_forces_in_region(s, s->step, 0, NULL);
}

void gp_sim_free_arrays(gp_sim *s) {
  gp_free(s->id);
  gp_free(s->x);
  gp_free(s->v);
  gp_free(s->w);
  gp_free(s->f);
  gp_free(s->tq);
  gp_free(s->r);
  gp_free(s->m);
  gp_free(s->inv_m);
  gp_free(s->inv_I);
  gp_free(s->wall);
  gp_free(s->wall_touch);
  gp_nlist_free(&s->nl);
  free_tbufs(s);
  gp_free(s->sf);
  gp_free(s->stq);
  gp_free(s->rec);
  gp_implicit_free(s);
}

gp_rc gp_sim_create(const gp_params *p, gp_sim **out, gp_error *err) {
  gp_sim *s = NULL;
  gp_rc rc = gp_sim_create_empty(p, &s, err);
  if (rc) goto fail;
  rc = gp_fill(s, err);
  if (rc) goto fail;
  gp_nlist_rebuild(s);
  gp_forces_compute(s);
  *out = s;
  return GP_OK;
fail:
  gp_sim_destroy(s);
  *out = NULL;
  return rc;
}

void gp_sim_destroy(gp_sim *s) {
  if (!s) return;
  gp_sim_free_arrays(s);
  gp_free(s);
}

void gp_sim_set_threads(gp_sim *s, int threads) { s->threads = threads < 1 ? 1 : threads; }
int gp_sim_threads(const gp_sim *s) { return s->threads; }
void gp_sim_record_contacts(gp_sim *s, int on) { s->record = on != 0; }

const gp_contact *gp_sim_contacts(const gp_sim *s, size_t *n) {
  *n = s->nrec;
  return s->rec;
}

const gp_params *gp_sim_params(const gp_sim *s) { return &s->p; }

void gp_sim_particles(const gp_sim *s, gp_particles *out) {
  out->n = s->n;
  out->id = s->id;
  out->x = (const double (*)[3])s->x;
  out->v = (const double (*)[3])s->v;
  out->w = (const double (*)[3])s->w;
  out->r = s->r;
  out->m = s->m;
}

int64_t gp_sim_step_count(const gp_sim *s) { return s->step; }
double gp_sim_dt(const gp_sim *s) { return s->dt; }
double gp_sim_time(const gp_sim *s) { return (double)s->step * s->dt - s->p.t_settle; }
int64_t gp_sim_settle_steps(const gp_sim *s) { return s->settle_steps; }
double gp_sim_gravity(const gp_sim *s) { return gp_sim_gravity_at(s, s->step); }
double gp_sim_piston_force(const gp_sim *s) { return s->piston_fx; }

void gp_sim_piston_force_sum(const gp_sim *s, double *sum, int64_t *count) {
  *sum = s->pf_sum;
  *count = s->pf_count;
}

void gp_sim_health_peaks(const gp_sim *s, double *overlap, int64_t *outside) {
  *overlap = s->ov_peak;
  *outside = s->out_peak;
}

void gp_sim_health_peaks_reset(gp_sim *s) {
  s->ov_peak = 0;
  s->out_peak = 0;
}

void gp_sim_piston_force_reset(gp_sim *s) {
  s->pf_sum = 0;
  s->pf_count = 0;
}

double gp_sim_max_overlap(const gp_sim *s) { return s->max_overlap; }
size_t gp_sim_n_contacts(const gp_sim *s) { return s->ncontacts; }
int64_t gp_sim_rebuilds(const gp_sim *s) { return s->nl.nbuilds; }
int64_t gp_sim_prunes(const gp_sim *s) { return s->nl.nprunes; }
void gp_sim_pair_counts(const gp_sim *s, size_t *listed, size_t *active) {
  *listed = *active = s->nl.npairs;
  if (s->nl.act_version != s->nl.version) return;
  *active = 0;
  for (int r = 0; r < s->nl.act_nr; r++) *active += s->nl.act_n[r];
}

static int cmp_size(const void *a, const void *b) {
  const size_t x = *(const size_t *)a, y = *(const size_t *)b;
  return (x > y) - (x < y);
}

void gp_sim_pair_spread(const gp_sim *s, size_t *median, size_t *p90, size_t *p99) {
  const size_t n = s->nl.npairs;
  *median = *p90 = *p99 = 0;
  if (n == 0) return;
  size_t *gap = gp_malloc(n * sizeof *gap, "pair spread");
  for (size_t k = 0; k < n; k++) {
    const uint32_t i = s->nl.pair[k][0], j = s->nl.pair[k][1];
    gap[k] = i > j ? (size_t)(i - j) : (size_t)(j - i);
  }
  qsort(gap, n, sizeof *gap, cmp_size);
  /* nearest-rank quantiles */
  *median = gap[(n - 1) / 2];
  *p90 = gap[(n - 1) * 9 / 10];
  *p99 = gap[(n - 1) * 99 / 100];
  gp_free(gap);
}

void gp_sim_solver_stats(const gp_sim *s, int64_t *solves, int64_t *iters,
                         int64_t *unconverged) {
  *solves = s->dm.solves;
  *iters = s->dm.iters_total;
  *unconverged = s->dm.unconverged;
}

void gp_sim_solver_stats_reset(gp_sim *s) {
  s->dm.solves = 0;
  s->dm.iters_total = 0;
  s->dm.unconverged = 0;
}

double gp_sim_kinetic_energy(const gp_sim *s) {
  double e = 0;
  for (size_t i = 0; i < s->n; i++) {
    double v2 = s->v[i][0] * s->v[i][0] + s->v[i][1] * s->v[i][1] + s->v[i][2] * s->v[i][2];
    double w2 = s->w[i][0] * s->w[i][0] + s->w[i][1] * s->w[i][1] + s->w[i][2] * s->w[i][2];
    e += 0.5 * s->m[i] * v2 + 0.5 * w2 / s->inv_I[i];
  }
  return e;
}

static const char *wall_name(int kind) {
  switch (kind) {
  case GP_CONTACT_BOTTOM: return "the bottom plate";
  case GP_CONTACT_TOP: return "the top plate";
  case GP_CONTACT_PISTON: return "the piston";
  case GP_CONTACT_FAR: return "the far wall";
  }
  return "?";
}

/* The health checks after a force evaluation: a non-finite grain, and
 * under health = abort an escaped grain or an overlap above overlap_max
 * (docs/physics.md "Health"). */
static gp_rc health(const gp_sim *s, gp_error *err) {
  double t = gp_sim_time(s);
  if (s->bad >= 0) {
    size_t i = (size_t)s->bad;
    const double *x = s->bad_x;
    const char *what = "has a non-finite position or force";
    if (isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2])) {
      if (x[2] <= 0) what = "left the cell through the bottom plate";
      else if (x[2] >= s->box[2]) what = "left the cell through the top plate";
      else if (x[0] <= gp_sim_piston_x(s)) what = "went behind the piston";
      else if (x[0] >= s->box[0]) what = "went through the far wall";
    }
    return gp_error_set(err, GP_ERR_UNSTABLE,
                        "grain %u at (%.6g, %.6g, %.6g) %s at t = %.6g (step %lld, dt = %g)",
                        s->id[i], x[0], x[1], x[2], what, t, (long long)s->step, s->dt);
  }
  if (!s->health_warn && s->max_overlap > s->p.overlap_max) {
    if (s->ov_kind == GP_CONTACT_PAIR)
      return gp_error_set(err, GP_ERR_UNSTABLE,
                          "grains %u and %u at (%.6g, %.6g, %.6g) overlap by %.4g of the "
                          "smaller diameter (overlap_max = %g) at t = %.6g (step %lld)",
                          s->id[s->ov_i], s->id[s->ov_j], s->ov_x[0], s->ov_x[1], s->ov_x[2],
                          s->max_overlap, s->p.overlap_max, t, (long long)s->step);
    return gp_error_set(err, GP_ERR_UNSTABLE,
                        "grain %u at (%.6g, %.6g, %.6g) overlaps %s by %.4g of its diameter "
                        "(overlap_max = %g) at t = %.6g (step %lld)",
                        s->id[s->ov_i], s->ov_x[0], s->ov_x[1], s->ov_x[2],
                        wall_name(s->ov_kind), s->max_overlap, s->p.overlap_max, t,
                        (long long)s->step);
  }
  return GP_OK;
}

/* The first half kick and the drift of grains lo..hi-1 of one step, and
 * their largest squared displacements from the list's xref (when both) and
 * from the prune's xp, into *m and *mp, a chunk at a time (gp_drift_chunk).
 * Compiled for the baseline, AVX2 and AVX-512, like the force loop. */
GP_CLONES static void drift(gp_sim *s, size_t lo, size_t hi, int both, double *m,
                            double *mp) {
  double md = 0, mq = 0;
  for (size_t c0 = lo; c0 < hi; c0 += GP_GRAIN_CHUNK)
    gp_drift_chunk(s, c0, hi - c0 < GP_GRAIN_CHUNK ? hi : c0 + GP_GRAIN_CHUNK, both, &md, &mq);
  *m = md;
  *mp = mq;
}

gp_rc gp_sim_step(gp_sim *s, int64_t nsteps, gp_error *err) {
  if (nsteps <= 0) return GP_OK;
  if (!s->nl.valid) gp_nlist_rebuild(s);
  gp_sim_prepare_threads(s);
  const double lim = 0.25 * s->p.skin * s->p.skin; /* (skin / 2)^2 */
  const double plim = gp_nlist_prune_lim(s);
  const size_t n = s->n;
  const int64_t step0 = s->step;
  /* each thread's largest squared displacements of the step from xref and
   * from the prune's xp, read by all */
  double (*tmax)[2] = gp_calloc((size_t)s->threads, sizeof *tmax, "step displacements");
  /* Three barriers a step (three more when the list is rebuilt or pruned):
   * after the drift, after the pair forces, after the per-grain pass (inside
   * the force evaluation, which also does the closing half kick).  The drift
   * of the next step needs only the grains' own forces, computed by the same
   * thread (the same share, gp_share), so it follows without a barrier; the
   * rebuild decision and the health verdict are computed alike by every
   * thread.  An explicit step but the call's last has the per-grain pass do
   * the next step's drift, chunk by chunk, while each chunk is in L1
   * (gp_drift_next): one pass over the grains' arrays fewer a step, which
   * a bed too large for the core's cache streams from memory.  The drift's
   * barrier stays: thread 0 combines the threads' buffers after the pass. */
#pragma omp parallel num_threads(s->threads)
  {
    const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
    gp_drift_next next = {0, 0, 0};
    int drifted = 0; /* this step's drift done by the last per-grain pass */
    for (int64_t k = 0; k < nsteps; k++) {
      double m = 0, mp = 0;
      /* read after the last prune's barrier, alike in every thread */
      const int both = !s->nl.xp_safe;
      if (drifted) {
        m = next.md;
        mp = next.mq;
      } else {
        size_t lo, hi;
        gp_share(n, tid, nth, &lo, &hi);
        drift(s, lo, hi, both, &m, &mp);
      }
      tmax[tid][0] = m;
      tmax[tid][1] = mp;
#pragma omp barrier
      double maxd2 = 0, maxp2 = 0;
      for (int t = 0; t < nth; t++) {
        if (tmax[t][0] > maxd2) maxd2 = tmax[t][0];
        if (tmax[t][1] > maxp2) maxp2 = tmax[t][1];
      }
      const int64_t step = step0 + k + 1;
      /* Rebuild when a grain moved more than skin/2 from xref, else prune
       * again when one moved half the prune skin from xp.  Without `both`
       * the first needs the second, and is tested exactly then. */
      if (maxd2 > lim || maxp2 > plim) {
#pragma omp single
        {
          if (both ? maxd2 > lim : gp_nlist_max_displacement2(s) > lim) {
            s->step = step; /* the rebuild records its step and piston position */
            gp_nlist_rebuild(s);
          }
          gp_nlist_prune_begin(s, nth); /* a new list is cut first (gp_nlist_cuts) */
        }
        tmax[tid][0] = gp_nlist_prune_range(s, tid); /* each thread its range */
#pragma omp barrier
#pragma omp single
        {
          double dref2 = 0;
          for (int t = 0; t < nth; t++)
            if (tmax[t][0] > dref2) dref2 = tmax[t][0];
          gp_nlist_prune_end(s, dref2);
        }
      }
      drifted = !s->implicit && k + 1 < nsteps;
      if (drifted) { /* xp_safe as the next step's drift reads it: no prune comes between */
        next.both = !s->nl.xp_safe;
        next.md = next.mq = 0;
      }
      int unhealthy = gp_forces_in_region(s, step, 1, drifted ? &next : NULL);
      if (tid == 0) s->step = step;
      if (unhealthy) break;
    }
  }
  gp_free(tmax);
  if (s->bad >= 0 || (!s->health_warn && s->max_overlap > s->p.overlap_max))
    return health(s, err);
  return GP_OK;
}
