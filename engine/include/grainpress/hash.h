/* grainpress/hash.h: FNV-1a 64, the one hash function of grainpress: the
 * job hash of the canonical parameters (gp_params_hash), the attribute
 * digest of checkpoints and snapshot files (io/h5.c) and the benchmark's
 * state hash (runner/bench.c).  Not a cryptographic hash. */
#ifndef GRAINPRESS_HASH_H
#define GRAINPRESS_HASH_H

#include <stddef.h>
#include <stdint.h>

/* The standard FNV-1a 64 offset basis (the checkpoint attribute digest). */
#define GP_FNV1A_OFFSET 0xcbf29ce484222325ULL
/* The basis the job hash and the benchmark's state hash start from:
 * 1469598103934665603, the standard basis (14695981039346656037) short of
 * its last digit.  Kept as it is: job hashes are stored in every database,
 * checkpoint and benchmark cache name. */
#define GP_FNV1A_OFFSET_JOB 1469598103934665603ULL

/* h folded with the n bytes at p (FNV-1a 64: xor a byte, multiply by the
 * prime 2^40 + 2^8 + 0xb3); start with one of the bases above. */
static inline uint64_t gp_fnv1a(uint64_t h, const void *p, size_t n) {
  const unsigned char *b = p;
  for (size_t k = 0; k < n; k++) {
    h ^= b[k];
    h *= 0x100000001b3ULL;
  }
  return h;
}

#endif
