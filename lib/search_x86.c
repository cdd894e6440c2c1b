/* search_x86.c - the search's kernels for x86-64 (AVX2, AVX-512) and the
 * choice among them; the scalar reference of each is in search_kernels.h
 * (the bodies) and search.c (the scalar table). Built only where
 * HP_X86_DISPATCH says (hp_internal.h); elsewhere this file is empty. */
#include "search_kernels.h"

#if HP_X86_DISPATCH
#include <immintrin.h>

#define AVX2 __attribute__((target("avx2,popcnt")))

/* The C3 = C4 batch pass for 4 entries at a time: per-lane popcounts by
 * nibble lookup (VPSHUFB), summed per entry by VPSADBW; the last cnt % 4
 * entries by the scalar body. The same counts as the scalar loop, so the
 * same keep mask. */
AVX2 static uint64_t blocks_pass_avx2(const uint64_t *sil_blocks, const uint64_t *ridge_blocks, uint32_t cnt,
                                      uint64_t ridge1, uint64_t ridge2, uint64_t sil_empty, uint32_t most)
{
    const __m256i lut = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4,
                                         0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
    const __m256i low = _mm256_set1_epi8(0x0f), zero = _mm256_setzero_si256();
    const __m256i rb1 = _mm256_set1_epi64x((long long)ridge1);
    const __m256i rb2 = _mm256_set1_epi64x((long long)ridge2);
    const __m256i se = _mm256_set1_epi64x((long long)sil_empty);
    const __m256i lim = _mm256_set1_epi64x((long long)most + 1);
    uint64_t keep = 0;
    uint32_t k, cnt4 = cnt & ~3u;
    for (k = 0; k < cnt4; k += 4) {
        __m256i sb = _mm256_loadu_si256((const __m256i *)(const void *)(sil_blocks + k));
        __m256i rb = _mm256_loadu_si256((const __m256i *)(const void *)(ridge_blocks + k));
        __m256i a = _mm256_andnot_si256(sb, rb1), b = _mm256_andnot_si256(sb, rb2), c = _mm256_and_si256(rb, se);
        __m256i ca = _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(a, low)),
                                     _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(a, 4), low)));
        __m256i cb = _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(b, low)),
                                     _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(b, 4), low)));
        __m256i cc = _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(c, low)),
                                     _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(c, 4), low)));
        __m256i n = _mm256_sad_epu8(_mm256_add_epi8(_mm256_add_epi8(ca, cb), cc), zero); /* bytes <= 24 */
        int m = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpgt_epi64(lim, n)));
        keep |= (uint64_t)(unsigned)m << k;
    }
    return keep | hp_blocks_pass_body(sil_blocks, ridge_blocks, cnt4, cnt, ridge1, ridge2, sil_empty, most);
}

/* The AVX2 table's other kernels: the scalar bodies with POPCNT. */
AVX2 static uint32_t outside_avx2(const uint64_t *a, const uint64_t *notb)
{
    return hp_outside_body(a, notb);
}

AVX2 static void probes_avx2(const uint64_t *sil_blocks, uint32_t count, uint64_t qsil, hp_probes *p)
{
    hp_probes_body(sil_blocks, count, qsil, p);
}

AVX2 static void block_counts_avx2(const uint64_t *q_ridge, const uint64_t *q_sil, const uint64_t *sil,
                                   const uint64_t *rid, uint64_t c1[8], uint64_t c2[8])
{
    hp_block_counts_body(q_ridge, q_sil, sil, rid, c1, c2);
}

/* 25 counts a block: 16 and 9 bytes widened to 16 bits, squared and summed by PMADDWD. */
AVX2 static void block_sqdiff_avx2(const uint8_t *q, const uint8_t *h, uint32_t d[64])
{
    const __m128i tail = _mm_setr_epi8(0, 0, 0, 0, 0, 0, 0, -1, -1, -1, -1, -1, -1, -1, -1, -1);
    int b;
    for (b = 0; b < 64; b++) {
        const uint8_t *x = q + 25 * b, *y = h + 25 * b;
        /* bytes 0..15, and 9..24 with 9..15 masked off: never past the record's end */
        __m256i d0 = _mm256_sub_epi16(_mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)x)),
                                      _mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)y)));
        __m256i d1 = _mm256_sub_epi16(
            _mm256_cvtepu8_epi16(_mm_and_si128(_mm_loadu_si128((const __m128i *)(x + 9)), tail)),
            _mm256_cvtepu8_epi16(_mm_and_si128(_mm_loadu_si128((const __m128i *)(y + 9)), tail)));
        __m256i s = _mm256_add_epi32(_mm256_madd_epi16(d0, d0), _mm256_madd_epi16(d1, d1));
        __m128i t = _mm_add_epi32(_mm256_castsi256_si128(s), _mm256_extracti128_si256(s, 1));
        t = _mm_add_epi32(t, _mm_shuffle_epi32(t, 0x4e));
        t = _mm_add_epi32(t, _mm_shuffle_epi32(t, 0xb1));
        d[b] = (uint32_t)_mm_cvtsi128_si32(t);
    }
}

const hp_search_kernels hp_search_kernels_avx2 = {"avx2",      blocks_pass_avx2,  outside_avx2,
                                                  probes_avx2, block_counts_avx2, block_sqdiff_avx2};

#if HP_CONFIG_SEARCH_AVX512
#define AVX512 __attribute__((target("avx512f,avx512vpopcntdq,popcnt")))

/* The same pass on 8 entries at a time with VPOPCNTQ; masked loads take
 * the batch's tail. */
AVX512 static uint64_t blocks_pass_avx512(const uint64_t *sil_blocks, const uint64_t *ridge_blocks, uint32_t cnt,
                                          uint64_t ridge1, uint64_t ridge2, uint64_t sil_empty, uint32_t most)
{
    const __m512i rb1 = _mm512_set1_epi64((long long)ridge1);
    const __m512i rb2 = _mm512_set1_epi64((long long)ridge2);
    const __m512i se = _mm512_set1_epi64((long long)sil_empty);
    const __m512i lim = _mm512_set1_epi64((long long)most);
    uint64_t keep = 0;
    uint32_t k;
    for (k = 0; k < cnt; k += 8) {
        __mmask8 live = (__mmask8)(cnt - k >= 8 ? 0xffu : (1u << (cnt - k)) - 1);
        __m512i sb = _mm512_maskz_loadu_epi64(live, sil_blocks + k);
        __m512i rb = _mm512_maskz_loadu_epi64(live, ridge_blocks + k);
        __m512i c = _mm512_add_epi64(_mm512_popcnt_epi64(_mm512_andnot_si512(sb, rb1)),
                                     _mm512_popcnt_epi64(_mm512_andnot_si512(sb, rb2)));
        c = _mm512_add_epi64(c, _mm512_popcnt_epi64(_mm512_and_si512(rb, se)));
        keep |= (uint64_t)_mm512_mask_cmple_epu64_mask(live, c, lim) << k;
    }
    return keep;
}

AVX512 static uint32_t outside_avx512(const uint64_t *a, const uint64_t *notb)
{
    __m512i s = _mm512_setzero_si512();
    int y;
    for (y = 0; y < HP_SIL_SIZE; y += 8)
        s = _mm512_add_epi64(s, _mm512_popcnt_epi64(_mm512_andnot_si512(_mm512_loadu_si512(notb + y),
                                                                        _mm512_loadu_si512(a + y))));
    return (uint32_t)_mm512_reduce_add_epi64(s);
}

/* 8 differences at a time; only those that would enter go to hp_probes_add(). */
AVX512 static void probes_avx512(const uint64_t *sil_blocks, uint32_t count, uint64_t qsil, hp_probes *p)
{
    const __m512i q = _mm512_set1_epi64((long long)qsil);
    uint64_t d[8];
    uint32_t i;
    for (i = 0; i < count; i += 8) {
        __mmask8 live = (__mmask8)(count - i >= 8 ? 0xffu : (1u << (count - i)) - 1), in;
        __m512i c = _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_maskz_loadu_epi64(live, sil_blocks + i), q));
        in = p->n < HP_CONFIG_SEARCH_PROBES
                 ? live
                 : _mm512_mask_cmplt_epu64_mask(live, c, _mm512_set1_epi64((long long)p->v[p->n - 1]));
        if (!in)
            continue;
        _mm512_storeu_si512(d, c);
        for (; in; in = (__mmask8)(in & (in - 1))) {
            int b = __builtin_ctz(in);
            hp_probes_add(p, (uint32_t)d[b], i + (uint32_t)b);
        }
    }
}

/* The per-block kernels: AVX2's (an AVX-512 CPU has AVX2). */
AVX512 static void block_counts_avx512(const uint64_t *q_ridge, const uint64_t *q_sil, const uint64_t *sil,
                                       const uint64_t *rid, uint64_t c1[8], uint64_t c2[8])
{
    block_counts_avx2(q_ridge, q_sil, sil, rid, c1, c2);
}

AVX512 static void block_sqdiff_avx512(const uint8_t *q, const uint8_t *h, uint32_t d[64])
{
    block_sqdiff_avx2(q, h, d);
}

const hp_search_kernels hp_search_kernels_avx512 = {"avx512",        blocks_pass_avx512,  outside_avx512,
                                                    probes_avx512, block_counts_avx512, block_sqdiff_avx512};
#endif

const hp_search_kernels *hp_search_kernels_x86_best(void)
{
#if HP_CONFIG_SEARCH_AVX512
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq"))
        return &hp_search_kernels_avx512;
#endif
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt"))
        return &hp_search_kernels_avx2;
    return &hp_search_kernels_scalar;
}

#else
typedef int hp_search_x86_unused; /* ISO C wants a translation unit to declare something */
#endif

