/* model/pairs_avx512.h: the force loop's distance test and gather, 8
 * pairs at a time with AVX-512 (model/pairs_avx512.c), for the block path
 * of the pair step (model/forces.c pair_forces); the switch that turns them
 * on (gp_pair_test8); and pair_opened, which both use. */
#ifndef GP_MODEL_PAIRS_AVX512_H
#define GP_MODEL_PAIRS_AVX512_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "model/contact.h"
#include "model/state.h"

/* Whether the force loop's distance test and its gather of the touching
 * pairs' velocities and springs take 8 pairs at a time with AVX-512
 * (model/pairs_avx512.c): -1 until gp_pair_test8_init asks
 * the CPU (called by gp_sim_prepare_threads), then 1 or 0.  Tests set it
 * to 0 to compare the two paths' bits. */
extern int gp_pair_test8;
void gp_pair_test8_init(void);

/* A pair that opened: no history, and its ends sum as zero. */
GP_HOT_INLINE void pair_opened(gp_hist *h, double (*ef)[6], const uint32_t epos[2]) {
  memset(h, 0, sizeof *h);
  memset(ef[epos[0]], 0, sizeof ef[0]);
  memset(ef[epos[1]], 0, sizeof ef[0]);
}

/* The distance test of the block path on pairs m.. while 8 remain before
 * hi and block B has 8 free slots: the touching pairs' geometry compressed
 * into B at slots *nb.., their pair, grain and grain indices into bk, bi,
 * bj; a pair that stopped touching gives its springs back (pair_opened).
 * The same IEEE operations in the same order as the scalar test of
 * forces.c (block_test), so the same bits (test_prune compares the two).
 * Returns the next m.  Call only where gp_pair_test8 is 1. */
size_t gp_pair_test8_run(const gp_sim *s, double rcap, size_t m, size_t hi, gp_pair_block *B,
                         uint32_t *bk, uint32_t *bi, uint32_t *bj, int *nb);

/* The velocities, spins and springs of B's touching pairs 0..nb-1, 8 at a
 * time with gathers: the same loads and subtraction as forces.c's
 * block_gather.  Returns how many it did (a multiple of 8; the caller does
 * the rest).  Call only where gp_pair_test8 is 1. */
int gp_pair_gather8(const gp_sim *s, int nb, const uint32_t *bk, const uint32_t *bi,
                    const uint32_t *bj, gp_pair_block *B);

#endif
