/* model/params.c: the parameter table, defaults, parsing, derivation and
 * the canonical form, and the snapshot list (snapshot_s) that resolving
 * parses.  The rules for derived values are written in
 * docs/physics.md ("Parameters"). */
#include "grainpress/params.h"
#include "grainpress/hash.h"
#include "model/lattice.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* offset and size of a field, the two columns of the table that locate it */
#define OFF(f) offsetof(gp_params, f), sizeof(((gp_params *)0)->f)
#define INF HUGE_VAL

#define GP_INTEGRATOR_EXPLICIT "explicit"
#define GP_INTEGRATOR_IMPLICIT "implicit_damping"

/* in_hash of the rows below */
#define HASH GP_HASH_YES
#define NOHASH GP_HASH_NO
#define IFSET GP_HASH_IF_SET

/* name, type, offset and size, min, max, zero_is_auto, min_exclusive,
 * in_hash, unset_is, help */
static const gp_param_info table[] = {
    {"D", GP_PT_DOUBLE, OFF(D), 1, 100, 0, 0, HASH, NULL, "plate gap (largest diameter = 1)"},
    {"W", GP_PT_DOUBLE, OFF(W), 3, 1e4, 1, 0, HASH, NULL, "periodic width; 0 = 100/D"},
    {"X", GP_PT_DOUBLE, OFF(X), 4, 1e5, 1, 0, HASH, NULL,
     "cell length in x; 0 = derived from the stop"},
    {"phi0", GP_PT_DOUBLE, OFF(phi0), 0, 0.7, 0, 1, HASH, NULL,
     "initial packing fraction nu0/nu_ref"},
    {"I", GP_PT_DOUBLE, OFF(I), 0, 100, 0, 1, HASH, NULL, "inertial number, u = I D^1.5"},
    {"d_min", GP_PT_DOUBLE, OFF(d_min), 0.1, 1, 0, 0, HASH, NULL, "smallest diameter"},
    {"nu_ref", GP_PT_DOUBLE, OFF(nu_ref), 0.1, 0.74, 0, 0, HASH, NULL,
     "plug solid fraction the fill assumes to reach phi0"},
    {"seed", GP_PT_U64, OFF(seed), 0, 1.8446744073709552e19, 0, 0, HASH, NULL, "fill RNG seed"},
    {"dt", GP_PT_DOUBLE, OFF(dt), 0, 1, 1, 1, HASH, NULL,
     "time step; 0 = 0.8 of the stability bound"},
    {"t_settle", GP_PT_DOUBLE, OFF(t_settle), 0, 1e3, 0, 1, HASH, NULL, "gravity ramp duration"},
    {"L_stop", GP_PT_DOUBLE, OFF(L_stop), 0, 1e5, 1, 1, HASH, NULL,
     "stop at this plug length; 0 = 11 D"},
    {"s_max", GP_PT_DOUBLE, OFF(s_max), 0, 1e5, 1, 1, HASH, NULL, "stop at this piston travel"},
    {"sample_ds", GP_PT_DOUBLE, OFF(sample_ds), 0, 1e3, 0, 1, HASH, NULL,
     "piston travel between samples"},
    {"cg_width", GP_PT_DOUBLE, OFF(cg_width), 0.05, 100, 0, 0, HASH, NULL,
     "coarse-graining width"},
    {"cg_dx", GP_PT_DOUBLE, OFF(cg_dx), 0.01, 100, 0, 0, HASH, NULL,
     "coarse-graining bin spacing"},
    {"k_n", GP_PT_DOUBLE, OFF(k_n), 0, 1e9, 0, 1, HASH, NULL, "normal stiffness"},
    {"gamma_n", GP_PT_DOUBLE, OFF(gamma_n), 0, 1e9, 0, 0, HASH, NULL, "normal dissipation"},
    {"k_t", GP_PT_DOUBLE, OFF(k_t), 0, 1e9, 0, 0, HASH, NULL, "sliding stiffness"},
    {"gamma_t", GP_PT_DOUBLE, OFF(gamma_t), 0, 1e9, 0, 0, HASH, NULL, "sliding dissipation"},
    {"mu_t", GP_PT_DOUBLE, OFF(mu_t), 0, 10, 0, 0, HASH, NULL, "sliding friction"},
    {"k_r", GP_PT_DOUBLE, OFF(k_r), 0, 1e9, 0, 0, HASH, NULL, "rolling stiffness"},
    {"gamma_r", GP_PT_DOUBLE, OFF(gamma_r), 0, 1e9, 0, 0, HASH, NULL, "rolling dissipation"},
    {"mu_r", GP_PT_DOUBLE, OFF(mu_r), 0, 10, 0, 0, HASH, NULL, "rolling friction between grains"},
    {"mu_r_wall", GP_PT_DOUBLE, OFF(mu_r_wall), 0, 10, 0, 0, HASH, NULL,
     "rolling friction at walls"},
    {"mu_t_wall", GP_PT_DOUBLE, OFF(mu_t_wall), 0, 10, 0, 0, IFSET, "mu_t",
     "sliding friction grain-plate; unset = mu_t"},
    {"mu_t_piston", GP_PT_DOUBLE, OFF(mu_t_piston), 0, 10, 0, 0, IFSET, "mu_t",
     "sliding friction grain-piston and grain-far wall; unset = mu_t"},
    {"skin", GP_PT_DOUBLE, OFF(skin), 0.01, 1, 0, 0, HASH, NULL, "Verlet skin"},
    {"overlap_max", GP_PT_DOUBLE, OFF(overlap_max), 0.001, 0.5, 0, 0, HASH, NULL,
     "health limit: overlap / smaller diameter"},
    {"sweep", GP_PT_STRING, OFF(sweep), 0, 0, 0, 0, NOHASH, NULL,
     "label grouping jobs (not hashed)"},
    {"snapshot_s", GP_PT_STRING, OFF(snapshot_s), 0, 0, 0, 0, NOHASH, NULL,
     "piston displacements of particle snapshots, e.g. \"5, 10\" (not hashed)"},
    {"integrator", GP_PT_STRING, OFF(integrator), 0, 0, 0, 0, IFSET, GP_INTEGRATOR_EXPLICIT,
     "explicit (default) or implicit_damping (normal dashpots solved implicitly)"},
    {"health", GP_PT_STRING, OFF(health), 0, 0, 0, 0, IFSET, "abort",
     "abort (default) or warn: a grain outside the cell or an overlap above overlap_max"},
    {"wall_spin", GP_PT_STRING, OFF(wall_spin), 0, 0, 0, 0, IFSET, "free",
     "free (default) or locked: the spin of a grain touching a wall held at zero"},
};
#undef HASH
#undef NOHASH
#undef IFSET

/* The string parameters with a fixed set of values: the first is the
 * default (the row's unset_is), which "" reads as. */
typedef struct choice_param {
  const char *name;
  const char *values[3]; /* NULL-terminated */
} choice_param;
static const choice_param CHOICES[] = {
    {"integrator", {GP_INTEGRATOR_EXPLICIT, GP_INTEGRATOR_IMPLICIT, NULL}},
    {"health", {"abort", "warn", NULL}},
    {"wall_spin", {"free", "locked", NULL}},
};
#define N_CHOICES (sizeof CHOICES / sizeof CHOICES[0])

/* Check the value of every choice parameter of q (after resolve_unset has
 * filled ""); the error names the parameter, the value and the allowed
 * values. */
static gp_rc check_choices(const gp_params *q, gp_error *err) {
  for (size_t k = 0; k < N_CHOICES; k++) {
    const gp_param_info *info = gp_params_find(CHOICES[k].name);
    const char *v = (const char *)q + info->offset;
    int ok = 0;
    for (const char *const *c = CHOICES[k].values; *c; c++) ok |= strcmp(v, *c) == 0;
    if (ok) continue;
    char allowed[64] = "";
    for (const char *const *c = CHOICES[k].values; *c; c++)
      snprintf(allowed + strlen(allowed), sizeof allowed - strlen(allowed), "%s%s",
               c == CHOICES[k].values ? "" : (c[1] ? ", " : " or "), *c);
    return gp_error_set(err, GP_ERR_INVALID, "%s = '%s': must be %s", CHOICES[k].name, v,
                        allowed);
  }
  return GP_OK;
}

/* The most steps a run may take: int64 with room, and about 30 years of
 * a core at 1e6 particle-steps/s for a single grain. */
#define GP_STEPS_MAX 1e15

/* The default dt of implicit_damping as a share of its (springs only)
 * bound, 3.97e-4 for the defaults: the base case matched the explicit run
 * at dt = 4e-4 and read the piston stress 12% low at 8e-4
 * (docs/performance.md "Fewer steps"). */
#define GP_IMPLICIT_DT_SHARE 0.42

const gp_param_info *gp_params_table(size_t *n) {
  *n = sizeof table / sizeof table[0];
  return table;
}

const gp_param_info *gp_params_find(const char *name) {
  for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
    if (strcmp(table[i].name, name) == 0) return &table[i];
  return NULL;
}

void gp_params_defaults(gp_params *p) {
  memset(p, 0, sizeof *p);
  p->D = 5;
  p->phi0 = 0.5;
  p->I = 0.01;
  p->d_min = 0.5;
  p->nu_ref = 0.57;
  p->seed = 1;
  p->t_settle = 10;
  p->sample_ds = 0.5;
  p->cg_width = 1;
  p->cg_dx = 0.5;
  p->k_n = 1e5;
  p->gamma_n = 1e3;
  p->k_t = 8e4;
  p->gamma_t = 0;
  p->mu_t = 0.4;
  p->k_r = 8e4;
  p->gamma_r = 0;
  p->mu_r = 1e-3;
  p->mu_r_wall = 1;
  p->skin = 0.1;
  p->overlap_max = 0.05;
  for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
    if (table[i].in_hash == GP_HASH_IF_SET && table[i].type == GP_PT_DOUBLE)
      *(double *)((char *)p + table[i].offset) = GP_PARAM_UNSET;
}

double gp_params_get(const gp_params *p, const gp_param_info *info) {
  const char *base = (const char *)p + info->offset;
  switch (info->type) {
  case GP_PT_DOUBLE: return *(const double *)base;
  case GP_PT_U64: return (double)*(const uint64_t *)base;
  case GP_PT_STRING: return NAN;
  }
  return NAN;
}

int gp_params_unset(const gp_params *p, const gp_param_info *info) {
  if (info->in_hash != GP_HASH_IF_SET) return 0;
  const char *base = (const char *)p + info->offset;
  if (info->type == GP_PT_STRING) return !base[0] || strcmp(base, info->unset_is) == 0;
  return info->type == GP_PT_DOUBLE && isnan(*(const double *)base);
}

double gp_params_value(const gp_params *p, const gp_param_info *info) {
  if (info->type == GP_PT_DOUBLE && gp_params_unset(p, info)) {
    const gp_param_info *from = gp_params_find(info->unset_is);
    return from ? gp_params_get(p, from) : NAN;
  }
  return gp_params_get(p, info);
}

double gp_params_mu_t_wall(const gp_params *p) {
  return isnan(p->mu_t_wall) ? p->mu_t : p->mu_t_wall;
}

double gp_params_mu_t_piston(const gp_params *p) {
  return isnan(p->mu_t_piston) ? p->mu_t : p->mu_t_piston;
}

static void range_text(const gp_param_info *in, char *buf, size_t n) {
  const char *lo = in->min_exclusive ? "(" : "[";
  if (in->max >= 1e18)
    snprintf(buf, n, "an integer >= %.17g", in->min);
  else if (in->zero_is_auto)
    snprintf(buf, n, "0 (derived) or in %s%g, %g]", lo, in->min, in->max);
  else
    snprintf(buf, n, "in %s%g, %g]", lo, in->min, in->max);
}

static int in_range(const gp_param_info *in, double v) {
  if (in->zero_is_auto && v == 0) return 1;
  if (in->in_hash == GP_HASH_IF_SET && isnan(v)) return 1; /* not set */
  if (!(v <= in->max)) return 0;
  return in->min_exclusive ? v > in->min : v >= in->min;
}

/* A field left 0 (derived) gets a value its table range allows, as a set
 * one must: a derived dt of 0 or an s_max of 1e31 is refused, not run. */
static int derived_in_range(const gp_param_info *in, double set, double v) {
  return set != 0 || (v != 0 && in_range(in, v));
}

gp_rc gp_params_set(gp_params *p, const char *name, const char *value, gp_error *err) {
  const gp_param_info *in = gp_params_find(name);
  if (!in) return gp_error_set(err, GP_ERR_INVALID, "unknown parameter '%s'", name);
  char *base = (char *)p + in->offset;
  char range[96];
  range_text(in, range, sizeof range);
  if (in->type == GP_PT_STRING) {
    size_t len = strlen(value);
    if (len >= in->size)
      return gp_error_set(err, GP_ERR_INVALID, "%s = '%.80s...': longer than %zu characters",
                          name, value, in->size - 1);
    for (size_t i = 0; i < len; i++) {
      unsigned char c = (unsigned char)value[i];
      if (c < 0x20 || c == 0x7f)
        return gp_error_set(err, GP_ERR_INVALID, "%s: control characters are not allowed",
                            name);
    }
    memcpy(base, value, len + 1);
    return GP_OK;
  }
  while (*value == ' ' || *value == '\t') value++;
  if (!*value) return gp_error_set(err, GP_ERR_INVALID, "%s: empty value; must be %s", name, range);
  char *end = NULL;
  errno = 0;
  if (in->type == GP_PT_U64) {
    if (*value == '-')
      return gp_error_set(err, GP_ERR_INVALID, "%s = %s: must be %s", name, value, range);
    unsigned long long u = strtoull(value, &end, 10);
    while (end && (*end == ' ' || *end == '\t')) end++;
    if (errno || !end || *end)
      return gp_error_set(err, GP_ERR_INVALID, "%s = %s: not an integer; must be %s", name,
                          value, range);
    *(uint64_t *)base = (uint64_t)u;
    return GP_OK;
  }
  double v = strtod(value, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  if (errno || !end || *end || !isfinite(v))
    return gp_error_set(err, GP_ERR_INVALID, "%s = %s: not a number; must be %s", name, value,
                        range);
  if (!in_range(in, v))
    return gp_error_set(err, GP_ERR_INVALID, "%s = %s: must be %s", name, value, range);
  *(double *)base = v;
  return GP_OK;
}

double gp_params_piston_speed(const gp_params *p) { return p->I * pow(p->D, 1.5); }

/* Stability of velocity Verlet for one contact of reduced mass m with spring k
 * and dashpot gamma (the dashpot sees the half-step velocity): with
 * b = gamma dt / m and h^2 = k dt^2 / m the amplification matrix has
 * det = 1 - b and trace = 2 - h^2 - b, stable iff b < 2 and h^2 < 4 - 2b
 * (docs/physics.md "Time step"). */
static double pair_bound(double m, double k, double gamma) {
  double a = k / m, c = gamma / m;
  double b_damp = gamma > 0 ? 2.0 / c : INF;
  double b_spring = a > 0 ? (-c + sqrt(c * c + 4.0 * a)) / a : INF;
  return fmin(b_damp, b_spring);
}

int gp_params_implicit(const gp_params *p) {
  return strcmp(p->integrator, GP_INTEGRATOR_IMPLICIT) == 0;
}

int gp_params_health_warn(const gp_params *p) { return strcmp(p->health, "warn") == 0; }
int gp_params_wall_spin_locked(const gp_params *p) { return strcmp(p->wall_spin, "locked") == 0; }

double gp_params_dt_bound(const gp_params *p) {
  double m_min = p->d_min * p->d_min * p->d_min;
  double m_pair = 0.5 * m_min; /* two of the lightest grains */
  /* implicit_damping: the normal dashpot is unconditionally stable */
  double bound = pair_bound(m_pair, p->k_n, gp_params_implicit(p) ? 0.0 : p->gamma_n);
  /* the undamped sliding and rolling springs: omega dt < 2, with the
   * tangential effective mass 2/7 m_eff of two solid spheres */
  if (p->k_t > 0) bound = fmin(bound, pair_bound(m_pair * 2.0 / 7.0, p->k_t, p->gamma_t));
  if (p->k_r > 0) {
    /* rolling: torque d^2 k_r against I = m d^2/10 of each (d = 2 R_eff = d_min/2) */
    double lever = 0.5 * p->d_min;
    double inertia = m_min * p->d_min * p->d_min / 10.0;
    double k_rot = p->k_r * lever * lever * 2.0; /* relative rotation of two grains */
    bound = fmin(bound, pair_bound(inertia, k_rot, p->gamma_r * lever * lever * 2.0));
  }
  return bound;
}

/* Solid fraction of the cell's whole cross section above which a fill would
 * not settle into a loose bed: random loose packing of frictional spheres. */
#define GP_NU_SETTLED_MAX 0.55

/* Solid fraction of the fill lattice of spacing a, less gp_fill_spacing's margin. */
static double lattice_nu(const gp_params *p, double a) {
  double W = p->W > 0 ? p->W : 100.0 / p->D;
  double X = p->X > 0 ? p->X : 100.0;
  double sites_per_volume = (double)gp_fill_capacity(X, W, p->D, a) / (W * p->D * X);
  return sites_per_volume * gp_fill_mean_volume(p->d_min) / GP_FILL_MARGIN;
}

double gp_params_phi0_lattice_max(const gp_params *p) { return lattice_nu(p, 1.0) / p->nu_ref; }

double gp_params_phi0_max(const gp_params *p) {
  double nu_lattice = lattice_nu(p, GP_FILL_A_MIN);
  /* a bed settled under gravity is no denser than random loose packing */
  double nu = nu_lattice < GP_NU_SETTLED_MAX ? nu_lattice : GP_NU_SETTLED_MAX;
  return nu / p->nu_ref;
}

gp_rc gp_snapshot_list_parse(const char *text, double s_max, double *s, size_t max,
                             size_t *n, gp_error *err) {
  size_t k = 0;
  const char *p = text ? text : "";
  *n = 0;
  while (*p == ' ' || *p == '\t') p++;
  if (!*p) return GP_OK;
  for (;;) {
    char *end;
    errno = 0;
    double v = strtod(p, &end);
    const char *e = end;
    while (*e == ' ' || *e == '\t') e++;
    if (end == p || errno == ERANGE || (*e && *e != ',') || !isfinite(v)) {
      size_t len = strcspn(p, ",");
      return gp_error_set(err, GP_ERR_INVALID,
                          "snapshot displacements \"%s\": \"%.*s\" is not a number (a comma "
                          "list such as 5, 10, 20)",
                          text, (int)len, p);
    }
    if (!(v > 0 && v <= s_max))
      return gp_error_set(err, GP_ERR_INVALID,
                          "snapshot displacements \"%s\": %g is outside (0, s_max = %g]", text, v,
                          s_max);
    if (k > 0 && !(v > s[k - 1]))
      return gp_error_set(err, GP_ERR_INVALID,
                          "snapshot displacements \"%s\": %g after %g, they must increase", text,
                          v, s[k - 1]);
    if (k == max)
      return gp_error_set(err, GP_ERR_INVALID,
                          "snapshot displacements \"%s\": more than %zu entries", text, max);
    s[k++] = v;
    if (!*e) break;
    p = e + 1;
    while (*p == ' ' || *p == '\t') p++;
  }
  *n = k;
  return GP_OK;
}

/* The GP_HASH_IF_SET rows in their unset form where they say what unset
 * says: "" becomes the default text, a number equal to the value it takes
 * unset becomes GP_PARAM_UNSET (so mu_t_wall = mu_t hashes as no
 * mu_t_wall). */
static void resolve_unset(gp_params *q) {
  for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
    const gp_param_info *in = &table[i];
    char *base = (char *)q + in->offset;
    if (in->in_hash != GP_HASH_IF_SET) continue;
    if (in->type == GP_PT_STRING && !base[0]) snprintf(base, in->size, "%s", in->unset_is);
    if (in->type == GP_PT_DOUBLE) {
      const gp_param_info *from = gp_params_find(in->unset_is);
      if (from && *(double *)base == gp_params_get(q, from)) *(double *)base = GP_PARAM_UNSET;
    }
  }
}

/* Each double parameter within its table range. */
static gp_rc check_ranges(const gp_params *q, gp_error *err) {
  size_t n;
  const gp_param_info *t = gp_params_table(&n);
  for (size_t i = 0; i < n; i++) {
    if (t[i].type != GP_PT_DOUBLE) continue;
    double v = gp_params_get(q, &t[i]);
    if (!in_range(&t[i], v)) {
      char range[96];
      range_text(&t[i], range, sizeof range);
      return gp_error_set(err, GP_ERR_INVALID, "%s = %.17g: must be %s", t[i].name, v, range);
    }
  }
  return GP_OK;
}

/* W from D when unset, and dt from the stability bound when unset; both
 * checked (p: the parameters as given, to tell a derived value). */
static gp_rc resolve_width_dt(const gp_params *p, gp_params *q, gp_error *err) {
  if (q->W == 0) q->W = 100.0 / q->D;
  if (q->W < 3)
    return gp_error_set(err, GP_ERR_INVALID,
                        "W = %g (100/D for D = %g): must be >= 3; set W explicitly", q->W, q->D);
  double bound = gp_params_dt_bound(q);
  const int implicit = gp_params_implicit(q);
  if (q->dt == 0) q->dt = (implicit ? GP_IMPLICIT_DT_SHARE : 0.8) * bound;
  const gp_param_info *dt_info = gp_params_find("dt");
  if (!derived_in_range(dt_info, p->dt, q->dt))
    return gp_error_set(err, GP_ERR_INVALID,
                        "dt = %g, derived from the stability bound %g of k_n = %g, gamma_n = %g: "
                        "must be in (0, %g]; set dt",
                        q->dt, bound, q->k_n, q->gamma_n, dt_info->max);
  if (q->dt > bound)
    return gp_error_set(err, GP_ERR_INVALID,
                        "dt = %g: above the stability bound %.4g of velocity Verlet for the "
                        "lightest contact (d_min = %g, %s; docs/physics.md); use "
                        "dt <= %.4g",
                        q->dt, bound, q->d_min,
                        implicit ? "k_n, k_t, k_r with implicit damping" : "k_n, gamma_n",
                        bound);
  return GP_OK;
}

/* The travel and the cell: L_stop, s_max and X when unset, and whether
 * the cell holds the travel and the plug. */
static gp_rc resolve_travel(const gp_params *p, gp_params *q, gp_error *err) {
  /* 11 D, not 10 D: the summary window 2D <= L <= 10D and the nu_m window
   * (the plug spanning 5D..10D) stay whole up to the last sample */
  if (q->L_stop == 0 && q->s_max == 0) q->L_stop = 11.0 * q->D;
  /* L/s without slip (docs/physics.md "Observables") */
  double ratio = q->phi0 / (1.0 - q->phi0);
  if (q->s_max == 0) {
    /* enough travel for the plug to reach L_stop: mass conservation with
     * 50% slack, plus the travel before the loose bed touches the top plate */
    q->s_max = 1.5 * q->L_stop / ratio + 3.0 * q->D;
  }
  double L_reach = q->s_max * ratio;
  if (q->L_stop > 0 && q->L_stop < L_reach) L_reach = q->L_stop;
  /* the cell holds the travel, the plug, the transition zone (about
   * D (1 - phi0) / tan 10 deg) and the phi0 window 5D..10D at t = 0 */
  double X_min = q->s_max + L_reach + 2.0 * q->D;
  double X_window = 10.0 * q->D + 3.0 * q->cg_width;
  if (X_min < X_window) X_min = X_window;
  if (q->X == 0) q->X = ceil(q->s_max + L_reach + 6.0 * q->D * (1.0 - q->phi0) + 2.0 * q->D);
  if (q->X < X_window) q->X = ceil(X_window);
  /* phi0 = 1e-30 asks for a travel of 1e31 (found by fuzz_jobfile, an
   * overflow counting lattice sites) */
  const gp_param_info *s_info = gp_params_find("s_max"), *x_info = gp_params_find("X");
  if (!derived_in_range(s_info, p->s_max, q->s_max))
    return gp_error_set(err, GP_ERR_INVALID,
                        "s_max = %.6g, derived from L_stop = %g and phi0 = %g: must be <= %g; "
                        "set s_max, or use a larger phi0",
                        q->s_max, q->L_stop, q->phi0, s_info->max);
  if (!derived_in_range(x_info, p->X, q->X))
    return gp_error_set(err, GP_ERR_INVALID,
                        "X = %.6g, derived from s_max = %g and a plug of up to %g: must be <= "
                        "%g; use a smaller s_max or L_stop",
                        q->X, q->s_max, L_reach, x_info->max);
  if (q->X < X_min)
    return gp_error_set(err, GP_ERR_INVALID,
                        "X = %g: too short for s_max = %g and a plug of up to %g (needs "
                        "X >= %.1f so the front never reaches the far wall)",
                        q->X, q->s_max, L_reach, X_min);
  return GP_OK;
}

double gp_params_stop_travel(const gp_params *p) {
  if (!(p->L_stop > 0) || !(p->phi0 > 0 && p->phi0 < 1) || p->I >= 1.0) return p->s_max;
  const double s = (p->L_stop + 0.25 + 0.225 * p->D * p->D) * (1.0 - p->phi0) / p->phi0;
  return s < p->s_max ? s : p->s_max;
}

/* What the run needs of the resolved parameters: a whole number of steps,
 * a fill that reaches phi0 and grows within t_settle, samples and a
 * coarse-graining step that fit. */
static gp_rc check_run(const gp_params *q, gp_error *err) {
  /* the step counts (run.c) must be whole int64 numbers: a tiny I or dt
   * asks for more steps than a run could take (found by fuzzing) */
  const double u = gp_params_piston_speed(q);
  const double nsteps = q->t_settle / q->dt + q->s_max / (u * q->dt);
  if (!(nsteps <= GP_STEPS_MAX))
    return gp_error_set(err, GP_ERR_INVALID,
                        "I = %g, dt = %g: the run would take %.3g steps (t_settle / dt + s_max / "
                        "(u dt), u = I D^1.5 = %g); at most %g",
                        q->I, q->dt, nsteps, u, GP_STEPS_MAX);
  double phi_max = gp_params_phi0_max(q);
  if (q->phi0 > phi_max)
    return gp_error_set(err, GP_ERR_INVALID,
                        "phi0 = %g: the hexagonal fill reaches at most phi0 = %.3f for D = %g, "
                        "W = %g (nu_ref = %g, d_min = %g)",
                        q->phi0, phi_max, q->D, q->W, q->nu_ref, q->d_min);
  double a = gp_fill_spacing(q);
  double t_grow = (double)gp_fill_grow_steps(q, a) * q->dt;
  if (t_grow > 0.9 * q->t_settle)
    return gp_error_set(err, GP_ERR_INVALID,
                        "t_settle = %g: too short for phi0 = %g, whose fill starts on a lattice "
                        "of spacing %.2f and must grow the grains over t = %.3g; use t_settle >= "
                        "%.3g",
                        q->t_settle, q->phi0, a, t_grow, t_grow / 0.9);
  if (q->sample_ds > q->s_max)
    return gp_error_set(err, GP_ERR_INVALID, "sample_ds = %g: larger than s_max = %g",
                        q->sample_ds, q->s_max);
  if (!(q->sample_ds / (u * q->dt) >= 0.5)) /* rounds to no step (run.c) */
    return gp_error_set(err, GP_ERR_INVALID,
                        "sample_ds = %g: shorter than one step of the piston (u dt = %g)",
                        q->sample_ds, u * q->dt);
  if (q->cg_dx > q->X / 4)
    return gp_error_set(err, GP_ERR_INVALID, "cg_dx = %g: must be <= X/4 = %g", q->cg_dx,
                        q->X / 4);
  return GP_OK;
}

/* snapshot_s parsed against the resolved s_max into q->snapshot. */
static gp_rc resolve_snapshots(gp_params *q, gp_error *err) {
  /* snapshot_s against the resolved s_max, parsed here once into
   * q->snapshot; the message starts "snapshot_s = " like every
   * one-parameter error (the job file reader points at its line) */
  gp_error e;
  if (gp_snapshot_list_parse(q->snapshot_s, q->s_max, q->snapshot, GP_SNAPSHOT_MAX,
                             &q->n_snapshot, &e) != GP_OK) {
    char pre[GP_SNAPSHOT_TEXT_MAX + 40];
    snprintf(pre, sizeof pre, "snapshot displacements \"%s\": ", q->snapshot_s);
    size_t lp = strlen(pre);
    const char *why = strncmp(e.msg, pre, lp) == 0 ? e.msg + lp : e.msg;
    return gp_error_set(err, GP_ERR_INVALID, "snapshot_s = \"%s\": %s", q->snapshot_s, why);
  }
  return GP_OK;
}

gp_rc gp_params_resolve(gp_params *p, gp_error *err) {
  gp_params q = *p;
  gp_rc rc = check_ranges(&q, err);
  if (rc) return rc;
  resolve_unset(&q);
  if ((rc = check_choices(&q, err)) || (rc = resolve_width_dt(p, &q, err)) ||
      (rc = resolve_travel(p, &q, err)) || (rc = check_run(&q, err)) ||
      (rc = resolve_snapshots(&q, err)))
    return rc;
  *p = q;
  return GP_OK;
}

size_t gp_params_canonical(const gp_params *p, char *buf, size_t n) {
  size_t nt, len = 0;
  const gp_param_info *t = gp_params_table(&nt);
  if (n) buf[0] = 0;
  for (size_t i = 0; i < nt; i++) {
    /* a GP_HASH_IF_SET row only when set, so that the jobs from before
     * it existed keep their hashes */
    if (t[i].in_hash == GP_HASH_NO || gp_params_unset(p, &t[i])) continue;
    char item[96];
    if (t[i].type == GP_PT_STRING)
      snprintf(item, sizeof item, "%s%s=%s", len ? ";" : "", t[i].name,
               (const char *)p + t[i].offset);
    else if (t[i].type == GP_PT_U64)
      snprintf(item, sizeof item, "%s%s=%" PRIu64, len ? ";" : "", t[i].name,
               *(const uint64_t *)((const char *)p + t[i].offset));
    else
      snprintf(item, sizeof item, "%s%s=%.17g", len ? ";" : "", t[i].name,
               gp_params_get(p, &t[i]));
    size_t il = strlen(item);
    if (len + il < n) memcpy(buf + len, item, il + 1);
    len += il;
  }
  return len;
}

void gp_params_hash(const gp_params *p, char hex[17]) {
  char buf[4096];
  size_t len = gp_params_canonical(p, buf, sizeof buf);
  if (len >= sizeof buf) len = sizeof buf - 1;
  snprintf(hex, 17, "%016" PRIx64, gp_fnv1a(GP_FNV1A_OFFSET_JOB, buf, len));
}
