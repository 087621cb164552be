/* fuzz_snaplist.c: the snapshot-list syntax (gp_snapshot_list_parse,
 * "5, 10, 20"): GP_OK with strictly increasing finite values in (0, s_max],
 * or an error with *n = 0; never a crash.  The first byte picks s_max. */
#include <math.h>

#include "fuzz_util.h"
#include "grainpress/checkpoint.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1 || size > 4096) return 0;
  static const double smax[4] = {10, 1e-3, 1e300, 0.5};
  double s_max = smax[data[0] & 3], s[64];
  char *text = fuzz_string(data + 1, size - 1);
  size_t n = 99;
  gp_error e = {GP_OK, ""};
  gp_rc rc = gp_snapshot_list_parse(text, s_max, s, 64, &n, &e);
  if (rc != GP_OK && n != 0) abort();
  if (rc == GP_OK) {
    if (n > 64) abort();
    for (size_t k = 0; k < n; k++)
      if (!isfinite(s[k]) || !(s[k] > 0) || s[k] > s_max || (k && !(s[k] > s[k - 1]))) abort();
  }
  free(text);
  return 0;
}
