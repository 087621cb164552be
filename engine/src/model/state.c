/* model/state.c: what every part of the model reads of a gp_sim besides
 * its arrays: the kinematics of gravity and the piston as functions of the
 * step counter (docs/physics.md), and the allocation of the grain arrays
 * and of the force loop's per-thread lists and one-thread sums.  No
 * physics of contacts, no stepping (sim.c), no I/O. */
#include <math.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "model/state.h"

double gp_sim_gravity_at(const gp_sim *s, int64_t k) {
  double t = (double)k * s->dt - s->p.t_settle;
  if (t >= 0) return 1.0;
  double g = (t + s->p.t_settle) / s->p.t_settle;
  return g < 0 ? 0 : g;
}

double gp_sim_piston_at(const gp_sim *s, int64_t k) {
  return k > s->settle_steps ? s->u * (double)(k - s->settle_steps) * s->dt : 0.0;
}

double gp_sim_piston_speed_at(const gp_sim *s, int64_t k) {
  return k >= s->settle_steps ? s->u : 0.0;
}

void gp_sim_alloc_grains(gp_sim *s, size_t n) {
  size_t m = n ? n : 1;
  s->n = n;
  s->id = gp_calloc(m, sizeof *s->id, "grain ids");
  s->x = gp_calloc(m, sizeof *s->x, "grain positions");
  s->v = gp_calloc(m, sizeof *s->v, "grain velocities");
  s->w = gp_calloc(m, sizeof *s->w, "grain angular velocities");
  s->f = gp_calloc(m, sizeof *s->f, "grain forces");
  s->tq = gp_calloc(m, sizeof *s->tq, "grain torques");
  s->r = gp_calloc(m, sizeof *s->r, "grain radii");
  s->m = gp_calloc(m, sizeof *s->m, "grain masses");
  s->inv_m = gp_calloc(m, sizeof *s->inv_m, "grain inverse masses");
  s->inv_I = gp_calloc(m, sizeof *s->inv_I, "grain inverse inertia");
  s->wall = gp_calloc(m, sizeof *s->wall, "wall history");
  s->wall_touch = gp_calloc(m, sizeof *s->wall_touch, "wall touching");
  s->nl.xref = gp_calloc(m, sizeof *s->nl.xref, "reference positions");
  s->nl.order = gp_calloc(m, sizeof *s->nl.order, "sort order");
}

double gp_sim_piston_x(const gp_sim *s) { return gp_sim_piston_at(s, s->step); }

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
