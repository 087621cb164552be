/* model/neighbors.h: the Verlet pair list of a gp_sim (model/neighbors.c):
 * its lifetime, rebuilds with the transfer of contact history by grain
 * ids, the split of the list into the threads' ranges and the pruned list
 * inside it.  The list's struct is part of the state (model/state.h); the
 * force loop that reads it is model/forces.h. */
#ifndef GP_MODEL_NEIGHBORS_H
#define GP_MODEL_NEIGHBORS_H

#include <stddef.h>
#include <stdint.h>

#include "model/state.h"

/* The list's lifetime: init zeroes an embedded list, free releases its
 * arrays and zeroes it again (NULL is a no-op). */
void gp_nlist_init(gp_nlist *nl);
void gp_nlist_free(gp_nlist *nl);

/* Rebuild the list if any grain moved more than skin/2 since the last
 * build (or the list is invalid); sorts grains by cell on rebuild. */
void gp_nlist_update(gp_sim *s);
/* Unconditional rebuild: keep open contacts' history by ids, sort by cell,
 * xref = x, build, restore history. */
void gp_nlist_rebuild(gp_sim *s);
/* Largest squared displacement since the last build (minimum image in y). */
double gp_nlist_max_displacement2(const gp_sim *s);
/* Give the listed pairs (ids, lower id first) their history and mark them
 * touching; returns how many were not in the list. */
size_t gp_nlist_set_history(gp_sim *s, size_t nrec, const uint32_t (*ids)[2],
                            const gp_hist *h);
/* Build the pair list from s->nl.xref (no sorting, no history change except
 * transfer by ids).  Used by update and after a checkpoint load. */
void gp_nlist_build(gp_sim *s);
/* The pruned list's skin, GP_PRUNE_SKIN or the Verlet skin if that is
 * smaller: an internal choice, not a job parameter, since it changes no
 * result (docs/performance.md). */
#define GP_PRUNE_SKIN 0.01
static inline double gp_nlist_prune_skin(const gp_sim *s) {
  return s->p.skin < GP_PRUNE_SKIN ? s->p.skin : GP_PRUNE_SKIN;
}
/* A touching pair's weight in the split of the list (gp_nlist.cut): the
 * force loop spends about this many times as long on it as on a listed
 * pair that is open (most of those are pruned out, the rest cost a test). */
#define GP_CUT_TOUCH_WEIGHT 8
/* Split the list into nr ranges of about equal weight and mark their seam
 * grains (gp_nlist.cut, seam), unless it is split so for this list version
 * already. */
void gp_nlist_cuts(gp_sim *s, int nr);
/* Prune the list at the current positions into nr ranges (gp_nlist.act,
 * xp): begin (one thread), then range r = 0..nr-1 (any thread each; returns
 * the largest squared displacement from xref of its share of the grains),
 * then end with the largest of those (one thread); gp_nlist_prune does
 * all three. */
void gp_nlist_prune_begin(gp_sim *s, int nr);
double gp_nlist_prune_range(gp_sim *s, int r);
void gp_nlist_prune_end(gp_sim *s, double dref2);
void gp_nlist_prune(gp_sim *s, int nr);
/* 1 when the pruned list is of the current list and no grain has moved
 * further from xp than gp_nlist_prune_lim allows. */
int gp_nlist_pruned(const gp_sim *s);
/* (prune skin / 2)^2, less a margin for rounding: the step loop prunes
 * again once a grain's squared displacement from xp exceeds it. */
static inline double gp_nlist_prune_lim(const gp_sim *s) {
  const double h = 0.5 * 0.99 * gp_nlist_prune_skin(s);
  return h * h;
}

/* Look up the pair history of grains with ids a, b (a < b); NULL when none. */
const gp_hist *gp_nlist_find_hist(const gp_sim *s, uint32_t ida, uint32_t idb);

#endif
