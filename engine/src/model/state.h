/* model/state.h: the inside of gp_sim (the struct, its neighbour list and
 * force buffers), the kinematics of the walls (gravity ramp, piston) and the
 * allocation of the grain arrays (model/state.c), and the small geometric
 * helpers every part of the model uses on that state.  The steps that act
 * on the state have their own headers: neighbors.h, forces.h, implicit.h,
 * fill.h, and sim_impl.h for the simulation's life (sim.c).  Shared by the
 * engine's own modules; not installed, not for the runner.
 *
 * Primary state (what a checkpoint saves): params, step, the grain arrays,
 * wall history, pair history (keyed by grain ids), the neighbour list's
 * reference positions and build state (so a loaded run rebuilds exactly the
 * list the uninterrupted run holds), the piston-force running sum.
 * Everything else here is derived and rebuilt on load. */
#ifndef GP_MODEL_STATE_H
#define GP_MODEL_STATE_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "grainpress/sim.h"
#include "model/contact.h"

/* The sliding friction of each wall, by kind - 1 (GP_CONTACT_BOTTOM ..
 * GP_CONTACT_FAR): the plates' gp_params_mu_t_wall, the piston's and the
 * far wall's gp_params_mu_t_piston (docs/physics.md "Contact laws"). */
static inline void gp_wall_mu_t(const gp_params *p, double mu[GP_NWALLS]) {
  mu[GP_CONTACT_BOTTOM - 1] = mu[GP_CONTACT_TOP - 1] = gp_params_mu_t_wall(p);
  mu[GP_CONTACT_PISTON - 1] = mu[GP_CONTACT_FAR - 1] = gp_params_mu_t_piston(p);
}

/* Verlet pair list with the pair history in the same order.  Pairs are
 * (i, j) array indices with id[i] < id[j]; built from xref. */
typedef struct gp_nlist {
  size_t npairs, cap;
  uint32_t (*pair)[2];
  gp_hist *hist;      /* history per pair; zero when not in contact */
  unsigned char *touching; /* 1 while the pair's contact is open (delta > 0) */
  double (*xref)[3];  /* positions at the last build (n entries) */
  double piston_ref;  /* piston x at the last build */
  int64_t build_step; /* step of the last build */
  int64_t nbuilds;
  int valid;          /* 0: rebuild before the next force evaluation */
  /* cell grid, derived */
  int nc[3];
  double cl[3];
  int *cell_head, *cell_next;
  int *order;         /* scratch permutation for sorting */
  /* The pairs' forces, written by whichever thread computed the pair and
   * summed per grain by the per-grain pass in list order, so the sums do
   * not depend on how the threads split the work (forces.c).  Grain i's
   * pair ends are gstart[i]..gstart[i+1]-1, in list order: ef[e] the force
   * and torque on grain i, zero while the pair is open; pair k's two ends
   * are epos[k][0] (its first grain's) and epos[k][1]. */
  double (*ef)[6];
  uint32_t *gstart, (*epos)[2];
  uint64_t version; /* counted by each build */
  /* The list's split into cut_nr ranges for the threads: range r is pairs
   * cut[r] .. cut[r+1]-1, cut so that each range holds about as much work
   * (gp_nlist_cuts: a touching pair weighs GP_CUT_TOUCH_WEIGHT, any other
   * listed pair 1).  Made once for each list version (cut_version) and
   * cut_nr, from the touching flags of that moment, and numbered by
   * cut_gen.  No split changes a bit.  With it, seam[i]: grain i has pairs
   * in more than one range, so its pairs go to their ends; every other
   * grain's pairs come from one thread, which adds them straight into the
   * grain's sum (gp_sums_f) in list order. */
  size_t *cut;
  unsigned char *seam;
  int cut_nr;
  uint64_t cut_version, cut_gen;
  /* The active pairs (a pruned list inside the Verlet list): of the list's
   * act_nr ranges (range r: pairs cut[r] .. cut[r+1]-1 of the cut numbered
   * act_gen, pruned by thread r), range r's pairs within r_i + r_j + the prune skin
   * of each other at xp, or touching, are act[act_lo[r] ..] (act_n[r] of
   * them, ascending; act_lo[r] is cut[r]), their grains ai, aj.  A pair
   * left out cannot touch before some grain moves half the prune skin from
   * xp, when the list is pruned again, so leaving it out changes no force
   * and no bit; the force loop tests only these.  Derived: valid while
   * act_version is version. */
  uint32_t *act;
  uint32_t *ai, *aj;
  size_t *act_lo, *act_n;
  int act_nr;
  uint64_t act_gen;
  double (*xp)[3];
  uint64_t act_version;
  int64_t nprunes;
  /* xp lies so close to xref that a grain within half the prune skin of xp
   * is within skin/2 of xref: while the prune holds, the list does too,
   * and the step loop tests the displacement from xp alone */
  int xp_safe;
  int prune_all; /* tests: every listed pair active, as before the pruning */
} gp_nlist;

/* One touching pair and its unit normal (from j to i), the damping
 * network of the implicit_damping solve (model/implicit.c). */
typedef struct gp_dpair {
  uint32_t i, j;
  double n[3];
} gp_dpair;

/* Scratch and counters of the implicit_damping solve (model/implicit.c).
 * Nothing here is primary state: the initial guess x0 is the last step's
 * velocity change dt f / m, read from the forces a checkpoint saves. */
typedef struct gp_damp {
  size_t n;                /* grains the arrays were sized for */
  size_t ld;               /* n rounded up to 8: the stride between components */
  /* vectors of 3 ld doubles, component-major (x of grain i at [i], y at
   * [ld + i], z at [2 ld + i]; the padding stays 0), so that the solve's
   * passes over the grains vectorise */
  double *x0;              /* initial guess */
  double *dg, *dv, *r, *z, *p, *q;
  double *pc;              /* inverse 3x3 diagonal block per grain, 6 ld: xx xy xz yy yz zz */
  double piston_corr;      /* implicit part of the piston's push on the grains */
  int64_t iters_total;     /* CG iterations since gp_sim_solver_stats_reset */
  int64_t solves, unconverged;
} gp_damp;

/* Per-thread scratch of the force loop: one thread's lists and counters.
 * The array s->tb is cache-line aligned and each entry a whole number of
 * lines, so no thread's counters share a line with another's (a false
 * sharing that cost 2 threads 5%, docs/performance.md). */
typedef struct gp_tbuf {
  _Alignas(GP_CACHE_LINE) gp_contact *rec;
  size_t nrec, caprec;
  size_t nrec_pairs;       /* rec[0..nrec_pairs-1] are pairs, the rest walls */
  double *pist;            /* the piston contacts' x forces, in grain order */
  size_t npist, cappist;
  gp_dpair *dp;            /* implicit_damping: this thread's touching pairs, in pair order */
  size_t ndp, capdp;
  double max_overlap;
  size_t ncontacts;
  /* worst overlap (for the health message) and first bad grain, with
   * their positions when found (the per-grain pass may drift the next
   * step before the verdict, gp_drift_next) */
  uint32_t ov_i, ov_j;
  int ov_kind;
  long bad; /* index of the first unhealthy grain in this thread's range, or -1 */
  double ov_x[3], bad_x[3];
  size_t nout; /* health = warn: grains of this thread's range outside the cell */
} gp_tbuf;

struct gp_sim {
  gp_params p;
  double dt;
  int64_t step;
  int64_t settle_steps;
  double u;            /* piston speed */
  double box[3];       /* X, W, D */
  /* Radius growth of the fill (docs/physics.md "Fill"): the lattice has
   * spacing fill_a <= 1; during the first grow_steps steps every contact
   * sees the radius min(r, cap(step)), cap rising linearly from fill_a / 2 to
   * 1/2.  A pure function of the step, so nothing of it is saved. */
  double fill_a;
  int64_t grow_steps;

  size_t n;
  uint32_t *id;
  double (*x)[3], (*v)[3], (*w)[3];
  double (*f)[3], (*tq)[3];
  double *r, *m, *inv_m, *inv_I;
  gp_hist (*wall)[GP_NWALLS]; /* wall contact history, per grain, indexed kind-1 */
  unsigned char (*wall_touch)[GP_NWALLS];

  gp_nlist nl;

  /* last force evaluation */
  double piston_fx;
  double max_overlap;
  size_t ncontacts;
  uint32_t ov_i, ov_j; /* grains of the largest overlap */
  int ov_kind;
  long bad;            /* first unhealthy grain of the last evaluation, or -1 */
  double ov_x[3];      /* the positions of grain ov_i and of grain bad at that */
  double bad_x[3];     /* evaluation (the health message) */
  double pf_sum;       /* running sum of piston_fx since reset */
  int64_t pf_count;
  /* since gp_sim_health_peaks_reset: the largest max_overlap of a step and
   * the most grains outside the cell at one step (health = warn only; 0
   * under abort, where either fails the run) */
  double ov_peak;
  int64_t out_peak;
  int health_warn;     /* p.health is warn */
  int spin_lock;       /* p.wall_spin is locked */

  int implicit;        /* p.integrator is implicit_damping */
  gp_damp dm;

  int threads;
  /* ntb lists; an evaluation uses tb[0..omp_get_num_threads()-1] (OpenMP
   * may give its region fewer threads than asked) */
  gp_tbuf *tb;
  int ntb;
  /* implicit_damping's sums of the grains off the seams (gp_nlist.seam;
   * an explicit step makes them in f and tq, gp_sums_f): their pairs add
   * straight into these, in list order, like the ends are summed, so the
   * bits are the same (n entries, zero between evaluations: the per-grain
   * pass zeroes what it reads). */
  double (*sf)[3], (*stq)[3];
  size_t sf_n;
  int record;
  gp_contact *rec;
  size_t nrec, caprec;
};

/* Gravity ramp g(t) and piston position / velocity at step k (state.c). */
double gp_sim_gravity_at(const gp_sim *s, int64_t k);
double gp_sim_piston_at(const gp_sim *s, int64_t k);
double gp_sim_piston_speed_at(const gp_sim *s, int64_t k);
/* Allocate the per-grain arrays for n grains (zeroed) (state.c). */
void gp_sim_alloc_grains(gp_sim *s, size_t n);

/* d = a - b with the minimum image in y (period W), and |d|^2: the force
 * loop's pair test, branch-free since its pairs touch about half the time. */
static inline double gp_min_image(const double a[3], const double b[3], double W, double d[3]) {
  const double dy = a[1] - b[1];
  d[0] = a[0] - b[0];
  d[1] = dy > 0.5 * W ? dy - W : (dy < -0.5 * W ? dy + W : dy);
  d[2] = a[2] - b[2];
  return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* The same |a - b|^2 as gp_min_image, for the displacement tests (the
 * step loop, the prune and gp_nlist_max_displacement2, which must decide
 * alike) and the prune's pair test: with branches, which are nearly never
 * taken here; the select form made the drift 3% slower. */
static inline double gp_min_image_d2(const double a[3], const double b[3], double W) {
  double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  if (d[1] > 0.5 * W) d[1] -= W;
  else if (d[1] < -0.5 * W) d[1] += W;
  return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* Grains the per-grain passes take at a time (the drift, sim.c; the
 * forces' per-grain pass, forces.c): their data stays in L1, and their
 * kicks run as flat loops over 3 GP_GRAIN_CHUNK doubles, vectorised. */
#define GP_GRAIN_CHUNK 64

/* A half kick of ng <= GP_GRAIN_CHUNK consecutive grains: v += hdt f im and
 * w += hdt t iI, component by component, each the same IEEE operations as
 * one grain at a time (so the same bits); v, w, f, t point at the first
 * grain's 3 components, im and iI at its inverse mass and inertia. */
GP_HOT_INLINE void gp_kick_chunk(double *restrict v, double *restrict w,
                                 const double *restrict f, const double *restrict t,
                                 const double *restrict im, const double *restrict iI,
                                 size_t ng, double hdt) {
  double im3[3 * GP_GRAIN_CHUNK], iI3[3 * GP_GRAIN_CHUNK];
  for (size_t l = 0; l < ng; l++)
    for (int a = 0; a < 3; a++) {
      im3[3 * l + (size_t)a] = im[l];
      iI3[3 * l + (size_t)a] = iI[l];
    }
  for (size_t q = 0; q < 3 * ng; q++) {
    v[q] += hdt * f[q] * im3[q];
    w[q] += hdt * t[q] * iI3[q];
  }
}

/* The first half kick and the drift of one step for the ng <= GP_GRAIN_CHUNK
 * grains c0..c1-1, and their largest squared displacements from the
 * list's xref (when both) and from the prune's xp, raised into *md and *mq:
 * the kick and the drift as flat loops, then each grain's wrap and tests.
 * An explicit step zeroes the grains' forces after the kick, for the pairs'
 * sums of the next evaluation (gp_sums_f).  Called by the step loop's drift
 * (sim.c) and, for the next step, by the forces' per-grain pass once a
 * chunk is done (forces.c): the same operations on the same grains, so the
 * same bits either way. */
GP_HOT_INLINE void gp_drift_chunk(gp_sim *s, size_t c0, size_t c1, int both, double *md,
                                  double *mq) {
  const double dt = s->dt, hdt = 0.5 * dt, W = s->box[1];
  const size_t ng = c1 - c0;
  double (*restrict X)[3] = s->x;
  const double (*restrict XR)[3] = (const double (*)[3])s->nl.xref;
  const double (*restrict XP)[3] = (const double (*)[3])s->nl.xp;
  gp_kick_chunk(s->v[c0], s->w[c0], s->f[c0], s->tq[c0], s->inv_m + c0, s->inv_I + c0, ng,
                hdt);
  if (!s->implicit) {
    memset(s->f[c0], 0, ng * sizeof s->f[0]);
    memset(s->tq[c0], 0, ng * sizeof s->tq[0]);
  }
  double *restrict xq = X[c0];
  const double *restrict vq = s->v[c0];
  for (size_t q = 0; q < 3 * ng; q++) xq[q] += dt * vq[q];
  double m = *md, mp = *mq;
  for (size_t i = c0; i < c1; i++) {
    double *x = X[i];
    if (x[1] < 0) x[1] += W;
    else if (x[1] >= W) x[1] -= W;
    if (both) { /* the test of gp_nlist_max_displacement2 */
      const double d2 = gp_min_image_d2(x, XR[i], W);
      if (d2 > m) m = d2;
    }
    const double e2 = gp_min_image_d2(x, XP[i], W);
    if (e2 > mp) mp = e2;
  }
  *md = m;
  *mq = mp;
}

/* Where the pairs' force and torque sums of the grains off the seams are
 * made: in s->f and s->tq themselves for an explicit step (the drift
 * zeroes them once it has kicked with them; gp_sums_zero outside the step
 * loop), in s->sf and s->stq for implicit_damping, whose solve needs the
 * last step's forces (the per-grain pass zeroes those as it reads them). */
static inline double (*gp_sums_f(const gp_sim *s))[3] { return s->implicit ? s->sf : s->f; }
static inline double (*gp_sums_tq(const gp_sim *s))[3] { return s->implicit ? s->stq : s->tq; }
static inline void gp_sums_zero(gp_sim *s) {
  if (s->implicit) return;
  memset(s->f, 0, s->n * sizeof s->f[0]);
  memset(s->tq, 0, s->n * sizeof s->tq[0]);
}

/* Thread tid's contiguous share lo..hi-1 of n grains out of nth threads:
 * the drift (sim.c) and the per-grain pass of the forces (forces.c) use
 * the same, so a thread drifts the grains whose forces it finished. */
static inline void gp_share(size_t n, int tid, int nth, size_t *lo, size_t *hi) {
  *lo = n * (size_t)tid / (size_t)nth;
  *hi = n * (size_t)(tid + 1) / (size_t)nth;
}

/* The radius cap of the growth phase at step k (INFINITY when none). */
static inline double gp_sim_radius_cap_at(const gp_sim *s, int64_t k) {
  if (k >= s->grow_steps) return INFINITY;
  return 0.5 * s->fill_a + 0.5 * (1.0 - s->fill_a) * (double)k / (double)s->grow_steps;
}

#endif
