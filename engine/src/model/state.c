/* model/state.c: what every part of the model reads of a gp_sim besides
 * its arrays: the kinematics of gravity and the piston as functions of the
 * step counter (docs/physics.md), and the allocation of the grain arrays.
 * No physics of contacts, no stepping and no freeing (sim.c), no I/O. */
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
