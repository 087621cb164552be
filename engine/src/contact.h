/* contact.h: the contact law of SPEC.md ("Contact laws"), Luding (2008) as
 * MercuryDPM's LinearViscoelasticFrictionSpecies implements it: linear
 * normal spring-dashpot (not clamped), sliding spring with a first-order
 * rotation and a Coulomb cap, rolling spring with lever 2 R_eff and a cap.
 *
 * A pure function of the two bodies' kinematics and one contact's history,
 * used for grain pairs and (with the wall's velocity, zero angular velocity
 * and dist = 0) for plates and piston.  No allocation, no globals. */
#ifndef GP_CONTACT_H
#define GP_CONTACT_H

#include <math.h>

#include "sim_impl.h"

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
static inline double gp_contact_force(const gp_law *law, const double n[3], double delta,
                                      double dist, double aP, double aI, const double vP[3],
                                      const double wP[3], const double vI[3],
                                      const double wI[3], double r_eff, double mu_r,
                                      double dt, gp_hist *h, double F[3], double tP[3],
                                      double tI[3]) {
  double dv[3] = {vP[0] - vI[0], vP[1] - vI[1], vP[2] - vI[2]};
  double wPn[3], wIn[3];
  gp_cross(wP, n, wPn);
  gp_cross(wI, n, wIn);
  /* v_rel = [vP + wP x (c - xP)] - [vI + wI x (c - xI)], c - xP = -aP n, c - xI = aI n */
  double vr[3];
  for (int a = 0; a < 3; a++) vr[a] = dv[a] - aP * wPn[a] - aI * wIn[a];
  double vn = gp_dot(vr, n);
  double vt[3] = {vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2]};

  /* normal: f_n = k delta - gamma v_n, not clamped */
  double fn = law->k_n * delta - law->gamma_n * vn;
  double cap_t = law->mu_t * fabs(fn);

  /* sliding spring: xi' = v_t - [xi . (vP - vI) / dist] n  (pairs), v_t (walls) */
  double Ft[3] = {0, 0, 0};
  if (law->k_t > 0) {
    double rot = dist > 0 ? gp_dot(h->t, dv) / dist : 0.0;
    for (int a = 0; a < 3; a++) h->t[a] += dt * (vt[a] - rot * n[a]);
    double F2 = 0;
    for (int a = 0; a < 3; a++) {
      Ft[a] = -law->k_t * h->t[a] - law->gamma_t * vt[a];
      F2 += Ft[a] * Ft[a];
    }
    if (F2 > cap_t * cap_t) {
      double sc = cap_t / sqrt(F2);
      for (int a = 0; a < 3; a++) {
        Ft[a] *= sc;
        h->t[a] = -(Ft[a] + law->gamma_t * vt[a]) / law->k_t;
      }
    }
  } else if (law->gamma_t > 0) {
    double F2 = 0;
    for (int a = 0; a < 3; a++) {
      Ft[a] = -law->gamma_t * vt[a];
      F2 += Ft[a] * Ft[a];
    }
    if (F2 > cap_t * cap_t) {
      double sc = cap_t / sqrt(F2);
      for (int a = 0; a < 3; a++) Ft[a] *= sc;
    }
  }
  for (int a = 0; a < 3; a++) F[a] = fn * n[a] + Ft[a];

  /* torques of the contact force: (c - xP) x F = -aP n x Ft; (c - xI) x (-F) = -aI n x Ft */
  double nFt[3];
  gp_cross(n, Ft, nFt);
  for (int a = 0; a < 3; a++) {
    tP[a] = -aP * nFt[a];
    tI[a] = -aI * nFt[a];
  }

  /* rolling: v_r = -d n x (wP - wI), d = 2 R_eff; torque d n x F_r on P, opposite on I */
  if (law->k_r > 0 || law->gamma_r > 0) {
    double d = 2.0 * r_eff;
    double dw[3] = {wP[0] - wI[0], wP[1] - wI[1], wP[2] - wI[2]};
    double ndw[3];
    gp_cross(n, dw, ndw);
    double vrol[3] = {-d * ndw[0], -d * ndw[1], -d * ndw[2]};
    double cap_r = mu_r * fabs(fn);
    double Fr[3];
    double F2 = 0;
    if (law->k_r > 0) {
      double rot = dist > 0 ? gp_dot(h->r, dv) / dist : 0.0;
      for (int a = 0; a < 3; a++) h->r[a] += dt * (vrol[a] - rot * n[a]);
    }
    for (int a = 0; a < 3; a++) {
      Fr[a] = -law->k_r * h->r[a] - law->gamma_r * vrol[a];
      F2 += Fr[a] * Fr[a];
    }
    if (F2 > cap_r * cap_r) {
      double sc = cap_r / sqrt(F2);
      for (int a = 0; a < 3; a++) {
        Fr[a] *= sc;
        if (law->k_r > 0) h->r[a] = -(Fr[a] + law->gamma_r * vrol[a]) / law->k_r;
      }
    }
    double nFr[3];
    gp_cross(n, Fr, nFr);
    for (int a = 0; a < 3; a++) {
      tP[a] += d * nFr[a];
      tI[a] -= d * nFr[a];
    }
  }
  return fn;
}

#endif
