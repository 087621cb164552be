/* forces.c: the fast force loop.  Pairs from the Verlet list are split in
 * contiguous chunks, one per thread, each thread summing into its own
 * buffer; the per-grain pass then adds the buffers in thread order, the
 * plate, piston and far-wall contacts and gravity.  The summation order is
 * fixed for a given thread count, so runs are bitwise repeatable. */
#include <math.h>
#include <omp.h>
#include <string.h>

#include "contact.h"
#include "grainpress/alloc.h"
#include "sim_impl.h"

static void law_of(const gp_params *p, gp_law *l) {
  l->k_n = p->k_n;
  l->gamma_n = p->gamma_n;
  l->k_t = p->k_t;
  l->gamma_t = p->gamma_t;
  l->mu_t = p->mu_t;
  l->k_r = p->k_r;
  l->gamma_r = p->gamma_r;
}

static void push_record(gp_tbuf *tb, uint32_t i, uint32_t j, int kind, double overlap,
                        const double F[3], const double branch[3], const double c[3]) {
  if (tb->nrec == tb->caprec) {
    tb->caprec = tb->caprec ? 2 * tb->caprec : 4096;
    tb->rec = gp_realloc(tb->rec, tb->caprec * sizeof *tb->rec, "contact records");
  }
  gp_contact *r = &tb->rec[tb->nrec++];
  r->i = i;
  r->j = j;
  r->kind = kind;
  r->overlap = overlap;
  memcpy(r->f, F, sizeof r->f);
  memcpy(r->branch, branch, sizeof r->branch);
  memcpy(r->c, c, sizeof r->c);
}

void gp_sim_prepare_threads(gp_sim *s) {
  if (s->ntb == s->threads && s->tb && s->tb_n == s->n) return;
  for (int t = 0; t < s->ntb; t++) {
    gp_free(s->tb[t].f);
    gp_free(s->tb[t].tq);
    gp_free(s->tb[t].rec);
  }
  gp_free(s->tb);
  s->ntb = s->threads;
  s->tb_n = s->n;
  s->tb = gp_calloc((size_t)s->ntb, sizeof *s->tb, "thread buffers");
  for (int t = 0; t < s->ntb; t++) {
    s->tb[t].f = gp_calloc(s->n ? s->n : 1, sizeof *s->tb[t].f, "thread forces");
    s->tb[t].tq = gp_calloc(s->n ? s->n : 1, sizeof *s->tb[t].tq, "thread torques");
  }
}

/* One wall contact of grain i: plane with unit normal nw (into the cell),
 * signed distance h of the centre from the plane, wall velocity vw. */
static inline void wall_contact(const gp_sim *s, const gp_law *law, size_t i, int kind,
                                const double nw[3], double h, const double vw[3],
                                double f[3], double t[3], gp_tbuf *tb) {
  gp_hist *hist = &s->wall[i][kind - 1];
  unsigned char *touch = &s->wall_touch[i][kind - 1];
  double r = fmin(s->r[i], gp_sim_radius_cap_at(s, s->step));
  if (h >= r) {
    if (*touch) {
      *touch = 0;
      memset(hist, 0, sizeof *hist);
    }
    return;
  }
  static const double zero[3] = {0, 0, 0};
  double delta = r - h, F[3], tP[3], tI[3];
  *touch = 1;
  gp_contact_force(law, nw, delta, 0.0, r - 0.5 * delta, 0.0, s->v[i], s->w[i], vw, zero, r,
                   s->p.mu_r_wall, s->dt, hist, F, tP, tI);
  for (int a = 0; a < 3; a++) {
    f[a] += F[a];
    t[a] += tP[a];
  }
  double ov = delta / (2.0 * r);
  if (ov > tb->max_overlap) {
    tb->max_overlap = ov;
    tb->ov_i = (uint32_t)i;
    tb->ov_j = (uint32_t)i;
    tb->ov_kind = kind;
  }
  tb->ncontacts++;
  if (kind == GP_CONTACT_PISTON) tb->piston_fx += F[0]; /* the push on the grains */
  if (s->record) {
    double c[3], br[3];
    for (int a = 0; a < 3; a++) {
      c[a] = s->x[i][a] - (r - 0.5 * delta) * nw[a];
      br[a] = s->x[i][a] - c[a];
    }
    push_record(tb, (uint32_t)i, (uint32_t)i, kind, delta, F, br, c);
  }
}

void gp_forces_in_region(gp_sim *s) {
  const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
  gp_tbuf *tb = &s->tb[tid];
  const size_t n = s->n;
  const double W = s->box[1], halfW = 0.5 * W, dt = s->dt, mu_r = s->p.mu_r;
  gp_law law;
  law_of(&s->p, &law);
  double (*restrict tf)[3] = tb->f, (*restrict tt)[3] = tb->tq;
  memset(tf, 0, n * sizeof *tf);
  memset(tt, 0, n * sizeof *tt);
  tb->nrec = 0;
  tb->piston_fx = 0;
  tb->max_overlap = 0;
  tb->ncontacts = 0;
  tb->bad = -1;

  const double (*restrict x)[3] = (const double (*)[3])s->x;
  const double *restrict r = s->r;
  const double rcap = gp_sim_radius_cap_at(s, s->step); /* growth phase of the fill */
  gp_nlist *nl = &s->nl;
  size_t np = nl->npairs;
  size_t lo = np * (size_t)tid / (size_t)nth, hi = np * (size_t)(tid + 1) / (size_t)nth;
  for (size_t k = lo; k < hi; k++) {
    const uint32_t i = nl->pair[k][0], j = nl->pair[k][1];
    double d[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
    if (d[1] > halfW) d[1] -= W;
    else if (d[1] < -halfW) d[1] += W;
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double ri = fmin(r[i], rcap), rj = fmin(r[j], rcap), rs = ri + rj;
    if (r2 >= rs * rs) {
      if (nl->touching[k]) {
        nl->touching[k] = 0;
        memset(&nl->hist[k], 0, sizeof nl->hist[k]);
      }
      continue;
    }
    const double dist = sqrt(r2), delta = rs - dist, inv = 1.0 / dist;
    const double nv[3] = {d[0] * inv, d[1] * inv, d[2] * inv};
    const double aP = ri - 0.5 * delta, aI = rj - 0.5 * delta;
    const double reff = ri * rj / rs;
    double F[3], tP[3], tI[3];
    nl->touching[k] = 1;
    gp_contact_force(&law, nv, delta, dist, aP, aI, s->v[i], s->w[i], s->v[j], s->w[j], reff,
                     mu_r, dt, &nl->hist[k], F, tP, tI);
    for (int a = 0; a < 3; a++) {
      tf[i][a] += F[a];
      tf[j][a] -= F[a];
      tt[i][a] += tP[a];
      tt[j][a] += tI[a];
    }
    const double ov = delta / (2.0 * (ri < rj ? ri : rj));
    if (ov > tb->max_overlap) {
      tb->max_overlap = ov;
      tb->ov_i = i;
      tb->ov_j = j;
      tb->ov_kind = GP_CONTACT_PAIR;
    }
    tb->ncontacts++;
    if (s->record) {
      double c[3];
      for (int a = 0; a < 3; a++) c[a] = x[i][a] - aP * nv[a];
      push_record(tb, i, j, GP_CONTACT_PAIR, delta, F, d, c);
    }
  }
#pragma omp barrier

  const double g = gp_sim_gravity_at(s, s->step);
  const double xp = gp_sim_piston_at(s, s->step);
  const double vpist[3] = {gp_sim_piston_speed_at(s, s->step), 0, 0};
  static const double still[3] = {0, 0, 0};
  static const double n_bot[3] = {0, 0, 1}, n_top[3] = {0, 0, -1};
  static const double n_pis[3] = {1, 0, 0}, n_far[3] = {-1, 0, 0};
  const double X = s->box[0], D = s->box[2];
#pragma omp for schedule(static)
  for (size_t i = 0; i < n; i++) {
    double f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
    for (int b = 0; b < s->ntb; b++) {
      for (int a = 0; a < 3; a++) {
        f[a] += s->tb[b].f[i][a];
        t[a] += s->tb[b].tq[i][a];
      }
    }
    wall_contact(s, &law, i, GP_CONTACT_BOTTOM, n_bot, x[i][2], still, f, t, tb);
    wall_contact(s, &law, i, GP_CONTACT_TOP, n_top, D - x[i][2], still, f, t, tb);
    wall_contact(s, &law, i, GP_CONTACT_PISTON, n_pis, x[i][0] - xp, vpist, f, t, tb);
    wall_contact(s, &law, i, GP_CONTACT_FAR, n_far, X - x[i][0], still, f, t, tb);
    f[2] -= s->m[i] * g;
    memcpy(s->f[i], f, sizeof f);
    memcpy(s->tq[i], t, sizeof t);
    int ok = isfinite(x[i][0]) && isfinite(x[i][1]) && isfinite(x[i][2]) && isfinite(f[0]) &&
             isfinite(f[1]) && isfinite(f[2]) && x[i][2] > 0 && x[i][2] < D && x[i][0] > xp &&
             x[i][0] < X;
    if (!ok && tb->bad < 0) tb->bad = (long)i;
  }
  /* implicit barrier of the loop above */
#pragma omp single
  {
    s->piston_fx = 0;
    s->max_overlap = 0;
    s->ncontacts = 0;
    s->bad = -1;
    s->nrec = 0;
    for (int b = 0; b < s->ntb; b++) {
      gp_tbuf *q = &s->tb[b];
      s->piston_fx += q->piston_fx;
      s->ncontacts += q->ncontacts;
      if (q->max_overlap > s->max_overlap) {
        s->max_overlap = q->max_overlap;
        s->ov_i = q->ov_i;
        s->ov_j = q->ov_j;
        s->ov_kind = q->ov_kind;
      }
      if (s->bad < 0 && q->bad >= 0) s->bad = q->bad;
      if (s->record) {
        if (s->nrec + q->nrec > s->caprec) {
          s->caprec = 2 * (s->nrec + q->nrec);
          s->rec = gp_realloc(s->rec, s->caprec * sizeof *s->rec, "contacts");
        }
        if (q->nrec) memcpy(s->rec + s->nrec, q->rec, q->nrec * sizeof *q->rec);
        s->nrec += q->nrec;
      }
    }
  }
}

void gp_forces_compute(gp_sim *s) {
  gp_sim_prepare_threads(s);
#pragma omp parallel num_threads(s->threads)
  gp_forces_in_region(s);
}
