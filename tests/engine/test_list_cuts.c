/* The split of the pair list among the threads (gp_nlist.cut):
 * - the ranges cover the list in order and hold equal weight at the
 *   moment they are cut, a touching pair weighing GP_CUT_TOUCH_WEIGHT and
 *   any other 1, to within one pair's weight;
 * - a list whose first half touches is cut before its middle;
 * - the cuts are made once for a list version and a thread count;
 * - the seam grains, marked with each cut, are those with pairs in two
 *   of its ranges, and one range has none;
 * - a run whose list is pruned for another thread count between its
 *   calls, so that its cuts are made again from other touching flags,
 *   keeps the one-thread trajectory bit for bit (a seam missing from the
 *   new cut would let two threads add into one grain's sum). */
#include <stdint.h>
#include <string.h>

#include "gp_test.h"
#include "testsim.h"

static uint64_t weight(const gp_nlist *nl, size_t k0, size_t k1) {
  uint64_t w = 0;
  for (size_t k = k0; k < k1; k++) w += nl->touching[k] ? GP_CUT_TOUCH_WEIGHT : 1;
  return w;
}

/* The cuts of nl into nr ranges: in order, covering, of equal weight. */
static void check_cuts(const gp_nlist *nl, int nr) {
  CHECK(nl->cut_nr == nr);
  CHECK(nl->cut[0] == 0 && nl->cut[nr] == nl->npairs);
  const uint64_t total = weight(nl, 0, nl->npairs);
  for (int r = 0; r < nr; r++) {
    CHECK(nl->cut[r] <= nl->cut[r + 1]);
    const double w = (double)weight(nl, nl->cut[r], nl->cut[r + 1]);
    CHECK_NEAR(w, (double)total / nr, GP_CUT_TOUCH_WEIGHT);
  }
}

/* seam[g] exactly when grain g has pairs in two of the cuts' ranges. */
static void check_seams(const gp_sim *s) {
  const gp_nlist *nl = &s->nl;
  int *own = malloc(s->n * sizeof *own);
  unsigned char *two = calloc(s->n, 1);
  for (size_t i = 0; i < s->n; i++) own[i] = -1;
  for (int t = 0; t < nl->cut_nr; t++)
    for (size_t k = nl->cut[t]; k < nl->cut[t + 1]; k++)
      for (int side = 0; side < 2; side++) {
        const uint32_t g = nl->pair[k][side];
        if (own[g] < 0) own[g] = t;
        else if (own[g] != t) two[g] = 1;
      }
  size_t nseam = 0;
  for (size_t i = 0; i < s->n; i++) {
    CHECK(nl->seam[i] == two[i]);
    nseam += two[i];
  }
  CHECK(nseam > 0 && nseam < s->n / 4);
  free(own);
  free(two);
}

int main(void) {
  gp_error e;
  gp_sim *one = ts_compaction_sim(1), *two = ts_compaction_sim(2);
  CHECK_OK(gp_sim_step(two, 12000, &e), &e); /* settled into contact */
  CHECK_OK(gp_sim_step(one, 12000, &e), &e);
  gp_nlist *nl = &two->nl;
  size_t touching = 0;
  for (size_t k = 0; k < nl->npairs; k++) touching += nl->touching[k];
  CHECK(touching > 100 && touching < nl->npairs); /* the bed is in contact */
  CHECK(nl->cut_nr == 2 && nl->act_gen == nl->cut_gen);
  check_seams(two);

  /* made once for a version and a thread count */
  const uint64_t gen = nl->cut_gen;
  const size_t mid = nl->cut[1];
  gp_nlist_cuts(two, 2);
  CHECK(nl->cut_gen == gen && nl->cut[1] == mid);
  /* made again (as for a new version), from the touching flags of now */
  nl->cut_version = nl->version - 1;
  gp_nlist_cuts(two, 2);
  CHECK(nl->cut_gen == gen + 1);
  check_cuts(nl, 2);
  for (int nr = 3; nr <= 5; nr++) {
    gp_nlist_cuts(two, nr);
    check_cuts(nl, nr);
    check_seams(two);
  }

  /* between the calls, the list pruned for one thread: the next call cuts
   * it for two again, marks the seams again, and keeps the bits */
  for (int round = 0; round < 5; round++) {
    const uint64_t g0 = nl->cut_gen;
    gp_nlist_prune(two, 1);
    const uint64_t g1 = nl->cut_gen;
    CHECK(nl->cut_nr == 1 && g1 != g0 && nl->act_gen == g1);
    size_t nseam = 0; /* one range: no seams */
    for (size_t i = 0; i < two->n; i++) nseam += nl->seam[i];
    CHECK(nseam == 0);
    CHECK_OK(gp_sim_step(two, 200, &e), &e);
    CHECK_OK(gp_sim_step(one, 200, &e), &e);
    CHECK(nl->cut_nr == 2 && nl->cut_gen != g1 && nl->act_gen == nl->cut_gen);
    check_seams(two);
    CHECK(ts_same_state(one, two));
  }

  /* a list whose first half touches and second half is open: cut early */
  gp_sim *t = ts_compaction_sim(1);
  gp_nlist *tl = &t->nl;
  const size_t np = tl->npairs;
  for (size_t k = 0; k < np; k++) tl->touching[k] = k < np / 2;
  gp_nlist_cuts(t, 2);
  check_cuts(tl, 2);
  CHECK(tl->cut[1] < np / 2 && tl->cut[1] > np / 4);
  gp_sim_destroy(t);

  gp_sim_destroy(one);
  gp_sim_destroy(two);
  TEST_END();
}
