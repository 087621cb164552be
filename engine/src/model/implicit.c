/* model/implicit.c: the implicit_damping integrator's solve (issue 11,
 * docs/physics.md "Implicit damping").
 *
 * Velocity Verlet kicks every grain by dt f / m per step, f with the
 * normal dashpots -gamma_n (v_rel . n) n at the half-step velocity.  Its
 * dashpot bound (gamma_n dt / m_eff < 2) is what limits dt for the SPEC's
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
#include <string.h>

#include "grainpress/alloc.h"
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
  d->x0 = d->dg = d->dv = d->r = d->z = d->p = d->q = NULL;
  d->pc = NULL;
  d->n = 0;
}

void gp_implicit_prepare(gp_sim *s) {
  gp_damp *d = &s->dm;
  if (d->x0 && d->n == s->n) return;
  gp_implicit_free(s);
  size_t m = s->n ? s->n : 1;
  d->n = s->n;
  d->x0 = gp_calloc(m, sizeof *d->x0, "implicit guess");
  d->dg = gp_calloc(m, sizeof *d->dg, "implicit diagonal");
  d->dv = gp_calloc(m, sizeof *d->dv, "implicit solution");
  d->r = gp_calloc(m, sizeof *d->r, "implicit residual");
  d->z = gp_calloc(m, sizeof *d->z, "implicit preconditioned residual");
  d->p = gp_calloc(m, sizeof *d->p, "implicit direction");
  d->q = gp_calloc(m, sizeof *d->q, "implicit product");
  d->pc = gp_calloc(m, sizeof *d->pc, "implicit preconditioner");
}

/* The diagonal of M + c C's wall and mass part per grain: m + c (plates
 * touched) on z, m + c (end walls touched) on x, m on y. */
static void mass_walls(const gp_sim *s, double c, double (*dg)[3]) {
  for (size_t i = 0; i < s->n; i++) {
    const unsigned char *t = s->wall_touch[i];
    const double cz = (double)(t[GP_CONTACT_BOTTOM - 1] + t[GP_CONTACT_TOP - 1]);
    const double cx = (double)(t[GP_CONTACT_PISTON - 1] + t[GP_CONTACT_FAR - 1]);
    dg[i][0] = s->m[i] + c * cx;
    dg[i][1] = s->m[i];
    dg[i][2] = s->m[i] + c * cz;
  }
}

/* The sums of the solve are kept in four partial sums, term k in lane
 * k % 4, added in lane order at the end: a fixed order (the same bits
 * every run and every clone), which the compiler may vectorise. */
GP_HOT_INLINE double lanes_sum(const double a[4]) { return (a[0] + a[1]) + (a[2] + a[3]); }

/* The pairs' part of y = (M + c C) p: y += c C_pairs p; returns p . c C_pairs p. */
GP_HOT_INLINE double apply_pairs(const gp_sim *s, double c, const double (*restrict p)[3],
                                 double (*restrict y)[3]) {
  double acc[4] = {0, 0, 0, 0};
  for (int b = 0; b < s->ntb; b++) {
    const gp_dpair *restrict dp = s->tb[b].dp;
    const size_t nd = s->tb[b].ndp;
    for (size_t k = 0; k < nd; k++) {
      const uint32_t i = dp[k].i, j = dp[k].j;
      const double n0 = dp[k].n[0], n1 = dp[k].n[1], n2 = dp[k].n[2];
      const double u = n0 * (p[i][0] - p[j][0]) + n1 * (p[i][1] - p[j][1]) +
                       n2 * (p[i][2] - p[j][2]);
      const double t = c * u;
      acc[k & 3] += t * u;
      y[i][0] += t * n0;
      y[i][1] += t * n1;
      y[i][2] += t * n2;
      y[j][0] -= t * n0;
      y[j][1] -= t * n1;
      y[j][2] -= t * n2;
    }
  }
  return lanes_sum(acc);
}

/* Over the m = 3n entries: p = z + beta p, q = dg p; returns p . q. */
GP_HOT_INLINE double pass_direction(size_t m, double beta, const double *restrict z,
                                    const double *restrict dg, double *restrict p,
                                    double *restrict q) {
  double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
  size_t k = 0;
  for (; k + 4 <= m; k += 4) {
    p[k] = z[k] + beta * p[k];
    p[k + 1] = z[k + 1] + beta * p[k + 1];
    p[k + 2] = z[k + 2] + beta * p[k + 2];
    p[k + 3] = z[k + 3] + beta * p[k + 3];
    q[k] = dg[k] * p[k];
    q[k + 1] = dg[k + 1] * p[k + 1];
    q[k + 2] = dg[k + 2] * p[k + 2];
    q[k + 3] = dg[k + 3] * p[k + 3];
    a0 += p[k] * q[k];
    a1 += p[k + 1] * q[k + 1];
    a2 += p[k + 2] * q[k + 2];
    a3 += p[k + 3] * q[k + 3];
  }
  for (; k < m; k++) {
    p[k] = z[k] + beta * p[k];
    q[k] = dg[k] * p[k];
    a0 += p[k] * q[k];
  }
  const double a[4] = {a0, a1, a2, a3};
  return lanes_sum(a);
}

/* The inverse of each grain's 3x3 diagonal block of M + c C. */
static void preconditioner(const gp_sim *s, double c, const double (*dg)[3], double (*pc)[6]) {
  const size_t n = s->n;
  for (size_t i = 0; i < n; i++) {
    pc[i][0] = dg[i][0]; /* xx */
    pc[i][1] = 0;        /* xy */
    pc[i][2] = 0;        /* xz */
    pc[i][3] = dg[i][1]; /* yy */
    pc[i][4] = 0;        /* yz */
    pc[i][5] = dg[i][2]; /* zz */
  }
  for (int b = 0; b < s->ntb; b++) {
    const gp_dpair *dp = s->tb[b].dp;
    for (size_t k = 0; k < s->tb[b].ndp; k++) {
      const double *nv = dp[k].n;
      const double nn[6] = {c * nv[0] * nv[0], c * nv[0] * nv[1], c * nv[0] * nv[2],
                            c * nv[1] * nv[1], c * nv[1] * nv[2], c * nv[2] * nv[2]};
      for (int e = 0; e < 6; e++) {
        pc[dp[k].i][e] += nn[e];
        pc[dp[k].j][e] += nn[e];
      }
    }
  }
  for (size_t i = 0; i < n; i++) { /* symmetric 3x3 inverse by cofactors */
    const double a = pc[i][0], bb = pc[i][1], cc = pc[i][2], d = pc[i][3], e = pc[i][4],
                 f = pc[i][5];
    const double A = d * f - e * e, B = cc * e - bb * f, C = bb * e - cc * d;
    const double det = a * A + bb * B + cc * C, inv = 1.0 / det;
    pc[i][0] = A * inv;
    pc[i][1] = B * inv;
    pc[i][2] = C * inv;
    pc[i][3] = (a * f - cc * cc) * inv;
    pc[i][4] = (bb * cc - a * e) * inv;
    pc[i][5] = (a * d - bb * bb) * inv;
  }
}

/* z = P r for one grain. */
GP_HOT_INLINE void precondition1(const double P[6], const double r[3], double z[3]) {
  z[0] = P[0] * r[0] + P[1] * r[1] + P[2] * r[2];
  z[1] = P[1] * r[0] + P[3] * r[1] + P[4] * r[2];
  z[2] = P[2] * r[0] + P[4] * r[1] + P[5] * r[2];
}

/* Over the grains: x += alpha p, r -= alpha q, z = P r; returns r . z. */
GP_HOT_INLINE double pass_update(size_t n, double alpha, const double (*restrict pc)[6],
                                 const double (*restrict p)[3], const double (*restrict q)[3],
                                 double (*restrict x)[3], double (*restrict r)[3],
                                 double (*restrict z)[3]) {
  double acc[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < n; i++) {
    for (int a = 0; a < 3; a++) {
      x[i][a] += alpha * p[i][a];
      r[i][a] -= alpha * q[i][a];
    }
    precondition1(pc[i], r[i], z[i]);
    acc[i & 3] += r[i][0] * z[i][0] + r[i][1] * z[i][1] + r[i][2] * z[i][2];
  }
  return lanes_sum(acc);
}

/* z = P r over the grains; returns r . z. */
GP_HOT_INLINE double pass_precondition(size_t n, const double (*restrict pc)[6],
                                       const double (*restrict r)[3], double (*restrict z)[3]) {
  double acc[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < n; i++) {
    precondition1(pc[i], r[i], z[i]);
    acc[i & 3] += r[i][0] * z[i][0] + r[i][1] * z[i][1] + r[i][2] * z[i][2];
  }
  return lanes_sum(acc);
}

/* The dashpot part of a record's force with the solved velocities: the
 * explicit loop used the half-step velocity, the step uses v + dv. */
static void correct_records(gp_sim *s, double gamma) {
  const double (*dv)[3] = (const double (*)[3])s->dm.dv;
  for (int b = 0; b < s->ntb; b++) {
    gp_tbuf *tb = &s->tb[b];
    for (size_t k = 0; k < tb->nrec; k++) {
      gp_contact *c = &tb->rec[k];
      const double *br = c->branch;
      const double len = sqrt(br[0] * br[0] + br[1] * br[1] + br[2] * br[2]);
      if (!(len > 0)) continue;
      const double nv[3] = {br[0] / len, br[1] / len, br[2] / len};
      double rel[3] = {dv[c->i][0], dv[c->i][1], dv[c->i][2]};
      if (c->kind == GP_CONTACT_PAIR)
        for (int a = 0; a < 3; a++) rel[a] -= dv[c->j][a];
      const double t = -gamma * (nv[0] * rel[0] + nv[1] * rel[1] + nv[2] * rel[2]);
      for (int a = 0; a < 3; a++) c->f[a] += t * nv[a];
    }
  }
}

GP_CLONES void gp_implicit_solve(gp_sim *s) {
  gp_damp *d = &s->dm;
  const size_t n = s->n, m = 3 * n;
  const double dt = s->dt, gamma = s->p.gamma_n, c = dt * gamma;
  double (*x)[3] = d->dv, (*r)[3] = d->r, (*z)[3] = d->z, (*p)[3] = d->p, (*q)[3] = d->q;
  double (*dg)[3] = d->dg;
  mass_walls(s, c, dg);
  preconditioner(s, c, (const double (*)[3])dg, d->pc);
  const double (*pc)[6] = (const double (*)[6])d->pc;
  /* the stopping norm is the right-hand side's (dt f), preconditioned */
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 3; a++) r[i][a] = dt * s->f[i][a];
  const double bz = pass_precondition(n, pc, (const double (*)[3])r, z);
  /* r = dt f - A x0 */
  memcpy(x, d->x0, n * sizeof *x);
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 3; a++) q[i][a] = dg[i][a] * x[i][a];
  apply_pairs(s, c, (const double (*)[3])x, q);
  for (size_t i = 0; i < n; i++)
    for (int a = 0; a < 3; a++) r[i][a] -= q[i][a];
  double rz = pass_precondition(n, pc, (const double (*)[3])r, z);
  const double stop = GP_IMPLICIT_TOL * GP_IMPLICIT_TOL * bz;
  double beta = 0;
  int it = 0;
  memset(p, 0, n * sizeof *p);
  /* three passes an iteration: the direction with its mass-and-wall
   * product, the pairs' product, the updates of x, r and the
   * preconditioned residual */
  while (rz > stop && it < GP_IMPLICIT_MAX_ITERS) {
    const double pq = pass_direction(m, beta, &z[0][0], &dg[0][0], &p[0][0], &q[0][0]) +
                      apply_pairs(s, c, (const double (*)[3])p, q);
    if (!(pq > 0)) break; /* p = 0 or a non-finite state: the health check reports it */
    const double alpha = rz / pq;
    const double rz1 = pass_update(n, alpha, pc, (const double (*)[3])p,
                                   (const double (*)[3])q, x, r, z);
    beta = rz1 / rz;
    rz = rz1;
    it++;
  }
  d->iters = it;
  d->iters_total += it;
  d->solves++;
  if (rz > stop) d->unconverged++;
  /* the effective force, and the implicit part of the piston's push */
  double pc_x = 0;
  for (size_t i = 0; i < n; i++) {
    for (int a = 0; a < 3; a++) s->f[i][a] = s->m[i] * x[i][a] / dt;
    if (s->wall_touch[i][GP_CONTACT_PISTON - 1]) pc_x += -gamma * x[i][0];
  }
  d->piston_corr = pc_x;
  if (s->record) correct_records(s, gamma);
}
