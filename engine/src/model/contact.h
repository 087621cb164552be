/* model/contact.h: the contact law of docs/physics.md ("Contact laws"), Luding (2008) as
 * MercuryDPM's LinearViscoelasticFrictionSpecies implements it: linear
 * normal spring-dashpot (not clamped), sliding spring with a first-order
 * rotation and a Coulomb cap, rolling spring with lever 2 R_eff and a cap.
 *
 * A pure function of the two bodies' kinematics and one contact's history,
 * used for grain pairs and (with the wall's velocity, zero angular velocity
 * and dist = 0) for plates and piston.  No allocation, no globals.
 *
 * This is the hot loop of the engine (docs/performance.md): it is always
 * inlined, so that the wall calls (constant normal, w_I = 0, no rotation)
 * fold their constants, and it is written to use few operations: the two
 * cross products of v_rel are one, (aP w_P + aI w_I) x n; the torques of the
 * sliding and rolling forces are one cross product each grain; the spring
 * reset at the cap scales the spring instead of dividing by k when the
 * dashpot is off (gamma = 0, the defaults), and the caller may pass 1/dist
 * (gp_contact_law) where it has it. */
#ifndef GP_CONTACT_H
#define GP_CONTACT_H

#include <math.h>

/* History of one contact: sliding spring xi_t and rolling spring xi_r.
 * Kept per pair in the neighbour list and per grain and wall in the sim
 * (model/state.h); the law reads and updates it and nothing else. */
typedef struct gp_hist {
  double t[3];
  double r[3];
} gp_hist;

#if defined(__GNUC__)
#define GP_HOT_INLINE static inline __attribute__((always_inline))
#else
#define GP_HOT_INLINE static inline
#endif

/* A hot function compiled for the baseline and for AVX2 and AVX-512
 * machines, chosen at load time (GCC target_clones); its GP_HOT_INLINE
 * helpers are compiled into each version.  Every version gives the same
 * bits: the operations are IEEE ones lane by lane, in the same order, with
 * no contraction into FMA (ISO C mode: -ffp-contract=off). */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    __GNUC__ >= 11
#define GP_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define GP_CLONES
#endif

typedef struct gp_law {
  double k_n, gamma_n;
  double k_t, gamma_t, mu_t;
  double k_r, gamma_r;
} gp_law;

static inline void gp_cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double gp_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The law with 1/|x_P - x_I| given (inv_dist = 0 for a wall: no spring
 * rotation).  Otherwise as gp_contact_force. */
GP_HOT_INLINE double gp_contact_law(const gp_law *law, const double n[3], double delta,
                                    double inv_dist, double aP, double aI,
                                    const double vP[3], const double wP[3],
                                    const double vI[3], const double wI[3], double r_eff,
                                    double mu_r, double dt, gp_hist *h, double F[3],
                                    double tP[3], double tI[3]) {
  const double dv[3] = {vP[0] - vI[0], vP[1] - vI[1], vP[2] - vI[2]};
  /* v_rel = [vP + wP x (c - xP)] - [vI + wI x (c - xI)], c - xP = -aP n, c - xI = aI n,
   * i.e. dv - (aP wP + aI wI) x n */
  const double ws[3] = {aP * wP[0] + aI * wI[0], aP * wP[1] + aI * wI[1],
                        aP * wP[2] + aI * wI[2]};
  double wsn[3];
  gp_cross(ws, n, wsn);
  const double vr[3] = {dv[0] - wsn[0], dv[1] - wsn[1], dv[2] - wsn[2]};
  const double vn = gp_dot(vr, n);
  const double vt[3] = {vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2]};

  /* normal: f_n = k delta - gamma v_n, not clamped */
  const double fn = law->k_n * delta - law->gamma_n * vn;
  const double afn = fabs(fn);

  /* sliding spring: xi' = v_t - [xi . (vP - vI) / dist] n  (pairs), v_t (walls) */
  double Ft[3] = {0, 0, 0};
  if (law->k_t > 0) {
    const double cap_t = law->mu_t * afn;
    const double rot = gp_dot(h->t, dv) * inv_dist;
    double F2 = 0;
    for (int a = 0; a < 3; a++) {
      h->t[a] += dt * (vt[a] - rot * n[a]);
      Ft[a] = -law->k_t * h->t[a] - law->gamma_t * vt[a];
      F2 += Ft[a] * Ft[a];
    }
    if (F2 > cap_t * cap_t) { /* slip: F_t at the cap, spring reset to -(F_t + gamma_t v_t)/k_t */
      const double sc = cap_t / sqrt(F2);
      for (int a = 0; a < 3; a++) Ft[a] *= sc;
      if (law->gamma_t == 0) {
        for (int a = 0; a < 3; a++) h->t[a] *= sc;
      } else {
        for (int a = 0; a < 3; a++) h->t[a] = -(Ft[a] + law->gamma_t * vt[a]) / law->k_t;
      }
    }
  } else if (law->gamma_t > 0) {
    const double cap_t = law->mu_t * afn;
    double F2 = 0;
    for (int a = 0; a < 3; a++) {
      Ft[a] = -law->gamma_t * vt[a];
      F2 += Ft[a] * Ft[a];
    }
    if (F2 > cap_t * cap_t) {
      const double sc = cap_t / sqrt(F2);
      for (int a = 0; a < 3; a++) Ft[a] *= sc;
    }
  }
  for (int a = 0; a < 3; a++) F[a] = fn * n[a] + Ft[a];

  /* rolling: v_r = -d n x (wP - wI), d = 2 R_eff; force F_r with the sliding spring's rules */
  double Fr[3] = {0, 0, 0};
  const double d = 2.0 * r_eff;
  if (law->k_r > 0 || law->gamma_r > 0) {
    const double dw[3] = {wP[0] - wI[0], wP[1] - wI[1], wP[2] - wI[2]};
    double ndw[3];
    gp_cross(n, dw, ndw);
    const double vrol[3] = {-d * ndw[0], -d * ndw[1], -d * ndw[2]};
    const double cap_r = mu_r * afn;
    if (law->k_r > 0) {
      const double rot = gp_dot(h->r, dv) * inv_dist;
      for (int a = 0; a < 3; a++) h->r[a] += dt * (vrol[a] - rot * n[a]);
    }
    double F2 = 0;
    for (int a = 0; a < 3; a++) {
      Fr[a] = -law->k_r * h->r[a] - law->gamma_r * vrol[a];
      F2 += Fr[a] * Fr[a];
    }
    if (F2 > cap_r * cap_r) {
      const double sc = cap_r / sqrt(F2);
      for (int a = 0; a < 3; a++) Fr[a] *= sc;
      if (law->k_r > 0) {
        if (law->gamma_r == 0) {
          for (int a = 0; a < 3; a++) h->r[a] *= sc;
        } else {
          for (int a = 0; a < 3; a++) h->r[a] = -(Fr[a] + law->gamma_r * vrol[a]) / law->k_r;
        }
      }
    }
  }

  /* torques: the contact force F = f_n n + F_t at c gives (c - xP) x F = -aP n x F_t on P and
   * (c - xI) x (-F) = -aI n x F_t on I; the rolling force d n x F_r on P, the opposite on I */
  const double qP[3] = {d * Fr[0] - aP * Ft[0], d * Fr[1] - aP * Ft[1], d * Fr[2] - aP * Ft[2]};
  const double qI[3] = {-aI * Ft[0] - d * Fr[0], -aI * Ft[1] - d * Fr[1],
                        -aI * Ft[2] - d * Fr[2]};
  gp_cross(n, qP, tP);
  gp_cross(n, qI, tI);
  return fn;
}

/* One contact between P and I.
 *   n      unit normal from I to P
 *   delta  overlap (> 0)
 *   dist   |x_P - x_I| for a pair; 0 for a wall (no spring rotation, xi' = v_t)
 *   aP, aI lever arms R - delta/2 from each centre to the contact point
 *   vP,wP,vI,wI velocities and angular velocities (wall: its velocity, w = 0)
 *   r_eff  effective radius (wall: R_P); mu_r the rolling cap (walls: 1)
 *   h      the contact's history, advanced by dt
 * Out: F the force on P (I feels -F), tP and tI the torques on P and I.
 * Returns f_n (for the friction caps' |f_n| and diagnostics). */
GP_HOT_INLINE double gp_contact_force(const gp_law *law, const double n[3], double delta,
                                      double dist, double aP, double aI, const double vP[3],
                                      const double wP[3], const double vI[3],
                                      const double wI[3], double r_eff, double mu_r,
                                      double dt, gp_hist *h, double F[3], double tP[3],
                                      double tI[3]) {
  return gp_contact_law(law, n, delta, dist > 0 ? 1.0 / dist : 0.0, aP, aI, vP, wP, vI, wI,
                        r_eff, mu_r, dt, h, F, tP, tI);
}

/* ---- the same law for a block of grain pairs, structure of arrays ----
 *
 * The force loop gathers up to GP_BLOCK touching pairs, runs this kernel,
 * then scatters forces and histories back in pair order (so the per-grain
 * sums are added in the same order as one pair at a time).  The kernel is
 * gp_contact_law operation for operation, with the cap's branch replaced by
 * a scale of 1 (x * 1.0 == x), so it gives the same bits; written as one
 * loop over the block so that the compiler vectorises it across pairs.  It
 * covers the defaults (k_t, k_r > 0, gamma_t = gamma_r = 0, see
 * gp_law_blockable); other laws take gp_contact_law pair by pair. */
/* 64: the vector loops' scalar remainders (up to 7 lanes) weigh half as
 * much as in blocks of 32, 1.035x on one thread (docs/performance.md). */
#define GP_BLOCK 64

typedef struct gp_pair_block {
  /* in: branch d = x_P - x_I (minimum image), radii, dv = v_P - v_I, spins */
  double dx[GP_BLOCK], dy[GP_BLOCK], dz[GP_BLOCK], ri[GP_BLOCK], rj[GP_BLOCK];
  double dvx[GP_BLOCK], dvy[GP_BLOCK], dvz[GP_BLOCK];
  double wPx[GP_BLOCK], wPy[GP_BLOCK], wPz[GP_BLOCK];
  double wIx[GP_BLOCK], wIy[GP_BLOCK], wIz[GP_BLOCK];
  /* in and out: the sliding and rolling springs */
  double htx[GP_BLOCK], hty[GP_BLOCK], htz[GP_BLOCK];
  double hrx[GP_BLOCK], hry[GP_BLOCK], hrz[GP_BLOCK];
  /* out: force on P, torques on P and I, overlap, normal, lever arm of P, and the
   * overlap as a fraction of the smaller diameter */
  double Fx[GP_BLOCK], Fy[GP_BLOCK], Fz[GP_BLOCK];
  double tPx[GP_BLOCK], tPy[GP_BLOCK], tPz[GP_BLOCK];
  double tIx[GP_BLOCK], tIy[GP_BLOCK], tIz[GP_BLOCK];
  double delta[GP_BLOCK], nx[GP_BLOCK], ny[GP_BLOCK], nz[GP_BLOCK], aP[GP_BLOCK];
  double ov[GP_BLOCK];
} gp_pair_block;

/* Whether gp_contact_block applies to this law. */
static inline int gp_law_blockable(const gp_law *law) {
  return law->k_t > 0 && law->k_r > 0 && law->gamma_t == 0 && law->gamma_r == 0;
}

/* The law for one contact of a block kernel, lane by lane: gp_contact_law
 * operation for operation, with the caps' branches replaced by a scale of
 * 1 (x * 1.0 == x), so it gives the same bits.  mu_t the sliding cap
 * (law->mu_t for a pair, the wall's own for a wall), n the unit normal, delta
 * the overlap, aP, aI the lever arms, d = 2 R_eff the rolling lever, inv =
 * 1/dist (0 for a wall: no spring rotation), dv = v_P - v_I, wP, wI the
 * spins; the springs ht, hr are advanced; out: the force F on P, the
 * torques tP, tI. */
/* A tangential spring of gp_contact_lane, sliding (u the sliding velocity)
 * or rolling (u the rolling one): the history h turned with the contact
 * (the rotation read off dv, inv = 1/|d|) and grown by dt u, the force
 * -k h - gamma u, and both scaled to the Coulomb cap when it exceeds it. */
GP_HOT_INLINE void gp_capped_spring(double k, double gamma, double cap, double dt, double inv,
                                    double nx, double ny, double nz, const double dv[3],
                                    const double u[3], double h[3], double Fo[3]) {
  double hx = h[0], hy = h[1], hz = h[2];
  const double rot = (hx * dv[0] + hy * dv[1] + hz * dv[2]) * inv;
  hx += dt * (u[0] - rot * nx);
  hy += dt * (u[1] - rot * ny);
  hz += dt * (u[2] - rot * nz);
  double Fx = -k * hx - gamma * u[0], Fy = -k * hy - gamma * u[1], Fz = -k * hz - gamma * u[2];
  /* (0 + a) + b + c of gp_contact_law is a + b + c: a = Fx^2 >= 0 */
  const double F2 = Fx * Fx + Fy * Fy + Fz * Fz;
  const int slip = F2 > cap * cap;
  const double sq = sqrt(slip ? F2 : 1.0), sc0 = cap / sq, sc = slip ? sc0 : 1.0;
  Fo[0] = Fx * sc;
  Fo[1] = Fy * sc;
  Fo[2] = Fz * sc;
  h[0] = hx * sc;
  h[1] = hy * sc;
  h[2] = hz * sc;
}

GP_HOT_INLINE void gp_contact_lane(const gp_law *law, double mu_t, double mu_r, double dt,
                                   double nx, double ny, double nz, double delta, double aP,
                                   double aI, double d, double inv, const double dv[3],
                                   const double wP[3], const double wI[3], double ht[3],
                                   double hr[3], double F[3], double tP[3], double tI[3]) {
  const double k_n = law->k_n, gamma_n = law->gamma_n, k_t = law->k_t;
  const double k_r = law->k_r, gamma_t = law->gamma_t, gamma_r = law->gamma_r;
  const double dvx = dv[0], dvy = dv[1], dvz = dv[2];
  const double wPx = wP[0], wPy = wP[1], wPz = wP[2];
  const double wIx = wI[0], wIy = wI[1], wIz = wI[2];
  /* v_rel = dv - (aP wP + aI wI) x n */
  const double wsx = aP * wPx + aI * wIx, wsy = aP * wPy + aI * wIy, wsz = aP * wPz + aI * wIz;
  const double vrx = dvx - (wsy * nz - wsz * ny), vry = dvy - (wsz * nx - wsx * nz),
               vrz = dvz - (wsx * ny - wsy * nx);
  const double vn = vrx * nx + vry * ny + vrz * nz;
  const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
  const double fn = k_n * delta - gamma_n * vn;
  const double afn = fabs(fn);
  /* sliding */
  double Ft[3];
  const double vt[3] = {vtx, vty, vtz};
  gp_capped_spring(k_t, gamma_t, mu_t * afn, dt, inv, nx, ny, nz, dv, vt, ht, Ft);
  const double Ftx = Ft[0], Fty = Ft[1], Ftz = Ft[2];
  F[0] = fn * nx + Ftx;
  F[1] = fn * ny + Fty;
  F[2] = fn * nz + Ftz;
  /* rolling */
  const double dwx = wPx - wIx, dwy = wPy - wIy, dwz = wPz - wIz;
  const double vrol[3] = {-d * (ny * dwz - nz * dwy), -d * (nz * dwx - nx * dwz),
                          -d * (nx * dwy - ny * dwx)};
  double Fr[3];
  gp_capped_spring(k_r, gamma_r, mu_r * afn, dt, inv, nx, ny, nz, dv, vrol, hr, Fr);
  const double Frx = Fr[0], Fry = Fr[1], Frz = Fr[2];
  /* torques, as gp_contact_law */
  const double qPx = d * Frx - aP * Ftx, qPy = d * Fry - aP * Fty, qPz = d * Frz - aP * Ftz;
  const double qIx = -aI * Ftx - d * Frx, qIy = -aI * Fty - d * Fry, qIz = -aI * Ftz - d * Frz;
  tP[0] = ny * qPz - nz * qPy;
  tP[1] = nz * qPx - nx * qPz;
  tP[2] = nx * qPy - ny * qPx;
  tI[0] = ny * qIz - nz * qIy;
  tI[1] = nz * qIx - nx * qIz;
  tI[2] = nx * qIy - ny * qIx;
}

/* Pairs 0..nb-1 of b, all touching (|d| < ri + rj); mu_r the rolling cap. */
GP_HOT_INLINE void gp_contact_block(const gp_law *law, double mu_r, double dt, int nb,
                                    gp_pair_block *restrict b) {
  for (int e = 0; e < nb; e++) {
    const double dx = b->dx[e], dy = b->dy[e], dz = b->dz[e];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double ri = b->ri[e], rj = b->rj[e], rs = ri + rj;
    const double dist = sqrt(r2), delta = rs - dist, inv = 1.0 / dist;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double aP = ri - 0.5 * delta, aI = rj - 0.5 * delta;
    const double reff = ri * rj / rs;
    const double dv[3] = {b->dvx[e], b->dvy[e], b->dvz[e]};
    const double wP[3] = {b->wPx[e], b->wPy[e], b->wPz[e]};
    const double wI[3] = {b->wIx[e], b->wIy[e], b->wIz[e]};
    double ht[3] = {b->htx[e], b->hty[e], b->htz[e]};
    double hr[3] = {b->hrx[e], b->hry[e], b->hrz[e]};
    double F[3], tP[3], tI[3];
    gp_contact_lane(law, law->mu_t, mu_r, dt, nx, ny, nz, delta, aP, aI, 2.0 * reff, inv, dv,
                    wP, wI, ht, hr, F, tP, tI);
    b->Fx[e] = F[0];
    b->Fy[e] = F[1];
    b->Fz[e] = F[2];
    b->tPx[e] = tP[0];
    b->tPy[e] = tP[1];
    b->tPz[e] = tP[2];
    b->tIx[e] = tI[0];
    b->tIy[e] = tI[1];
    b->tIz[e] = tI[2];
    b->htx[e] = ht[0];
    b->hty[e] = ht[1];
    b->htz[e] = ht[2];
    b->hrx[e] = hr[0];
    b->hry[e] = hr[1];
    b->hrz[e] = hr[2];
    b->delta[e] = delta;
    b->nx[e] = nx;
    b->ny[e] = ny;
    b->nz[e] = nz;
    b->aP[e] = aP;
    b->ov[e] = delta / (2.0 * (ri < rj ? ri : rj));
  }
}

/* ---- the same law for a block of wall contacts ----
 *
 * gp_contact_law as wall_contact (model/forces.c) calls it, for a block of
 * grains touching a plate, the piston or the far wall, through the same
 * lane as the pairs: the same bits, vectorised across the block.  For the
 * laws gp_law_blockable takes. */
typedef struct gp_wall_block {
  /* in: wall normal (into the cell), overlap, lever arm R - delta/2, R */
  double nx[GP_BLOCK], ny[GP_BLOCK], nz[GP_BLOCK], delta[GP_BLOCK], aP[GP_BLOCK], r[GP_BLOCK];
  /* in: the sliding friction of the wall (the plates' mu_t_wall, the piston's and far
   * wall's mu_t_piston) */
  double mu[GP_BLOCK];
  /* in: the grain's velocity less the wall's, and its spin */
  double dvx[GP_BLOCK], dvy[GP_BLOCK], dvz[GP_BLOCK];
  double wx[GP_BLOCK], wy[GP_BLOCK], wz[GP_BLOCK];
  /* in and out: the sliding and rolling springs */
  double htx[GP_BLOCK], hty[GP_BLOCK], htz[GP_BLOCK];
  double hrx[GP_BLOCK], hry[GP_BLOCK], hrz[GP_BLOCK];
  /* out: force and torque on the grain */
  double Fx[GP_BLOCK], Fy[GP_BLOCK], Fz[GP_BLOCK];
  double tx[GP_BLOCK], ty[GP_BLOCK], tz[GP_BLOCK];
} gp_wall_block;

/* Contacts 0..nb-1 of b, all touching; mu_r the walls' rolling cap, b->mu
 * each contact's sliding cap (law->mu_t is not read).  The wall's side of
 * gp_contact_law's arguments: lever arm and spin 0, inv_dist 0, r_eff = R
 * (the same constants, so the compiler folds them alike). */
GP_HOT_INLINE void gp_wall_block_law(const gp_law *law, double mu_r, double dt, int nb,
                                     gp_wall_block *restrict b) {
  static const double still[3] = {0, 0, 0};
  for (int e = 0; e < nb; e++) {
    const double dv[3] = {b->dvx[e], b->dvy[e], b->dvz[e]};
    const double wP[3] = {b->wx[e], b->wy[e], b->wz[e]};
    double ht[3] = {b->htx[e], b->hty[e], b->htz[e]};
    double hr[3] = {b->hrx[e], b->hry[e], b->hrz[e]};
    double F[3], tP[3], tI[3];
    gp_contact_lane(law, b->mu[e], mu_r, dt, b->nx[e], b->ny[e], b->nz[e], b->delta[e],
                    b->aP[e], 0.0, 2.0 * b->r[e], 0.0, dv, wP, still, ht, hr, F, tP, tI);
    b->Fx[e] = F[0];
    b->Fy[e] = F[1];
    b->Fz[e] = F[2];
    b->tx[e] = tP[0];
    b->ty[e] = tP[1];
    b->tz[e] = tP[2];
    b->htx[e] = ht[0];
    b->hty[e] = ht[1];
    b->htz[e] = ht[2];
    b->hrx[e] = hr[0];
    b->hry[e] = hr[1];
    b->hrz[e] = hr[2];
  }
}

#endif
