/* model/forces.c: the fast force loop.  Pairs from the Verlet list are split in
 * contiguous chunks, one per thread.  A grain whose pairs all fall in one
 * thread's chunk gets them added straight into its sum (gp_sums_f: its
 * force itself, or gp_sim.sf for implicit_damping), in list order; a grain
 * on a seam between chunks gets them written to the slots of its pair ends
 * (gp_nlist.ef), which the per-grain pass sums in list order too.  It then
 * adds the plate, piston and far-wall contacts (each wall with its own
 * sliding friction, gp_wall_mu_t) and gravity.  No sum depends on how the work is split, so a run
 * is bitwise the same on any number of threads. */
#include <float.h>
#include <math.h>
#include <omp.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "model/contact.h"
#include "model/forces.h"
#include "model/implicit.h"
#include "model/pairs_avx512.h"
#include "model/state.h"

static void law_of(const gp_params *p, gp_law *l) {
  l->k_n = p->k_n;
  l->gamma_n = p->gamma_n;
  l->k_t = p->k_t;
  l->gamma_t = p->gamma_t;
  l->mu_t = p->mu_t;
  l->k_r = p->k_r;
  l->gamma_r = p->gamma_r;
}

static void push_record(gp_tbuf *tb, uint32_t i, uint32_t j, int kind, double overlap,
                        const double F[3], const double branch[3], const double c[3]) {
  if (tb->nrec == tb->caprec) {
    tb->caprec = tb->caprec ? 2 * tb->caprec : 4096;
    tb->rec = gp_realloc(tb->rec, tb->caprec * sizeof *tb->rec, "contact records");
  }
  gp_contact *r = &tb->rec[tb->nrec++];
  r->i = i;
  r->j = j;
  r->kind = kind;
  r->overlap = overlap;
  memcpy(r->f, F, sizeof r->f);
  memcpy(r->branch, branch, sizeof r->branch);
  memcpy(r->c, c, sizeof r->c);
}

/* A piston contact's x force into the thread's list: combine sums the
 * lists in grain order, whatever the split. */
static void push_piston(gp_tbuf *tb, double fx) {
  if (tb->npist == tb->cappist) {
    tb->cappist = tb->cappist ? 2 * tb->cappist : 256;
    tb->pist = gp_realloc(tb->pist, tb->cappist * sizeof *tb->pist, "piston contacts");
  }
  tb->pist[tb->npist++] = fx;
}

/* The block kernel runs inside gp_forces_in_region, compiled for the
 * baseline, AVX2 and AVX-512 (GP_CLONES, contact.h). */
/* A wall contact's overlap ov of grain i (at x) of kind `kind`, kept when
 * it is the thread's largest so far. */
static inline void tb_wall_overlap(gp_tbuf *tb, double ov, size_t i, int kind,
                                   const double x[3]) {
  if (ov <= tb->max_overlap) return;
  tb->max_overlap = ov;
  tb->ov_i = (uint32_t)i;
  tb->ov_j = (uint32_t)i;
  tb->ov_kind = kind;
  memcpy(tb->ov_x, x, sizeof tb->ov_x);
}

/* One wall contact of grain i, called when the grain reaches the wall
 * (h < r) or was touching it: plane with unit normal nw (into the cell),
 * signed distance h of the centre from the plane, wall velocity vw, r the
 * grain's radius as contacts see it, mu_t the wall's sliding friction
 * (pair_law gives the rest of the law).  Out of line: few grains touch a wall,
 * and the per-grain pass stays small (a version per wall with its normal
 * folded in measured no faster). */
static __attribute__((noinline)) void wall_contact(const gp_sim *s, const gp_law *pair_law,
                                                  double mu_t, size_t i, double r, int kind,
                                                  const double nw[3], double h,
                                                  const double vw[3], double f[3],
                                                  double t[3], gp_tbuf *tb) {
  gp_hist *hist = &s->wall[i][kind - 1];
  unsigned char *touch = &s->wall_touch[i][kind - 1];
  if (h >= r) {
    if (*touch) {
      *touch = 0;
      memset(hist, 0, sizeof *hist);
    }
    return;
  }
  static const double zero[3] = {0, 0, 0};
  double delta = r - h, F[3], tP[3], tI[3];
  gp_law wlaw = *pair_law, *law = &wlaw;
  wlaw.mu_t = mu_t; /* the wall's own sliding friction */
  *touch = 1;
  gp_contact_law(law, nw, delta, 0.0, r - 0.5 * delta, 0.0, s->v[i], s->w[i], vw, zero, r,
                 s->p.mu_r_wall, s->dt, hist, F, tP, tI);
  for (int a = 0; a < 3; a++) {
    f[a] += F[a];
    t[a] += tP[a];
  }
  tb_wall_overlap(tb, delta / (2.0 * r), i, kind, s->x[i]);
  tb->ncontacts++;
  if (kind == GP_CONTACT_PISTON) push_piston(tb, F[0]); /* the push on the grains */
  if (s->record) {
    double c[3], br[3];
    for (int a = 0; a < 3; a++) {
      c[a] = s->x[i][a] - (r - 0.5 * delta) * nw[a];
      br[a] = s->x[i][a] - c[a];
    }
    push_record(tb, (uint32_t)i, (uint32_t)i, kind, delta, F, br, c);
  }
}

/* What one thread's share of the pairs found: the largest overlap (and its
 * grains) and the number of touching pairs. */
typedef struct pair_result {
  double max_ov;
  uint32_t ov_i, ov_j;
  size_t ncontacts;
} pair_result;

/* wall_spin = locked: a grain touching a plate, the piston or the far wall
 * is prohibited from rotating (docs/physics.md "Walls"): its spin and the
 * torque on it are set to zero, so that neither half kick spins it.  The
 * wall contacts of this evaluation have already seen its spin. */
static void lock_wall_spins(gp_sim *s, size_t c0, size_t c1, double (*tc)[3]) {
  for (size_t i = c0; i < c1; i++) {
    const unsigned char *wt = s->wall_touch[i];
    if (!(wt[0] | wt[1] | wt[2] | wt[3])) continue;
    memset(s->w[i], 0, sizeof s->w[i]);
    memset(tc[i - c0], 0, sizeof tc[i - c0]);
  }
}

/* Step 1: zero the thread's scalars and lists. */
GP_HOT_INLINE void tbuf_reset(gp_tbuf *tb) {
  tb->nrec = 0;
  tb->ndp = 0;
  tb->npist = 0;
  tb->max_overlap = 0;
  tb->ncontacts = 0;
  tb->bad = -1;
  tb->nout = 0;
}

/* The touching pair (i, j) with unit normal n into the thread's damping
 * network (implicit_damping only). */
static void push_dpair(gp_tbuf *tb, uint32_t i, uint32_t j, double nx, double ny, double nz) {
  if (tb->ndp == tb->capdp) {
    tb->capdp = tb->capdp ? 2 * tb->capdp : 4096;
    tb->dp = gp_realloc(tb->dp, tb->capdp * sizeof *tb->dp, "damping network");
  }
  gp_dpair *d = &tb->dp[tb->ndp++];
  d->i = i;
  d->j = j;
  d->n[0] = nx;
  d->n[1] = ny;
  d->n[2] = nz;
}

/* The seam grains for this evaluation's split (gp_nlist.seam), or NULL
 * when the list is cut for another, or pruned for another cut: then every
 * pair goes to its ends, slower and the same bits. */
static inline const unsigned char *seams(const gp_sim *s) {
  const gp_nlist *nl = &s->nl;
  const int nth = omp_get_num_threads();
  return nl->cut_version == nl->version && nl->cut_nr == nth && nl->act_gen == nl->cut_gen &&
                 s->sf_n == s->n
             ? nl->seam
             : NULL;
}

/* The arrays step 2 reads and writes, loaded from the simulation once a
 * share (pair_forces): a store through touching (unsigned char) may alias
 * any field of s, so a helper that read them from s would reload them
 * after each such store. */
typedef struct pair_arrays {
  double W;
  double (*restrict ef)[6];
  const uint32_t (*restrict epos)[2];
  const unsigned char *restrict seam; /* off the seams: straight into the grains' sums */
  double (*restrict tf)[3], (*restrict tt)[3];
  const double (*restrict x)[3], (*restrict v)[3], (*restrict w)[3];
  const double *restrict r;
  const uint32_t *restrict act, *restrict ai, *restrict aj;
  unsigned char *restrict touching;
  gp_hist *restrict hist;
  int record, implicit;
} pair_arrays;

GP_HOT_INLINE pair_arrays pair_arrays_of(gp_sim *s) {
  return (pair_arrays){.W = s->box[1],
                       .ef = s->nl.ef,
                       .epos = (const uint32_t (*)[2])s->nl.epos,
                       .seam = seams(s),
                       .tf = gp_sums_f(s),
                       .tt = gp_sums_tq(s),
                       .x = (const double (*)[3])s->x,
                       .v = (const double (*)[3])s->v,
                       .w = (const double (*)[3])s->w,
                       .r = s->r,
                       .act = s->nl.act,
                       .ai = s->nl.ai,
                       .aj = s->nl.aj,
                       .touching = s->nl.touching,
                       .hist = s->nl.hist,
                       .record = s->record,
                       .implicit = s->implicit};
}

/* Step 2, block path (a): the distance test of the pairs m.. (below hi)
 * into block B until it holds GP_BLOCK touching pairs, the touching pairs'
 * geometry kept at slots *nb..: branch-free, every pair is written to slot
 * *nb, which only a touching pair keeps (about half the pairs touch, so a
 * branch here is mispredicted half the time).  A pair that stopped
 * touching gives its springs back (pair_opened).  Returns the next pair. */
GP_HOT_INLINE size_t block_test(const pair_arrays *A, double rcap, size_t m, size_t hi,
                                gp_pair_block *B, uint32_t *bk, uint32_t *bi, uint32_t *bj,
                                int *nb_io) {
  const double W = A->W;
  double (*restrict ef)[6] = A->ef;
  const uint32_t (*restrict epos)[2] = A->epos;
  const double (*restrict x)[3] = A->x;
  const double *restrict r = A->r;
  const uint32_t *restrict act = A->act, *restrict ai = A->ai, *restrict aj = A->aj;
  unsigned char *restrict touching = A->touching;
  gp_hist *restrict hist = A->hist;
  int nb = *nb_io;
  for (; m < hi && nb < GP_BLOCK; m++) {
    const uint32_t k = act[m], i = ai[m], j = aj[m];
    double d[3];
    const double r2 = gp_min_image(x[i], x[j], W, d);
    const double ri = r[i] < rcap ? r[i] : rcap, rj = r[j] < rcap ? r[j] : rcap;
    const double rs = ri + rj;
    const int touch = r2 < rs * rs;
    if (touching[k] && !touch) pair_opened(&hist[k], ef, epos[k]);
    touching[k] = (unsigned char)touch;
    B->dx[nb] = d[0];
    B->dy[nb] = d[1];
    B->dz[nb] = d[2];
    B->ri[nb] = ri;
    B->rj[nb] = rj;
    bk[nb] = k;
    bi[nb] = i;
    bj[nb] = j;
    nb += touch;
  }
  *nb_io = nb;
  return m;
}

/* Step 2, block path (b): the velocities, spins and springs of the block's
 * touching pairs e0..nb-1 (only theirs are read; gp_pair_gather8 gathers
 * the first ones where it runs). */
GP_HOT_INLINE void block_gather(const pair_arrays *A, int e0, int nb, const uint32_t *bk,
                                const uint32_t *bi, const uint32_t *bj, gp_pair_block *B) {
  const double (*restrict v)[3] = A->v;
  const double (*restrict w)[3] = A->w;
  const gp_hist *restrict hist = A->hist;
  for (int e = e0; e < nb; e++) {
    const uint32_t i = bi[e], j = bj[e];
    B->dvx[e] = v[i][0] - v[j][0];
    B->dvy[e] = v[i][1] - v[j][1];
    B->dvz[e] = v[i][2] - v[j][2];
    B->wPx[e] = w[i][0];
    B->wPy[e] = w[i][1];
    B->wPz[e] = w[i][2];
    B->wIx[e] = w[j][0];
    B->wIy[e] = w[j][1];
    B->wIz[e] = w[j][2];
    const gp_hist *h = &hist[bk[e]];
    B->htx[e] = h->t[0];
    B->hty[e] = h->t[1];
    B->htz[e] = h->t[2];
    B->hrx[e] = h->r[0];
    B->hry[e] = h->r[1];
    B->hrz[e] = h->r[2];
  }
}

/* Step 2, block path (c), in pair order: each pair's force and torques
 * into the grains' sums (off the seams) or the pair's ends, its springs
 * back, the largest overlap into *acc, the damping network and the
 * records. */
GP_HOT_INLINE void block_scatter(const pair_arrays *A, const gp_pair_block *B, int nb,
                                 const uint32_t *bk, const uint32_t *bi, const uint32_t *bj,
                                 gp_tbuf *tb, pair_result *acc) {
  double (*restrict ef)[6] = A->ef;
  const uint32_t (*restrict epos)[2] = A->epos;
  const unsigned char *restrict seam = A->seam;
  double (*restrict tf)[3] = A->tf, (*restrict tt)[3] = A->tt;
  const double (*restrict x)[3] = A->x;
  gp_hist *restrict hist = A->hist;
  const int record = A->record, implicit = A->implicit;
  for (int e = 0; e < nb; e++) {
    const uint32_t i = bi[e], j = bj[e];
    if (seam && !seam[i]) {
      tf[i][0] += B->Fx[e];
      tf[i][1] += B->Fy[e];
      tf[i][2] += B->Fz[e];
      tt[i][0] += B->tPx[e];
      tt[i][1] += B->tPy[e];
      tt[i][2] += B->tPz[e];
    } else {
      double *a = ef[epos[bk[e]][0]];
      a[0] = B->Fx[e];
      a[1] = B->Fy[e];
      a[2] = B->Fz[e];
      a[3] = B->tPx[e];
      a[4] = B->tPy[e];
      a[5] = B->tPz[e];
    }
    if (seam && !seam[j]) {
      tf[j][0] -= B->Fx[e];
      tf[j][1] -= B->Fy[e];
      tf[j][2] -= B->Fz[e];
      tt[j][0] += B->tIx[e];
      tt[j][1] += B->tIy[e];
      tt[j][2] += B->tIz[e];
    } else {
      double *b = ef[epos[bk[e]][1]];
      b[0] = -B->Fx[e]; /* x + -F is x - F exactly */
      b[1] = -B->Fy[e];
      b[2] = -B->Fz[e];
      b[3] = B->tIx[e];
      b[4] = B->tIy[e];
      b[5] = B->tIz[e];
    }
    gp_hist *h = &hist[bk[e]];
    h->t[0] = B->htx[e];
    h->t[1] = B->hty[e];
    h->t[2] = B->htz[e];
    h->r[0] = B->hrx[e];
    h->r[1] = B->hry[e];
    h->r[2] = B->hrz[e];
    const double F[3] = {B->Fx[e], B->Fy[e], B->Fz[e]};
    const double delta = B->delta[e], ov = B->ov[e];
    if (ov > acc->max_ov) {
      acc->max_ov = ov;
      acc->ov_i = i;
      acc->ov_j = j;
    }
    if (implicit) push_dpair(tb, i, j, B->nx[e], B->ny[e], B->nz[e]);
    if (record) {
      const double d[3] = {B->dx[e], B->dy[e], B->dz[e]};
      const double c[3] = {x[i][0] - B->aP[e] * B->nx[e], x[i][1] - B->aP[e] * B->ny[e],
                           x[i][2] - B->aP[e] * B->nz[e]};
      push_record(tb, i, j, GP_CONTACT_PAIR, delta, F, d, c);
    }
  }
  acc->ncontacts += (size_t)nb;
}

/* Step 2, the pair-by-pair path (a law the block kernel does not take):
 * pairs lo..hi-1 through gp_contact_law, with the same sums, records and
 * overlap as the block path. */
GP_HOT_INLINE void pairs_one_by_one(const pair_arrays *A, const gp_law *law, double mu_r,
                                    double dt, double rcap, size_t lo, size_t hi, gp_tbuf *tb,
                                    pair_result *acc) {
  const double W = A->W;
  double (*restrict ef)[6] = A->ef;
  const uint32_t (*restrict epos)[2] = A->epos;
  const unsigned char *restrict seam = A->seam;
  double (*restrict tf)[3] = A->tf, (*restrict tt)[3] = A->tt;
  const double (*restrict x)[3] = A->x;
  const double *restrict r = A->r;
  const int record = A->record, implicit = A->implicit;
  const uint32_t *restrict act = A->act, *restrict ai = A->ai, *restrict aj = A->aj;
  unsigned char *restrict touching = A->touching;
  gp_hist *restrict hist = A->hist;
  const double (*restrict v)[3] = A->v;
  const double (*restrict w)[3] = A->w;
  for (size_t m = lo; m < hi; m++) {
    const uint32_t k = act[m], i = ai[m], j = aj[m];
    double d[3];
    const double r2 = gp_min_image(x[i], x[j], W, d);
    /* min(r, rcap) as a compare, not a libm fmin call: radii are never NaN */
    const double ri = r[i] < rcap ? r[i] : rcap, rj = r[j] < rcap ? r[j] : rcap, rs = ri + rj;
    if (r2 >= rs * rs) {
      if (touching[k]) {
        touching[k] = 0;
        pair_opened(&hist[k], ef, epos[k]);
      }
      continue;
    }
    const double dist = sqrt(r2), delta = rs - dist, inv = 1.0 / dist;
    const double nv[3] = {d[0] * inv, d[1] * inv, d[2] * inv};
    const double aP = ri - 0.5 * delta, aI = rj - 0.5 * delta;
    const double reff = ri * rj / rs;
    double F[3], tP[3], tI[3];
    touching[k] = 1;
    gp_contact_law(law, nv, delta, inv, aP, aI, v[i], w[i], v[j], w[j], reff, mu_r, dt,
                   &hist[k], F, tP, tI);
    double *ea = ef[epos[k][0]], *eb = ef[epos[k][1]];
    for (int a = 0; a < 3; a++) {
      if (seam && !seam[i]) {
        tf[i][a] += F[a];
        tt[i][a] += tP[a];
      } else {
        ea[a] = F[a];
        ea[3 + a] = tP[a];
      }
      if (seam && !seam[j]) {
        tf[j][a] -= F[a];
        tt[j][a] += tI[a];
      } else {
        eb[a] = -F[a];
        eb[3 + a] = tI[a];
      }
    }
    const double ov = delta / (2.0 * (ri < rj ? ri : rj));
    if (ov > acc->max_ov) {
      acc->max_ov = ov;
      acc->ov_i = i;
      acc->ov_j = j;
    }
    acc->ncontacts++;
    if (implicit) push_dpair(tb, i, j, nv[0], nv[1], nv[2]);
    if (record) {
      double c[3];
      for (int a = 0; a < 3; a++) c[a] = x[i][a] - aP * nv[a];
      push_record(tb, i, j, GP_CONTACT_PAIR, delta, F, d, c);
    }
  }
}

/* Step 2: active pairs lo..hi-1 (gp_nlist.act: a range of the thread's)
 * into the grains' sums or the pairs' slots, the largest overlap and the
 * contact count added to *o (the thread's ranges in list order).
 * A law the block kernel takes (gp_law_blockable) goes in blocks: test,
 * gather, the law on the block, scatter in pair order; any other law pair
 * by pair.  The running results are kept in a local (acc), not in *o: the
 * force stores may alias *tb, and so *o. */
GP_HOT_INLINE void pair_forces(gp_sim *s, const gp_law *law, double rcap, size_t lo,
                               size_t hi, gp_tbuf *tb, pair_result *o) {
  const pair_arrays A = pair_arrays_of(s);
  const double dt = s->dt, mu_r = s->p.mu_r;
  pair_result acc = *o;
  if (!gp_law_blockable(law)) {
    pairs_one_by_one(&A, law, mu_r, dt, rcap, lo, hi, tb, &acc);
    *o = acc;
    return;
  }
  gp_pair_block B;
  uint32_t bk[GP_BLOCK], bi[GP_BLOCK], bj[GP_BLOCK];
  const int test8 = gp_pair_test8 > 0;
  size_t m = lo;
  while (m < hi) {
    int nb = 0;
    if (test8) m = gp_pair_test8_run(s, rcap, m, hi, &B, bk, bi, bj, &nb);
    /* with gp_pair_test8_run, only the last pairs (fewer than 8) of the share */
    if (!test8 || m + 8 > hi) m = block_test(&A, rcap, m, hi, &B, bk, bi, bj, &nb);
    if (nb == 0) continue;
    block_gather(&A, test8 ? gp_pair_gather8(s, nb, bk, bi, bj, &B) : 0, nb, bk, bi, bj, &B);
    gp_contact_block(law, mu_r, dt, nb, &B);
    block_scatter(&A, &B, nb, bk, bi, bj, tb, &acc);
  }
  *o = acc;
}

/* The wall contacts of the chunk's grains, through gp_wall_block_law in
 * blocks: added to f, t (the chunk's forces and torques: s->f itself or a
 * chunk-local copy, grains_pass) in grain order, each grain's in the
 * order bottom, top, piston, far (wall_contact's order, so the same sums). */
typedef struct wall_entry {
  uint32_t i;    /* grain */
  int kind;
  double h, r;   /* distance of the centre from the wall, the grain's radius */
} wall_entry;

static const double wall_normal[GP_NWALLS][3] = {
    {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}}; /* bottom, top, piston, far */

GP_HOT_INLINE void wall_blocks(gp_sim *s, const gp_law *law, const double wall_mu[GP_NWALLS],
                               const wall_entry *we, int nwe, size_t c0, double vp,
                               double (*f)[3], double (*t)[3], gp_tbuf *tb) {
  gp_wall_block B;
  const double (*restrict v)[3] = (const double (*)[3])s->v;
  const double (*restrict w)[3] = (const double (*)[3])s->w;
  for (int e0 = 0; e0 < nwe; e0 += GP_BLOCK) {
    const int nb = nwe - e0 < GP_BLOCK ? nwe - e0 : GP_BLOCK;
    for (int e = 0; e < nb; e++) {
      const wall_entry *q = &we[e0 + e];
      const double *nw = wall_normal[q->kind - 1];
      const double delta = q->r - q->h;
      const double vw0 = q->kind == GP_CONTACT_PISTON ? vp : 0.0;
      B.mu[e] = wall_mu[q->kind - 1];
      B.nx[e] = nw[0];
      B.ny[e] = nw[1];
      B.nz[e] = nw[2];
      B.delta[e] = delta;
      B.aP[e] = q->r - 0.5 * delta;
      B.r[e] = q->r;
      B.dvx[e] = v[q->i][0] - vw0;
      B.dvy[e] = v[q->i][1] - 0.0;
      B.dvz[e] = v[q->i][2] - 0.0;
      B.wx[e] = w[q->i][0];
      B.wy[e] = w[q->i][1];
      B.wz[e] = w[q->i][2];
      const gp_hist *h = &s->wall[q->i][q->kind - 1];
      B.htx[e] = h->t[0];
      B.hty[e] = h->t[1];
      B.htz[e] = h->t[2];
      B.hrx[e] = h->r[0];
      B.hry[e] = h->r[1];
      B.hrz[e] = h->r[2];
    }
    gp_wall_block_law(law, s->p.mu_r_wall, s->dt, nb, &B);
    for (int e = 0; e < nb; e++) {
      const wall_entry *q = &we[e0 + e];
      const size_t i = q->i, l = i - c0;
      gp_hist *h = &s->wall[i][q->kind - 1];
      h->t[0] = B.htx[e];
      h->t[1] = B.hty[e];
      h->t[2] = B.htz[e];
      h->r[0] = B.hrx[e];
      h->r[1] = B.hry[e];
      h->r[2] = B.hrz[e];
      const double F[3] = {B.Fx[e], B.Fy[e], B.Fz[e]};
      f[l][0] += F[0];
      f[l][1] += F[1];
      f[l][2] += F[2];
      t[l][0] += B.tx[e];
      t[l][1] += B.ty[e];
      t[l][2] += B.tz[e];
      const double delta = B.delta[e];
      tb_wall_overlap(tb, delta / (2.0 * q->r), i, q->kind, s->x[i]);
      tb->ncontacts++;
      if (q->kind == GP_CONTACT_PISTON) push_piston(tb, F[0]); /* the push on the grains */
      if (s->record) {
        const double *nw = wall_normal[q->kind - 1];
        double c[3], br[3];
        for (int a = 0; a < 3; a++) {
          c[a] = s->x[i][a] - (q->r - 0.5 * delta) * nw[a];
          br[a] = s->x[i][a] - c[a];
        }
        push_record(tb, (uint32_t)i, (uint32_t)i, q->kind, delta, F, br, c);
      }
    }
  }
}

/* Grain i's sum over its pair ends e0..e1-1 of the list, in list order:
 * every end, the open pairs' zero (x + 0 is x: the sums start at +0). */
GP_HOT_INLINE void grain_end_sums(const double (*restrict ef)[6], uint32_t e0, uint32_t e1,
                                  double *fi, double *ti) {
  double f0 = 0, f1 = 0, f2 = 0, t0 = 0, t1 = 0, t2 = 0;
  for (uint32_t e = e0; e < e1; e++) {
    const double *c = ef[e];
    f0 += c[0];
    f1 += c[1];
    f2 += c[2];
    t0 += c[3];
    t1 += c[4];
    t2 += c[5];
  }
  fi[0] = f0;
  fi[1] = f1;
  fi[2] = f2;
  ti[0] = t0;
  ti[1] = t1;
  ti[2] = t2;
}

/* The health test, the chunk's at once: isfinite(a) as |a| <= DBL_MAX
 * (false for NaN), & for &&, over the flat positions and forces, then
 * the walls; the grain only when one fails.  Grains c0..c1-1, their
 * forces fc[0..]; the first bad grain goes to tb->bad, the escaped ones
 * under health = warn to tb->nout. */
GP_HOT_INLINE void chunk_health(const double (*restrict x)[3], double (*fc)[3], size_t c0,
                                size_t c1, double xp, double X, double D, int warn,
                                gp_tbuf *tb) {
  const size_t ng = c1 - c0;
  const double *restrict xq = x[c0], *restrict fq = fc[0];
  int ok = 1, in = 1;
  for (size_t q = 0; q < 3 * ng; q++) ok &= (fabs(xq[q]) <= DBL_MAX) & (fabs(fq[q]) <= DBL_MAX);
  for (size_t i = c0; i < c1; i++)
    in &= (x[i][2] > 0) & (x[i][2] < D) & (x[i][0] > xp) & (x[i][0] < X);
  if (!in && warn) /* health = warn: an escaped grain is counted, not failed */
    for (size_t i = c0; i < c1; i++)
      tb->nout += !((x[i][2] > 0) & (x[i][2] < D) & (x[i][0] > xp) & (x[i][0] < X));
  if (!(ok & (in | warn)) && tb->bad < 0)
    for (size_t i = c0; i < c1; i++) {
      const double *fi = fc[i - c0];
      const int fin = (fabs(x[i][0]) <= DBL_MAX) & (fabs(x[i][1]) <= DBL_MAX) &
                      (fabs(x[i][2]) <= DBL_MAX) & (fabs(fi[0]) <= DBL_MAX) &
                      (fabs(fi[1]) <= DBL_MAX) & (fabs(fi[2]) <= DBL_MAX);
      const int ini = (x[i][2] > 0) & (x[i][2] < D) & (x[i][0] > xp) & (x[i][0] < X);
      if (!(fin & (ini | warn))) {
        tb->bad = (long)i;
        memcpy(tb->bad_x, x[i], sizeof tb->bad_x);
        break;
      }
    }
}

/* Step 3 (after the barrier), the per-grain pass over this thread's share
 * of the grains (gp_share, the step loop's drift has the same): each
 * grain's touching pairs summed in list order, the plate, piston and far-wall
 * contacts, gravity, the closing half kick when step_end, the health
 * check, and with `next` the next step's first half kick and drift while
 * the chunk is in L1.  Ends with a barrier. */
GP_HOT_INLINE void grains_pass(gp_sim *s, const gp_law *law, const double wall_mu[GP_NWALLS],
                               double rcap, int64_t step, int step_end, gp_drift_next *next,
                               gp_tbuf *tb, int tid, int nth) {
  /* not restrict: the fused drift (next) moves the grains of a chunk once
   * it is done, through s->x */
  const double (*x)[3] = (const double (*)[3])s->x;
  const double *restrict r = s->r;
  const double (*restrict ef)[6] = (const double (*)[6])s->nl.ef;
  const uint32_t *restrict gstart = s->nl.gstart;
  const unsigned char *restrict seam = seams(s);
  /* off the seams the pairs' sums are made: in f itself (explicit), or
   * in sf, zeroed here for the next time (implicit_damping) */
  const int direct = !s->implicit;
  double (*sf)[3] = gp_sums_f(s), (*stq)[3] = gp_sums_tq(s); /* f itself: not restrict */
  const double g = gp_sim_gravity_at(s, step);
  const double xp = gp_sim_piston_at(s, step);
  const double vp = gp_sim_piston_speed_at(s, step);
  const double vpist[3] = {vp, 0, 0};
  static const double still[3] = {0, 0, 0};
  const double X = s->box[0], D = s->box[2];
  const int blocked = gp_law_blockable(law), warn = s->health_warn;
  size_t lo, hi;
  gp_share(s->n, tid, nth, &lo, &hi);
  double f[GP_GRAIN_CHUNK][3], t[GP_GRAIN_CHUNK][3];
  wall_entry we[GP_NWALLS * GP_GRAIN_CHUNK];
  for (size_t c0 = lo; c0 < hi; c0 += GP_GRAIN_CHUNK) {
    const size_t c1 = hi - c0 < GP_GRAIN_CHUNK ? hi : c0 + GP_GRAIN_CHUNK;
    /* the chunk's forces: s->f itself, or a copy in L1 */
    double (*fc)[3] = direct ? s->f + c0 : f, (*tc)[3] = direct ? s->tq + c0 : t;
    int nwe = 0;
    for (size_t i = c0; i < c1; i++) {
      double *fi = fc[i - c0], *ti = tc[i - c0];
      if (seam && !seam[i]) { /* off the seams: the sum is made, in fi itself when direct */
        if (!direct) {
          memcpy(fi, sf[i], sizeof sf[i]);
          memcpy(ti, stq[i], sizeof stq[i]);
          memset(sf[i], 0, sizeof sf[i]);
          memset(stq[i], 0, sizeof stq[i]);
        }
      } else {
        grain_end_sums(ef, gstart[i], gstart[i + 1], fi, ti);
      }
      /* the radius min(r, rcap) of the growth phase (r itself once it is over) */
      const double ri = r[i] < rcap ? r[i] : rcap;
      unsigned char *wt = s->wall_touch[i];
      const double hw[GP_NWALLS] = {x[i][2], D - x[i][2], x[i][0] - xp, X - x[i][0]};
      for (int k = 0; k < GP_NWALLS; k++) {
        if (hw[k] < ri) {
          if (blocked) {
            wt[k] = 1;
            we[nwe].i = (uint32_t)i;
            we[nwe].kind = k + 1;
            we[nwe].h = hw[k];
            we[nwe].r = ri;
            nwe++;
          } else {
            wall_contact(s, law, wall_mu[k], i, ri, k + 1, wall_normal[k], hw[k],
                         k + 1 == GP_CONTACT_PISTON ? vpist : still, fi, ti, tb);
          }
        } else if (wt[k]) { /* the contact opened */
          wt[k] = 0;
          memset(&s->wall[i][k], 0, sizeof s->wall[i][k]);
        }
      }
    }
    if (nwe) wall_blocks(s, law, wall_mu, we, nwe, c0, vp, fc, tc, tb);
    if (s->spin_lock) lock_wall_spins(s, c0, c1, tc);
    const size_t ng = c1 - c0;
    for (size_t i = c0; i < c1; i++) {
      fc[i - c0][2] -= s->m[i] * g;
      if (s->implicit) /* the solve's initial guess: the last step's velocity change */
        for (int a = 0; a < 3; a++)
          s->dm.x0[(size_t)a * s->dm.ld + i] = s->dt * s->f[i][a] * s->inv_m[i];
    }
    if (!direct) {
      memcpy(s->f[c0], f, ng * sizeof f[0]);
      memcpy(s->tq[c0], t, ng * sizeof t[0]);
    }
    /* the closing half kick of velocity Verlet (sim.c), here to save a pass
     * (implicit_damping kicks after its solve, gp_forces_in_region) */
    if (step_end && !s->implicit)
      gp_kick_chunk(s->v[c0], s->w[c0], fc[0], tc[0], s->inv_m + c0, s->inv_I + c0, ng,
                    0.5 * s->dt);
    chunk_health(x, fc, c0, c1, xp, X, D, warn, tb);
    if (next) gp_drift_chunk(s, c0, c1, next->both, &next->md, &next->mq);
  }
#pragma omp barrier
}

/* Step 4: combine the threads' scalars, in thread order, into the same
 * values in every thread; thread 0 alone stores them (and the contact list)
 * in s.  The buffers it reads are rewritten only after the next step's
 * first barrier, which thread 0 reaches last.  Returns the verdict. */
GP_HOT_INLINE int combine(gp_sim *s, int tid, int step_end) {
  const int nth = omp_get_num_threads(); /* this evaluation's lists: tb[0..nth-1] */
  double piston_fx = 0, max_overlap = 0;
  long bad = -1;
  int64_t nout = 0;
  for (int b = 0; b < nth; b++) /* in grain order: the same sum on any split */
    for (size_t k = 0; k < s->tb[b].npist; k++) piston_fx += s->tb[b].pist[k];
  if (s->implicit) piston_fx = s->dm.piston_corr + piston_fx; /* the solve's part of the push */
  for (int b = 0; b < nth; b++) {
    const gp_tbuf *q = &s->tb[b];
    if (q->max_overlap > max_overlap) max_overlap = q->max_overlap;
    if (bad < 0 && q->bad >= 0) bad = q->bad;
    nout += (int64_t)q->nout;
  }
  if (tid == 0) {
    s->piston_fx = piston_fx;
    s->max_overlap = 0;
    s->ncontacts = 0;
    s->bad = bad;
    s->nrec = 0;
    for (int b = 0; b < nth; b++) {
      gp_tbuf *q = &s->tb[b];
      s->ncontacts += q->ncontacts;
      if (q->max_overlap > s->max_overlap) {
        s->max_overlap = q->max_overlap;
        s->ov_i = q->ov_i;
        s->ov_j = q->ov_j;
        s->ov_kind = q->ov_kind;
        memcpy(s->ov_x, q->ov_x, sizeof s->ov_x);
      }
      if (q->bad >= 0 && q->bad == bad) memcpy(s->bad_x, q->bad_x, sizeof s->bad_x);
      if (s->record && s->nrec + q->nrec > s->caprec) {
        s->caprec = 2 * (s->nrec + q->nrec);
        s->rec = gp_realloc(s->rec, s->caprec * sizeof *s->rec, "contacts");
      }
      s->nrec += q->nrec;
    }
    if (s->record) { /* the pairs in list order, then the walls in grain order */
      size_t at = 0;
      for (int part = 0; part < 2; part++)
        for (int b = 0; b < nth; b++) {
          const gp_tbuf *q = &s->tb[b];
          const size_t from = part ? q->nrec_pairs : 0, to = part ? q->nrec : q->nrec_pairs;
          if (to > from) memcpy(s->rec + at, q->rec + from, (to - from) * sizeof *q->rec);
          at += to - from;
        }
    }
    if (step_end) {
      s->pf_sum += s->piston_fx;
      s->pf_count++;
    }
    if (s->health_warn) { /* the peaks since the last sample */
      if (s->max_overlap > s->ov_peak) s->ov_peak = s->max_overlap;
      if (nout > s->out_peak) s->out_peak = nout;
    }
  }
  return bad >= 0 || (!s->health_warn && max_overlap > s->p.overlap_max);
}

GP_CLONES int gp_forces_in_region(gp_sim *s, int64_t step, int step_end,
                                  gp_drift_next *next) {
  const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
  gp_tbuf *tb = &s->tb[tid];
  gp_law law;
  double wall_mu[GP_NWALLS];
  law_of(&s->p, &law);
  gp_wall_mu_t(&s->p, wall_mu);
  tbuf_reset(tb);
  const double rcap = gp_sim_radius_cap_at(s, step); /* growth phase of the fill */
  /* the list's ranges pruned at these positions (gp_sim_prepare_threads, the
   * step loop), one a thread, or consecutive ones when OpenMP gave fewer */
  const size_t nr = (size_t)s->nl.act_nr;
  pair_result pr = {0, 0, 0, 0};
  for (size_t q = nr * (size_t)tid / (size_t)nth; q < nr * (size_t)(tid + 1) / (size_t)nth; q++) {
    const size_t lo = s->nl.act_lo[q];
    pair_forces(s, &law, rcap, lo, lo + s->nl.act_n[q], tb, &pr);
  }
  if (pr.max_ov > 0) {
    tb->max_overlap = pr.max_ov;
    tb->ov_i = pr.ov_i;
    tb->ov_j = pr.ov_j;
    tb->ov_kind = GP_CONTACT_PAIR;
    memcpy(tb->ov_x, s->x[pr.ov_i], sizeof tb->ov_x); /* nothing drifts before the barrier */
  }
  tb->ncontacts = pr.ncontacts;
  tb->nrec_pairs = tb->nrec;
#pragma omp barrier
  grains_pass(s, &law, wall_mu, rcap, step, step_end, s->implicit ? NULL : next, tb, tid, nth);
  if (s->implicit) {
    /* the dashpots at the kicked velocity (implicit.c), then the closing half kick */
#pragma omp single
    gp_implicit_solve(s);
    if (step_end) {
      const double hdt = 0.5 * s->dt;
      const size_t n = s->n;
#pragma omp for schedule(static)
      for (size_t i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
          s->v[i][a] += hdt * s->f[i][a] * s->inv_m[i];
          s->w[i][a] += hdt * s->tq[i][a] * s->inv_I[i];
        }
    }
  }
  /* implicit barrier of the per-grain loop: every thread now combines the
   * threads' scalars and returns the same verdict, so no barrier follows */
  return combine(s, tid, step_end);
}
