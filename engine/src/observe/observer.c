/* observe/observer.c: the samples and profiles of one run, and its final analysis.
 * gp_observer_sample reads the sim (scalars, contacts, coarse-grained
 * profile); gp_observer_provisional gives a cheap front of the latest sample
 * for progress lines and the stop criterion; gp_observer_analyse chooses
 * nu_m and phi0 as docs/physics.md "Observables" defines them, refits every front
 * with them and builds the summary (summary.c).  Samples and profiles are
 * plain data so the checkpoint can save and restore them. */
#include <math.h>
#include <string.h>

#include "grainpress/alloc.h"
#include "grainpress/observe.h"

struct gp_observer {
  gp_params p;
  size_t n, cap;
  gp_sample *smp;
  gp_profile *pr;
};

gp_observer *gp_observer_create(const gp_params *p) {
  gp_observer *o = gp_calloc(1, sizeof *o, "observer");
  o->p = *p;
  return o;
}

void gp_observer_destroy(gp_observer *o) {
  if (!o) return;
  for (size_t i = 0; i < o->n; i++) gp_profile_free(&o->pr[i]);
  gp_free(o->pr);
  gp_free(o->smp);
  gp_free(o);
}

size_t gp_observer_count(const gp_observer *o) { return o ? o->n : 0; }

const gp_sample *gp_observer_get(const gp_observer *o, size_t i) {
  return o && i < o->n ? &o->smp[i] : NULL;
}

const gp_profile *gp_observer_profile(const gp_observer *o, size_t i) {
  return o && i < o->n ? &o->pr[i] : NULL;
}

static void gp_observer_grow(gp_observer *o) {
  if (o->n < o->cap) return;
  o->cap = o->cap ? 2 * o->cap : 64;
  o->smp = gp_realloc(o->smp, o->cap * sizeof *o->smp, "observer samples");
  o->pr = gp_realloc(o->pr, o->cap * sizeof *o->pr, "observer profiles");
}

/* A plug-density estimate from one profile, with no other information:
 * nu0 = the largest nu away from the kernel-cut zones (3 w from piston and
 * far wall); with L_d the direct plug length for nu0:
 *   L_d >= 10 D: the mean of nu over [5D, 10D] (the paper's definition);
 *   else the mean of nu over [max(D, 3w), L_d - 3w] if that spans >= D;
 *   else nu0.
 * *spans is set to 1 in the first case. */
static double gp_nu_m_estimate(const gp_profile *pr, const gp_params *p, int *spans) {
  *spans = 0;
  double cut = 3.0 * p->cg_width, D = p->D, len = pr->nbins * pr->dx, nu0 = NAN;
  for (size_t k = 0; k < pr->nbins; k++) {
    double x = (k + 0.5) * pr->dx, v = gp_profile_at(pr, k, GP_F_NU);
    if (x < cut || x > len - cut) continue;
    if (!(v <= nu0)) nu0 = v;
  }
  if (!(nu0 > 0.0)) return NAN;
  gp_front f;
  gp_front_fit(pr, p, nu0, p->phi0, NAN, &f);
  if (f.L_direct >= 10.0 * D) {
    double m = gp_profile_mean(pr, GP_F_NU, 5.0 * D, 10.0 * D);
    if (m > 0.0) {
      *spans = 1;
      return m;
    }
  }
  double a = fmax(D, cut), b = f.L_direct - cut;
  if (b - a >= D) {
    double m = gp_profile_mean(pr, GP_F_NU, a, b);
    if (m > 0.0) return m;
  }
  return nu0;
}

/* The sample nearest t = 0 (phi0 is defined there), or n when none. */
static size_t gp_observer_t0(const gp_observer *o) {
  size_t best = o->n;
  for (size_t i = 0; i < o->n; i++)
    if (best == o->n || fabs(o->smp[i].t) < fabs(o->smp[best].t)) best = i;
  return best;
}

/* phi0 = mean of nu over [5D, 10D] at t = 0, over nu_m (NaN when unknown). */
static double gp_observer_phi0(const gp_observer *o, double nu_m) {
  size_t i0 = gp_observer_t0(o);
  if (i0 == o->n || !(nu_m > 0.0)) return NAN;
  return gp_profile_mean(&o->pr[i0], GP_F_NU, 5.0 * o->p.D, 10.0 * o->p.D) / nu_m;
}

void gp_observer_provisional(const gp_observer *o, gp_front *out) {
  memset(out, 0, sizeof *out);
  out->b = out->tan_theta = out->theta_deg = out->L = out->L_undisturbed = NAN;
  out->resid = out->L_direct = out->L_top = NAN;
  if (!o || o->n == 0) return;
  const gp_sample *s = &o->smp[o->n - 1];
  int spans;
  const gp_profile *pr = &o->pr[o->n - 1];
  /* Never below 0.95 of the fill's nu_ref, the plug fraction the job expects:
   * a bed compacted near the piston but not yet a plug (phi ~ 0.7) would
   * otherwise be its own reference and read as a plug of its length. */
  double nu_m = fmax(gp_nu_m_estimate(pr, &o->p, &spans), 0.95 * o->p.nu_ref);
  /* No plug yet while the densest part of the bed is hardly denser than the
   * undisturbed bed near the far wall (phi0 < 0.7 there): a front fitted to a
   * uniform loose bed would call the whole cell a plug and stop the run. */
  double cut = 3.0 * o->p.cg_width, len = (double)pr->nbins * pr->dx;
  double far = gp_profile_mean(pr, GP_F_NU, len - cut - o->p.D, len - cut);
  if (!(far < 0.8 * nu_m)) return;
  double phi0 = gp_observer_phi0(o, nu_m);
  if (!isfinite(phi0)) phi0 = o->p.phi0;
  gp_front_fit(pr, &o->p, nu_m, phi0, s->top_contact_x, out);
}

void gp_mobilised_friction(const gp_contact *ct, size_t nc, const double (*x)[3], size_t n,
                           double xp, double L, double *plates, double *piston) {
  double ft_pl = 0.0, fn_pl = 0.0, ft_pi = 0.0, fn_pi = 0.0;
  int n_pl = 0, n_pi = 0;
  for (size_t c = 0; ct && c < nc; c++) {
    const gp_contact *k = &ct[c];
    if (k->i >= n) continue;
    const double *f = k->f, xg = x[k->i][0] - xp;
    if ((k->kind == GP_CONTACT_BOTTOM || k->kind == GP_CONTACT_TOP) && xg > 0.0 && xg <= L) {
      ft_pl += sqrt(f[0] * f[0] + f[1] * f[1]);
      fn_pl += fabs(f[2]);
      n_pl++;
    } else if (k->kind == GP_CONTACT_PISTON) {
      ft_pi += sqrt(f[1] * f[1] + f[2] * f[2]);
      fn_pi += fabs(f[0]);
      n_pi++;
    }
  }
  *plates = n_pl && fn_pl > 0.0 ? ft_pl / fn_pl : NAN;
  *piston = n_pi && fn_pi > 0.0 ? ft_pi / fn_pi : NAN;
}

gp_rc gp_observer_sample(gp_observer *o, gp_sim *s, gp_error *err) {
  const gp_params *p = gp_sim_params(s);
  double area = p->W * p->D, xp = gp_sim_piston_x(s);
  gp_sample smp;
  memset(&smp, 0, sizeof smp);
  smp.step = gp_sim_step_count(s);
  smp.t = gp_sim_time(s);
  smp.s = xp;
  double sum = 0.0;
  int64_t count = 0;
  gp_sim_piston_force_sum(s, &sum, &count);
  smp.sigma_p_now = gp_sim_piston_force(s) / area;
  /* Mean over the sample interval (docs/physics.md "Piston force": sigma_n^p
   * from the piston's contact forces), so one noisy step does not stand for
   * the interval. */
  smp.sigma_p = count > 0 ? sum / (double)count / area : smp.sigma_p_now;
  smp.max_overlap = gp_sim_max_overlap(s);
  int64_t nout = 0;
  gp_sim_health_peaks(s, &smp.overlap_peak, &nout);
  smp.n_outside = (double)nout;
  smp.ekin = gp_sim_kinetic_energy(s);
  smp.n_contacts = (double)gp_sim_n_contacts(s);

  gp_particles pa;
  gp_sim_particles(s, &pa);
  size_t nc = 0;
  const gp_contact *ct = gp_sim_contacts(s, &nc);
  smp.top_contact_x = NAN;
  for (size_t c = 0; ct && c < nc; c++) {
    if (ct[c].kind != GP_CONTACT_TOP || ct[c].i >= pa.n) continue;
    double x = pa.x[ct[c].i][0] - xp;
    if (!(x <= smp.top_contact_x)) smp.top_contact_x = x;
  }

  gp_profile pr = {0, 0.0, NULL};
  gp_rc rc = gp_cg_compute(s, &pr, err);
  if (rc != GP_OK) {
    gp_profile_free(&pr);
    return rc;
  }
  gp_sim_piston_force_reset(s);
  gp_sim_health_peaks_reset(s);
  gp_observer_grow(o);
  o->smp[o->n] = smp;
  o->pr[o->n] = pr;
  o->n++;
  gp_sample *last = &o->smp[o->n - 1];
  gp_observer_provisional(o, &last->front);
  /* the plug zone of the plates' friction: where the bed touches both
   * plates, a length read off this step's contacts like the friction
   * itself (the fronts depend on nu_m, known only at the end) */
  gp_mobilised_friction(ct, nc, pa.x, pa.n, xp, smp.top_contact_x, &last->mu_mob_plates,
                        &last->mu_mob_piston);
  return GP_OK;
}

gp_rc gp_observer_restore(gp_observer *o, const gp_sample *smp, const gp_profile *pr,
                          gp_error *err) {
  if (!smp || !pr || (pr->nbins && !pr->v))
    return gp_error_set(err, GP_ERR_INVALID, "observer restore: sample %zu has no profile data",
                        o->n);
  gp_observer_grow(o);
  o->smp[o->n] = *smp;
  gp_profile_init(&o->pr[o->n], pr->nbins, pr->dx);
  if (pr->nbins) memcpy(o->pr[o->n].v, pr->v, pr->nbins * GP_NFIELDS * sizeof(double));
  o->n++;
  return GP_OK;
}

gp_rc gp_observer_analyse(gp_observer *o, gp_summary *out, gp_error *err) {
  const gp_params *p = &o->p;
  const double D = p->D;
  unsigned char *in = NULL, *prev = NULL;
  if (o->n == 0) {
    gp_summary_compute(NULL, NULL, 0, p, NAN, 1, 0, NAN, 0, out);
    return GP_OK;
  }
  /* nu_m (docs/physics.md "Observables"): mean of nu over [5D, 10D] at the
   * times the plug spans that range, i.e. the direct plug length reaches 10D.  The set of such samples
   * depends on nu_m through phi = nu / nu_m, so iterate from the last
   * sample's estimate until the set stops changing (at most 8 rounds). */
  int spans = 0, fallback = 0, n_nu = 0;
  double nu_last = gp_nu_m_estimate(&o->pr[o->n - 1], p, &spans);
  double nu_m = nu_last;
  in = gp_calloc(o->n, 1, "analyse span set");
  prev = gp_calloc(o->n, 1, "analyse span set");
  for (int round = 0; round < 8 && nu_m > 0.0; round++) {
    double sum = 0.0;
    int cnt = 0;
    for (size_t i = 0; i < o->n; i++) {
      gp_front f;
      gp_front_fit(&o->pr[i], p, nu_m, p->phi0, NAN, &f);
      double m = gp_profile_mean(&o->pr[i], GP_F_NU, 5.0 * D, 10.0 * D);
      in[i] = f.L_direct >= 10.0 * D && m > 0.0;
      if (in[i]) {
        sum += m;
        cnt++;
      }
    }
    if (cnt == 0) break;
    nu_m = sum / cnt;
    n_nu = cnt;
    if (round > 0 && memcmp(in, prev, o->n) == 0) break;
    memcpy(prev, in, o->n);
  }
  if (n_nu == 0) {
    /* Fallback (docs/physics.md): the plug never spanned 5D..10D. */
    nu_m = nu_last;
    fallback = 1;
    n_nu = isfinite(nu_m) ? 1 : 0;
  }
  double phi0 = gp_observer_phi0(o, nu_m);
  int n_phi0 = isfinite(phi0) ? 1 : 0;
  double phi0_fit = n_phi0 ? phi0 : p->phi0;
  for (size_t i = 0; i < o->n; i++)
    gp_front_fit(&o->pr[i], p, nu_m, phi0_fit, o->smp[i].top_contact_x, &o->smp[i].front);
  gp_summary_compute(o->smp, o->pr, o->n, p, nu_m, fallback, n_nu, phi0, n_phi0, out);
  gp_free(in);
  gp_free(prev);
  (void)err;
  return GP_OK;
}
