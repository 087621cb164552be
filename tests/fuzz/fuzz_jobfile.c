/* fuzz_jobfile.c: the job-file parser (runner/jobfile.c, libinih underneath)
 * on arbitrary bytes: it must return GP_OK or an error naming the file,
 * never crash, leak or read out of bounds; on error nothing is appended. */
#include "fuzz_util.h"
#include "jobs/jobfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > 4096) return 0; /* job files are short; long inputs only sweep more */
  const char *path = fuzz_file(data, size, ".ini");
  if (!path) return 0;
  gp_joblist l;
  gp_error e = {GP_OK, ""};
  gp_joblist_init(&l);
  gp_rc rc = gp_jobfile_parse(path, &l, &e);
  if (rc != GP_OK && (l.n != 0 || !strstr(e.msg, path))) abort(); /* all or nothing, named */
  if (rc == GP_OK && e.msg[0] == 0 && l.n == 0 && size == 0) { /* an empty file: no jobs */ }
  gp_joblist_free(&l);
  unlink(path);
  return 0;
}
