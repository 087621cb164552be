/* The block kernel of the force loop (contact.h gp_contact_block) against
 * the pair-at-a-time law gp_contact_law: the same bits for force, torques
 * and both springs, on random pair kinematics and histories that stick, slip
 * and roll at the cap, in blocks of every size 1..GP_BLOCK; and
 * gp_law_blockable refuses the laws the kernel does not cover. */
#include <gsl/gsl_rng.h>
#include <math.h>
#include <string.h>

#include "contact.h"
#include "gp_test.h"

static double urand(gsl_rng *r, double a, double b) { return a + (b - a) * gsl_rng_uniform(r); }

static int same(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

int main(void) {
  gp_law law = {1e5, 1e3, 8e4, 0, 0.4, 8e4, 0};
  const double mu_r = 1e-3, dt = 5e-5;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 7);
  CHECK(gp_law_blockable(&law));
  int nslip = 0, nstick = 0, nroll = 0, nfree = 0, bad = 0;
  for (int nb = 1; nb <= GP_BLOCK; nb++) {
    gp_pair_block B;
    double vP[GP_BLOCK][3], vI[GP_BLOCK][3], wP[GP_BLOCK][3], wI[GP_BLOCK][3];
    gp_hist h[GP_BLOCK];
    for (int e = 0; e < nb; e++) {
      double ri = urand(rng, 0.25, 0.5), rj = urand(rng, 0.25, 0.5);
      double n[3] = {urand(rng, -1, 1), urand(rng, -1, 1), urand(rng, -1, 1)};
      double nn = sqrt(gp_dot(n, n));
      double dist = ri + rj - urand(rng, 1e-5, 1e-2);
      B.dx[e] = n[0] / nn * dist;
      B.dy[e] = n[1] / nn * dist;
      B.dz[e] = n[2] / nn * dist;
      B.ri[e] = ri;
      B.rj[e] = rj;
      /* springs from tiny (stick) to large (slip at the cap) */
      double hs = e % 3 == 0 ? 1e-7 : (e % 3 == 1 ? 1e-4 : 1e-2);
      double ws = e % 2 ? 5.0 : 1e-2; /* spins that roll past the cap, or not */
      for (int a = 0; a < 3; a++) {
        vP[e][a] = urand(rng, -1, 1);
        vI[e][a] = urand(rng, -1, 1);
        wP[e][a] = urand(rng, -ws, ws);
        wI[e][a] = urand(rng, -ws, ws);
        h[e].t[a] = urand(rng, -hs, hs);
        h[e].r[a] = urand(rng, -hs, hs);
      }
      B.dvx[e] = vP[e][0] - vI[e][0];
      B.dvy[e] = vP[e][1] - vI[e][1];
      B.dvz[e] = vP[e][2] - vI[e][2];
      B.wPx[e] = wP[e][0];
      B.wPy[e] = wP[e][1];
      B.wPz[e] = wP[e][2];
      B.wIx[e] = wI[e][0];
      B.wIy[e] = wI[e][1];
      B.wIz[e] = wI[e][2];
      B.htx[e] = h[e].t[0];
      B.hty[e] = h[e].t[1];
      B.htz[e] = h[e].t[2];
      B.hrx[e] = h[e].r[0];
      B.hry[e] = h[e].r[1];
      B.hrz[e] = h[e].r[2];
    }
    gp_contact_block(&law, mu_r, dt, nb, &B);
    for (int e = 0; e < nb; e++) {
      /* the pair-at-a-time law, from the same inputs the force loop gives it */
      double d[3] = {B.dx[e], B.dy[e], B.dz[e]};
      double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      double ri = B.ri[e], rj = B.rj[e], rs = ri + rj;
      double dist = sqrt(r2), delta = rs - dist, inv = 1.0 / dist;
      double n[3] = {d[0] * inv, d[1] * inv, d[2] * inv};
      double F[3], tP[3], tI[3];
      gp_hist h0 = h[e];
      gp_contact_law(&law, n, delta, inv, ri - 0.5 * delta, rj - 0.5 * delta, vP[e], wP[e],
                     vI[e], wI[e], ri * rj / rs, mu_r, dt, &h[e], F, tP, tI);
      /* whether a cap acted: the same contact with caps out of reach differs */
      gp_law nocap = law;
      nocap.mu_t = 1e30;
      gp_hist hn = h0;
      double Fn[3], tPn[3], tIn[3];
      gp_contact_law(&nocap, n, delta, inv, ri - 0.5 * delta, rj - 0.5 * delta, vP[e], wP[e],
                     vI[e], wI[e], ri * rj / rs, 1e30, dt, &hn, Fn, tPn, tIn);
      if (!same(hn.t[0], h[e].t[0])) nslip++;
      else nstick++;
      if (!same(hn.r[0], h[e].r[0])) nroll++;
      else nfree++;
      int ok = same(B.Fx[e], F[0]) && same(B.Fy[e], F[1]) && same(B.Fz[e], F[2]) &&
               same(B.tPx[e], tP[0]) && same(B.tPy[e], tP[1]) && same(B.tPz[e], tP[2]) &&
               same(B.tIx[e], tI[0]) && same(B.tIy[e], tI[1]) && same(B.tIz[e], tI[2]) &&
               same(B.htx[e], h[e].t[0]) && same(B.hty[e], h[e].t[1]) &&
               same(B.htz[e], h[e].t[2]) && same(B.hrx[e], h[e].r[0]) &&
               same(B.hry[e], h[e].r[1]) && same(B.hrz[e], h[e].r[2]) &&
               same(B.delta[e], delta) && same(B.nx[e], n[0]) && same(B.aP[e], ri - 0.5 * delta);
      if (!ok) {
        if (!bad) fprintf(stderr, "block %d pair %d: block kernel differs from gp_contact_law\n", nb, e);
        bad++;
      }
    }
  }
  CHECK(bad == 0);
  /* the draws cover both sides of each cap */
  fprintf(stderr, "sliding: %d at the cap, %d below; rolling: %d at the cap, %d below\n", nslip, nstick, nroll,
          nfree);
  CHECK(nslip > 20 && nstick > 20 && nroll > 20 && nfree > 20);
  gp_law damped_t = law, damped_r = law, no_spring = law;
  damped_t.gamma_t = 10;
  damped_r.gamma_r = 10;
  no_spring.k_r = 0;
  CHECK(!gp_law_blockable(&damped_t));
  CHECK(!gp_law_blockable(&damped_r));
  CHECK(!gp_law_blockable(&no_spring));
  gsl_rng_free(rng);
  TEST_END();
}
