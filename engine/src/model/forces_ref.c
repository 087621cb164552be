/* model/forces_ref.c: the O(N^2) reference contact search and force loop, kept
 * for tests of the fast loop (SWIFT keeps _naive kernels the same way).
 * Same contact law, independent search: every pair, minimum image in y. */
#include <math.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "model/contact.h"
#include "model/neighbors.h"
#include "model/sim_impl.h"
#include "model/state.h"

static void ref_wall(const gp_sim *s, const gp_law *pair_law, size_t i, int kind,
                     const double nw[3], double h, const double vw[3], double f[3], double t[3]) {
  double r = fmin(s->r[i], gp_sim_radius_cap_at(s, s->step));
  if (h >= r) return;
  static const double zero[3] = {0, 0, 0};
  gp_hist hist = s->wall_touch[i][kind - 1] ? s->wall[i][kind - 1] : (gp_hist){{0}, {0}};
  double delta = r - h, F[3], tP[3], tI[3];
  double mu[GP_NWALLS];
  gp_wall_mu_t(&s->p, mu);
  gp_law law = *pair_law;
  law.mu_t = mu[kind - 1]; /* the wall's own sliding friction */
  gp_contact_force(&law, nw, delta, 0.0, r - 0.5 * delta, 0.0, s->v[i], s->w[i], vw, zero, r,
                   s->p.mu_r_wall, s->dt, &hist, F, tP, tI);
  for (int a = 0; a < 3; a++) {
    f[a] += F[a];
    t[a] += tP[a];
  }
}

void gp_sim_forces_reference(const gp_sim *s, double (*f)[3], double (*tq)[3]) {
  const size_t n = s->n;
  const double W = s->box[1];
  gp_law law = {s->p.k_n, s->p.gamma_n, s->p.k_t, s->p.gamma_t, s->p.mu_t, s->p.k_r,
                s->p.gamma_r};
  const double rcap = gp_sim_radius_cap_at(s, s->step);
  memset(f, 0, n * sizeof *f);
  memset(tq, 0, n * sizeof *tq);
  for (size_t a = 0; a < n; a++)
    for (size_t b = a + 1; b < n; b++) {
      size_t i = s->id[a] < s->id[b] ? a : b, j = i == a ? b : a; /* i: lower id (P) */
      double d[3];
      for (int k = 0; k < 3; k++) d[k] = s->x[i][k] - s->x[j][k];
      d[1] -= W * round(d[1] / W);
      double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      double ri = fmin(s->r[i], rcap), rj = fmin(s->r[j], rcap);
      double delta = ri + rj - dist;
      if (delta <= 0) continue;
      double nv[3] = {d[0] / dist, d[1] / dist, d[2] / dist};
      const gp_hist *old = gp_nlist_find_hist(s, s->id[i], s->id[j]);
      gp_hist hist = old ? *old : (gp_hist){{0}, {0}};
      double F[3], tP[3], tI[3];
      double reff = ri * rj / (ri + rj);
      gp_contact_force(&law, nv, delta, dist, ri - 0.5 * delta, rj - 0.5 * delta,
                       s->v[i], s->w[i], s->v[j], s->w[j], reff, s->p.mu_r, s->dt, &hist, F,
                       tP, tI);
      for (int k = 0; k < 3; k++) {
        f[i][k] += F[k];
        f[j][k] -= F[k];
        tq[i][k] += tP[k];
        tq[j][k] += tI[k];
      }
    }
  const double g = gp_sim_gravity_at(s, s->step), xp = gp_sim_piston_at(s, s->step);
  const double vp[3] = {gp_sim_piston_speed_at(s, s->step), 0, 0}, still[3] = {0, 0, 0};
  const double nb[3] = {0, 0, 1}, nt[3] = {0, 0, -1}, npi[3] = {1, 0, 0}, nf[3] = {-1, 0, 0};
  for (size_t i = 0; i < n; i++) {
    ref_wall(s, &law, i, GP_CONTACT_BOTTOM, nb, s->x[i][2], still, f[i], tq[i]);
    ref_wall(s, &law, i, GP_CONTACT_TOP, nt, s->box[2] - s->x[i][2], still, f[i], tq[i]);
    ref_wall(s, &law, i, GP_CONTACT_PISTON, npi, s->x[i][0] - xp, vp, f[i], tq[i]);
    ref_wall(s, &law, i, GP_CONTACT_FAR, nf, s->box[0] - s->x[i][0], still, f[i], tq[i]);
    f[i][2] -= s->m[i] * g;
  }
}

void gp_sim_forces_fast(const gp_sim *cs, double (*f)[3], double (*tq)[3]) {
  gp_sim *s = (gp_sim *)cs; /* state is restored before returning */
  size_t n = s->n, np = s->nl.npairs;
  gp_hist *hist = gp_malloc((np ? np : 1) * sizeof *hist, "saved history");
  unsigned char *touch = gp_malloc(np ? np : 1, "saved touching");
  gp_hist (*wall)[GP_NWALLS] = gp_malloc((n ? n : 1) * sizeof *wall, "saved wall history");
  unsigned char (*wt)[GP_NWALLS] = gp_malloc((n ? n : 1) * sizeof *wt, "saved wall touching");
  double (*sf)[3] = gp_malloc((n ? n : 1) * sizeof *sf, "saved forces");
  double (*st)[3] = gp_malloc((n ? n : 1) * sizeof *st, "saved torques");
  memcpy(hist, s->nl.hist, np * sizeof *hist);
  memcpy(touch, s->nl.touching, np);
  memcpy(wall, s->wall, n * sizeof *wall);
  memcpy(wt, s->wall_touch, n * sizeof *wt);
  memcpy(sf, s->f, n * sizeof *sf);
  memcpy(st, s->tq, n * sizeof *st);
  double pfx = s->piston_fx, mo = s->max_overlap;
  size_t nc = s->ncontacts;
  gp_forces_compute(s);
  memcpy(f, s->f, n * sizeof *f);
  memcpy(tq, s->tq, n * sizeof *tq);
  memcpy(s->nl.hist, hist, np * sizeof *hist);
  memcpy(s->nl.touching, touch, np);
  memcpy(s->wall, wall, n * sizeof *wall);
  memcpy(s->wall_touch, wt, n * sizeof *wt);
  memcpy(s->f, sf, n * sizeof *sf);
  memcpy(s->tq, st, n * sizeof *st);
  s->piston_fx = pfx;
  s->max_overlap = mo;
  s->ncontacts = nc;
  gp_free(hist);
  gp_free(touch);
  gp_free(wall);
  gp_free(wt);
  gp_free(sf);
  gp_free(st);
}
