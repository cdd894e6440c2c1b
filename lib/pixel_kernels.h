/* pixel_kernels.h - the operator's path's per-pixel inner loops as a table
 * of kernels (not installed): the learned skin's lookup (RGB24, YUYV) and
 * the 3 x 3 majority filter's row.
 *
 * The scalar bodies below are the reference; pixel_neon.c (aarch64) and
 * pixel_x86.c (SSSE3, AVX2) hold their own versions and tables, and
 * hp_pixel_kernels_select() gives the best one the CPU and the build
 * allow, chosen once per call of the binarization or the filter (a
 * pointer read). Every table gives exactly the scalar table's results;
 * tests/test_binarize.c and tests/test_majority.c compare them kernel by
 * kernel on every table this CPU runs.
 *
 * The lookup's SIMD versions first test 16 or 32 pixels at once against
 * the table's "any" bitmaps (a bit per word of the table: does any cell of
 * that word hold hand?), 128 bytes each, which a vector table lookup
 * (TBL, PSHUFB) reads; only a group with a pixel that may be hand goes
 * through the table pixel by pixel. Background whose colour no hand cell
 * shares costs a few vector instructions per 16 pixels.
 */
#ifndef HP_PIXEL_KERNELS_H
#define HP_PIXEL_KERNELS_H

#include "hp_internal.h"

/* RGB24: flags[i] = the table's bit for pixel i of p (n <= 256 pixels).
 * Planes first, then the words' indices, then the lookups: the first two
 * loops vectorise, the third is one load and a shift a pixel. */
HP_INLINE void hp_learned_rgb_body(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    uint8_t pr[256], pg[256], pb[256];
    uint16_t idx[256];
    int i;
    for (i = 0; i < n; i++) {
        pr[i] = p[3 * i];
        pg[i] = p[3 * i + 1];
        pb[i] = p[3 * i + 2];
    }
    for (i = 0; i < n; i++)
        idx[i] = (uint16_t)((pr[i] & 0xf8u) << 2 | pg[i] >> 3);
    for (i = 0; i < n; i++)
        flags[i] = (uint8_t)((lut->rgb[idx[i]] >> (pb[i] >> 3)) & 1u);
}

/* YUYV, n even (<= 256): a word per pair (its Cb, Cr), a bit per pixel (its Y). */
HP_INLINE void hp_learned_yuyv_body(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    int i;
    for (i = 0; i < n / 2; i++) {
        uint32_t w = lut->yuv[(p[4 * i + 1] & 0xf8u) << 2 | p[4 * i + 3] >> 3];
        flags[2 * i] = (uint8_t)((w >> (p[4 * i] >> 3)) & 1u);
        flags[2 * i + 1] = (uint8_t)((w >> (p[4 * i + 2] >> 3)) & 1u);
    }
}

/* s = a + b + c: the sum's bit 0 in *s, its bit 1 returned */
HP_INLINE uint64_t hp_full_add(uint64_t a, uint64_t b, uint64_t c, uint64_t *s)
{
    uint64_t t = a ^ b;
    *s = t ^ c;
    return (a & b) | (c & t);
}

/* The majority of words [from, n) of a row: out[w] = pixels of row cur
 * whose 3 x 3 neighbourhood over rows up, cur, down has at least 5 set.
 * Each row is padded: r[-1] and r[n] are 0 (outside the frame). 64 pixels
 * a word, bit-sliced: each row shifted a pixel each way, the nine planes
 * summed with full adders into four bit planes of the count. */
HP_INLINE void hp_majority_row_body(const uint64_t *up, const uint64_t *cur, const uint64_t *down, uint64_t *out,
                                    int from, int n)
{
    int w;
    for (w = from; w < n; w++) {
        uint64_t a0, a1, b0, b1, c0, c1, t0, k1, u, v, w2, w4, w8;
        a1 = hp_full_add((up[w] << 1) | (up[w - 1] >> 63), up[w], (up[w] >> 1) | (up[w + 1] << 63), &a0);
        b1 = hp_full_add((cur[w] << 1) | (cur[w - 1] >> 63), cur[w], (cur[w] >> 1) | (cur[w + 1] << 63), &b0);
        c1 = hp_full_add((down[w] << 1) | (down[w - 1] >> 63), down[w], (down[w] >> 1) | (down[w + 1] << 63),
                         &c0);
        k1 = hp_full_add(a0, b0, c0, &t0); /* ones: t0, and a carry of weight 2 */
        v = hp_full_add(a1, b1, c1, &u);   /* twos: u, and v of weight 4 */
        w2 = u ^ k1;
        w4 = v ^ (u & k1);
        w8 = v & u & k1;
        out[w] = w8 | (w4 & (w2 | t0)); /* count >= 5 */
    }
}

/* The lookups take runs of at most 256 pixels (binarize.c's chunk). */
typedef struct hp_pixel_kernels {
    const char *name;
    void (*learned_rgb)(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags);
    void (*learned_yuyv)(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags);
    void (*majority_row)(const uint64_t *up, const uint64_t *cur, const uint64_t *down, uint64_t *out, int n);
} hp_pixel_kernels;

extern const hp_pixel_kernels hp_pixel_kernels_scalar;
#if HP_NEON_KERNELS
extern const hp_pixel_kernels hp_pixel_kernels_neon;
#endif
#if HP_X86_DISPATCH
extern const hp_pixel_kernels hp_pixel_kernels_ssse3;
extern const hp_pixel_kernels hp_pixel_kernels_avx2;
#endif

/* The best table for this CPU. */
const hp_pixel_kernels *hp_pixel_kernels_select(void);

/* Every table this CPU runs, best last, for the tests: *n of them. */
const hp_pixel_kernels *const *hp_pixel_kernels_all(int *n);

#endif
