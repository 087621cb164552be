/* cluster.h: the subcommands for running past one machine: `grainpress
 * slurm` (write, and with --submit submit, the batch script of an array
 * of workers) and `grainpress ingest` (load the results of task files into
 * the main database).  Same contract as commands.h: argv[0] is the
 * subcommand, errors go to stderr, the exit status is returned. */
#ifndef GP_RUNNER_CLUSTER_H
#define GP_RUNNER_CLUSTER_H

int gp_cmd_slurm(int argc, char **argv);
int gp_cmd_ingest(int argc, char **argv);

#endif
