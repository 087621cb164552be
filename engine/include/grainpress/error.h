/* grainpress/error.h: the one error-code enum of the engine, and the error
 * message buffer every fallible function fills.  Library code returns a
 * gp_rc and never exits; only main() decides what an error means for the
 * process. */
#ifndef GRAINPRESS_ERROR_H
#define GRAINPRESS_ERROR_H

#include <stddef.h>

typedef enum gp_rc {
  GP_OK = 0,
  GP_ERR_INVALID,  /* a parameter or argument out of its allowed range */
  GP_ERR_IO,       /* a file could not be read or written */
  GP_ERR_CORRUPT,  /* a file was read but its content is wrong (checksum, version, truncation) */
  GP_ERR_UNSTABLE, /* the simulation left its healthy state (NaN, overlap, grain out of the cell) */
  GP_ERR_NUMERIC,  /* a numerical routine (GSL) failed */
  GP_ERR_INTERNAL  /* a broken invariant: a bug */
} gp_rc;

/* Filled by the function that fails; msg names the thing and the value. */
typedef struct gp_error {
  gp_rc rc;
  char msg[1024];
} gp_error;

/* Record an error (printf-style) in err (which may be NULL) and return rc. */
gp_rc gp_error_set(gp_error *err, gp_rc rc, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefix the message already in err with more context ("job 4: " + msg). */
void gp_error_prefix(gp_error *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* A static name for rc ("invalid", "io", ...). */
const char *gp_rc_name(gp_rc rc);

/* Make GSL report errors by return code instead of aborting the process.
 * Idempotent; called by gp_sim_create and by the runner at start-up. */
void gp_gsl_quiet(void);

#endif
