/* util/exit.c: an error code's exit code (util/exit.h). */
#include "util/exit.h"

int gp_exit_code(gp_rc rc) {
  switch ((int)rc) {
  case GP_OK: return GP_EXIT_OK;
  case GP_ERR_INVALID: return GP_EXIT_USAGE;
  case GP_ERR_IO: return GP_EXIT_IO;
  case GP_ERR_CORRUPT: return GP_EXIT_DB;
  default: return (int)rc == (int)GP_ERR_DB ? GP_EXIT_DB : GP_EXIT_FAIL;
  }
}
