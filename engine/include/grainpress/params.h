/* grainpress/params.h: the parameters of one job, their defaults, their
 * allowed ranges and their canonical form.  Everything that names a
 * parameter (job files, --set, checkpoint attributes, database columns)
 * iterates the one table below, so a parameter is added in one place.
 *
 * Units (docs/physics.md "Units"): largest diameter 1, its mass 1, g = 1. */
#ifndef GRAINPRESS_PARAMS_H
#define GRAINPRESS_PARAMS_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "grainpress/error.h"

#define GP_SWEEP_MAX 64
/* integrator: its text with the NUL ("explicit", "implicit_damping") */
#define GP_INTEGRATOR_MAX 24
/* health, wall_spin: their texts with the NUL ("abort", "warn"; "free", "locked") */
#define GP_CHOICE_MAX 16
/* snapshot_s: its text (with the NUL) and the number of displacements it may list */
#define GP_SNAPSHOT_TEXT_MAX 512
#define GP_SNAPSHOT_MAX 100
#define GP_PI 3.14159265358979323846

typedef struct gp_params {
  /* geometry and driving */
  double D;      /* plate gap */
  double W;      /* periodic width in y; 0 = 100 / D (piston area 100) */
  double X;      /* cell length in x (piston start to far wall); 0 = derived */
  double phi0;   /* requested initial packing fraction (nu / nu_ref) */
  double I;      /* inertial number; piston speed u = I D^(3/2) */
  double d_min;  /* smallest diameter; diameters uniform in [d_min, 1] */
  double nu_ref; /* plug solid fraction assumed by the fill to reach phi0 */
  uint64_t seed; /* GSL mt19937 seed of the fill */
  /* time stepping and stop */
  double dt;        /* time step; 0 = default (0.8 of the dashpot bound) */
  double t_settle;  /* gravity ramps from 0 at t = -t_settle to 1 at t = 0 */
  double L_stop;    /* stop when the plug reaches this length; 0 = 10 D (unless s_max set) */
  double s_max;     /* stop at this piston travel; 0 = derived from L_stop */
  double sample_ds; /* piston travel between samples */
  double cg_width;  /* coarse-graining Gaussian standard deviation */
  double cg_dx;     /* coarse-graining bin spacing */
  /* contact law (docs/physics.md "Contact laws") */
  double k_n, gamma_n;
  double k_t, gamma_t, mu_t;
  double k_r, gamma_r, mu_r, mu_r_wall;
  /* sliding friction of a grain on the plates (z = 0, z = D) and on the
   * piston and far wall: GP_PARAM_UNSET (the default) means mu_t, any value
   * in [0, 10] that one, 0 frictionless.  Read them through
   * gp_params_mu_t_wall and gp_params_mu_t_piston. */
  double mu_t_wall, mu_t_piston;
  /* numerics and health */
  double skin;        /* Verlet skin */
  double overlap_max; /* largest allowed overlap, as a fraction of the smaller diameter */
  char sweep[GP_SWEEP_MAX]; /* label grouping jobs; not part of the job hash */
  /* piston displacements s at which the runner appends a particle snapshot
   * ("5, 10, 20"; "" for none): each in (0, s_max], increasing.  Not part of
   * the job hash: snapshots change no result (docs/cli.md). */
  char snapshot_s[GP_SNAPSHOT_TEXT_MAX];
  /* "explicit" (velocity Verlet, the default; "" reads as it) or
   * "implicit_damping" (the normal dashpots of pairs and walls solved
   * backward in time, docs/physics.md "Implicit damping").  Part of the job
   * hash only when it is not explicit, so the hashes of explicit jobs are
   * those of the parameter table without it. */
  char integrator[GP_INTEGRATOR_MAX];
  /* "abort" (the default; "" reads as it): a grain outside the cell (behind
   * the piston, past a plate or the far wall) or an overlap above
   * overlap_max fails the run.  "warn": the run goes on (the walls are
   * half-spaces that push back however deep a grain goes); every sample
   * records the largest overlap and the most grains outside since the one
   * before (docs/physics.md "Health").  A non-finite grain fails either way.
   * In the job hash only when not abort. */
  char health[GP_CHOICE_MAX];
  /* "free" (the default; "" reads as it): a grain touching a wall spins,
   * resisted by the rolling friction mu_r_wall.  "locked": every spin
   * component of a grain touching a plate, the piston or the far wall is
   * held at zero (its torque dropped), the literal reading of "prohibited
   * from rotating" (docs/physics.md "Walls").  In the job hash only when not
   * free. */
  char wall_spin[GP_CHOICE_MAX];
  /* derived, not in the table: snapshot_s parsed by gp_params_resolve
   * (n_snapshot displacements, increasing, each in (0, s_max]); 0 entries
   * until the params are resolved */
  size_t n_snapshot;
  double snapshot[GP_SNAPSHOT_MAX];
} gp_params;

typedef enum gp_param_type { GP_PT_DOUBLE, GP_PT_U64, GP_PT_STRING } gp_param_type;

/* A number parameter not set: its row's unset_is parameter gives its value.
 * NaN, so that no value a job could set means it (NULL in the jobs table). */
#define GP_PARAM_UNSET NAN

/* How a parameter enters the canonical form, i.e. the job's identity. */
typedef enum gp_param_hash {
  GP_HASH_NO = 0,  /* never: labels and outputs that change no result */
  GP_HASH_YES = 1, /* always, with its resolved value */
  /* Only when set, so that adding such a parameter keeps the hashes of every
   * existing job: a text other than "" and the row's default text unset_is;
   * a number other than GP_PARAM_UNSET.  gp_params_resolve turns "" into the
   * default text, and a number equal to the value it would take unset into
   * GP_PARAM_UNSET, so that a default written out hashes as one left out. */
  GP_HASH_IF_SET = 2
} gp_param_hash;

/* One row of the parameter table. */
typedef struct gp_param_info {
  const char *name;   /* as in job files, --set and the jobs table */
  gp_param_type type;
  size_t offset;      /* offsetof(gp_params, field) */
  size_t size;        /* sizeof the field (a GP_PT_STRING's char array, with its NUL) */
  double min, max;    /* allowed closed range, after "zero means derived" */
  int zero_is_auto;   /* 0 means "derive it" (W, X, dt, L_stop, s_max) */
  int min_exclusive;  /* the range is (min, max] instead of [min, max] */
  gp_param_hash in_hash; /* whether (and when) in the canonical form and the job hash */
  /* GP_HASH_IF_SET rows, what the parameter is when not set: for a text,
   * its default text ("explicit"); for a number, the name of the parameter
   * whose value it takes ("mu_t").  NULL for the other rows. */
  const char *unset_is;
  const char *help;
} gp_param_info;

/* The table, in canonical order; *n receives its length. */
const gp_param_info *gp_params_table(size_t *n);
/* The row named name, or NULL. */
const gp_param_info *gp_params_find(const char *name);

/* The defaults: D = 5, phi0 = 0.5, I = 0.01, seed 1, the contact table;
 * the GP_HASH_IF_SET numbers (mu_t_wall, mu_t_piston) GP_PARAM_UNSET. */
void gp_params_defaults(gp_params *p);

/* Parse value for the parameter name, check it against its range and store it.
 * Errors name the parameter, the value and the allowed range. */
gp_rc gp_params_set(gp_params *p, const char *name, const char *value, gp_error *err);

/* Fill every "0 = derived" field (W, X, dt, L_stop, s_max) and check the
 * parameters together: each range, dt below the stability bound, a cell long
 * enough for the stop criterion, a phi0 the fill can reach.  On error p is
 * left unchanged. */
gp_rc gp_params_resolve(gp_params *p, gp_error *err);

/* Canonical text of the hashed parameters ("D=5;W=20;..." with %.17g; the
 * GP_HASH_IF_SET ones only when set), written to buf (size n); returns the
 * length it needs.  Call on resolved
 * params so that defaults and explicit values hash alike. */
size_t gp_params_canonical(const gp_params *p, char *buf, size_t n);
/* 16 hex digits of the FNV-1a 64-bit hash of the canonical text, into hex[17]. */
void gp_params_hash(const gp_params *p, char hex[17]);

/* The snapshot list of snapshot_s (the paper's Figures 1 and 4), which
 * gp_params_resolve parses into gp_params.snapshot.  Parse a list such as
 * "5, 10, 20" into s[0..*n-1] (at most max entries): each a finite number
 * in (0, s_max], strictly increasing; "" is an empty list.  Errors name the
 * list, the bad entry and the allowed range; on error *n is 0. */
gp_rc gp_snapshot_list_parse(const char *text, double s_max, double *s, size_t max,
                             size_t *n, gp_error *err);

/* Value of a parameter as a double (U64 converted), for tables and attributes:
 * the stored one, GP_PARAM_UNSET for a number not set. */
double gp_params_get(const gp_params *p, const gp_param_info *info);
/* 1 when the row is GP_HASH_IF_SET and p does not set it: a number at
 * GP_PARAM_UNSET, a text "" or its default text. */
int gp_params_unset(const gp_params *p, const gp_param_info *info);
/* The value the model uses: gp_params_get, or for a number not set the
 * value of its unset_is parameter. */
double gp_params_value(const gp_params *p, const gp_param_info *info);
/* The sliding friction of grain-plate contacts (z = 0 and z = D) and of
 * grain-piston and grain-far-wall contacts: the parameter when set, else
 * mu_t.  Grain pairs always use mu_t. */
double gp_params_mu_t_wall(const gp_params *p);
double gp_params_mu_t_piston(const gp_params *p);

/* Derived quantities. */
double gp_params_piston_speed(const gp_params *p); /* u = I D^1.5 */
/* Stability bound of velocity Verlet for the lightest pair (m_eff =
 * m_min / 2) with its spring and over-damped dashpot, and for its sliding
 * and rolling springs: the smallest of them (docs/physics.md).  With the
 * implicit_damping integrator the normal dashpot drops out of the bound
 * (springs only). */
double gp_params_dt_bound(const gp_params *p);
/* 1 when p->integrator is implicit_damping (after gp_params_resolve). */
int gp_params_implicit(const gp_params *p);
/* 1 when p->health is warn / p->wall_spin is locked (after gp_params_resolve). */
int gp_params_health_warn(const gp_params *p);
int gp_params_wall_spin_locked(const gp_params *p);
/* The piston travel at which a resolved job is expected to stop: s_max
 * without an L_stop or at I >= 1 (no plug of 2 D forms there), else the
 * travel at which the plug reaches L_stop,
 * (L_stop + 0.25 + 0.225 D^2) (1 - phi0) / phi0 (the plug's front moves
 * at about phi0 / (1 - phi0) of the piston's speed once it spans the gap;
 * the offset fitted to the paper-windows jobs at D = 2, 3, 5 and 8,
 * docs/performance.md "The model against the jobs that ran"), and never
 * past s_max.  An estimate for the cost model; the run itself stops on
 * its measured plug. */
double gp_params_stop_travel(const gp_params *p);
/* Densest phi0 the fill reaches for this D, W, d_min and nu_ref: the lattice
 * of the smallest spacing, or a settled cross-section solid fraction of 0.55,
 * whichever is less. */
double gp_params_phi0_max(const gp_params *p);
/* Densest phi0 the lattice of spacing 1 holds (no growth phase): every
 * layer that fits, less the fill's 5% margin for random diameters. */
double gp_params_phi0_lattice_max(const gp_params *p);

#endif
