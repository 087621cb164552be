/* queue/db_impl.h: the inside of the queue's handle, shared by the two
 * files of the queue (db.c opens it, queue.c moves the jobs).  Not for
 * the rest of the runner: gp_queue is opaque (db.h). */
#ifndef GP_QUEUE_DB_IMPL_H
#define GP_QUEUE_DB_IMPL_H

#include <stdint.h>

#include <sqlite3.h>

#include "grainpress/error.h"
#include "queue/sqlguard.h"

struct gp_queue {
  sqlite3 *db;
  char *path;
  char *dir;  /* absolute directory of the database */
  char *runs; /* its run directories: <dir>/<db name less .db>.runs; a task file's: <dir> */
  char netfs[32];       /* the network filesystem it is on, "" when local */
  unsigned long ftype;  /* its statfs f_type */
  int taskfile;         /* application_id is GP_TASKFILE_APPID */
  gp_sqlguard guard; /* why the authorizer refused user SQL (sqlguard.h) */
  double busy_since, busy_limit; /* the current wait for a lock; its bound */
  int busy_logged;
  uint32_t busy_rng; /* jitter, seeded by the pid */
};

/* err = "database FILE: what: SQLite's message" (and "no space left on
 * the device" when the disk is full), GP_ERR_DB; returns GP_ERR_DB. */
gp_rc gp_db_error(sqlite3 *db, gp_error *err, const char *what);

#endif
