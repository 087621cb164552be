/* util/files.h: small filesystem helpers the runner shares (worker, bench,
 * the report's files). */
#ifndef GP_RUNNER_FILES_H
#define GP_RUNNER_FILES_H

#include <stdio.h>

#include "grainpress/error.h"

/* mkdir -p: create dir and its missing parents.  GP_OK when dir then exists
 * as a directory, else GP_ERR_IO with the reason (strerror) in err; the
 * caller names the directory. */
gp_rc gp_mkdir_p(const char *dir, gp_error *err);

/* Put a file written to tmp in the place of path: f (open on tmp) is
 * flushed to disk and closed, then tmp renamed to path, so a reader sees
 * the old file or the whole new one.  On any failure tmp is removed and
 * GP_ERR_IO names the file.  f is closed in every case. */
gp_rc gp_file_commit(FILE *f, const char *tmp, const char *path, gp_error *err);

#endif
