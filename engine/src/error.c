/* error.c: error messages and the GSL error policy. */
#include "grainpress/error.h"

#include <gsl/gsl_errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

gp_rc gp_error_set(gp_error *err, gp_rc rc, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    err->rc = rc;
  }
  return rc;
}

void gp_error_prefix(gp_error *err, const char *fmt, ...) {
  if (!err) return;
  char head[256];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(head, sizeof head, fmt, ap);
  va_end(ap);
  char tmp[sizeof err->msg];
  size_t hl = strlen(head), ml = strlen(err->msg);
  if (hl >= sizeof tmp) hl = sizeof tmp - 1;
  if (hl + ml >= sizeof tmp) ml = sizeof tmp - 1 - hl;
  memcpy(tmp, head, hl);
  memcpy(tmp + hl, err->msg, ml);
  tmp[hl + ml] = 0;
  memcpy(err->msg, tmp, sizeof tmp);
}

const char *gp_rc_name(gp_rc rc) {
  switch (rc) {
  case GP_OK: return "ok";
  case GP_ERR_INVALID: return "invalid";
  case GP_ERR_IO: return "io";
  case GP_ERR_CORRUPT: return "corrupt";
  case GP_ERR_UNSTABLE: return "unstable";
  case GP_ERR_NUMERIC: return "numeric";
  case GP_ERR_INTERNAL: return "internal";
  }
  return "unknown";
}

void gp_gsl_quiet(void) { gsl_set_error_handler_off(); }
