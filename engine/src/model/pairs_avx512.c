/* model/pairs_avx512.c: the block path's distance test and gather, 8 pairs
 * at a time on AVX-512 machines (gathers, a mask, the touching pairs
 * compressed into the block), and the CPU check that turns them on
 * (gp_pair_test8).  Compiled for those instructions function by function
 * (target attributes), so the file builds anywhere; elsewhere the two are
 * never called.  Contracts: model/pairs_avx512.h. */
#include "model/pairs_avx512.h"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>

__attribute__((target("avx512f,avx512vl,avx512dq"))) size_t gp_pair_test8_run(
    const gp_sim *s, double rcap, size_t m, size_t hi, gp_pair_block *B, uint32_t *bk,
    uint32_t *bi, uint32_t *bj, int *nbp) {
  const double W = s->box[1];
  const double *xb = &s->x[0][0];
  const uint32_t *act = s->nl.act, *ai = s->nl.ai, *aj = s->nl.aj;
  unsigned char *touching = s->nl.touching;
  const __m512d vW = _mm512_set1_pd(W), vhalf = _mm512_set1_pd(0.5 * W),
                vmhalf = _mm512_set1_pd(-(0.5 * W)), vcap = _mm512_set1_pd(rcap);
  int nb = *nbp;
  for (; m + 8 <= hi && nb <= GP_BLOCK - 8; m += 8) {
    const __m256i vk = _mm256_loadu_si256((const __m256i *)(act + m));
    const __m256i vi = _mm256_loadu_si256((const __m256i *)(ai + m));
    const __m256i vj = _mm256_loadu_si256((const __m256i *)(aj + m));
    const __m256i vi3 = _mm256_add_epi32(_mm256_add_epi32(vi, vi), vi);
    const __m256i vj3 = _mm256_add_epi32(_mm256_add_epi32(vj, vj), vj);
    const __m512d dx = _mm512_sub_pd(_mm512_i32gather_pd(vi3, xb, 8),
                                     _mm512_i32gather_pd(vj3, xb, 8));
    __m512d dy = _mm512_sub_pd(_mm512_i32gather_pd(vi3, xb + 1, 8),
                               _mm512_i32gather_pd(vj3, xb + 1, 8));
    const __m512d dz = _mm512_sub_pd(_mm512_i32gather_pd(vi3, xb + 2, 8),
                                     _mm512_i32gather_pd(vj3, xb + 2, 8));
    /* dy > W/2 ? dy - W : (dy < -W/2 ? dy + W : dy), both masks of the first dy */
    const __mmask8 up = _mm512_cmp_pd_mask(dy, vhalf, _CMP_GT_OQ);
    const __mmask8 dn = _mm512_cmp_pd_mask(dy, vmhalf, _CMP_LT_OQ);
    dy = _mm512_mask_sub_pd(dy, up, dy, vW);
    dy = _mm512_mask_add_pd(dy, dn, dy, vW);
    const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    /* min_pd(a, b) is a < b ? a : b, as the scalar test */
    const __m512d ri = _mm512_min_pd(_mm512_i32gather_pd(vi, s->r, 8), vcap);
    const __m512d rj = _mm512_min_pd(_mm512_i32gather_pd(vj, s->r, 8), vcap);
    const __m512d rs = _mm512_add_pd(ri, rj);
    const __mmask8 touch = _mm512_cmp_pd_mask(r2, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);
    unsigned old = 0;
    for (int l = 0; l < 8; l++) old |= (unsigned)touching[act[m + (size_t)l]] << l;
    /* the lanes whose contact opened or closed (rare) */
    for (unsigned ch = old ^ (unsigned)touch; ch; ch &= ch - 1) {
      const size_t k = act[m + (size_t)__builtin_ctz(ch)];
      if (touching[k]) pair_opened(&s->nl.hist[k], s->nl.ef, s->nl.epos[k]);
      touching[k] ^= 1;
    }
    _mm512_storeu_pd(B->dx + nb, _mm512_maskz_compress_pd(touch, dx));
    _mm512_storeu_pd(B->dy + nb, _mm512_maskz_compress_pd(touch, dy));
    _mm512_storeu_pd(B->dz + nb, _mm512_maskz_compress_pd(touch, dz));
    _mm512_storeu_pd(B->ri + nb, _mm512_maskz_compress_pd(touch, ri));
    _mm512_storeu_pd(B->rj + nb, _mm512_maskz_compress_pd(touch, rj));
    _mm256_storeu_si256((__m256i *)(bk + nb), _mm256_maskz_compress_epi32(touch, vk));
    _mm256_storeu_si256((__m256i *)(bi + nb), _mm256_maskz_compress_epi32(touch, vi));
    _mm256_storeu_si256((__m256i *)(bj + nb), _mm256_maskz_compress_epi32(touch, vj));
    nb += __builtin_popcount(touch);
  }
  *nbp = nb;
  return m;
}

/* 64-bit indices in the gathers, so any list size. */
__attribute__((target("avx512f,avx512vl,avx512dq"))) int gp_pair_gather8(
    const gp_sim *s, int nb, const uint32_t *bk, const uint32_t *bi, const uint32_t *bj,
    gp_pair_block *B) {
  const double *vb = &s->v[0][0], *wb = &s->w[0][0], *hb = &s->nl.hist[0].t[0];
  _Static_assert(sizeof(gp_hist) == 6 * sizeof(double), "a spring pair is 6 doubles");
  int e = 0;
  for (; e + 8 <= nb; e += 8) {
    const __m512i i1 = _mm512_cvtepu32_epi64(_mm256_loadu_si256((const __m256i *)(bi + e)));
    const __m512i j1 = _mm512_cvtepu32_epi64(_mm256_loadu_si256((const __m256i *)(bj + e)));
    const __m512i k1 = _mm512_cvtepu32_epi64(_mm256_loadu_si256((const __m256i *)(bk + e)));
    const __m512i i3 = _mm512_add_epi64(_mm512_slli_epi64(i1, 1), i1);
    const __m512i j3 = _mm512_add_epi64(_mm512_slli_epi64(j1, 1), j1);
    const __m512i k6 = _mm512_slli_epi64(_mm512_add_epi64(_mm512_slli_epi64(k1, 1), k1), 1);
    _mm512_storeu_pd(B->dvx + e, _mm512_sub_pd(_mm512_i64gather_pd(i3, vb, 8),
                                               _mm512_i64gather_pd(j3, vb, 8)));
    _mm512_storeu_pd(B->dvy + e, _mm512_sub_pd(_mm512_i64gather_pd(i3, vb + 1, 8),
                                               _mm512_i64gather_pd(j3, vb + 1, 8)));
    _mm512_storeu_pd(B->dvz + e, _mm512_sub_pd(_mm512_i64gather_pd(i3, vb + 2, 8),
                                               _mm512_i64gather_pd(j3, vb + 2, 8)));
    _mm512_storeu_pd(B->wPx + e, _mm512_i64gather_pd(i3, wb, 8));
    _mm512_storeu_pd(B->wPy + e, _mm512_i64gather_pd(i3, wb + 1, 8));
    _mm512_storeu_pd(B->wPz + e, _mm512_i64gather_pd(i3, wb + 2, 8));
    _mm512_storeu_pd(B->wIx + e, _mm512_i64gather_pd(j3, wb, 8));
    _mm512_storeu_pd(B->wIy + e, _mm512_i64gather_pd(j3, wb + 1, 8));
    _mm512_storeu_pd(B->wIz + e, _mm512_i64gather_pd(j3, wb + 2, 8));
    _mm512_storeu_pd(B->htx + e, _mm512_i64gather_pd(k6, hb, 8));
    _mm512_storeu_pd(B->hty + e, _mm512_i64gather_pd(k6, hb + 1, 8));
    _mm512_storeu_pd(B->htz + e, _mm512_i64gather_pd(k6, hb + 2, 8));
    _mm512_storeu_pd(B->hrx + e, _mm512_i64gather_pd(k6, hb + 3, 8));
    _mm512_storeu_pd(B->hry + e, _mm512_i64gather_pd(k6, hb + 4, 8));
    _mm512_storeu_pd(B->hrz + e, _mm512_i64gather_pd(k6, hb + 5, 8));
  }
  return e;
}

int gp_pair_test8 = -1;

void gp_pair_test8_init(void) {
  if (gp_pair_test8 < 0) {
    __builtin_cpu_init();
    gp_pair_test8 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                    __builtin_cpu_supports("avx512dq");
  }
}
#else
int gp_pair_test8 = 0;
void gp_pair_test8_init(void) {}
size_t gp_pair_test8_run(const gp_sim *s, double rcap, size_t m, size_t hi, gp_pair_block *B,
                         uint32_t *bk, uint32_t *bi, uint32_t *bj, int *nbp) {
  (void)s, (void)rcap, (void)hi, (void)B, (void)bk, (void)bi, (void)bj, (void)nbp;
  return m; /* never called: gp_pair_test8 is 0 */
}
int gp_pair_gather8(const gp_sim *s, int nb, const uint32_t *bk, const uint32_t *bi,
                    const uint32_t *bj, gp_pair_block *B) {
  (void)s, (void)nb, (void)bk, (void)bi, (void)bj, (void)B;
  return 0; /* never called: gp_pair_test8 is 0 */
}
#endif

