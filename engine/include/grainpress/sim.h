/* grainpress/sim.h: the simulation handle.  A gp_sim owns the grains, the
 * plates, the piston and the contact history, and advances them with
 * velocity Verlet.  It knows nothing of files, samples or databases: the
 * observers and the checkpoint writer read it through the accessors here.
 *
 * Geometry (docs/physics.md "The system"): plates at z = 0 and z = D,
 * periodic in y with width W, piston (normal +x) at x = s(t) = u max(t, 0), far wall at x = X.
 * Clock: the integer step counter; t = step * dt - t_settle. */
#ifndef GRAINPRESS_SIM_H
#define GRAINPRESS_SIM_H

#include <stddef.h>
#include <stdint.h>

#include "grainpress/error.h"
#include "grainpress/params.h"

typedef struct gp_sim gp_sim;

/* Read-only view of the grain arrays (valid until the next step). */
typedef struct gp_particles {
  size_t n;
  const uint32_t *id;     /* stable grain id, 0..n-1 at creation */
  const double (*x)[3];   /* position (y wrapped into [0, W)) */
  const double (*v)[3];   /* velocity */
  const double (*w)[3];   /* angular velocity */
  const double *r;        /* radius */
  const double *m;        /* mass */
} gp_particles;

/* What touches a grain. */
typedef enum gp_contact_kind {
  GP_CONTACT_PAIR = 0,
  GP_CONTACT_BOTTOM = 1, /* plate z = 0 */
  GP_CONTACT_TOP = 2,    /* plate z = D */
  GP_CONTACT_PISTON = 3,
  GP_CONTACT_FAR = 4,    /* far wall x = X */
  GP_NWALLS = 4
} gp_contact_kind;

/* One active contact of the last force evaluation.  For a pair, i is the
 * grain of lower id (the contact law's P), j the other, f the force on i (j feels -f),
 * branch = x_i - x_j (minimum image).  For a wall, j is unused, f the force
 * on grain i and branch = x_i - contact point. */
typedef struct gp_contact {
  uint32_t i, j;    /* indices into the current gp_particles arrays */
  int kind;         /* gp_contact_kind */
  double overlap;
  double f[3];
  double branch[3];
  double c[3];      /* contact point (y not wrapped for pairs across the boundary) */
} gp_contact;

/* Build the cell and fill it (lattice, polydispersity, phi0 control) at
 * t = -t_settle.  p must be resolved (gp_params_resolve).  Returns GP_OK and
 * *out, or an error code with err filled and *out NULL. */
gp_rc gp_sim_create(const gp_params *p, gp_sim **out, gp_error *err);
/* Free everything; NULL is a no-op. */
void gp_sim_destroy(gp_sim *s);

/* OpenMP threads of the force loop (default 1).  Results are bitwise
 * repeatable for a fixed thread count. */
void gp_sim_set_threads(gp_sim *s, int threads);
int gp_sim_threads(const gp_sim *s);

/* Advance nsteps steps.  Stops early with GP_ERR_UNSTABLE and a message
 * naming grain, position and time when a health check fails. */
gp_rc gp_sim_step(gp_sim *s, int64_t nsteps, gp_error *err);

/* When on, each force evaluation records the active contacts (gp_sim_contacts). */
void gp_sim_record_contacts(gp_sim *s, int on);
/* Contacts of the last force evaluation done with recording on. */
const gp_contact *gp_sim_contacts(const gp_sim *s, size_t *n);

const gp_params *gp_sim_params(const gp_sim *s);
void gp_sim_particles(const gp_sim *s, gp_particles *out);
int64_t gp_sim_step_count(const gp_sim *s);
double gp_sim_dt(const gp_sim *s);
double gp_sim_time(const gp_sim *s);       /* t = step dt - t_settle */
int64_t gp_sim_settle_steps(const gp_sim *s); /* the step at which t = 0 */
double gp_sim_piston_x(const gp_sim *s);   /* s = u max(t, 0) */
double gp_sim_gravity(const gp_sim *s);    /* the ramp g(t) in [0, 1] */

/* Normal force between the piston and the grains in the last force
 * evaluation: the x-component of the piston's force on the grains, equal
 * and opposite to theirs on the piston; > 0 in compression. */
double gp_sim_piston_force(const gp_sim *s);
/* Sum of that force over the steps since the last reset, and their count;
 * reset with gp_sim_piston_force_reset (the sample interval's running sum). */
void gp_sim_piston_force_sum(const gp_sim *s, double *sum, int64_t *count);
void gp_sim_piston_force_reset(gp_sim *s);
/* Since the last gp_sim_health_peaks_reset: the largest overlap (as a
 * fraction of the smaller diameter) of any step, and the most grains outside
 * the cell (behind the piston, past a plate or the far wall) at one step.
 * Kept under health = warn only (both 0 under abort, where either fails the
 * run); the observer reads and resets them at every sample. */
void gp_sim_health_peaks(const gp_sim *s, double *overlap, int64_t *outside);
void gp_sim_health_peaks_reset(gp_sim *s);
/* Largest overlap / smaller diameter over all contacts, last force evaluation. */
double gp_sim_max_overlap(const gp_sim *s);
/* Number of active contacts (pairs + walls), last force evaluation. */
size_t gp_sim_n_contacts(const gp_sim *s);
/* Translational + rotational kinetic energy. */
double gp_sim_kinetic_energy(const gp_sim *s);
/* Neighbour-list rebuilds so far (for tests and the benchmark). */
int64_t gp_sim_rebuilds(const gp_sim *s);
/* Prunes of the list so far, and the pairs the list and its active part
 * (the pairs the force loop tests) hold now (for tests and the benchmark). */
int64_t gp_sim_prunes(const gp_sim *s);
void gp_sim_pair_counts(const gp_sim *s, size_t *listed, size_t *active);
/* How far apart in memory the listed pairs' grains lie: the median and the
 * 90th and 99th percentiles of |i - j| over the list's pairs (i, j their
 * array indices), 0 for an empty list.  The engine keeps the grains in
 * cell order (re-sorted at every rebuild), so these stay near the grains
 * of a few cell columns whatever the bed has been through; the benchmark
 * prints them beside the rate (docs/performance.md "Memory order"). */
void gp_sim_pair_spread(const gp_sim *s, size_t *median, size_t *p90, size_t *p99);
/* implicit_damping: the solves since the last reset, their conjugate-
 * gradient iterations and how many stopped at the iteration cap before
 * reaching the tolerance (all 0 for the explicit integrator). */
void gp_sim_solver_stats(const gp_sim *s, int64_t *solves, int64_t *iters,
                         int64_t *unconverged);
void gp_sim_solver_stats_reset(gp_sim *s);

/* Reference implementation for tests: the O(N^2) contact search and force
 * loop, on a copy of the state, same laws.  Writes per-grain force and
 * torque (arrays of n) without touching s's history.  Forces are those the
 * fast loop would produce at the current state with the current history. */
void gp_sim_forces_reference(const gp_sim *s, double (*f)[3], double (*tq)[3]);
/* The fast loop's forces at the current state, same contract (no history update). */
void gp_sim_forces_fast(const gp_sim *s, double (*f)[3], double (*tq)[3]);

#endif
