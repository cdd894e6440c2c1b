/* pixel_x86.c - the pixel kernels for x86-64: SSSE3 (16 pixels a step)
 * and AVX2 (32: the same in both 128-bit lanes); the scalar reference is
 * in pixel_kernels.h. Built only where HP_X86_DISPATCH says
 * (hp_internal.h); elsewhere this file is empty.
 *
 * The learned skin: PSHUFB takes the two channels that pick a pixel's word
 * out of RGB24 or YUYV, and reads the 128-byte "any" bitmap as eight
 * 16-byte tables (an index is moved into each table's range with a
 * saturating add that sets bit 7, PSHUFB's zero, outside it); only a group
 * with a pixel whose word holds a hand cell goes through the table pixel
 * by pixel. The majority filter: two or four words a vector. */
#include "pixel_kernels.h"

#if HP_X86_DISPATCH
#include <immintrin.h>

#define SSSE3 __attribute__((target("ssse3")))
#define AVX2 __attribute__((target("avx2")))

/* PSHUFB masks: the R and G bytes of 16 RGB24 pixels out of their three
 * 16-byte loads, the Cb and Cr bytes of 16 YUYV pairs out of their four */
static const int8_t RGB_R[3][16] = {{0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
                                    {-1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14, -1, -1, -1, -1, -1},
                                    {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 4, 7, 10, 13}};
static const int8_t RGB_G[3][16] = {{1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
                                    {-1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1},
                                    {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14}};
static const int8_t YUV_CB[4][16] = {{1, 5, 9, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
                                     {-1, -1, -1, -1, 1, 5, 9, 13, -1, -1, -1, -1, -1, -1, -1, -1},
                                     {-1, -1, -1, -1, -1, -1, -1, -1, 1, 5, 9, 13, -1, -1, -1, -1},
                                     {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 5, 9, 13}};
static const int8_t YUV_CR[4][16] = {{3, 7, 11, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
                                     {-1, -1, -1, -1, 3, 7, 11, 15, -1, -1, -1, -1, -1, -1, -1, -1},
                                     {-1, -1, -1, -1, -1, -1, -1, -1, 3, 7, 11, 15, -1, -1, -1, -1},
                                     {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 3, 7, 11, 15}};
static const uint8_t POW2[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};

static inline const __m128i *m128(const void *p)
{
    return (const __m128i *)p;
}

/* ---- SSSE3 ---- */

/* Nonzero lanes: that pixel's word (a, b: the two channels' top five bits)
 * holds a hand cell. Byte (a >> 3) << 2 | b >> 6 of the bitmap, bit
 * (b >> 3) & 7; the byte shifts by 16-bit lanes, masked so that no bit
 * crosses a byte. */
SSSE3 static __m128i any_hand_ssse3(const uint8_t *any, __m128i a, __m128i b)
{
    const __m128i f8 = _mm_set1_epi8((char)0xf8), three = _mm_set1_epi8(3), seven = _mm_set1_epi8(7);
    __m128i at = _mm_or_si128(_mm_srli_epi16(_mm_and_si128(a, f8), 1), _mm_and_si128(_mm_srli_epi16(b, 6), three));
    __m128i byte = _mm_setzero_si128(), bit;
    int k;
    for (k = 0; k < 8; k++) {
        __m128i in = _mm_adds_epu8(_mm_sub_epi8(at, _mm_set1_epi8((char)(16 * k))), _mm_set1_epi8(0x70));
        byte = _mm_or_si128(byte, _mm_shuffle_epi8(_mm_loadu_si128(m128(any + 16 * k)), in));
    }
    bit = _mm_shuffle_epi8(_mm_loadu_si128(m128(POW2)), _mm_and_si128(_mm_srli_epi16(b, 3), seven));
    return _mm_and_si128(byte, bit);
}

SSSE3 static int none_ssse3(__m128i v)
{
    return _mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128())) == 0xffff;
}

SSSE3 static __m128i gather3_ssse3(const __m128i v[3], const int8_t m[3][16])
{
    return _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(v[0], _mm_loadu_si128(m128(m[0]))),
                                     _mm_shuffle_epi8(v[1], _mm_loadu_si128(m128(m[1])))),
                        _mm_shuffle_epi8(v[2], _mm_loadu_si128(m128(m[2]))));
}

SSSE3 static __m128i gather4_ssse3(const __m128i v[4], const int8_t m[4][16])
{
    __m128i r = _mm_setzero_si128();
    int k;
    for (k = 0; k < 4; k++)
        r = _mm_or_si128(r, _mm_shuffle_epi8(v[k], _mm_loadu_si128(m128(m[k]))));
    return r;
}

SSSE3 static void learned_rgb_ssse3(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    int i;
    for (i = 0; i + 16 <= n; i += 16) {
        __m128i v[3];
        const uint8_t *q = p + 3 * i;
        v[0] = _mm_loadu_si128(m128(q));
        v[1] = _mm_loadu_si128(m128(q + 16));
        v[2] = _mm_loadu_si128(m128(q + 32));
        if (none_ssse3(any_hand_ssse3(lut->rgb_any, gather3_ssse3(v, RGB_R), gather3_ssse3(v, RGB_G))))
            _mm_storeu_si128((__m128i *)(void *)(flags + i), _mm_setzero_si128());
        else
            hp_learned_rgb_body(q, 16, lut, flags + i);
    }
    hp_learned_rgb_body(p + 3 * i, n - i, lut, flags + i);
}

SSSE3 static void learned_yuyv_ssse3(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    int i, k;
    for (i = 0; i + 32 <= n; i += 32) {
        __m128i v[4];
        const uint8_t *q = p + 2 * i;
        for (k = 0; k < 4; k++)
            v[k] = _mm_loadu_si128(m128(q + 16 * k));
        if (none_ssse3(any_hand_ssse3(lut->yuv_any, gather4_ssse3(v, YUV_CB), gather4_ssse3(v, YUV_CR)))) {
            _mm_storeu_si128((__m128i *)(void *)(flags + i), _mm_setzero_si128());
            _mm_storeu_si128((__m128i *)(void *)(flags + i + 16), _mm_setzero_si128());
        } else {
            hp_learned_yuyv_body(q, 32, lut, flags + i);
        }
    }
    hp_learned_yuyv_body(p + 2 * i, n - i, lut, flags + i);
}

SSSE3 static __m128i full_add_ssse3(__m128i a, __m128i b, __m128i c, __m128i *s)
{
    __m128i t = _mm_xor_si128(a, b);
    *s = _mm_xor_si128(t, c);
    return _mm_or_si128(_mm_and_si128(a, b), _mm_and_si128(c, t));
}

SSSE3 static __m128i row_sum_ssse3(const uint64_t *r, int w, __m128i *s0)
{
    __m128i m = _mm_loadu_si128(m128(r + w)), l = _mm_loadu_si128(m128(r + w - 1)),
            h = _mm_loadu_si128(m128(r + w + 1));
    return full_add_ssse3(_mm_or_si128(_mm_slli_epi64(m, 1), _mm_srli_epi64(l, 63)), m,
                          _mm_or_si128(_mm_srli_epi64(m, 1), _mm_slli_epi64(h, 63)), s0);
}

SSSE3 static void majority_row_ssse3(const uint64_t *up, const uint64_t *cur, const uint64_t *down, uint64_t *out,
                                     int n)
{
    int w;
    for (w = 0; w + 2 <= n; w += 2) {
        __m128i a0, b0, c0, t0, u;
        __m128i a1 = row_sum_ssse3(up, w, &a0), b1 = row_sum_ssse3(cur, w, &b0), c1 = row_sum_ssse3(down, w, &c0);
        __m128i k1 = full_add_ssse3(a0, b0, c0, &t0), v = full_add_ssse3(a1, b1, c1, &u);
        __m128i w2 = _mm_xor_si128(u, k1), w4 = _mm_xor_si128(v, _mm_and_si128(u, k1));
        __m128i w8 = _mm_and_si128(_mm_and_si128(v, u), k1);
        _mm_storeu_si128((__m128i *)(void *)(out + w), _mm_or_si128(w8, _mm_and_si128(w4, _mm_or_si128(w2, t0))));
    }
    hp_majority_row_body(up, cur, down, out, w, n);
}

const hp_pixel_kernels hp_pixel_kernels_ssse3 = {"ssse3", learned_rgb_ssse3, learned_yuyv_ssse3, majority_row_ssse3};

/* ---- AVX2: the same in both lanes (lane 1 the next 16 pixels) ---- */

AVX2 static __m256i both(const void *lo, const void *hi)
{
    return _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(m128(lo))), _mm_loadu_si128(m128(hi)), 1);
}

AVX2 static __m256i twice(const void *p)
{
    return both(p, p);
}

AVX2 static __m256i any_hand_avx2(const uint8_t *any, __m256i a, __m256i b)
{
    const __m256i f8 = _mm256_set1_epi8((char)0xf8), three = _mm256_set1_epi8(3), seven = _mm256_set1_epi8(7);
    __m256i at = _mm256_or_si256(_mm256_srli_epi16(_mm256_and_si256(a, f8), 1),
                                 _mm256_and_si256(_mm256_srli_epi16(b, 6), three));
    __m256i byte = _mm256_setzero_si256(), bit;
    int k;
    for (k = 0; k < 8; k++) {
        __m256i in = _mm256_adds_epu8(_mm256_sub_epi8(at, _mm256_set1_epi8((char)(16 * k))), _mm256_set1_epi8(0x70));
        byte = _mm256_or_si256(byte, _mm256_shuffle_epi8(twice(any + 16 * k), in));
    }
    bit = _mm256_shuffle_epi8(twice(POW2), _mm256_and_si256(_mm256_srli_epi16(b, 3), seven));
    return _mm256_and_si256(byte, bit);
}

AVX2 static int none_avx2(__m256i v)
{
    return _mm256_movemask_epi8(_mm256_cmpeq_epi8(v, _mm256_setzero_si256())) == -1;
}

AVX2 static void learned_rgb_avx2(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    int i, k;
    for (i = 0; i + 32 <= n; i += 32) {
        const uint8_t *q = p + 3 * i;
        __m256i v[3], r = _mm256_setzero_si256(), g = _mm256_setzero_si256();
        for (k = 0; k < 3; k++) {
            v[k] = both(q + 16 * k, q + 48 + 16 * k);
            r = _mm256_or_si256(r, _mm256_shuffle_epi8(v[k], twice(RGB_R[k])));
            g = _mm256_or_si256(g, _mm256_shuffle_epi8(v[k], twice(RGB_G[k])));
        }
        if (none_avx2(any_hand_avx2(lut->rgb_any, r, g)))
            _mm256_storeu_si256((__m256i *)(void *)(flags + i), _mm256_setzero_si256());
        else
            hp_learned_rgb_body(q, 32, lut, flags + i);
    }
    hp_learned_rgb_body(p + 3 * i, n - i, lut, flags + i);
}

AVX2 static void learned_yuyv_avx2(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    int i, k;
    for (i = 0; i + 64 <= n; i += 64) {
        const uint8_t *q = p + 2 * i;
        __m256i cb = _mm256_setzero_si256(), cr = _mm256_setzero_si256();
        for (k = 0; k < 4; k++) {
            __m256i v = both(q + 16 * k, q + 64 + 16 * k);
            cb = _mm256_or_si256(cb, _mm256_shuffle_epi8(v, twice(YUV_CB[k])));
            cr = _mm256_or_si256(cr, _mm256_shuffle_epi8(v, twice(YUV_CR[k])));
        }
        if (none_avx2(any_hand_avx2(lut->yuv_any, cb, cr))) {
            _mm256_storeu_si256((__m256i *)(void *)(flags + i), _mm256_setzero_si256());
            _mm256_storeu_si256((__m256i *)(void *)(flags + i + 32), _mm256_setzero_si256());
        } else {
            hp_learned_yuyv_body(q, 64, lut, flags + i);
        }
    }
    hp_learned_yuyv_body(p + 2 * i, n - i, lut, flags + i);
}

AVX2 static __m256i full_add_avx2(__m256i a, __m256i b, __m256i c, __m256i *s)
{
    __m256i t = _mm256_xor_si256(a, b);
    *s = _mm256_xor_si256(t, c);
    return _mm256_or_si256(_mm256_and_si256(a, b), _mm256_and_si256(c, t));
}

AVX2 static __m256i row_sum_avx2(const uint64_t *r, int w, __m256i *s0)
{
    __m256i m = _mm256_loadu_si256((const __m256i *)(const void *)(r + w)),
            l = _mm256_loadu_si256((const __m256i *)(const void *)(r + w - 1)),
            h = _mm256_loadu_si256((const __m256i *)(const void *)(r + w + 1));
    return full_add_avx2(_mm256_or_si256(_mm256_slli_epi64(m, 1), _mm256_srli_epi64(l, 63)), m,
                         _mm256_or_si256(_mm256_srli_epi64(m, 1), _mm256_slli_epi64(h, 63)), s0);
}

AVX2 static void majority_row_avx2(const uint64_t *up, const uint64_t *cur, const uint64_t *down, uint64_t *out,
                                   int n)
{
    int w;
    for (w = 0; w + 4 <= n; w += 4) {
        __m256i a0, b0, c0, t0, u;
        __m256i a1 = row_sum_avx2(up, w, &a0), b1 = row_sum_avx2(cur, w, &b0), c1 = row_sum_avx2(down, w, &c0);
        __m256i k1 = full_add_avx2(a0, b0, c0, &t0), v = full_add_avx2(a1, b1, c1, &u);
        __m256i w2 = _mm256_xor_si256(u, k1), w4 = _mm256_xor_si256(v, _mm256_and_si256(u, k1));
        __m256i w8 = _mm256_and_si256(_mm256_and_si256(v, u), k1);
        _mm256_storeu_si256((__m256i *)(void *)(out + w),
                            _mm256_or_si256(w8, _mm256_and_si256(w4, _mm256_or_si256(w2, t0))));
    }
    hp_majority_row_body(up, cur, down, out, w, n);
}

const hp_pixel_kernels hp_pixel_kernels_avx2 = {"avx2", learned_rgb_avx2, learned_yuyv_avx2, majority_row_avx2};

#endif

typedef int hp_pixel_x86_unused; /* ISO C: a translation unit is not empty */
