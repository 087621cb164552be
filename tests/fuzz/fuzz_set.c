/* fuzz_set.c: --set NAME=VALUE arguments (gp_jobfile_parse_sets), the input
 * split at newlines into up to 8 arguments: GP_OK or an error naming the
 * argument ("--set #k ..."), never a crash; on error nothing appended. */
#include "fuzz_util.h"
#include "jobs/jobfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > 2048) return 0;
  char *s = fuzz_string(data, size);
  const char *args[8];
  size_t n = 0;
  for (char *p = s; n < 8;) {
    args[n++] = p;
    char *nl = strchr(p, '\n');
    if (!nl) break;
    *nl = 0;
    p = nl + 1;
  }
  gp_joblist l;
  gp_error e = {GP_OK, ""};
  gp_joblist_init(&l);
  gp_rc rc = gp_jobfile_parse_sets(args, n, &l, &e);
  if (rc != GP_OK && (l.n != 0 || !strstr(e.msg, "--set"))) abort();
  gp_joblist_free(&l);
  free(s);
  return 0;
}
