/* The pruned list (gp_nlist.act): the force loop tests only the listed
 * pairs within the prune skin, pruned again once a grain moves half of it.
 * Leaving the other pairs out must change no bit: a compaction run that
 * prunes many times gives bitwise the trajectory of the same run with
 * every listed pair active, on 1 and 2 threads, and the pruned list is
 * smaller than the list while doing so.  The AVX-512 distance test
 * (gp_pair_test8) gives the scalar test's bits.  A grain moved between two calls
 * (not by the step loop) invalidates the prune. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gp_test.h"
#include "testsim.h"
#include "pairs_avx512.h"

static gp_sim *make(int threads, int all) {
  gp_sim *s = ts_compaction_sim(threads);
  if (all) {
    s->nl.prune_all = 1;
    s->nl.act_version = s->nl.version - 1; /* prune again before the next evaluation */
  }
  return s;
}

#define same ts_same_state

int main(void) {
  gp_error e;
  for (int threads = 1; threads <= 2; threads++) {
    gp_sim *a = make(threads, 0), *b = make(threads, 1);
    int smaller = 0;
    for (int chunk = 0; chunk < 30; chunk++) { /* 3000 steps in calls of 100 */
      CHECK_OK(gp_sim_step(a, 100, &e), &e);
      CHECK_OK(gp_sim_step(b, 100, &e), &e);
      size_t la, aa, lb, ab;
      gp_sim_pair_counts(a, &la, &aa);
      gp_sim_pair_counts(b, &lb, &ab);
      CHECK(ab == lb);
      smaller += aa < la;
      if (!same(a, b)) {
        fprintf(stderr, "threads %d: pruned run differs after %d steps\n", threads,
                100 * (chunk + 1));
        CHECK(0);
        break;
      }
    }
    CHECK(smaller == 30);
    CHECK(gp_sim_rebuilds(a) > 1);
    CHECK(gp_sim_prunes(a) > gp_sim_rebuilds(a) + 5); /* prunes between the rebuilds */
    fprintf(stderr, "threads %d: %lld prunes, %lld rebuilds\n", threads,
            (long long)gp_sim_prunes(a), (long long)gp_sim_rebuilds(a));
    gp_sim_destroy(a);
    gp_sim_destroy(b);
  }
  /* the AVX-512 distance test (8 pairs at a time) against the scalar one */
  gp_pair_test8_init();
  if (gp_pair_test8) {
    gp_sim *v8 = make(2, 0);
    CHECK_OK(gp_sim_step(v8, 3000, &e), &e);
    gp_pair_test8 = 0;
    gp_sim *v1 = make(2, 0);
    CHECK_OK(gp_sim_step(v1, 3000, &e), &e);
    gp_pair_test8 = 1;
    CHECK(same(v8, v1));
    gp_sim_destroy(v8);
    gp_sim_destroy(v1);
  } else {
    fprintf(stderr, "no AVX-512 here: the scalar distance test only\n");
  }
  /* a grain moved from outside the step loop: the prune no longer holds */
  gp_sim *s = make(1, 0);
  CHECK_OK(gp_sim_step(s, 10, &e), &e);
  CHECK(gp_nlist_pruned(s));
  s->x[0][2] += 0.6 * GP_PRUNE_SKIN;
  CHECK(!gp_nlist_pruned(s));
  const int64_t before = gp_sim_prunes(s);
  CHECK_OK(gp_sim_step(s, 1, &e), &e);
  CHECK(gp_sim_prunes(s) == before + 1);
  CHECK(gp_nlist_pruned(s));
  gp_sim_destroy(s);
  TEST_END();
}
