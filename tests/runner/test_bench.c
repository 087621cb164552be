/* test_bench.c: `grainpress bench` (runner/cli/bench.c) end to end, on a short
 * settle: usage errors exit 2 with a message, the report has every key and
 * a rate that is particles * steps / seconds, the settled-state cache is
 * written, reused and bitwise the state a fresh settle gives, and the
 * LIGGGHTS data file holds the same grains inside the cell; the bed's size
 * and the piston travel before the timed steps (cached the same way), and
 * --workers: copies stepped at once end where one alone does. */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/bench.h"
#include "gp_test.h"

static char g_out[1 << 16];

/* Run gp_cmd_bench on a NULL-terminated argument list with stdout captured
 * into g_out; returns its status. */
static int bench(const char *first, ...) __attribute__((sentinel));
static int bench(const char *first, ...) {
  char *argv[32];
  int argc = 0;
  argv[argc++] = (char *)"bench";
  va_list ap;
  va_start(ap, first);
  for (const char *a = first; a && argc < 31; a = va_arg(ap, const char *))
    argv[argc++] = (char *)a;
  va_end(ap);
  argv[argc] = NULL;

  fflush(stdout);
  FILE *tmp = tmpfile();
  int saved = dup(1);
  if (!tmp || saved < 0) {
    fprintf(stderr, "test_bench: cannot capture stdout\n");
    exit(1);
  }
  dup2(fileno(tmp), 1);
  int rc = gp_cmd_bench(argc, argv);
  fflush(stdout);
  dup2(saved, 1);
  close(saved);
  rewind(tmp);
  size_t k = fread(g_out, 1, sizeof g_out - 1, tmp);
  g_out[k] = '\0';
  fclose(tmp);
  fprintf(stderr, "--- bench");
  for (int i = 1; i < argc; i++) fprintf(stderr, " %s", argv[i]);
  fprintf(stderr, " -> %d\n%s", rc, g_out);
  return rc;
}

/* The value text of "key: value" in g_out, or NULL. */
static const char *value_of(const char *key) {
  static char buf[4096];
  size_t kl = strlen(key);
  const char *p = g_out;
  while (p && *p) {
    if (strncmp(p, key, kl) == 0 && p[kl] == ':' && p[kl + 1] == ' ') {
      const char *v = p + kl + 2;
      size_t n = strcspn(v, "\n");
      if (n >= sizeof buf) n = sizeof buf - 1;
      memcpy(buf, v, n);
      buf[n] = '\0';
      return buf;
    }
    p = strchr(p, '\n');
    if (p) p++;
  }
  return NULL;
}

static double num_of(const char *key) {
  const char *v = value_of(key);
  return v ? strtod(v, NULL) : NAN;
}

/* The last non-empty line of g_out. */
static const char *last_line(void) {
  static char buf[256];
  size_t n = strlen(g_out);
  while (n > 0 && g_out[n - 1] == '\n') n--;
  size_t s = n;
  while (s > 0 && g_out[s - 1] != '\n') s--;
  size_t len = n - s < sizeof buf - 1 ? n - s : sizeof buf - 1;
  memcpy(buf, g_out + s, len);
  buf[len] = '\0';
  return buf;
}

static void remove_dir(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return;
  struct dirent *e;
  char path[4096];
  while ((e = readdir(d)) != NULL) {
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    unlink(path);
  }
  closedir(d);
  rmdir(dir);
}

/* mkdtemp(tmpl), counted as a failure when it cannot: 1 when made. */
static int temp_dir(char *tmpl) {
  if (mkdtemp(tmpl)) return 1;
  perror("mkdtemp");
  gp_test_failures++;
  return 0;
}

static void test_usage(void) {
  CHECK(bench("--threads", "0", NULL) == 2);
  CHECK(bench("--threads", "-3", NULL) == 2);
  CHECK(bench("--threads", "2x", NULL) == 2);
  CHECK(bench("--steps", "-1", NULL) == 2);
  CHECK(bench("--steps", "0", NULL) == 2);
  CHECK(bench("--steps=abc", NULL) == 2);
  CHECK(bench("--dt", "-1e-5", NULL) == 2);
  CHECK(bench("--dt", "nan", NULL) == 2);
  CHECK(bench("--settle-time", "0", NULL) == 2);
  CHECK(bench("--threads", NULL) == 2);
  CHECK(bench("--frobnicate", NULL) == 2);
  /* 1e9 steps at u = 0.112, dt = 5e-5 would push the piston 5590 */
  CHECK(bench("--steps", "1000000000", "--no-cache", NULL) == 2);
  /* a dt far above the dashpot bound is refused by the engine's resolve */
  CHECK(bench("--dt", "0.01", "--no-cache", NULL) == 2);
  /* blocks of fewer than 100 steps, or that do not divide --steps */
  CHECK(bench("--blocks", "50", "--steps", "100", NULL) == 2);
  CHECK(bench("--blocks", "300", "--steps", "1000", "--no-cache", NULL) == 2);
  CHECK(bench("--W", "0", NULL) == 2);
  CHECK(bench("--X", "-5", NULL) == 2);
  CHECK(bench("--I", "0", NULL) == 2);
  CHECK(bench("--travel", "-1", NULL) == 2);
  CHECK(bench("--workers", "0", NULL) == 2);
  CHECK(bench("--workers", "257", NULL) == 2);
  CHECK(bench("--workers", "2", "--threads", "2", NULL) == 2);
  CHECK(bench("--workers", "2", "--samples", "3", NULL) == 2);
  CHECK(bench("--workers", "2", "--blocks", "100", "--steps", "200", NULL) == 2);
  /* a cell too short for the travel: the engine's X rule, named */
  CHECK(bench("--X", "30", "--travel", "20", "--no-cache", NULL) == 2);
  CHECK(bench("--help", NULL) == 0);
  CHECK(strstr(g_out, "usage: grainpress bench") != NULL);
  CHECK(strstr(g_out, "--travel S") != NULL && strstr(g_out, "--workers N") != NULL);
  CHECK(strstr(g_out, "--blocks B") != NULL);
}

static void check_report(int steps, int threads) {
  const char *keys[] = {"particles", "steps", "threads", "dt", "seconds",
                        "particle_steps_per_s", "settle", "state_hash", "peak_rss_bytes"};
  for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
    if (!value_of(keys[k])) {
      fprintf(stderr, "missing key %s\n", keys[k]);
      CHECK(value_of(keys[k]) != NULL);
    }
  }
  CHECK(strncmp(last_line(), "particle_steps_per_s: ", 22) == 0);
  double n = num_of("particles");
  /* densest hexagonal fill of 60 x 10 x 5: 5 layers of 10 rows of about
   * 60 sites (3,000; an estimate was "about 3,550") */
  CHECK(n >= 2800 && n <= 4200);
  /* more than the bed's own arrays (15 doubles a grain), less than 1 GiB */
  CHECK(num_of("peak_rss_bytes") > 120.0 * n && num_of("peak_rss_bytes") < 1073741824.0);
  CHECK_NEAR(num_of("steps"), steps, 0);
  CHECK_NEAR(num_of("threads"), threads, 0);
  CHECK_REL(num_of("dt"), 5e-5, 1e-12);
  double secs = num_of("seconds");
  CHECK(secs > 0);
  /* seconds is printed with 6 decimals: allow for that rounding */
  double rate = num_of("particle_steps_per_s");
  CHECK(fabs(rate - n * steps / secs) <= 1e-5 * rate + n * steps * 1e-6 / (secs * secs));
}

static void test_runs(void) {
  char dir[] = "bench-cache-XXXXXX";
  if (!temp_dir(dir)) return;
  char hash_fresh[64] = "", hash_cached[64] = "", hash_nocache[64] = "";

  /* 1: settles (2000 steps), writes the cache */
  CHECK(bench("--settle-time", "0.1", "--steps", "20", "--cache", dir, NULL) == 0);
  check_report(20, 1);
  const char *how = value_of("settle");
  CHECK(how && strncmp(how, "settled 2000 steps", 18) == 0 && strstr(how, "saved") != NULL);
  if (value_of("state_hash")) snprintf(hash_fresh, sizeof hash_fresh, "%s", value_of("state_hash"));
  double n1 = num_of("particles");

  /* 2: the same problem loads the cache and ends in the bitwise same state */
  CHECK(bench("--settle-time", "0.1", "--steps", "20", "--cache", dir, NULL) == 0);
  check_report(20, 1);
  how = value_of("settle");
  CHECK(how && strncmp(how, "loaded ", 7) == 0);
  if (value_of("state_hash"))
    snprintf(hash_cached, sizeof hash_cached, "%s", value_of("state_hash"));
  CHECK(hash_fresh[0] && strcmp(hash_fresh, hash_cached) == 0);
  CHECK_NEAR(num_of("particles"), n1, 0);

  /* 3: --no-cache settles again and agrees bitwise */
  CHECK(bench("--settle-time", "0.1", "--steps", "20", "--no-cache", NULL) == 0);
  how = value_of("settle");
  CHECK(how && strstr(how, "not cached") != NULL);
  if (value_of("state_hash"))
    snprintf(hash_nocache, sizeof hash_nocache, "%s", value_of("state_hash"));
  CHECK(strcmp(hash_fresh, hash_nocache) == 0);

  /* 4: two threads, from the cache; a different settle time is another key */
  CHECK(bench("--settle-time", "0.1", "--steps", "10", "--threads", "2", "--cache", dir,
              NULL) == 0);
  check_report(10, 2);
  CHECK(strncmp(value_of("settle") ? value_of("settle") : "", "loaded ", 7) == 0);

  /* 5: the same steps in blocks: the same bits, and the blocks' rates in
   * order around the whole run's */
  char hash_one[64] = "";
  CHECK(bench("--settle-time", "0.1", "--steps", "400", "--cache", dir, NULL) == 0);
  if (value_of("state_hash")) snprintf(hash_one, sizeof hash_one, "%s", value_of("state_hash"));
  CHECK(bench("--settle-time", "0.1", "--steps", "400", "--blocks", "100", "--cache", dir,
              NULL) == 0);
  check_report(400, 1);
  CHECK(hash_one[0] && value_of("state_hash") && strcmp(hash_one, value_of("state_hash")) == 0);
  CHECK_NEAR(num_of("blocks"), 4, 0);
  const double p25 = num_of("block_rate_p25"), med = num_of("block_rate_median"),
               p75 = num_of("block_rate_p75"), top = num_of("block_rate_max"),
               rate = num_of("particle_steps_per_s");
  CHECK(p25 > 0 && p25 <= med && med <= p75 && p75 <= top);
  /* the run's rate, the blocks' harmonic mean, lies between the slowest (p25 of
   * four) and the fastest */
  CHECK(p25 <= rate * (1 + 1e-6) && rate <= top * (1 + 1e-6));
  CHECK(bench("--settle-time", "0.1", "--steps", "20", "--cache", dir, NULL) == 0);
  CHECK(value_of("blocks") == NULL); /* only when asked */

  /* 6: the LIGGGHTS data file of the state at t = 0 */
  char data[128];
  snprintf(data, sizeof data, "%s/bench.data", dir);
  CHECK(bench("--settle-time", "0.1", "--steps", "1", "--cache", dir, "--write-lammps", data,
              NULL) == 0);
  FILE *f = fopen(data, "r");
  CHECK(f != NULL);
  if (f) {
    char line[512];
    long natoms = -1, seen = 0, bad = 0, nvel = 0;
    int section = 0; /* 1 atoms, 2 velocities */
    const double rho_p = 6.0 / acos(-1.0);
    while (fgets(line, sizeof line, f)) {
      long id;
      int type;
      double d, rho, x, y, z;
      if (strstr(line, " atoms") && natoms < 0) natoms = strtol(line, NULL, 10);
      if (strncmp(line, "Atoms", 5) == 0) section = 1;
      if (strncmp(line, "Velocities", 10) == 0) section = 2;
      if (section == 1 &&
          sscanf(line, "%ld %d %lf %lf %lf %lf %lf", &id, &type, &d, &rho, &x, &y, &z) == 7) {
        seen++;
        if (type != 1 || d < 0.5 - 1e-12 || d > 1 + 1e-12 || fabs(rho - rho_p) > 1e-9 ||
            x < 0 || x > 60 || y < 0 || y > 10 || z < 0 || z > 5)
          bad++;
      }
      double vv[6];
      if (section == 2 && sscanf(line, "%ld %lf %lf %lf %lf %lf %lf", &id, &vv[0], &vv[1],
                                 &vv[2], &vv[3], &vv[4], &vv[5]) == 7)
        nvel++;
    }
    fclose(f);
    CHECK_NEAR((double)natoms, n1, 0);
    CHECK_NEAR((double)seen, n1, 0);
    CHECK_NEAR((double)nvel, n1, 0);
    CHECK(bad == 0);
  }
  remove_dir(dir);
}

/* The bed after a piston travel: the state there is cached apart from the
 * settled one, and a cached travel, a fresh one and an uncached one end the
 * timed steps in the same bits; the bed's size is the one asked for; the
 * listed pairs' index gaps are ordered and stay within a few cell columns. */
static void test_travel(void) {
  char dir[] = "bench-travel-XXXXXX";
  if (!temp_dir(dir)) return;
  char h1[64] = "", h2[64] = "";
  /* I = 1: a travel of 1 is some 1,800 steps */
  CHECK(bench("--settle-time", "0.1", "--I", "1", "--travel", "1", "--steps", "50", "--cache",
              dir, NULL) == 0);
  check_report(50, 1);
  const char *how = value_of("settle");
  CHECK(how && strstr(how, "settled 2000 steps") && strstr(how, "travel 1 in 1789 steps") &&
        strstr(how, "bench-travel-"));
  if (value_of("state_hash")) snprintf(h1, sizeof h1, "%s", value_of("state_hash"));
  const double n = num_of("particles");
  const double med = num_of("pair_index_gap_median"), p90 = num_of("pair_index_gap_p90"),
               p99 = num_of("pair_index_gap_p99");
  CHECK(med >= 1 && med <= p90 && p90 <= p99);
  /* cell order: a pair's grains lie within about two cell columns (W / cell
   * x D / cell cells of about 1.5 grains) of each other, far below n */
  CHECK(p99 < 0.1 * n);

  CHECK(bench("--settle-time", "0.1", "--I", "1", "--travel", "1", "--steps", "50", "--cache",
              dir, NULL) == 0);
  how = value_of("settle");
  CHECK(how && strncmp(how, "loaded ", 7) == 0 && strstr(how, "bench-travel-"));
  CHECK(value_of("state_hash") && strcmp(h1, value_of("state_hash")) == 0);
  CHECK(bench("--settle-time", "0.1", "--I", "1", "--travel", "1", "--steps", "50",
              "--no-cache", NULL) == 0);
  CHECK(value_of("state_hash") && strcmp(h1, value_of("state_hash")) == 0);
  /* no travel: another state */
  CHECK(bench("--settle-time", "0.1", "--I", "1", "--steps", "50", "--cache", dir, NULL) == 0);
  if (value_of("state_hash")) snprintf(h2, sizeof h2, "%s", value_of("state_hash"));
  CHECK(h2[0] && strcmp(h1, h2) != 0);

  /* a narrower, shorter bed holds fewer grains, in proportion */
  CHECK(bench("--settle-time", "0.1", "--W", "5", "--X", "56", "--steps", "20", "--no-cache",
              NULL) == 0);
  CHECK(value_of("problem") && strstr(value_of("problem"), "W=5 X=56"));
  const double n_small = num_of("particles");
  CHECK(n_small > 0.8 * n * (5.0 * 56.0) / (10.0 * 60.0) &&
        n_small < 1.2 * n * (5.0 * 56.0) / (10.0 * 60.0));
  remove_dir(dir);
}

/* --workers 2: two processes step copies of the bed at once and one alone
 * first; every copy ends in the state the plain bench reaches, and the
 * combined rate is two copies' work over the shared wall time. */
static void test_workers(void) {
  char dir[] = "bench-workers-XXXXXX";
  if (!temp_dir(dir)) return;
  char plain[64] = "";
  CHECK(bench("--settle-time", "0.1", "--steps", "200", "--cache", dir, NULL) == 0);
  if (value_of("state_hash")) snprintf(plain, sizeof plain, "%s", value_of("state_hash"));
  CHECK(bench("--settle-time", "0.1", "--steps", "200", "--workers", "2", "--cache", dir,
              NULL) == 0);
  CHECK(value_of("workers_same_state") && strcmp(value_of("workers_same_state"), "yes") == 0);
  CHECK(plain[0] && value_of("state_hash") && strcmp(plain, value_of("state_hash")) == 0);
  CHECK_NEAR(num_of("workers"), 2, 0);
  CHECK(strncmp(last_line(), "particle_steps_per_s: ", 22) == 0);
  const double n = num_of("particles"), secs = num_of("seconds"),
               solo = num_of("solo_particle_steps_per_s"),
               comb = num_of("particle_steps_per_s"), lo = num_of("worker_particle_steps_per_s_min"),
               hi = num_of("worker_particle_steps_per_s_max");
  CHECK(secs > 0 && solo > 0 && lo > 0 && lo <= hi);
  CHECK_REL(comb, 2.0 * n * 200.0 / secs, 1e-4);
  CHECK_REL(num_of("workers_speedup"), comb / solo, 1e-3);
  /* the shared wall time is at least the slowest worker's own */
  CHECK(comb <= 2.0 * lo * (1 + 1e-4));
  remove_dir(dir);
}

int main(void) {
  test_usage();
  test_runs();
  test_travel();
  test_workers();
  TEST_END();
}
