/* model/implicit.c: the implicit_damping integrator's solve
 * (docs/physics.md "Implicit damping").
 *
 * Velocity Verlet kicks every grain by dt f / m per step, f with the
 * normal dashpots -gamma_n (v_rel . n) n at the half-step velocity.  Its
 * dashpot bound (gamma_n dt / m_eff < 2) is what limits dt for the paper's
 * heavily over-damped contacts.  Here the dashpots see the velocity after
 * the kick instead (backward Euler on the damping, unconditionally stable):
 *
 *   M dv = dt [f - C dv]   i.e.   (M + dt C) dv = dt f,
 *
 * f the force the explicit loop computed, C the damping matrix of the
 * touching pairs (gamma_n n n^T on the pair's relative velocity) and walls
 * (gamma_n n n^T on the grain's).  M + dt C is symmetric positive definite:
 * conjugate gradients with the 3x3 diagonal blocks as preconditioner,
 * started from the last step's velocity change.  The step then kicks with
 * the effective force M dv / dt, stored in s->f, so the half kicks of
 * sim.c, the checkpoints and a restart are those of the explicit scheme.
 * The loops run in a fixed order (pairs in list order, thread buffers in
 * thread order), so a run is bitwise repeatable for its thread count. */
#include <math.h>
#include <omp.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "model/implicit.h"
#include "model/state.h"

/* relative residual, in the preconditioner's norm, at which CG stops.  On
 * the benchmark bed at dt = 3.97e-4: 22, 10.2, 7.3 and 4.7 iterations a step
 * at 1e-8, 1e-4, 1e-3 and 1e-2; at 1e-2 the base case's piston stress came
 * out 5.9 +- 2.2% low against 3.2 +- 2.5% at 1e-4 (docs/performance.md
 * "Fewer steps"), so 1e-4. */
#define GP_IMPLICIT_TOL 1e-4
#define GP_IMPLICIT_MAX_ITERS 500

void gp_implicit_free(gp_sim *s) {
  gp_damp *d = &s->dm;
  gp_free(d->x0);
  gp_free(d->dg);
  gp_free(d->dv);
  gp_free(d->r);
  gp_free(d->z);
  gp_free(d->p);
  gp_free(d->q);
  gp_free(d->pc);
  d->x0 = d->dg = d->dv = d->r = d->z = d->p = d->q = d->pc = NULL;
  d->n = d->ld = 0;
}

void gp_implicit_prepare(gp_sim *s) {
  gp_damp *d = &s->dm;
  if (d->x0 && d->n == s->n) return;
  gp_implicit_free(s);
  d->n = s->n;
  d->ld = s->n ? (s->n + 7) & ~(size_t)7 : 8;
  const size_t m = 3 * d->ld;
  d->x0 = gp_calloc(m, sizeof *d->x0, "implicit guess");
  d->dg = gp_calloc(m, sizeof *d->dg, "implicit diagonal");
  d->dv = gp_calloc(m, sizeof *d->dv, "implicit solution");
  d->r = gp_calloc(m, sizeof *d->r, "implicit residual");
  d->z = gp_calloc(m, sizeof *d->z, "implicit preconditioned residual");
  d->p = gp_calloc(m, sizeof *d->p, "implicit direction");
  d->q = gp_calloc(m, sizeof *d->q, "implicit product");
  d->pc = gp_calloc(6 * d->ld, sizeof *d->pc, "implicit preconditioner");
}

/* Every vector is 3 ld doubles, component a of grain i at [a ld + i]; the
 * padding (i = n .. ld-1) is 0 in every vector and in the preconditioner,
 * so the passes may run over it (0 terms) in whole blocks of 4 grains. */

/* The diagonal of M + c C's wall and mass part per grain: m + c (plates
 * touched) on z, m + c (end walls touched) on x, m on y. */
static void mass_walls(const gp_sim *s, double c, size_t ld, double *restrict dg) {
  for (size_t i = 0; i < s->n; i++) {
    const unsigned char *t = s->wall_touch[i];
    const double cz = (double)(t[GP_CONTACT_BOTTOM - 1] + t[GP_CONTACT_TOP - 1]);
    const double cx = (double)(t[GP_CONTACT_PISTON - 1] + t[GP_CONTACT_FAR - 1]);
    dg[i] = s->m[i] + c * cx;
    dg[ld + i] = s->m[i];
    dg[2 * ld + i] = s->m[i] + c * cz;
  }
}

/* The sums of the solve are kept in four partial sums (term k in lane
 * k % 4 of a flat pass, grain i in lane i % 4 of a pass over grains), added
 * in lane order at the end: a fixed order, the same bits every run and
 * every clone, which the compiler vectorises. */
GP_HOT_INLINE double lanes_sum(const double a[4]) { return (a[0] + a[1]) + (a[2] + a[3]); }

/* The pairs' part of y = (M + c C) p: y += c C_pairs p; returns p . c C_pairs p. */
GP_HOT_INLINE double apply_pairs(const gp_sim *s, double c, size_t ld, const double *restrict p,
                                 double *restrict y) {
  const double *restrict px = p, *restrict py = p + ld, *restrict pz = p + 2 * ld;
  double *restrict yx = y, *restrict yy = y + ld, *restrict yz = y + 2 * ld;
  double acc[4] = {0, 0, 0, 0};
  size_t lane = 0; /* counted across the threads' lists: the same sums on any split */
  for (int b = 0, nb = omp_get_num_threads(); b < nb; b++) { /* this evaluation's lists */
    const gp_dpair *restrict dp = s->tb[b].dp;
    const size_t nd = s->tb[b].ndp;
    for (size_t k = 0; k < nd; k++, lane++) {
      const uint32_t i = dp[k].i, j = dp[k].j;
      const double n0 = dp[k].n[0], n1 = dp[k].n[1], n2 = dp[k].n[2];
      const double u = n0 * (px[i] - px[j]) + n1 * (py[i] - py[j]) + n2 * (pz[i] - pz[j]);
      const double t = c * u;
      acc[lane & 3] += t * u;
      yx[i] += t * n0;
      yy[i] += t * n1;
      yz[i] += t * n2;
      yx[j] -= t * n0;
      yy[j] -= t * n1;
      yz[j] -= t * n2;
    }
  }
  return lanes_sum(acc);
}

/* Over the m = 3 ld entries: p = z + beta p, q = dg p; returns p . q. */
GP_HOT_INLINE double pass_direction(size_t m, double beta, const double *restrict z,
                                    const double *restrict dg, double *restrict p,
                                    double *restrict q) {
  double acc[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < m; k += 4)
    for (int l = 0; l < 4; l++) {
      p[k + l] = z[k + l] + beta * p[k + l];
      q[k + l] = dg[k + l] * p[k + l];
      acc[l] += p[k + l] * q[k + l];
    }
  return lanes_sum(acc);
}

/* The inverse of each grain's 3x3 diagonal block of M + c C. */
static void preconditioner(const gp_sim *s, double c, size_t ld, const double *restrict dg,
                           double *restrict pc) {
  const size_t n = s->n;
  double *restrict xx = pc, *restrict xy = pc + ld, *restrict xz = pc + 2 * ld;
  double *restrict yy = pc + 3 * ld, *restrict yz = pc + 4 * ld, *restrict zz = pc + 5 * ld;
  for (size_t i = 0; i < n; i++) {
    xx[i] = dg[i];
    xy[i] = 0;
    xz[i] = 0;
    yy[i] = dg[ld + i];
    yz[i] = 0;
    zz[i] = dg[2 * ld + i];
  }
  for (int b = 0, nb = omp_get_num_threads(); b < nb; b++) {
    const gp_dpair *dp = s->tb[b].dp;
    for (size_t k = 0; k < s->tb[b].ndp; k++) {
      const double *nv = dp[k].n;
      const double nn[6] = {c * nv[0] * nv[0], c * nv[0] * nv[1], c * nv[0] * nv[2],
                            c * nv[1] * nv[1], c * nv[1] * nv[2], c * nv[2] * nv[2]};
      const uint32_t ij[2] = {dp[k].i, dp[k].j};
      for (int g = 0; g < 2; g++) {
        xx[ij[g]] += nn[0];
        xy[ij[g]] += nn[1];
        xz[ij[g]] += nn[2];
        yy[ij[g]] += nn[3];
        yz[ij[g]] += nn[4];
        zz[ij[g]] += nn[5];
      }
    }
  }
  for (size_t i = 0; i < n; i++) { /* symmetric 3x3 inverse by cofactors */
    const double a = xx[i], bb = xy[i], cc = xz[i], d = yy[i], e = yz[i], f = zz[i];
    const double A = d * f - e * e, B = cc * e - bb * f, C = bb * e - cc * d;
    const double det = a * A + bb * B + cc * C, inv = 1.0 / det;
    xx[i] = A * inv;
    xy[i] = B * inv;
    xz[i] = C * inv;
    yy[i] = (a * f - cc * cc) * inv;
    yz[i] = (bb * cc - a * e) * inv;
    zz[i] = (a * d - bb * bb) * inv;
  }
}

/* Over the grains (blocks of 4, padding included): when alpha is not 0,
 * x += alpha p and r -= alpha q; then z = P r; returns r . z. */
GP_HOT_INLINE double pass_update(size_t ld, int update, double alpha, const double *restrict pc,
                                 const double *restrict p, const double *restrict q,
                                 double *restrict x, double *restrict r, double *restrict z) {
  const double *restrict xx = pc, *restrict xy = pc + ld, *restrict xz = pc + 2 * ld;
  const double *restrict yy = pc + 3 * ld, *restrict yz = pc + 4 * ld, *restrict zz = pc + 5 * ld;
  double acc[4] = {0, 0, 0, 0};
  for (size_t i0 = 0; i0 < ld; i0 += 4)
    for (int l = 0; l < 4; l++) {
      const size_t i = i0 + (size_t)l;
      if (update)
        for (int a = 0; a < 3; a++) {
          x[a * ld + i] += alpha * p[a * ld + i];
          r[a * ld + i] -= alpha * q[a * ld + i];
        }
      const double r0 = r[i], r1 = r[ld + i], r2 = r[2 * ld + i];
      const double z0 = xx[i] * r0 + xy[i] * r1 + xz[i] * r2;
      const double z1 = xy[i] * r0 + yy[i] * r1 + yz[i] * r2;
      const double z2 = xz[i] * r0 + yz[i] * r1 + zz[i] * r2;
      z[i] = z0;
      z[ld + i] = z1;
      z[2 * ld + i] = z2;
      acc[l] += r0 * z0 + r1 * z1 + r2 * z2;
    }
  return lanes_sum(acc);
}

/* The dashpot part of a record's force with the solved velocities: the
 * explicit loop used the half-step velocity, the step uses v + dv. */
static void correct_records(gp_sim *s, double gamma) {
  const double *dv = s->dm.dv;
  const size_t ld = s->dm.ld;
  for (int b = 0, nb = omp_get_num_threads(); b < nb; b++) {
    gp_tbuf *tb = &s->tb[b];
    for (size_t k = 0; k < tb->nrec; k++) {
      gp_contact *c = &tb->rec[k];
      const double *br = c->branch;
      const double len = sqrt(br[0] * br[0] + br[1] * br[1] + br[2] * br[2]);
      if (!(len > 0)) continue;
      const double nv[3] = {br[0] / len, br[1] / len, br[2] / len};
      double rel[3] = {dv[c->i], dv[ld + c->i], dv[2 * ld + c->i]};
      if (c->kind == GP_CONTACT_PAIR)
        for (int a = 0; a < 3; a++) rel[a] -= dv[a * ld + c->j];
      const double t = -gamma * (nv[0] * rel[0] + nv[1] * rel[1] + nv[2] * rel[2]);
      for (int a = 0; a < 3; a++) c->f[a] += t * nv[a];
    }
  }
}

GP_CLONES void gp_implicit_solve(gp_sim *s) {
  gp_damp *d = &s->dm;
  const size_t n = s->n, ld = d->ld, m = 3 * ld;
  const double dt = s->dt, gamma = s->p.gamma_n, c = dt * gamma;
  double *x = d->dv, *r = d->r, *z = d->z, *p = d->p, *q = d->q, *dg = d->dg;
  mass_walls(s, c, ld, dg);
  preconditioner(s, c, ld, dg, d->pc);
  const double *pc = d->pc;
  /* the stopping norm is the right-hand side's (dt f), preconditioned */
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 3; a++) r[a * ld + i] = dt * s->f[i][a];
  const double bz = pass_update(ld, 0, 0.0, pc, p, q, x, r, z);
  /* r = dt f - A x0 */
  memcpy(x, d->x0, m * sizeof *x);
  for (size_t k = 0; k < m; k++) q[k] = dg[k] * x[k];
  apply_pairs(s, c, ld, x, q);
  for (size_t k = 0; k < m; k++) r[k] -= q[k];
  double rz = pass_update(ld, 0, 0.0, pc, p, q, x, r, z);
  const double stop = GP_IMPLICIT_TOL * GP_IMPLICIT_TOL * bz;
  double beta = 0;
  int it = 0;
  memset(p, 0, m * sizeof *p);
  /* three passes an iteration: the direction with its mass-and-wall
   * product, the pairs' product, the updates of x, r and the
   * preconditioned residual */
  while (rz > stop && it < GP_IMPLICIT_MAX_ITERS) {
    const double pq = pass_direction(m, beta, z, dg, p, q) + apply_pairs(s, c, ld, p, q);
    if (!(pq > 0)) break; /* p = 0 or a non-finite state: the health check reports it */
    const double alpha = rz / pq;
    const double rz1 = pass_update(ld, 1, alpha, pc, p, q, x, r, z);
    beta = rz1 / rz;
    rz = rz1;
    it++;
  }
  d->iters_total += it;
  d->solves++;
  if (rz > stop) d->unconverged++;
  /* the effective force, and the implicit part of the piston's push */
  double pc_x = 0;
  for (size_t i = 0; i < n; i++) {
    for (int a = 0; a < 3; a++) s->f[i][a] = s->m[i] * x[a * ld + i] / dt;
    if (s->wall_touch[i][GP_CONTACT_PISTON - 1]) pc_x += -gamma * x[i];
  }
  d->piston_corr = pc_x;
  if (s->record) correct_records(s, gamma);
}
