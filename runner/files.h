/* files.h: small filesystem helpers the runner shares (worker, bench). */
#ifndef GP_RUNNER_FILES_H
#define GP_RUNNER_FILES_H

/* mkdir -p: create dir and its missing parents; 0 when dir then exists as a
 * directory, -1 otherwise (errno set). */
int gp_mkdir_p(const char *dir);

#endif
