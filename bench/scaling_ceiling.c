/* scaling_ceiling: the 1 -> T thread speed-up that a perfectly split,
 * barrier-synchronised step loop gets on this machine, for comparing with
 * `grainpress bench --threads T` (docs/performance.md).
 *
 * Each step has PHASES phases; in each, every thread updates its equal
 * share of N doubles (REPS sweeps of an arithmetic update, no sharing)
 * and waits at an OpenMP barrier, as the engine's step loop does.  Choose
 * REPS so that a one-thread step takes as long as a grainpress step.
 *
 * usage: scaling_ceiling THREADS STEPS N REPS PHASES
 * prints: threads, steps, seconds, us_per_step */
#define _POSIX_C_SOURCE 200809L
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static long arg(char **argv, int k, long lo) {
  char *end;
  long v = strtol(argv[k], &end, 10);
  if (*end || v < lo) {
    fprintf(stderr, "scaling_ceiling: argument %d '%s' must be an integer >= %ld\n", k,
            argv[k], lo);
    exit(2);
  }
  return v;
}

int main(int argc, char **argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: scaling_ceiling THREADS STEPS N REPS PHASES\n");
    return 2;
  }
  const int nth = (int)arg(argv, 1, 1), reps = (int)arg(argv, 4, 1), phases = (int)arg(argv, 5, 1);
  const long steps = arg(argv, 2, 1);
  const size_t n = (size_t)arg(argv, 3, 1);
  double *a = malloc((size_t)phases * n * sizeof *a);
  if (!a) {
    fprintf(stderr, "scaling_ceiling: out of memory\n");
    return 1;
  }
  for (size_t i = 0; i < (size_t)phases * n; i++) a[i] = 1.0 + 1e-9 * (double)i;
  const double t0 = now();
#pragma omp parallel num_threads(nth)
  {
    const int tid = omp_get_thread_num(), nt = omp_get_num_threads();
    const size_t lo = n * (size_t)tid / (size_t)nt, hi = n * (size_t)(tid + 1) / (size_t)nt;
    for (long k = 0; k < steps; k++)
      for (int ph = 0; ph < phases; ph++) {
        double *b = a + (size_t)ph * n;
        for (int r = 0; r < reps; r++)
          for (size_t i = lo; i < hi; i++) b[i] = b[i] * 0.999999 + 1e-7 / (b[i] + 1.0);
#pragma omp barrier
      }
  }
  const double t = now() - t0;
  double sum = 0;
  for (size_t i = 0; i < (size_t)phases * n; i++) sum += a[i];
  printf("threads: %d\nsteps: %ld\nchecksum: %.6g\nseconds: %.6f\nus_per_step: %.3f\n", nth,
         steps, sum, t, 1e6 * t / (double)steps);
  free(a);
  return 0;
}
