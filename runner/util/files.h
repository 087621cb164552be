/* files.h: small filesystem helpers the runner shares (worker, bench). */
#ifndef GP_RUNNER_FILES_H
#define GP_RUNNER_FILES_H

#include "grainpress/error.h"

/* mkdir -p: create dir and its missing parents.  GP_OK when dir then exists
 * as a directory, else GP_ERR_IO with the reason (strerror) in err; the
 * caller names the directory. */
gp_rc gp_mkdir_p(const char *dir, gp_error *err);

#endif
