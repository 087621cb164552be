/* Two grains in head-on contact against the closed-form damped linear
 * oscillator m_eff delta'' + gamma delta' + k delta = 0, delta(0) = 0,
 * delta'(0) = v0: over-damped (the paper's gamma = 1e3) and under-damped
 * (gamma = 50: contact duration pi / omega, restitution exp(-beta pi / omega)). */
#include <math.h>

#include "gp_test.h"
#include "testsim.h"

/* Run the collision; record overlap at given times, contact duration and
 * the velocity ratio after separation. */
static void collide(double gamma, double dt, double v0, double tmax, double *t_sample,
                    double *delta_out, int ns, double *t_contact, double *restitution) {
  gp_params p;
  ts_params(&p, 5, 10, 60);
  p.gamma_n = gamma;
  p.dt = dt;
  double x[2][3] = {{30 - 0.5, 5, 2.5}, {30 + 0.5, 5, 2.5}}; /* just touching */
  double v[2][3] = {{0.5 * v0, 0, 0}, {-0.5 * v0, 0, 0}};
  double d[2] = {1, 1};
  gp_sim *s = ts_make(&p, 2, (const double (*)[3])x, d, (const double (*)[3])v, 0);
  gp_error e;
  int k = 0, started = 0;
  double t0 = 0, t = 0;
  *t_contact = NAN;
  *restitution = NAN;
  for (long step = 0; t < tmax; step++) {
    CHECK_OK(gp_sim_step(s, 1, &e), &e);
    t = (step + 1) * dt;
    double gap = s->x[1][0] - s->x[0][0];
    double delta = 1.0 - gap;
    if (!started && delta > 0) {
      started = 1;
      t0 = 0; /* contact starts at t = 0: the grains touch initially */
    }
    while (k < ns && t >= t_sample[k] - 1e-12) delta_out[k++] = delta;
    if (started && delta <= 0 && isnan(*t_contact)) {
      *t_contact = t - t0;
      *restitution = (s->v[1][0] - s->v[0][0]) / v0;
    }
  }
  gp_sim_destroy(s);
}

int main(void) {
  const double k = 1e5, m_eff = 0.5, v0 = 0.1;
  const double w0 = sqrt(k / m_eff);
  /* over-damped: delta = v0 (e^{s1 t} - e^{s2 t}) / (s1 - s2) */
  {
    double gamma = 1e3, beta = gamma / (2 * m_eff);
    double q = sqrt(beta * beta - w0 * w0), s1 = -beta + q, s2 = -beta - q;
    double ts[4] = {2e-4, 1e-3, 4e-3, 1e-2}, dl[4], tc, e;
    collide(gamma, 1e-6, v0, 1.2e-2, ts, dl, 4, &tc, &e);
    for (int i = 0; i < 4; i++) {
      double exact = v0 * (exp(s1 * ts[i]) - exp(s2 * ts[i])) / (s1 - s2);
      CHECK_REL(dl[i], exact, 2e-3);
    }
    /* the unclamped over-damped contact never opens within the run */
    CHECK(isnan(tc));
  }
  /* under-damped: delta = v0 / omega e^{-beta t} sin(omega t) */
  {
    double gamma = 50, beta = gamma / (2 * m_eff), w = sqrt(w0 * w0 - beta * beta);
    double ts[3] = {1e-3, 3e-3, 5e-3}, dl[3], tc, e;
    collide(gamma, 1e-6, v0, 1e-2, ts, dl, 3, &tc, &e);
    for (int i = 0; i < 3; i++) {
      double exact = v0 / w * exp(-beta * ts[i]) * sin(w * ts[i]);
      CHECK_NEAR(dl[i], exact, 2e-3 * v0 / w);
    }
    CHECK_REL(tc, GP_PI / w, 2e-3);
    CHECK_REL(e, exp(-beta * GP_PI / w), 5e-3);
  }
  TEST_END();
}
