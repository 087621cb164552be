/* fuzz_checkpoint.c: the checkpoint loader fed mutated checkpoint files
 * (seed: corpus/checkpoint/small.h5, a real checkpoint of a small run).
 * gp_checkpoint_load and gp_checkpoint_verify must load or refuse with a
 * message naming the file; never crash, leak, or abort on an allocation
 * sized by the file. */
#include "fuzz_util.h"
#include "grainpress/checkpoint.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > 1 << 20) return 0;
  const char *path = fuzz_file(data, size, ".h5");
  if (!path) return 0;
  gp_run *r = NULL;
  gp_error e = {GP_OK, ""};
  gp_rc rc = gp_checkpoint_load(path, 1, &r, NULL, &e);
  if (rc != GP_OK && (r != NULL || !strstr(e.msg, path))) abort();
  gp_run_destroy(r);
  e.msg[0] = 0;
  rc = gp_checkpoint_verify(path, &e);
  if (rc != GP_OK && !strstr(e.msg, path)) abort();
  unlink(path);
  return 0;
}
