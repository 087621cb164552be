/* bench.h: `grainpress bench`, the standard benchmark problem (D = 5,
 * W = 10, X = 60, densest fill, I = 0.01) timed over N piston steps.
 * See docs/performance.md for the problem, the LIGGGHTS comparison and the
 * numbers measured. */
#ifndef GP_RUNNER_BENCH_H
#define GP_RUNNER_BENCH_H

/* Run `grainpress bench` with argv[0] = "bench" and the options after it.
 * Prints the report to stdout (last line `particle_steps_per_s: X`) and
 * errors to stderr.  Returns the process exit status: 0 on success, 1 when
 * the simulation or a file failed, 2 on bad usage.  Never exits. */
int gp_cmd_bench(int argc, char **argv);

#endif
