/* alloc.c: checked allocation.  Out of memory is not an error a job can
 * recover from, so it is reported with the allocation's label and the
 * process aborts (the queue then sees an expired lease and retries). */
#include "grainpress/alloc.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void gp_oom(size_t size, const char *label) {
  fprintf(stderr, "grainpress: out of memory allocating %zu bytes for %s\n", size,
          label ? label : "?");
  abort();
}

void *gp_malloc(size_t size, const char *label) {
  void *p = malloc(size ? size : 1);
  if (!p) gp_oom(size, label);
  return p;
}

void *gp_calloc(size_t count, size_t size, const char *label) {
  void *p = calloc(count ? count : 1, size ? size : 1);
  if (!p) gp_oom(count * size, label);
  return p;
}

void *gp_calloc_lines(size_t count, size_t size, const char *label) {
  size_t bytes = count * size;
  if (count && bytes / count != size) gp_oom(SIZE_MAX, label);
  bytes = (bytes + GP_CACHE_LINE - 1) / GP_CACHE_LINE * GP_CACHE_LINE; /* aligned_alloc wants it */
  if (!bytes) bytes = GP_CACHE_LINE;
  void *p = aligned_alloc(GP_CACHE_LINE, bytes);
  if (!p) gp_oom(bytes, label);
  memset(p, 0, bytes);
  return p;
}

void *gp_realloc(void *p, size_t size, const char *label) {
  void *q = realloc(p, size ? size : 1);
  if (!q) gp_oom(size, label);
  return q;
}

char *gp_strdup(const char *s, const char *label) {
  size_t n = strlen(s) + 1;
  char *p = gp_malloc(n, label);
  memcpy(p, s, n);
  return p;
}

void gp_free(void *p) { free(p); }
