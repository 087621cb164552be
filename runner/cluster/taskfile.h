/* taskfile.h: the pattern for a database on a network filesystem, where
 * workers on several hosts must not share one SQLite file (netfs.h).
 * assign: at submit time, the queued jobs of the main database are dealt
 * out to N task files, <runs>/batch<B>-task<k>.db, small grainpress
 * databases (same schema, same job ids, application_id GP_TASKFILE_APPID)
 * that live next to the job directories and share them, so checkpoints are
 * where the main database expects them.  Each array task runs one worker on
 * its own file with the ordinary queue and store code (queue.h, store.h:
 * the one interface both paths use).  ingest: on the head node, the
 * finished jobs of task files are copied into the main database, each in
 * one transaction; running it again changes nothing.  Not here: the batch
 * script (slurm.c). */
#ifndef GP_RUNNER_TASKFILE_H
#define GP_RUNNER_TASKFILE_H

#include <stddef.h>
#include <stdint.h>

#include "queue/queue.h"

/* The task files of one assignment. */
typedef struct gp_assignment {
  int batch;      /* B of batch<B>-task<k>.db: one more than the highest there */
  int tasks;      /* files written: min(the tasks asked for, the jobs queued) */
  size_t njobs;   /* jobs assigned */
  char pattern[1100]; /* <runs>/batch<B>-task%d.db */
} gp_assignment;

/* Deal the queued jobs of q (highest priority first, then the oldest) out
 * to at most ntasks task files, round robin, and mark them in q as
 * running, worker "assigned:batch<B>-task<k>.db", with no lease (so no
 * worker on q claims them), each with an event "assigned".  GP_ERR_INVALID
 * when nothing is queued. */
gp_rc gp_taskfile_assign(gp_queue *q, int ntasks, gp_assignment *a, gp_error *err);

/* What ingest did with one file. */
typedef struct gp_ingest_stats {
  int done;       /* finished jobs copied into the main database */
  int failed;     /* failed jobs recorded as failed there */
  int already;    /* done there already (an earlier ingest): left alone */
  int skipped;    /* cancelled there, or no longer assigned to this file: left alone */
  int unfinished; /* still queued or running in the file */
  char unfinished_ids[256]; /* "3, 7, ..." */
} gp_ingest_stats;

/* Copy the finished jobs of the task file at path into q: for each job done
 * in the file and not done (nor cancelled) in q, its sample, profile and
 * summary rows, its events, its state columns, plus an event "ingested";
 * a failed job likewise when q's job is still assigned to that file.  One
 * transaction per file.  GP_ERR_INVALID when path is not a task file or
 * holds a job whose parameters (hash) differ from q's job of that id. */
gp_rc gp_taskfile_ingest(gp_queue *q, const char *path, gp_ingest_stats *st, gp_error *err);

/* The task files in the runs folder of q, sorted (gp_malloc'd array of
 * gp_malloc'd strings, *n of them; free with gp_taskfile_list_free). */
gp_rc gp_taskfile_list(gp_queue *q, char ***paths, size_t *n, gp_error *err);
void gp_taskfile_list_free(char **paths, size_t n);

#endif
