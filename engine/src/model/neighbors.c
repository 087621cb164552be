/* model/neighbors.c: cell lists, the Verlet pair list with a skin, re-sorting of
 * the grains by cell, and the transfer of contact history by grain ids
 * across rebuilds (LAMMPS fix_neigh_history does the same).
 *
 * The list is a pure function of (xref, grain order, box): a loaded
 * checkpoint that restores xref and the order rebuilds exactly the list
 * of the uninterrupted run, so the force sums come out in the same order. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "model/neighbors.h"
#include "model/state.h"

/* ---- the list's lifetime ---- */

void gp_nlist_init(gp_nlist *nl) { memset(nl, 0, sizeof *nl); }

void gp_nlist_free(gp_nlist *nl) {
  if (!nl) return;
  gp_free(nl->pair);
  gp_free(nl->hist);
  gp_free(nl->touching);
  gp_free(nl->xref);
  gp_free(nl->cell_head);
  gp_free(nl->cell_next);
  gp_free(nl->order);
  gp_free(nl->ef);
  gp_free(nl->gstart);
  gp_free(nl->epos);
  gp_free(nl->seam);
  gp_free(nl->act);
  gp_free(nl->ai);
  gp_free(nl->aj);
  gp_free(nl->act_lo);
  gp_free(nl->act_n);
  gp_free(nl->cut);
  gp_free(nl->xp);
  memset(nl, 0, sizeof *nl);
}


/* ---- history hash: (id_a, id_b) -> record index, open addressing ---- */

typedef struct hmap {
  size_t mask;
  uint64_t *key; /* 0 = empty; key = ((a << 32) | b) + 1 */
  size_t *val;
} hmap;

static uint64_t hkey(uint32_t a, uint32_t b) { return (((uint64_t)a << 32) | b) + 1; }

static size_t hslot(uint64_t k, size_t mask) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  return (size_t)k & mask;
}

static void hmap_init(hmap *h, size_t n) {
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  h->mask = cap - 1;
  h->key = gp_calloc(cap, sizeof *h->key, "history hash keys");
  h->val = gp_malloc(cap * sizeof *h->val, "history hash values");
}

static void hmap_free(hmap *h) {
  gp_free(h->key);
  gp_free(h->val);
}

static void hmap_put(hmap *h, uint64_t k, size_t v) {
  size_t i = hslot(k, h->mask);
  while (h->key[i] && h->key[i] != k) i = (i + 1) & h->mask;
  h->key[i] = k;
  h->val[i] = v;
}

static int hmap_get(const hmap *h, uint64_t k, size_t *v) {
  size_t i = hslot(k, h->mask);
  while (h->key[i]) {
    if (h->key[i] == k) {
      *v = h->val[i];
      return 1;
    }
    i = (i + 1) & h->mask;
  }
  return 0;
}

/* ---- cells ---- */

static void grid_setup(gp_sim *s) {
  gp_nlist *nl = &s->nl;
  double cut = 1.0 + s->p.skin; /* largest r_i + r_j + skin */
  for (int a = 0; a < 3; a++) {
    int nc = (int)floor(s->box[a] / cut);
    if (nc < 1) nc = 1;
    nl->nc[a] = nc;
    nl->cl[a] = s->box[a] / nc;
  }
  if (nl->nc[1] < 3) { /* too few for a periodic stencil: one cell, minimum image */
    nl->nc[1] = 1;
    nl->cl[1] = s->box[1];
  }
}

static int cell_coord(double x, double cl, int nc) {
  int c = (int)floor(x / cl);
  return c < 0 ? 0 : (c >= nc ? nc - 1 : c);
}

static int cell_of(const gp_nlist *nl, const double x[3]) {
  int cx = cell_coord(x[0], nl->cl[0], nl->nc[0]);
  int cy = cell_coord(x[1], nl->cl[1], nl->nc[1]);
  int cz = cell_coord(x[2], nl->cl[2], nl->nc[2]);
  return (cx * nl->nc[1] + cy) * nl->nc[2] + cz;
}

/* Sort the grains by cell (stable counting sort) and permute every
 * per-grain array.  The order is part of the primary state. */
static void sort_by_cell(gp_sim *s) {
  gp_nlist *nl = &s->nl;
  size_t n = s->n;
  int ncell = nl->nc[0] * nl->nc[1] * nl->nc[2];
  int *count = gp_calloc((size_t)ncell + 1, sizeof *count, "sort counts");
  int *cell = gp_malloc(n * sizeof *cell, "sort cells");
  for (size_t i = 0; i < n; i++) {
    cell[i] = cell_of(nl, s->x[i]);
    count[cell[i] + 1]++;
  }
  for (int c = 0; c < ncell; c++) count[c + 1] += count[c];
  int *perm = nl->order; /* perm[new] = old */
  for (size_t i = 0; i < n; i++) perm[count[cell[i]]++] = (int)i;
  gp_free(count);
  gp_free(cell);

  int identity = 1;
  for (size_t i = 0; i < n && identity; i++) identity = perm[i] == (int)i;
  if (identity) return;

  size_t maxsz = sizeof(gp_hist) * GP_NWALLS;
  char *tmp = gp_malloc(n * maxsz, "sort scratch");
#define PERMUTE(arr)                                                 \
  do {                                                               \
    size_t sz_ = sizeof *(arr);                                      \
    for (size_t k_ = 0; k_ < n; k_++)                                \
      memcpy(tmp + k_ * sz_, (const char *)(arr) + (size_t)perm[k_] * sz_, sz_); \
    memcpy((arr), tmp, n * sz_);                                     \
  } while (0)
  PERMUTE(s->id);
  PERMUTE(s->x);
  PERMUTE(s->v);
  PERMUTE(s->w);
  PERMUTE(s->f);
  PERMUTE(s->tq);
  PERMUTE(s->r);
  PERMUTE(s->m);
  PERMUTE(s->inv_m);
  PERMUTE(s->inv_I);
  PERMUTE(s->wall);
  PERMUTE(s->wall_touch);
#undef PERMUTE
  gp_free(tmp);
}

static void push_pair(gp_nlist *nl, uint32_t i, uint32_t j) {
  if (nl->npairs == nl->cap) {
    nl->cap = nl->cap ? 2 * nl->cap : 1024;
    nl->pair = gp_realloc(nl->pair, nl->cap * sizeof *nl->pair, "pair list");
  }
  nl->pair[nl->npairs][0] = i;
  nl->pair[nl->npairs][1] = j;
  nl->npairs++;
}

/* Each grain's pair ends in list order (gp_nlist.gstart, epos), and room
 * for their forces, zero: a counting sort of the 2 npairs ends. */
static void build_grain_ends(gp_nlist *nl, size_t n) {
  gp_free(nl->ef);
  gp_free(nl->gstart);
  gp_free(nl->epos);
  const size_t np = nl->npairs;
  nl->ef = gp_calloc(np ? 2 * np : 1, sizeof *nl->ef, "pair end forces"); /* open: zero */
  nl->gstart = gp_calloc(n + 1, sizeof *nl->gstart, "grain pair starts");
  nl->epos = gp_malloc((np ? np : 1) * sizeof *nl->epos, "pair ends");
  for (size_t k = 0; k < np; k++) {
    nl->gstart[nl->pair[k][0] + 1]++;
    nl->gstart[nl->pair[k][1] + 1]++;
  }
  for (size_t i = 0; i < n; i++) nl->gstart[i + 1] += nl->gstart[i];
  uint32_t *fill = gp_malloc((n ? n : 1) * sizeof *fill, "grain pair fill");
  memcpy(fill, nl->gstart, n * sizeof *fill);
  for (size_t k = 0; k < np; k++)
    for (int side = 0; side < 2; side++) nl->epos[k][side] = fill[nl->pair[k][side]]++;
  gp_free(fill);
}

/* Pair k's weight in the split of the list (gp_nlist.cut). */
static inline uint64_t cut_weight(const gp_nlist *nl, size_t k) {
  return nl->touching[k] ? GP_CUT_TOUCH_WEIGHT : 1;
}

void gp_nlist_cuts(gp_sim *s, int nr) {
  gp_nlist *nl = &s->nl;
  if (nl->cut && nl->cut_version == nl->version && nl->cut_nr == nr) return;
  const size_t np = nl->npairs;
  nl->cut = gp_realloc(nl->cut, ((size_t)nr + 1) * sizeof *nl->cut, "list cuts");
  uint64_t total = 0;
  for (size_t k = 0; k < np; k++) total += cut_weight(nl, k);
  /* range r starts at the first pair whose preceding weight reaches r/nr of
   * the total; integer arithmetic, so the cuts are the same everywhere */
  uint64_t w = 0;
  size_t k = 0;
  nl->cut[0] = 0;
  for (int r = 1; r < nr; r++) {
    const uint64_t goal = total * (uint64_t)r / (uint64_t)nr;
    while (k < np && w < goal) w += cut_weight(nl, k++);
    nl->cut[r] = k;
  }
  nl->cut[nr] = np;
  /* the seams: the grains with pairs in two ranges */
  const size_t n = s->n;
  nl->seam = gp_realloc(nl->seam, n ? n : 1, "seam grains");
  memset(nl->seam, 0, n);
  int *own = gp_malloc((n ? n : 1) * sizeof *own, "seam owners");
  for (size_t i = 0; i < n; i++) own[i] = -1;
  for (int t = 0; t < nr; t++)
    for (size_t q = nl->cut[t]; q < nl->cut[t + 1]; q++)
      for (int side = 0; side < 2; side++) {
        const uint32_t g = nl->pair[q][side];
        if (own[g] < 0) own[g] = t;
        else if (own[g] != t) nl->seam[g] = 1;
      }
  gp_free(own);
  nl->cut_nr = nr;
  nl->cut_version = nl->version;
  nl->cut_gen++;
}

void gp_nlist_prune_begin(gp_sim *s, int nr) {
  gp_nlist *nl = &s->nl;
  const size_t n = s->n, np = nl->npairs;
  if (np > UINT32_MAX) { /* act holds 32-bit pair indices (some 700 million grains) */
    fprintf(stderr, "grainpress: %zu listed pairs, more than the pruned list indexes\n", np);
    abort();
  }
  nl->act = gp_realloc(nl->act, (np ? np : 1) * sizeof *nl->act, "active pairs");
  nl->ai = gp_realloc(nl->ai, (np ? np : 1) * sizeof *nl->ai, "active pairs' grains");
  nl->aj = gp_realloc(nl->aj, (np ? np : 1) * sizeof *nl->aj, "active pairs' grains");
  nl->act_lo = gp_realloc(nl->act_lo, (size_t)nr * sizeof *nl->act_lo, "active pair starts");
  nl->act_n = gp_realloc(nl->act_n, (size_t)nr * sizeof *nl->act_n, "active pair counts");
  nl->xp = gp_realloc(nl->xp, (n ? n : 1) * sizeof *nl->xp, "prune positions");
  nl->act_nr = nr;
  gp_nlist_cuts(s, nr);
  memcpy(nl->act_lo, nl->cut, (size_t)nr * sizeof *nl->act_lo);
  nl->act_gen = nl->cut_gen;
}

double gp_nlist_prune_range(gp_sim *s, int r) {
  gp_nlist *nl = &s->nl;
  const size_t n = s->n, nr = (size_t)nl->act_nr;
  const double W = s->box[1], ps = gp_nlist_prune_skin(s);
  const size_t k0 = nl->cut[r], k1 = nl->cut[r + 1];
  size_t na = k0;
  for (size_t k = k0; k < k1; k++) {
    const uint32_t i = nl->pair[k][0], j = nl->pair[k][1];
    /* the full radii: the growth phase's capped ones are smaller */
    const double cut = s->r[i] + s->r[j] + ps;
    if (nl->prune_all || nl->touching[k] || gp_min_image_d2(s->x[i], s->x[j], W) < cut * cut) {
      nl->act[na] = (uint32_t)k;
      nl->ai[na] = i;
      nl->aj[na] = j;
      na++;
    }
  }
  nl->act_n[r] = na - k0;
  /* the range's grains: xp = x, and their largest squared distance from xref */
  size_t g0, g1;
  gp_share(n, r, (int)nr, &g0, &g1);
  double m = 0;
  for (size_t i = g0; i < g1; i++) {
    memcpy(nl->xp[i], s->x[i], sizeof nl->xp[i]);
    const double d2 = gp_min_image_d2(s->x[i], nl->xref[i], W);
    if (d2 > m) m = d2;
  }
  return m;
}

void gp_nlist_prune_end(gp_sim *s, double dref2) {
  gp_nlist *nl = &s->nl;
  /* the triangle inequality, with a margin for the rounding of the tests */
  nl->xp_safe =
      sqrt(dref2) + sqrt(gp_nlist_prune_lim(s)) < 0.5 * s->p.skin * (1 - 1e-9);
  nl->act_version = nl->version;
  nl->nprunes++;
}

void gp_nlist_prune(gp_sim *s, int nr) {
  gp_nlist_prune_begin(s, nr);
  double m = 0;
  for (int r = 0; r < nr; r++) {
    const double d2 = gp_nlist_prune_range(s, r);
    if (d2 > m) m = d2;
  }
  gp_nlist_prune_end(s, m);
}

int gp_nlist_pruned(const gp_sim *s) {
  const gp_nlist *nl = &s->nl;
  if (!nl->valid || !nl->act || nl->act_version != nl->version) return 0;
  const double W = s->box[1], lim = gp_nlist_prune_lim(s);
  for (size_t i = 0; i < s->n; i++)
    if (gp_min_image_d2(s->x[i], nl->xp[i], W) > lim) return 0;
  return 1;
}

void gp_nlist_build(gp_sim *s) {
  gp_nlist *nl = &s->nl;
  size_t n = s->n;
  grid_setup(s);
  int ncell = nl->nc[0] * nl->nc[1] * nl->nc[2];
  gp_free(nl->cell_head);
  nl->cell_head = gp_malloc(((size_t)ncell + 1) * sizeof *nl->cell_head, "cell starts");
  nl->cell_next = gp_realloc(nl->cell_next, (n ? n : 1) * sizeof *nl->cell_next, "cell members");
  /* cell_head[c] .. cell_head[c+1]: members of cell c in cell_next, in grain order */
  int *cell = gp_malloc((n ? n : 1) * sizeof *cell, "build cells");
  memset(nl->cell_head, 0, ((size_t)ncell + 1) * sizeof *nl->cell_head);
  for (size_t i = 0; i < n; i++) {
    cell[i] = cell_of(nl, nl->xref[i]);
    nl->cell_head[cell[i] + 1]++;
  }
  for (int c = 0; c < ncell; c++) nl->cell_head[c + 1] += nl->cell_head[c];
  int *fill = gp_malloc(((size_t)ncell + 1) * sizeof *fill, "build fill");
  memcpy(fill, nl->cell_head, ((size_t)ncell + 1) * sizeof *fill);
  for (size_t i = 0; i < n; i++) nl->cell_next[fill[cell[i]]++] = (int)i;
  gp_free(fill);
  gp_free(cell);

  /* half stencil: 13 neighbour cells (4 when y has a single cell) */
  int off[13][3], noff = 0;
  for (int dx = -1; dx <= 1; dx++)
    for (int dy = -1; dy <= 1; dy++)
      for (int dz = -1; dz <= 1; dz++) {
        if (nl->nc[1] == 1 && dy != 0) continue;
        if (dx > 0 || (dx == 0 && dy > 0) || (dx == 0 && dy == 0 && dz > 0)) {
          off[noff][0] = dx;
          off[noff][1] = dy;
          off[noff][2] = dz;
          noff++;
        }
      }

  const double W = s->box[1], skin = s->p.skin;
  nl->npairs = 0;
  for (int cx = 0; cx < nl->nc[0]; cx++)
    for (int cy = 0; cy < nl->nc[1]; cy++)
      for (int cz = 0; cz < nl->nc[2]; cz++) {
        int c = (cx * nl->nc[1] + cy) * nl->nc[2] + cz;
        for (int a = nl->cell_head[c]; a < nl->cell_head[c + 1]; a++) {
          int i = nl->cell_next[a];
          for (int o = -1; o < noff; o++) {
            int b0, b1;
            if (o < 0) { /* own cell: members after i */
              b0 = a + 1;
              b1 = nl->cell_head[c + 1];
            } else {
              int nx = cx + off[o][0], ny = cy + off[o][1], nz = cz + off[o][2];
              if (nx < 0 || nx >= nl->nc[0] || nz < 0 || nz >= nl->nc[2]) continue;
              ny = (ny + nl->nc[1]) % nl->nc[1];
              int c2 = (nx * nl->nc[1] + ny) * nl->nc[2] + nz;
              b0 = nl->cell_head[c2];
              b1 = nl->cell_head[c2 + 1];
            }
            for (int b = b0; b < b1; b++) {
              int j = nl->cell_next[b];
              double d[3];
              for (int k = 0; k < 3; k++) d[k] = nl->xref[i][k] - nl->xref[j][k];
              if (d[1] > 0.5 * W) d[1] -= W;
              else if (d[1] < -0.5 * W) d[1] += W;
              double cut = s->r[i] + s->r[j] + skin;
              if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut) {
                if (s->id[i] < s->id[j]) push_pair(nl, (uint32_t)i, (uint32_t)j);
                else push_pair(nl, (uint32_t)j, (uint32_t)i);
              }
            }
          }
        }
      }
  gp_free(nl->hist);
  gp_free(nl->touching);
  nl->hist = gp_calloc(nl->npairs ? nl->npairs : 1, sizeof *nl->hist, "pair history");
  nl->touching = gp_calloc(nl->npairs ? nl->npairs : 1, 1, "pair touching");
  build_grain_ends(nl, n);
  nl->version++;
  nl->valid = 1;
}

size_t gp_nlist_set_history(gp_sim *s, size_t nrec, const uint32_t (*ids)[2],
                            const gp_hist *h) {
  gp_nlist *nl = &s->nl;
  hmap m;
  hmap_init(&m, nl->npairs);
  for (size_t k = 0; k < nl->npairs; k++)
    hmap_put(&m, hkey(s->id[nl->pair[k][0]], s->id[nl->pair[k][1]]), k);
  size_t missing = 0;
  for (size_t r = 0; r < nrec; r++) {
    size_t k;
    if (hmap_get(&m, hkey(ids[r][0], ids[r][1]), &k)) {
      nl->hist[k] = h[r];
      nl->touching[k] = 1;
    } else {
      missing++;
    }
  }
  hmap_free(&m);
  return missing;
}

const gp_hist *gp_nlist_find_hist(const gp_sim *s, uint32_t ida, uint32_t idb) {
  const gp_nlist *nl = &s->nl;
  for (size_t k = 0; k < nl->npairs; k++) {
    uint32_t a = s->id[nl->pair[k][0]], b = s->id[nl->pair[k][1]];
    if (a == ida && b == idb) return nl->touching[k] ? &nl->hist[k] : NULL;
  }
  return NULL;
}

void gp_nlist_rebuild(gp_sim *s) {
  gp_nlist *nl = &s->nl;
  /* keep the open contacts' history, keyed by ids */
  size_t nopen = 0;
  for (size_t k = 0; k < nl->npairs; k++) nopen += nl->touching[k];
  uint32_t (*ids)[2] = gp_malloc((nopen ? nopen : 1) * sizeof *ids, "rebuild ids");
  gp_hist *h = gp_malloc((nopen ? nopen : 1) * sizeof *h, "rebuild history");
  size_t r = 0;
  for (size_t k = 0; k < nl->npairs; k++) {
    if (!nl->touching[k]) continue;
    ids[r][0] = s->id[nl->pair[k][0]];
    ids[r][1] = s->id[nl->pair[k][1]];
    h[r] = nl->hist[k];
    r++;
  }
  grid_setup(s);
  nl->order = gp_realloc(nl->order, (s->n ? s->n : 1) * sizeof *nl->order, "sort order");
  sort_by_cell(s);
  nl->xref = gp_realloc(nl->xref, (s->n ? s->n : 1) * sizeof *nl->xref, "reference positions");
  memcpy(nl->xref, s->x, s->n * sizeof *s->x);
  nl->piston_ref = gp_sim_piston_x(s);
  nl->build_step = s->step;
  nl->nbuilds++;
  gp_nlist_build(s);
  /* every open contact is within its cutoff now, so none can be missing */
  size_t missing = gp_nlist_set_history(s, nopen, ids, h);
  (void)missing;
#ifdef GP_DEBUG_CHECKS
  if (missing) {
    fprintf(stderr, "grainpress: %zu open contacts lost at a neighbour rebuild\n", missing);
    abort();
  }
#endif
  gp_free(ids);
  gp_free(h);
}

double gp_nlist_max_displacement2(const gp_sim *s) {
  const gp_nlist *nl = &s->nl;
  const double W = s->box[1];
  double m = 0;
  for (size_t i = 0; i < s->n; i++) {
    const double d2 = gp_min_image_d2(s->x[i], nl->xref[i], W);
    if (d2 > m) m = d2;
  }
  return m;
}

void gp_nlist_update(gp_sim *s) {
  double half = 0.5 * s->p.skin;
  if (!s->nl.valid || gp_nlist_max_displacement2(s) > half * half) gp_nlist_rebuild(s);
}
