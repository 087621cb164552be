/* grainpress/alloc.h: the one allocation-failure policy.  Every heap
 * allocation in grainpress goes through these; on failure they print the
 * label and the size and abort, so call sites need no error path for
 * out-of-memory (Redis zmalloc does the same). */
#ifndef GRAINPRESS_ALLOC_H
#define GRAINPRESS_ALLOC_H

#include <stddef.h>

void *gp_malloc(size_t size, const char *label);
void *gp_calloc(size_t count, size_t size, const char *label);
void *gp_realloc(void *p, size_t size, const char *label);
/* Zeroed, starting on a cache line and rounded up to whole lines: for
 * arrays whose entries different threads write (their entries then share
 * no line when each is a whole number of lines long; freed by gp_free). */
#define GP_CACHE_LINE 64
void *gp_calloc_lines(size_t count, size_t size, const char *label);
char *gp_strdup(const char *s, const char *label);
void gp_free(void *p);

#endif
