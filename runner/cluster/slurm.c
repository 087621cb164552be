/* cluster/slurm.c: the batch script, sbatch, worker ids.  The script is meant to
 * be read: every #SBATCH line has the reason for it next to it, and
 * docs/cluster.md walks through one. */
#define _XOPEN_SOURCE 700
#include "cluster/slurm.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gp_revision.h" /* GP_GIT_REVISION, written at build time */
#include "grainpress/alloc.h"

long gp_slurm_parse_time(const char *s) {
  long d = 0, h, m, sec;
  int used = 0;
  char extra;
  if (!s || !*s) return -1;
  if (strchr(s, '-')) {
    if (sscanf(s, "%ld-%ld:%ld:%ld%n%c", &d, &h, &m, &sec, &used, &extra) != 4) return -1;
  } else if (sscanf(s, "%ld:%ld:%ld%n%c", &h, &m, &sec, &used, &extra) != 3) {
    return -1;
  }
  if (s[used] || d < 0 || d > 365 || h < 0 || h > 9999 || m < 0 || m > 59 || sec < 0 || sec > 59)
    return -1;
  for (const char *c = s; *c; c++) /* digits, '-' and ':' only (sscanf takes "+1", " 1") */
    if (!((*c >= '0' && *c <= '9') || *c == '-' || *c == ':')) return -1;
  return ((d * 24 + h) * 60 + m) * 60 + sec;
}

/* 1 when s can go into a #SBATCH line and an unquoted shell word. */
static int plain_path(const char *s) {
  return s && *s && !strpbrk(s, " \t\n\r'\"$`\\%;&|<>()*?[]#!{}~");
}

/* The script as text (gp_malloc'd). */
static char *script_text(const gp_slurm_script *s) {
  /* the fixed text is under 4 kB; each path appears at most 4 times */
  size_t cap = 8192 + 4 * (strlen(s->exe) + strlen(s->db) + strlen(s->runs) +
                           (s->taskfiles ? strlen(s->taskfiles) : 0) +
                           (s->partition ? strlen(s->partition) : 0)) +
               (s->command ? strlen(s->command) : 0), len = 0;
  char *b = gp_malloc(cap, "batch script");
  char when[64] = "";
  time_t t = time(NULL);
  struct tm tm;
  localtime_r(&t, &tm);
  strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S %Z", &tm);
  const char *name = strrchr(s->db, '/') ? strrchr(s->db, '/') + 1 : s->db;
  int nl = (int)strlen(name);
  if (nl > 3 && !strcmp(name + nl - 3, ".db")) nl -= 3;
#define OUT(...) len += (size_t)snprintf(b + len, cap - len, __VA_ARGS__)
  OUT("#!/bin/bash\n");
  OUT("# grainpress on Slurm: an array of %d task%s, each one grainpress worker\n", s->tasks,
      s->tasks == 1 ? "" : "s");
  if (s->taskfiles)
    OUT("# on its own task file (jobs assigned at submit time, for a database on a\n"
        "# network filesystem), results ingested into %s afterwards.\n", s->db);
  else
    OUT("# claiming jobs from the one queue in %s.\n", s->db);
  OUT("# Written by: %s\n", s->command ? s->command : "grainpress slurm");
  OUT("#   (grainpress " GP_VERSION ", " GP_GIT_REVISION ", %s)\n", when);
  OUT("# Submit it with: sbatch <this file>; docs/cluster.md explains each line.\n");
  OUT("#\n# One array task is one worker: one job at a time, on --cpus-per-task cores.\n");
  OUT("#SBATCH --job-name=grainpress-%.*s\n", nl, name);
  OUT("#SBATCH --array=0-%d\n", s->tasks - 1);
  OUT("#SBATCH --ntasks=1\n");
  OUT("#SBATCH --cpus-per-task=%d\n", s->threads);
  if (s->time_s > 0) {
    long d = s->time_s / 86400, h = (s->time_s / 3600) % 24, m = (s->time_s / 60) % 60,
         x = s->time_s % 60;
    OUT("# The wall-clock limit of each task; a job longer than that goes on in the\n"
        "# next task from its checkpoint.\n");
    if (d) OUT("#SBATCH --time=%ld-%02ld:%02ld:%02ld\n", d, h, m, x);
    else OUT("#SBATCH --time=%02ld:%02ld:%02ld\n", h, m, x);
  } else {
    OUT("# No --time: the partition's default time limit applies.\n");
  }
  if (s->partition) OUT("#SBATCH --partition=%s\n", s->partition);
  OUT("# 120 s before the time limit (up to 60 s sooner: Slurm's event resolution)\n"
      "# Slurm sends USR1 to the batch shell only (B:), which is the worker itself\n"
      "# (exec below): it checkpoints, gives its job back and exits 0.\n");
  OUT("#SBATCH --signal=B:USR1@120\n");
  OUT("# Preempted, or its node failed: Slurm queues the task again and runs this\n"
      "# script from the top (SLURM_RESTART_COUNT counts the restarts, and is part\n"
      "# of the worker id); the job resumes from its last checkpoint.\n");
  OUT("#SBATCH --requeue\n");
  OUT("# One log per array task (%%A: array job id, %%a: task index), appended to,\n"
      "# not truncated, when the task is requeued.\n");
  OUT("#SBATCH --output=%s/slurm-%%A_%%a.out\n", s->runs);
  OUT("#SBATCH --open-mode=append\n");
  OUT("# Run directories and checkpoints are found relative to the database.\n");
  int dl = (int)(strrchr(s->db, '/') - s->db);
  OUT("#SBATCH --chdir=%.*s\n", dl ? dl : 1, s->db);
  OUT("\n");
  char extra[96] = "";
  size_t el = 0;
  if (s->checkpoint_every >= 0)
    el += (size_t)snprintf(extra + el, sizeof extra - el, " --checkpoint-every %g",
                           s->checkpoint_every);
  if (s->lease_s > 0) snprintf(extra + el, sizeof extra - el, " --lease %g", s->lease_s);
  if (s->taskfiles) {
    const char *pct = strstr(s->taskfiles, "%d");
    OUT("# This task's jobs, assigned by grainpress slurm: its own small SQLite file\n"
        "# next to the job directories (checkpoints) in the runs folder; the worker\n"
        "# writes the results there, and `grainpress ingest --db %s`\n"
        "# loads them into the main database once the array has finished.\n", s->db);
    OUT("db=%.*s${SLURM_ARRAY_TASK_ID:?not an array task}%s\n", (int)(pct - s->taskfiles),
        s->taskfiles, pct + 2);
    OUT("# exec: the worker replaces this shell, so Slurm's signals reach it.\n");
    OUT("exec %s work --db \"$db\" --until-empty --threads %d%s\n", s->exe, s->threads, extra);
  } else {
    OUT("# exec: the worker replaces this shell, so Slurm's signals reach it.  It\n"
        "# claims jobs (leases renewed by heartbeats, taken over when a task dies)\n"
        "# until nothing is left to claim, then the task ends.\n");
    OUT("exec %s work --db %s --until-empty --threads %d%s\n", s->exe, s->db, s->threads, extra);
  }
#undef OUT
  return b;
}

gp_rc gp_slurm_write_script(const gp_slurm_script *s, const char *path, gp_error *err) {
  gp_rc rc = GP_OK;
  char *text = NULL, tmp[4200];
  int fd = -1;
  const char *bad = !plain_path(s->exe) ? s->exe : !plain_path(s->db) ? s->db
                    : !plain_path(s->runs) ? s->runs : NULL;
  if (bad)
    return gp_error_set(err, GP_ERR_INVALID,
                        "path %s: white space, quotes or shell characters cannot go into "
                        "the batch script; move or rename it", bad);
  if (s->db[0] != '/' || !strrchr(s->db, '/'))
    return gp_error_set(err, GP_ERR_INVALID, "database path %s: must be absolute", s->db);
  text = script_text(s);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0755);
  size_t len = strlen(text);
  if (fd < 0 || write(fd, text, len) != (ssize_t)len || fsync(fd) != 0) {
    rc = gp_error_set(err, GP_ERR_IO, "batch script %s: cannot write: %s", tmp, strerror(errno));
    goto end;
  }
  close(fd);
  fd = -1;
  if (rename(tmp, path) != 0) {
    rc = gp_error_set(err, GP_ERR_IO, "batch script %s: cannot rename from %s: %s", path, tmp,
                      strerror(errno));
    goto end;
  }
  {
    char *dir = gp_strdup(path, "script dir"), *slash = strrchr(dir, '/');
    if (slash) *slash = 0;
    int dfd = open(slash ? (slash == dir ? "/" : dir) : ".", O_RDONLY);
    if (dfd >= 0) {
      fsync(dfd);
      close(dfd);
    }
    gp_free(dir);
  }
end:
  if (fd >= 0) close(fd);
  if (rc != GP_OK) unlink(tmp);
  gp_free(text);
  return rc;
}

gp_rc gp_slurm_submit(const char *path, char *id, size_t n, gp_error *err) {
  int out[2], ex[2];
  char buf[4096];
  size_t got = 0;
  if (pipe(out) != 0) return gp_error_set(err, GP_ERR_IO, "sbatch: pipe: %s", strerror(errno));
  /* ex: the child's errno when sbatch cannot be run; closed by a
   * successful exec (close-on-exec), so the parent reads nothing then */
  if (pipe(ex) != 0 || fcntl(ex[1], F_SETFD, FD_CLOEXEC) != 0) {
    int e = errno;
    close(out[0]);
    close(out[1]);
    return gp_error_set(err, GP_ERR_IO, "sbatch: pipe: %s", strerror(e));
  }
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    int e = errno;
    close(out[0]);
    close(out[1]);
    close(ex[0]);
    close(ex[1]);
    return gp_error_set(err, GP_ERR_IO, "sbatch: fork: %s", strerror(e));
  }
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    close(out[1]);
    close(ex[0]);
    execlp("sbatch", "sbatch", "--parsable", path, (char *)NULL);
    int e = errno;
    ssize_t w = write(ex[1], &e, sizeof e);
    (void)w; /* the parent sees exit status 127 without it */
    _exit(127);
  }
  close(ex[1]);
  close(out[1]);
  for (;;) {
    ssize_t r = read(out[0], buf + got, sizeof buf - 1 - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += (size_t)r;
    if (got == sizeof buf - 1) break;
  }
  close(out[0]);
  buf[got] = 0;
  int exec_errno = 0;
  ssize_t r;
  while ((r = read(ex[0], &exec_errno, sizeof exec_errno)) < 0 && errno == EINTR) {
  }
  close(ex[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (r == (ssize_t)sizeof exec_errno)
    return gp_error_set(err, GP_ERR_IO, "cannot run sbatch: %s (is this a Slurm login node? is "
                        "sbatch on PATH?)", strerror(exec_errno));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return gp_error_set(err, GP_ERR_IO, "sbatch %s failed (exit status %d; its message above)",
                        path, WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  /* --parsable: "<job id>[;<cluster>]\n" */
  size_t k = strspn(buf, "0123456789");
  if (k == 0)
    return gp_error_set(err, GP_ERR_IO, "sbatch %s: no job id in its output '%.100s'", path, buf);
  snprintf(id, n, "%.*s", (int)k, buf);
  return GP_OK;
}
