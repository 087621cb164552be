/* slurm.h: grainpress under Slurm: the batch script of an array of workers
 * (`grainpress slurm`, docs/cluster.md explains it line by line), its
 * submission with sbatch, and the worker ids that say on which host, in
 * which array task and after how many requeues a worker ran.  Not here:
 * the database (queue.c, taskfile.c) or argument parsing (cluster.c). */
#ifndef GP_RUNNER_SLURM_H
#define GP_RUNNER_SLURM_H

#include <stddef.h>

#include "grainpress/error.h"

/* What the batch script does. */
typedef struct gp_slurm_script {
  const char *exe;        /* absolute path of the grainpress binary */
  const char *db;         /* absolute path of the main database */
  const char *runs;       /* absolute runs folder of db (logs, task files) */
  const char *taskfiles;  /* NULL: every task works the shared queue db; else
                             the task files' path with %d for the array index */
  int tasks;              /* array size, 1.. */
  int threads;            /* --cpus-per-task and work --threads */
  long time_s;            /* time limit in seconds; 0: the partition's default */
  const char *partition;  /* NULL: the cluster's default */
  double checkpoint_every; /* work --checkpoint-every; < 0: the worker's default */
  double lease_s;         /* work --lease; <= 0: the worker's default */
  const char *command;    /* the grainpress command line that made it (a comment) */
} gp_slurm_script;

/* Write the batch script s to path (replaced atomically: temp file, fsync,
 * rename), executable.  GP_ERR_IO naming path when it cannot be written;
 * GP_ERR_INVALID when a path holds a character a #SBATCH line or the shell
 * line cannot carry (white space, quotes, $, `, \, %). */
gp_rc gp_slurm_write_script(const gp_slurm_script *s, const char *path, gp_error *err);

/* Run `sbatch --parsable path`; the Slurm job id (digits) into id (n
 * bytes).  GP_ERR_IO when sbatch cannot be run or fails (its message in
 * err). */
gp_rc gp_slurm_submit(const char *path, char *id, size_t n, gp_error *err);

/* "[D-]HH:MM:SS" -> seconds; -1 when malformed (minutes and seconds 0..59). */
long gp_slurm_parse_time(const char *s);

#endif
