/* cli/bench.c: `grainpress bench`, the benchmark of the force loop on the
 * standard problem (docs/performance.md).
 *
 * The problem: D = 5, W = 10, cell length X = 60, the densest hexagonal fill
 * (every lattice layer that fits, about 3,550 grains), I = 0.01 and
 * dt = 5e-5.  The bed is settled under the gravity ramp (t_settle, default
 * 10, i.e. 2e5 steps) once and cached as a checkpoint keyed by the hash of
 * the resolved parameters; later runs load it.  Then N steps with the piston
 * moving are timed with CLOCK_MONOTONIC; settling and loading are not
 * counted.
 *
 * What this is not: a physics run (no samples, no observer output), or a
 * test of the answers (the engine tests do that).  It only reads the engine
 * through its public headers. */
#define _POSIX_C_SOURCE 200809L

#include "cli/bench.h"

#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "grainpress/alloc.h"
#include "grainpress/checkpoint.h"
#include "grainpress/error.h"
#include "grainpress/hash.h"
#include "grainpress/params.h"
#include "grainpress/observe.h"
#include "grainpress/run.h"
#include "grainpress/sim.h"
#include "cli/args.h"
#include "util/files.h"

/* The standard problem. */
#define BENCH_D 5.0
#define BENCH_W 10.0
#define BENCH_X 60.0
#define BENCH_I 0.01
#define BENCH_DT 5e-5
#define BENCH_STEPS 2000
/* Piston travel allowed by the parameters; the benchmark refuses more steps
 * than reach it.  Fixed (not derived from --steps) so that the settled state
 * is cached once for every step count. */
#define BENCH_S_MAX 5.0

#define BENCH_PATH_MAX 4096

typedef struct bench_opts {
  int threads;
  int64_t steps;
  double dt;           /* 0: the benchmark's 5e-5 */
  double settle_time;  /* < 0: the engine's default t_settle */
  int use_cache;
  char cache_dir[BENCH_PATH_MAX]; /* empty: the default directory */
  const char *write_lammps;       /* data file of the state at t = 0, or NULL */
  uint64_t seed;
  int64_t samples;     /* sampled steps timed after the plain ones (0: none) */
  const char *integrator; /* NULL: the engine's default (explicit) */
  int64_t block;          /* time the steps in blocks of this many (0: in one) */
  double W, X;            /* the bed's width and length (0: the standard's) */
  double I;               /* the piston's inertial number (0: the standard's) */
  double travel;          /* piston travel before the timed steps */
  int workers;            /* > 1: that many single-thread processes at once */
  int64_t save_every;     /* steps between the saves of a state being made (0: the default) */
} bench_opts;

static const char BENCH_HELP[] =
    "usage: grainpress bench [--threads T] [--steps N] [--dt DT]\n"
    "                        [--settle-time T] [--cache DIR | --no-cache]\n"
    "                        [--seed S] [--write-lammps FILE]\n"
    "                        [--integrator explicit|implicit_damping]\n"
    "                        [--samples K] [--blocks B]\n"
    "                        [--W W] [--X X] [--I I] [--travel S] [--workers N]\n"
    "                        [--save-every K]\n"
    "\n"
    "Times N steps (default 2000) of the standard problem: D = 5, W = 10,\n"
    "cell length 60, the densest hexagonal fill (3,390 grains at seed 1),\n"
    "piston at I = 0.01, dt = 5e-5.  The bed is settled first (gravity ramp\n"
    "over --settle-time, default the engine's t_settle = 10) and the settled\n"
    "state is cached in DIR (default $XDG_CACHE_HOME/grainpress or\n"
    "~/.cache/grainpress) as bench-settled-<params hash>.h5; with --travel S\n"
    "the piston then pushes S before the timed steps, and that state is\n"
    "cached too (bench-travel-<params hash>.h5).  Settling, travel and\n"
    "loading are not timed.  A state being made is saved on the way\n"
    "(bench-<kind>-<params hash>.partial.h5, ten times over work of more\n"
    "than 2e8 particle-steps, or every --save-every steps): a bench that is\n"
    "stopped or killed goes on from there the next time, to the same bits.\n"
    "\n"
    "  --threads T        OpenMP threads of the force loop (default 1)\n"
    "  --steps N          timed steps, N >= 1 (default 2000)\n"
    "  --dt DT            time step (default 5e-5; must be below the engine's bound)\n"
    "  --settle-time T    settling time before the piston starts (> 0)\n"
    "  --cache DIR        where settled states are kept\n"
    "  --no-cache         settle every time, write no cache\n"
    "  --seed S           fill seed (default 1)\n"
    "  --write-lammps F   write the state at t = 0 as a LIGGGHTS data file\n"
    "  --integrator I     explicit (default) or implicit_damping; the settled\n"
    "                     state is that integrator's (cached apart)\n"
    "                     (bench/liggghts/in.bench reads it)\n"
    "  --samples K        after the timed steps, time K sampled steps (contacts\n"
    "                     recorded, coarse graining, front, observer) and report\n"
    "                     sampling's share of a run that samples every sample_ds\n"
    "  --blocks B         take the N steps in blocks of B (B divides N, B >= 100)\n"
    "                     and report the blocks' rates too: quartiles and the\n"
    "                     fastest, as block_rate_p25 .. block_rate_max (a\n"
    "                     machine whose speed wanders shows it there; the\n"
    "                     trajectory is the same bits)\n"
    "  --W W, --X X       the bed's width and cell length (default 10 and 60;\n"
    "                     W = 20, X = 178 is the paper's base case bed)\n"
    "  --I I              the piston's inertial number (default 0.01), for the\n"
    "                     travel and the timed steps alike\n"
    "  --travel S         push the piston S (>= 0, default 0) before the timed\n"
    "                     steps, so they time a compacted, sheared bed\n"
    "  --workers N        time N single-thread processes stepping copies of\n"
    "                     the bed at once (a study's throughput on N cores),\n"
    "                     then one alone in the same run; reports both, their\n"
    "                     ratio as workers_speedup and whether every copy ended\n"
    "                     in the same state (1..256; not with --threads > 1,\n"
    "                     --samples or --blocks)\n"
    "  --save-every K     save the state being settled or pushed every K\n"
    "                     steps (K >= 1; with the cache only)\n"
    "\n"
    "Output: one 'key: value' line each; the last is particle_steps_per_s\n"
    "(with --workers, the N processes' combined rate).  Long settling and\n"
    "travel print their progress on stderr.\n"
    "Exit status: 0 done, 1 the simulation or a file failed, 2 bad usage.\n";

/* Parse argv into o (the one option parser, args.c).  Returns 0 to go on,
 * else the command ends with *code (0 after --help, 2 on bad usage, the
 * message already on stderr). */
static int bench_parse(int argc, char **argv, bench_opts *o, int *code) {
  memset(o, 0, sizeof *o);
  o->use_cache = 1;
  const char *cache = NULL;
  long long threads = 1, steps = BENCH_STEPS, seed = 1, samples = 0, block = 0,
            workers = 1, save_every = 0;
  double settle = -1.0;
  const gp_opt opts[] = {
      {.name = "--threads", .kind = GP_OPT_INT, .out = &threads,
       .rule = "must be an integer in 1..1024", .ilo = 1, .ihi = 1024},
      {.name = "--steps", .kind = GP_OPT_INT, .out = &steps, .rule = "must be an integer >= 1",
       .ilo = 1, .ihi = INT64_MAX / 2},
      {.name = "--dt", .kind = GP_OPT_REAL, .out = &o->dt, .rule = "must be a number > 0",
       .lo = 0, .hi = INFINITY, .lo_open = 1},
      {.name = "--settle-time", .kind = GP_OPT_REAL, .out = &settle,
       .rule = "must be a number > 0", .lo = 0, .hi = INFINITY, .lo_open = 1},
      {.name = "--cache", .kind = GP_OPT_TEXT, .out = &cache,
       .rule = "must be a directory path of 1 to 4031 characters",
       .max_len = sizeof o->cache_dir - 65},
      {.name = "--no-cache", .kind = GP_OPT_FLAG, .out = &o->use_cache, .set_to = 0},
      {.name = "--seed", .kind = GP_OPT_INT, .out = &seed, .rule = "must be an integer >= 0",
       .ilo = 0, .ihi = INT64_MAX},
      {.name = "--write-lammps", .kind = GP_OPT_TEXT, .out = &o->write_lammps,
       .rule = "must be a file name", .max_len = BENCH_PATH_MAX},
      {.name = "--samples", .kind = GP_OPT_INT, .out = &samples,
       .rule = "must be an integer in 1..1000", .ilo = 1, .ihi = 1000},
      {.name = "--integrator", .kind = GP_OPT_TEXT, .out = &o->integrator,
       .rule = "must be explicit or implicit_damping", .max_len = GP_INTEGRATOR_MAX - 1},
      {.name = "--blocks", .kind = GP_OPT_INT, .out = &block,
       .rule = "must be an integer >= 100 that divides --steps", .ilo = 100,
       .ihi = INT64_MAX / 2},
      {.name = "--W", .kind = GP_OPT_REAL, .out = &o->W, .rule = "must be a number > 0",
       .lo = 0, .hi = INFINITY, .lo_open = 1},
      {.name = "--X", .kind = GP_OPT_REAL, .out = &o->X, .rule = "must be a number > 0",
       .lo = 0, .hi = INFINITY, .lo_open = 1},
      {.name = "--I", .kind = GP_OPT_REAL, .out = &o->I, .rule = "must be a number > 0",
       .lo = 0, .hi = INFINITY, .lo_open = 1},
      {.name = "--travel", .kind = GP_OPT_REAL, .out = &o->travel,
       .rule = "must be a number >= 0", .lo = 0, .hi = INFINITY},
      {.name = "--workers", .kind = GP_OPT_INT, .out = &workers,
       .rule = "must be an integer in 1..256", .ilo = 1, .ihi = 256},
      {.name = "--save-every", .kind = GP_OPT_INT, .out = &save_every,
       .rule = "must be an integer >= 1", .ilo = 1, .ihi = INT64_MAX / 2},
  };
  gp_cmdline cl = {.cmd = "bench", .help = BENCH_HELP, .opts = opts,
                   .nopts = sizeof opts / sizeof opts[0]};
  if (gp_args_done(gp_args_parse(&cl, argc, argv), code)) return 1;
  o->threads = (int)threads;
  o->steps = steps;
  o->seed = (uint64_t)seed;
  o->samples = samples;
  o->block = block;
  o->settle_time = settle;
  o->workers = (int)workers;
  o->save_every = save_every;
  if (save_every > 0 && !o->use_cache) {
    fprintf(stderr, "grainpress bench: --save-every %lld saves into the cache: it takes no "
                    "--no-cache\n(see grainpress bench --help)\n",
            save_every);
    *code = 2;
    return 1;
  }
  if (o->workers > 1 && (threads > 1 || samples > 0 || block > 0)) {
    fprintf(stderr,
            "grainpress bench: --workers %d runs single-thread processes: it takes no "
            "--threads above 1, --samples or --blocks\n(see grainpress bench --help)\n",
            o->workers);
    *code = 2;
    return 1;
  }
  if (block > 0 && steps % block != 0) {
    fprintf(stderr,
            "grainpress bench: --blocks %lld: must divide --steps (%lld)\n"
            "(see grainpress bench --help)\n",
            block, steps);
    *code = 2;
    return 1;
  }
  if (cache) snprintf(o->cache_dir, sizeof o->cache_dir, "%s", cache);
  return 0;
}

/* The standard problem's parameters, resolved.  phi0 is the densest fill
 * the engine can reach (every layer); when the exact maximum is refused for
 * rounding, a hair below it. */
static gp_rc bench_params(const bench_opts *o, gp_params *out, gp_error *err) {
  gp_params p;
  gp_params_defaults(&p);
  p.D = BENCH_D;
  p.W = o->W > 0.0 ? o->W : BENCH_W;
  p.X = o->X > 0.0 ? o->X : BENCH_X;
  p.I = o->I > 0.0 ? o->I : BENCH_I;
  p.seed = o->seed;
  p.dt = o->dt > 0.0 ? o->dt : BENCH_DT;
  if (o->integrator) snprintf(p.integrator, sizeof p.integrator, "%s", o->integrator);
  if (o->settle_time > 0.0) p.t_settle = o->settle_time;
  p.s_max = BENCH_S_MAX + o->travel;
  snprintf(p.sweep, sizeof p.sweep, "bench");
  double phi_max = gp_params_phi0_lattice_max(&p);
  gp_rc rc = GP_ERR_INVALID;
  /* exact maximum first, then slightly below (floating-point slack) */
  const double shrink[3] = {1.0, 1.0 - 1e-9, 1.0 - 1e-6};
  for (int k = 0; k < 3; k++) {
    gp_params q = p;
    q.phi0 = phi_max * shrink[k];
    rc = gp_params_resolve(&q, err);
    if (rc == GP_OK) {
      *out = q;
      return GP_OK;
    }
    /* dt and other errors do not go away by lowering phi0 */
    if (k == 0 && !strstr(err->msg, "phi0")) break;
  }
  gp_error_prefix(err, "benchmark problem: ");
  return rc;
}

/* The default cache directory, or "" when there is none (no HOME). */
static void bench_default_cache(char *dir, size_t n) {
  const char *xdg = getenv("XDG_CACHE_HOME");
  const char *home = getenv("HOME");
  if (xdg && xdg[0] == '/')
    snprintf(dir, n, "%s/grainpress", xdg);
  else if (home && home[0])
    snprintf(dir, n, "%s/.cache/grainpress", home);
  else
    dir[0] = '\0';
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The rates of n timed blocks of `work` particle-steps each: quartiles
 * and the fastest (the nearest-rank quantiles of the sorted rates). */
static void bench_print_blocks(double *secs, int64_t n, double work) {
  for (int64_t b = 0; b < n; b++) secs[b] = secs[b] > 0 ? work / secs[b] : 0.0;
  qsort(secs, (size_t)n, sizeof *secs, cmp_double);
  printf("blocks: %" PRId64 "\n", n);
  printf("block_rate_p25: %.6g\n", secs[(n - 1) / 4]);
  printf("block_rate_median: %.6g\n", secs[(n - 1) / 2]);
  printf("block_rate_p75: %.6g\n", secs[(3 * (n - 1)) / 4]);
  printf("block_rate_max: %.6g\n", secs[n - 1]);
}

static double bench_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* FNV-1a 64 over the grain state in id order (x, v, w, r), so two runs can
 * be compared bitwise whatever order the engine keeps its arrays in. */
static uint64_t bench_state_hash(const gp_sim *s) {
  gp_particles P;
  gp_sim_particles(s, &P);
  size_t *where = gp_malloc((P.n ? P.n : 1) * sizeof *where, "bench id index");
  for (size_t i = 0; i < P.n; i++) where[i] = SIZE_MAX;
  for (size_t i = 0; i < P.n; i++)
    if (P.id[i] < P.n) where[P.id[i]] = i;
  uint64_t h = GP_FNV1A_OFFSET_JOB;
  for (size_t k = 0; k < P.n; k++) {
    size_t i = where[k];
    double vals[10] = {0};
    if (i != SIZE_MAX) {
      for (int a = 0; a < 3; a++) {
        vals[a] = P.x[i][a];
        vals[3 + a] = P.v[i][a];
        vals[6 + a] = P.w[i][a];
      }
      vals[9] = P.r[i];
    } else {
      vals[0] = NAN; /* ids not 0..n-1: make it visible */
    }
    h = gp_fnv1a(h, vals, sizeof vals);
  }
  gp_free(where);
  return h;
}

/* Write the current state of s as a LAMMPS/LIGGGHTS data file (atom_style
 * granular: id type diameter density x y z; then velocities and angular
 * velocities).  Type 1: grains; type 2 is left for the walls. */
static gp_rc bench_write_lammps(const gp_sim *s, const char *path, gp_error *err) {
  const gp_params *p = gp_sim_params(s);
  gp_particles P;
  gp_sim_particles(s, &P);
  FILE *f = fopen(path, "w");
  if (!f) return gp_error_set(err, GP_ERR_IO, "--write-lammps %s: %s", path, strerror(errno));
  const double pi = acos(-1.0);
  fprintf(f, "grainpress bench state at t = %.17g (piston x = %.17g), %zu grains\n\n",
          gp_sim_time(s), gp_sim_piston_x(s), P.n);
  fprintf(f, "%zu atoms\n2 atom types\n\n", P.n);
  fprintf(f, "0 %.17g xlo xhi\n0 %.17g ylo yhi\n0 %.17g zlo zhi\n\nAtoms\n\n", p->X, p->W,
          p->D);
  for (size_t i = 0; i < P.n; i++) {
    double r = P.r[i];
    double rho = P.m[i] / (4.0 / 3.0 * pi * r * r * r);
    fprintf(f, "%zu 1 %.17g %.17g %.17g %.17g %.17g\n", i + 1, 2.0 * r, rho, P.x[i][0],
            P.x[i][1], P.x[i][2]);
  }
  fprintf(f, "\nVelocities\n\n");
  for (size_t i = 0; i < P.n; i++)
    fprintf(f, "%zu %.17g %.17g %.17g %.17g %.17g %.17g\n", i + 1, P.v[i][0], P.v[i][1],
            P.v[i][2], P.w[i][0], P.w[i][1], P.w[i][2]);
  int bad = ferror(f);
  if (fclose(f) != 0) bad = 1;
  if (bad) return gp_error_set(err, GP_ERR_IO, "--write-lammps %s: write failed", path);
  return GP_OK;
}

/* The cache file of the state at the start of the timed steps:
 * DIR/bench-<kind>-<params hash>.h5, or "" without a cache. */
static void bench_cache_path(const bench_opts *o, const gp_params *p, const char *kind,
                             char *dir, size_t dn, char *path, size_t pn) {
  dir[0] = path[0] = '\0';
  if (!o->use_cache) return;
  if (o->cache_dir[0])
    snprintf(dir, dn, "%s", o->cache_dir);
  else
    bench_default_cache(dir, dn);
  if (!dir[0]) return;
  char hex[17];
  gp_params_hash(p, hex);
  snprintf(path, pn, "%s/bench-%s-%s.h5", dir, kind, hex);
}

/* The run saved at path when it is there and holds these parameters;
 * NULL (and a line on stderr when a file was refused) else.  *prev says
 * whether path.prev was taken. */
static gp_run *bench_cache_open(const char *path, const gp_params *p, int threads, int *prev) {
  struct stat st;
  *prev = 0;
  if (!path[0] || stat(path, &st) != 0) return NULL;
  gp_error lerr = {0};
  gp_run *r = NULL;
  if (gp_checkpoint_load(path, threads, &r, prev, &lerr) != GP_OK) {
    fprintf(stderr, "grainpress bench: cached %s refused (%s); making it again\n", path,
            lerr.msg);
    return NULL;
  }
  char hex[17], hex2[17];
  gp_params_hash(p, hex);
  gp_params_hash(gp_sim_params(gp_run_sim(r)), hex2);
  if (strcmp(hex, hex2) == 0) return r;
  fprintf(stderr, "grainpress bench: cached %s holds parameters %s, not %s; making it again\n",
          path, hex2, hex);
  gp_run_destroy(r);
  return NULL;
}

/* The cached run at path when it is there and holds these parameters at
 * the step of a piston travel s (0: t = 0); NULL (and a line on stderr
 * when a file was refused) else. */
static gp_run *bench_cache_load(const char *path, const gp_params *p, int threads, double s,
                                char *how, size_t hown) {
  int prev = 0;
  gp_run *r = bench_cache_open(path, p, threads, &prev);
  if (!r) return NULL;
  const int64_t want = gp_run_step_at(r, s), at = gp_sim_step_count(gp_run_sim(r));
  if (at == want) {
    snprintf(how, hown, "loaded %s%s", path, prev ? ".prev" : "");
    return r;
  }
  fprintf(stderr, "grainpress bench: cached %s is at step %" PRId64 ", not %" PRId64
                  "; making it again\n", path, at, want);
  gp_run_destroy(r);
  return NULL;
}

/* The partial file of the state cached at path (DIR/bench-KIND-HASH.h5):
 * DIR/bench-KIND-HASH.partial.h5; "" without a cache. */
static void bench_partial_path(const char *path, char *out, size_t n) {
  const size_t l = strlen(path);
  out[0] = '\0';
  if (l > 3) snprintf(out, n, "%.*s.partial.h5", (int)(l - 3), path);
}

/* The partial state at path of a stage that runs from the step of travel
 * s_from (s_from < 0: from the fill, step 0) to that of s_to, when it holds
 * these parameters strictly inside the stage; NULL else. */
static gp_run *bench_partial_load(const char *path, const gp_params *p, int threads,
                                  double s_from, double s_to) {
  int prev = 0;
  gp_run *r = bench_cache_open(path, p, threads, &prev);
  if (!r) return NULL;
  const int64_t lo = s_from < 0 ? 0 : gp_run_step_at(r, s_from), hi = gp_run_step_at(r, s_to),
                at = gp_sim_step_count(gp_run_sim(r));
  if (at > lo && at < hi) return r;
  gp_run_destroy(r);
  return NULL;
}

/* The partial file at path is spent once the state is cached: removed (a
 * line on stderr if it cannot be; a stale one is never loaded before the
 * cache). */
static void bench_partial_drop(const char *path) {
  gp_error e = {0};
  if (path[0] && gp_checkpoint_remove(path, &e) != GP_OK)
    fprintf(stderr, "grainpress bench: %s\n", e.msg);
}

/* Save run to the cache at path (a line on stderr if it cannot); 1 when saved. */
static int bench_cache_save(gp_run *run, const char *dir, const char *path, const char *what) {
  if (!path[0]) return 0;
  gp_error serr = {0};
  gp_provenance prov = {what};
  if (gp_mkdir_p(dir, &serr) != GP_OK) {
    fprintf(stderr, "grainpress bench: cache directory %s: %s; not caching\n", dir, serr.msg);
    return 0;
  }
  if (gp_checkpoint_save(run, path, &prov, &serr) != GP_OK) {
    fprintf(stderr, "grainpress bench: caching the %s in %s failed: %s\n", what, path,
            serr.msg);
    return 0;
  }
  return 1;
}

/* Step run from its step to step `to`, a stage that began at step `from`.
 * The stage goes in chunks of `every` steps (every = 0: ten chunks when it
 * is more than 2e8 particle-steps, else one), counted from `from`; after
 * each chunk but the last the state is saved to partial (when not "");
 * when the stage is in chunks, a line "<what>: 40% (step k of n)" goes to
 * stderr at each tenth of it. */
static gp_rc bench_advance(gp_run *run, int64_t from, int64_t to, int64_t every,
                           const char *what, const char *dir, const char *partial,
                           gp_error *err) {
  gp_sim *s = gp_run_sim(run);
  gp_particles P;
  gp_sim_particles(s, &P);
  const int64_t n = to - from;
  int64_t chunk = every;
  if (chunk <= 0) chunk = (double)n * (double)P.n > 2e8 ? (n + 9) / 10 : n; /* some 20 s or more */
  if (chunk <= 0) chunk = 1;
  int tenth = -1; /* the last tenth of the stage shown */
  for (int64_t at = gp_sim_step_count(s); at < to;) {
    int64_t next = from + ((at - from) / chunk + 1) * chunk;
    if (next > to) next = to;
    gp_rc rc = gp_sim_step(s, next - at, err);
    if (rc != GP_OK) return rc;
    at = next;
    const int t = (int)(10 * (at - from) / n);
    if (chunk < n && t != tenth) {
      fprintf(stderr, "grainpress bench: %s: %d%% (step %" PRId64 " of %" PRId64 ")\n", what,
              (int)(100 * (at - from) / n), at - from, n);
      tenth = t;
    }
    if (at < to && partial[0])
      bench_cache_save(run, dir, partial, "grainpress bench partial state");
  }
  return GP_OK;
}

/* The run at the start of the timed steps: the settled bed (fill and the
 * gravity ramp to t = 0), then with --travel the piston pushed that far.
 * Each state is loaded from the cache when a valid one is there, else made
 * and saved to it, going on from its partial state when one is there (and
 * saving that on the way).  *how says which. */
static gp_rc bench_start(const bench_opts *o, const gp_params *p, gp_run **out, char *how,
                         size_t hown, gp_error *err) {
  gp_rc rc = GP_OK;
  gp_run *run = NULL;
  char dir[BENCH_PATH_MAX], path[BENCH_PATH_MAX + 64], tpath[BENCH_PATH_MAX + 64];
  char ppath[BENCH_PATH_MAX + 80], tppath[BENCH_PATH_MAX + 80];
  char shown[BENCH_PATH_MAX + 256], from[96] = "";
  *out = NULL;
  bench_cache_path(o, p, "settled", dir, sizeof dir, path, sizeof path);
  bench_cache_path(o, p, "travel", dir, sizeof dir, tpath, sizeof tpath);
  bench_partial_path(path, ppath, sizeof ppath);
  bench_partial_path(tpath, tppath, sizeof tppath);
  if (o->travel > 0) {
    run = bench_cache_load(tpath, p, o->threads, o->travel, how, hown);
    if (run) goto done;
    run = bench_partial_load(tppath, p, o->threads, 0, o->travel);
    if (run) {
      snprintf(shown, sizeof shown, "settled earlier");
      goto travel;
    }
  }

  run = bench_cache_load(path, p, o->threads, 0, shown, sizeof shown);
  if (!run) {
    run = bench_partial_load(ppath, p, o->threads, -1, 0);
    if (run)
      snprintf(from, sizeof from, " (from the partial state at step %" PRId64 ")",
               gp_sim_step_count(gp_run_sim(run)));
    else if ((rc = gp_run_create(p, o->threads, &run, err)) != GP_OK)
      goto end;
    const int64_t nsettle = gp_sim_settle_steps(gp_run_sim(run));
    double t0 = bench_now();
    rc = bench_advance(run, 0, nsettle, o->save_every, "settling", dir, ppath, err);
    if (rc != GP_OK) {
      gp_error_prefix(err, "settling the benchmark bed: ");
      goto end;
    }
    double tsettle = bench_now() - t0;
    int saved = bench_cache_save(run, dir, path, "grainpress bench settled state");
    if (saved) bench_partial_drop(ppath);
    snprintf(shown, sizeof shown, "settled %" PRId64 " steps%s in %.3f s%s%s", nsettle, from,
             tsettle, saved ? ", saved " : ", not cached", saved ? path : "");
  }
  if (!(o->travel > 0)) {
    snprintf(how, hown, "%s", shown);
    goto done;
  }
travel:;
  const int64_t t_from = gp_run_step_at(run, 0), t_to = gp_run_step_at(run, o->travel),
                at = gp_sim_step_count(gp_run_sim(run));
  from[0] = '\0';
  if (at > t_from)
    snprintf(from, sizeof from, " (from the partial state at step %" PRId64 ")", at);
  double t0 = bench_now();
  rc = bench_advance(run, t_from, t_to, o->save_every, "travel", dir, tppath, err);
  if (rc != GP_OK) {
    gp_error_prefix(err, "pushing the piston %g before the timed steps: ", o->travel);
    goto end;
  }
  int saved = bench_cache_save(run, dir, tpath, "grainpress bench state after travel");
  if (saved) bench_partial_drop(tppath);
  snprintf(how, hown, "%s; travel %g in %" PRId64 " steps%s, %.3f s%s%s", shown, o->travel,
           t_to - t_from, from, bench_now() - t0, saved ? ", saved " : ", not cached",
           saved ? tpath : "");
done:
  *out = run;
  run = NULL;
end:
  gp_run_destroy(run);
  return rc;
}

/* Sampling cost: a sampled step is a step with the contacts recorded plus
 * gp_observer_sample; its extra time over a plain step (plain seconds),
 * per sample, against the steps between two samples of a run (sample_ds
 * of piston travel): *extra seconds, *share of a run's time, a sample
 * *every steps.  Steps samples sampled steps of run's sim. */
static gp_rc bench_sampling(gp_run *run, const gp_params *p, int64_t samples, double plain,
                            double *extra, double *share, int64_t *every, gp_error *err) {
  gp_sim *s = gp_run_sim(run);
  gp_observer *obs = gp_run_observer(run);
  gp_rc rc = GP_OK;
  double ts = bench_now();
  for (int64_t k = 0; k < samples && rc == GP_OK; k++) {
    gp_sim_record_contacts(s, 1);
    rc = gp_sim_step(s, 1, err);
    gp_sim_record_contacts(s, 0);
    if (rc == GP_OK) rc = gp_observer_sample(obs, s, err);
  }
  double per = (bench_now() - ts) / (double)samples;
  if (rc != GP_OK) return rc;
  *every = (int64_t)llround(gp_sim_params(s)->sample_ds /
                            (gp_params_piston_speed(p) * gp_sim_dt(s)));
  if (*every < 1) *every = 1;
  *extra = per - plain;
  *share = *extra / (*extra + (double)*every * plain);
  return GP_OK;
}

/* The problem and the state after the timed steps, one "key: value" a
 * line: what the bench ran, and the state hash two builds must agree on. */
static void bench_print_state(gp_sim *s, const gp_params *p, const char *how, int64_t rebuilds,
                              int64_t prunes, size_t n, int64_t steps, uint64_t hash) {
  printf("problem: D=%g W=%g X=%g I=%g phi0=%.6g seed=%" PRIu64 " t_settle=%g\n", p->D, p->W,
         p->X, p->I, p->phi0, p->seed, p->t_settle);
  printf("settle: %s\n", how);
  printf("piston_speed: %.12g\n", gp_params_piston_speed(p));
  printf("skin: %.6g\n", gp_sim_params(s)->skin);
  printf("contacts: %zu\n", gp_sim_n_contacts(s));
  printf("rebuilds: %" PRId64 "\n", rebuilds);
  printf("prunes: %" PRId64 "\n", prunes);
  size_t listed, active;
  gp_sim_pair_counts(s, &listed, &active);
  printf("pairs_listed: %zu\npairs_active: %zu\n", listed, active);
  size_t med, p90, p99;
  gp_sim_pair_spread(s, &med, &p90, &p99);
  printf("pair_index_gap_median: %zu\npair_index_gap_p90: %zu\npair_index_gap_p99: %zu\n", med,
         p90, p99);
  printf("state_hash: %016" PRIx64 "\n", hash);
  /* the process's high-water mark: the libraries, the bed, its lists, and
   * whatever settling, travel or a cache load needed on the way (with
   * --workers, the parent's: each copy's own is about the same) */
  struct rusage ru;
  if (getrusage(RUSAGE_SELF, &ru) == 0) printf("peak_rss_bytes: %lld\n", (long long)ru.ru_maxrss * 1024LL);
  printf("particles: %zu\n", n);
  printf("steps: %" PRId64 "\n", steps);
  printf("threads: %d\n", gp_sim_threads(s));
  printf("dt: %.6g\n", gp_sim_dt(s));
  printf("integrator: %s\n", gp_sim_params(s)->integrator);
}

/* One process's timed steps, as the parent reads them from its pipe. */
typedef struct bench_child {
  double t0, t1;     /* CLOCK_MONOTONIC, the same clock in every process */
  uint64_t hash;     /* bench_state_hash after the steps */
  int ok;
} bench_child;

/* Fork nw processes that each step their copy of run's bed by `steps`
 * once the parent lets them all go at once, and collect what each timed
 * in res[0..nw-1].  Returns 0 when every one came back. */
static int bench_fork(gp_run *run, int nw, int64_t steps, bench_child *res) {
  int go[2], back[2];
  if (pipe(go) != 0) return -1;
  if (pipe(back) != 0) {
    close(go[0]);
    close(go[1]);
    return -1;
  }
  fflush(NULL);
  int started = 0;
  pid_t *pid = gp_calloc((size_t)nw, sizeof *pid, "bench workers");
  for (; started < nw; started++) {
    pid[started] = fork();
    if (pid[started] < 0) break;
    if (pid[started] == 0) {
      close(go[1]);
      close(back[0]);
      bench_child c = {0};
      char b;
      gp_sim *s = gp_run_sim(run);
      gp_error err = {0};
      if (read(go[0], &b, 1) == 1) {
        c.t0 = bench_now();
        c.ok = gp_sim_step(s, steps, &err) == GP_OK;
        c.t1 = bench_now();
        c.hash = bench_state_hash(s);
      }
      if (!c.ok && err.msg[0]) fprintf(stderr, "grainpress bench: worker: %s\n", err.msg);
      /* one write of a few dozen bytes: atomic on a pipe, so the results
       * of the processes do not interleave */
      ssize_t w = write(back[1], &c, sizeof c);
      _exit(w == (ssize_t)sizeof c && c.ok ? 0 : 1);
    }
  }
  close(go[0]);
  close(back[1]);
  /* every process is waiting on go: release them together */
  for (int k = 0; k < started; k++) {
    const char b = 'g';
    if (write(go[1], &b, 1) != 1) break;
  }
  close(go[1]);
  int got = 0;
  while (got < started && read(back[0], &res[got], sizeof res[got]) == (ssize_t)sizeof res[got])
    got++;
  close(back[0]);
  int bad = started < nw || got < nw;
  for (int k = 0; k < started; k++) {
    int st = 0;
    if (waitpid(pid[k], &st, 0) != pid[k] || !WIFEXITED(st) || WEXITSTATUS(st) != 0) bad = 1;
  }
  gp_free(pid);
  return bad ? -1 : 0;
}

/* --workers N: N processes at once, each stepping its own copy of the bed,
 * then this process alone on its own (the same start, the same steps:
 * every copy must end in its state, which the report's state lines are);
 * the combined rate is all their particle-steps over the time from the
 * first start to the last end. */
static int bench_workers(gp_run *run, const gp_params *p, const bench_opts *o,
                         const char *how) {
  gp_sim *s = gp_run_sim(run);
  gp_particles P;
  gp_sim_particles(s, &P);
  const double work = (double)P.n * (double)o->steps;
  bench_child solo = {0};
  bench_child *res = gp_calloc((size_t)o->workers, sizeof *res, "bench worker results");
  int status = 1;
  gp_error err = {0};
  const int64_t rebuilds0 = gp_sim_rebuilds(s), prunes0 = gp_sim_prunes(s);
  if (bench_fork(run, o->workers, o->steps, res) != 0) {
    fprintf(stderr, "grainpress bench: a worker process failed or could not start\n");
    goto end;
  }
  solo.t0 = bench_now();
  if (gp_sim_step(s, o->steps, &err) != GP_OK) {
    fprintf(stderr, "grainpress bench: timed steps failed: %s\n", err.msg);
    goto end;
  }
  solo.t1 = bench_now();
  solo.hash = bench_state_hash(s);
  double first = res[0].t0, last = res[0].t1, slow = INFINITY, fast = 0.0;
  int same = 1;
  for (int k = 0; k < o->workers; k++) {
    if (res[k].t0 < first) first = res[k].t0;
    if (res[k].t1 > last) last = res[k].t1;
    const double r = work / (res[k].t1 - res[k].t0);
    if (r < slow) slow = r;
    if (r > fast) fast = r;
    same = same && res[k].hash == solo.hash;
  }
  const double solo_rate = work / (solo.t1 - solo.t0);
  const double combined = (double)o->workers * work / (last - first);
  bench_print_state(s, p, how, gp_sim_rebuilds(s) - rebuilds0, gp_sim_prunes(s) - prunes0, P.n,
                    o->steps, solo.hash);
  printf("workers: %d\n", o->workers);
  printf("workers_same_state: %s\n", same ? "yes" : "no");
  printf("solo_seconds: %.6f\n", solo.t1 - solo.t0);
  printf("seconds: %.6f\n", last - first);
  printf("solo_particle_steps_per_s: %.6g\n", solo_rate);
  printf("worker_particle_steps_per_s_min: %.6g\n", slow);
  printf("worker_particle_steps_per_s_max: %.6g\n", fast);
  printf("workers_speedup: %.4g\n", combined / solo_rate);
  printf("particle_steps_per_s: %.6g\n", combined);
  fflush(stdout);
  status = same ? 0 : 1;
  if (!same) fprintf(stderr, "grainpress bench: the workers' copies ended in different states\n");
end:
  gp_free(res);
  return status;
}

int gp_cmd_bench(int argc, char **argv) {
  bench_opts o;
  int status = 1;
  gp_run *run = NULL;
  gp_error err = {0};
  gp_params p;
  char how[3 * BENCH_PATH_MAX]; /* what bench_start did: two cache paths and some words */
  double *bsecs = NULL; /* each block's seconds, then its rate */

  int code;
  if (bench_parse(argc, argv, &o, &code)) return code;

  gp_gsl_quiet();
  if (bench_params(&o, &p, &err) != GP_OK) {
    fprintf(stderr, "grainpress bench: %s\n", err.msg);
    /* a value the user gave (--dt, --settle-time) that the engine refuses */
    return (o.dt > 0.0 || o.settle_time > 0.0 || o.integrator || o.W > 0.0 || o.X > 0.0 ||
            o.I > 0.0 || o.travel > 0.0)
               ? 2
               : 1;
  }
  double travel = gp_params_piston_speed(&p) * p.dt * (double)o.steps;
  if (travel > BENCH_S_MAX) {
    fprintf(stderr, "grainpress bench: --steps %" PRId64 " moves the piston %.3g, more than "
                    "the benchmark's %.3g; use fewer steps\n", o.steps, travel, BENCH_S_MAX);
    return 2;
  }

  if (bench_start(&o, &p, &run, how, sizeof how, &err) != GP_OK) {
    fprintf(stderr, "grainpress bench: %s\n", err.msg);
    goto end;
  }
  gp_sim *s = gp_run_sim(run);
  gp_sim_set_threads(s, o.threads);
  gp_sim_record_contacts(s, 0);
  if (o.write_lammps && bench_write_lammps(s, o.write_lammps, &err) != GP_OK) {
    fprintf(stderr, "grainpress bench: %s\n", err.msg);
    goto end;
  }

  gp_particles P;
  gp_sim_particles(s, &P);
  if (o.workers > 1) {
    status = bench_workers(run, &p, &o, how);
    goto end;
  }
  int64_t rebuilds0 = gp_sim_rebuilds(s);
  int64_t prunes0 = gp_sim_prunes(s);
  gp_sim_solver_stats_reset(s);
  const int64_t nblocks = o.block > 0 ? o.steps / o.block : 1;
  bsecs = gp_malloc((size_t)nblocks * sizeof *bsecs, "block times");
  double t0 = bench_now(), tb = t0;
  gp_rc rc = GP_OK;
  for (int64_t b = 0; b < nblocks && rc == GP_OK; b++) {
    rc = gp_sim_step(s, o.steps / nblocks, &err);
    const double t = bench_now();
    bsecs[b] = t - tb;
    tb = t;
  }
  double secs = tb - t0;
  int64_t solves, iters, unconverged;
  gp_sim_solver_stats(s, &solves, &iters, &unconverged);
  if (rc != GP_OK) {
    fprintf(stderr, "grainpress bench: timed steps failed: %s\n", err.msg);
    goto end;
  }
  double sample_extra = 0.0, sample_share = 0.0;
  int64_t sample_every = 0;
  if (o.samples > 0 &&
      bench_sampling(run, &p, o.samples, secs / (double)o.steps, &sample_extra, &sample_share,
                     &sample_every, &err) != GP_OK) {
    fprintf(stderr, "grainpress bench: sampled steps failed: %s\n", err.msg);
    goto end;
  }
  bench_print_state(s, &p, how, gp_sim_rebuilds(s) - rebuilds0, gp_sim_prunes(s) - prunes0, P.n,
                    o.steps, bench_state_hash(s));
  if (solves > 0) {
    printf("cg_iterations_per_step: %.4g\n", (double)iters / (double)solves);
    printf("cg_unconverged_steps: %" PRId64 "\n", unconverged);
  }
  printf("seconds: %.6f\n", secs);
  if (o.block > 0) bench_print_blocks(bsecs, nblocks, (double)P.n * (double)o.block);
  if (o.samples > 0) {
    printf("samples: %" PRId64 "\n", o.samples);
    printf("sample_seconds: %.6g\n", sample_extra);
    printf("sample_every_steps: %" PRId64 "\n", sample_every);
    printf("sample_share: %.6g\n", sample_share);
  }
  /* time to solution compares integrators of different dt: simulated time per second */
  printf("simulated_time_per_s: %.6g\n", secs > 0 ? gp_sim_dt(s) * (double)o.steps / secs : 0.0);
  printf("particle_steps_per_s: %.6g\n", secs > 0 ? (double)P.n * (double)o.steps / secs : 0.0);
  fflush(stdout);
  status = 0;
end:
  gp_free(bsecs);
  gp_run_destroy(run);
  return status;
}
