/* util/files.c: small filesystem helpers the runner shares (files.h). */
#define _POSIX_C_SOURCE 200809L

#include "util/files.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int mkdir_p(const char *dir) {
  char buf[4096];
  if (snprintf(buf, sizeof buf, "%s", dir) >= (int)sizeof buf) {
    errno = ENAMETOOLONG;
    return -1;
  }
  for (char *p = buf + 1; *p; p++)
    if (*p == '/') {
      *p = 0;
      if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
      *p = '/';
    }
  if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
  struct stat st;
  if (stat(dir, &st) != 0) return -1;
  if (!S_ISDIR(st.st_mode)) {
    errno = ENOTDIR;
    return -1;
  }
  return 0;
}

gp_rc gp_mkdir_p(const char *dir, gp_error *err) {
  if (mkdir_p(dir) == 0) return GP_OK;
  return gp_error_set(err, GP_ERR_IO, "%s", strerror(errno));
}

gp_rc gp_file_commit(FILE *f, const char *tmp, const char *path, gp_error *err) {
  int bad = ferror(f) || fflush(f) != 0 || fsync(fileno(f)) != 0;
  if (fclose(f) != 0 || bad) {
    unlink(tmp);
    return gp_error_set(err, GP_ERR_IO, "cannot write %s", tmp);
  }
  if (rename(tmp, path) != 0) {
    int e = errno;
    unlink(tmp);
    return gp_error_set(err, GP_ERR_IO, "cannot rename %s to %s: %s", tmp, path, strerror(e));
  }
  return GP_OK;
}
