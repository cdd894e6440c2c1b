/* pixel_neon.c - the pixel kernels for aarch64 NEON (the board's
 * Cortex-A53); the scalar reference is in pixel_kernels.h. Elsewhere this
 * file is empty.
 *
 * The learned skin: LD3 / LD4 take 16 pixels (16 YUYV pairs) apart into
 * planes, the "any" bitmap (128 bytes, two 64-byte TBL tables) says for
 * each pixel whether its word of the table has any hand cell, and only a
 * group with one goes through the table: its 16 words by lane loads,
 * each pixel's bit by vector shifts. The majority filter: two words a
 * vector, the same full adders. */
#include "pixel_kernels.h"

#if HP_NEON_KERNELS
#include <arm_neon.h>

static const uint8_t POW2[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};

/* one LD1 of four registers (in the loop: GCC would otherwise keep the
 * tables elsewhere and copy them into TBL's consecutive registers, four
 * MOVs a table each time) */
static inline uint8x16x4_t load64(const uint8_t *t)
{
    return vld1q_u8_x4(t);
}

/* Nonzero lanes: that pixel's word (a, b: the two channels' top five
 * bits) holds a hand cell. */
static inline uint8x16_t any_hand(uint8x16x4_t t0, uint8x16x4_t t1, uint8x16_t pow2, uint8x16_t a, uint8x16_t b)
{
    /* byte (a >> 3) << 2 | b >> 6, bit (b >> 3) & 7 of the bitmap; TBL gives 0 for an index past its table */
    uint8x16_t at = vsriq_n_u8(vshlq_n_u8(vshrq_n_u8(a, 3), 2), b, 6);
    uint8x16_t byte = vorrq_u8(vqtbl4q_u8(t0, at), vqtbl4q_u8(t1, vsubq_u8(at, vdupq_n_u8(64))));
    uint8x16_t bit = vqtbl1q_u8(pow2, vandq_u8(vshrq_n_u8(b, 3), vdupq_n_u8(7)));
    return vandq_u8(byte, bit);
}

/* Four words of the table into the lanes of one vector (A53 has no gather:
 * a lane load each, its address from the index lane). */
static inline uint32x4_t words4(const uint32_t *t, uint16x8_t idx, int half)
{
    uint32x4_t v = vdupq_n_u32(0);
    if (half) {
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 4), v, 0);
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 5), v, 1);
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 6), v, 2);
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 7), v, 3);
    } else {
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 0), v, 0);
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 1), v, 1);
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 2), v, 2);
        v = vld1q_lane_u32(t + vgetq_lane_u16(idx, 3), v, 3);
    }
    return v;
}

/* Bit s[k] of word w[k] for 16 lanes (four vectors of words; s: the bit
 * numbers, 0..31), as 16 bytes of 0 or 1. */
static inline uint8x16_t bits16(const uint32x4_t w[4], uint8x16_t s)
{
    int8x16_t neg = vnegq_s8(vreinterpretq_s8_u8(s)); /* a right shift is a negative left one */
    int16x8_t lo = vmovl_s8(vget_low_s8(neg)), hi = vmovl_high_s8(neg);
    uint32x4_t one = vdupq_n_u32(1);
    uint32x4_t b0 = vandq_u32(vshlq_u32(w[0], vmovl_s16(vget_low_s16(lo))), one);
    uint32x4_t b1 = vandq_u32(vshlq_u32(w[1], vmovl_high_s16(lo)), one);
    uint32x4_t b2 = vandq_u32(vshlq_u32(w[2], vmovl_s16(vget_low_s16(hi))), one);
    uint32x4_t b3 = vandq_u32(vshlq_u32(w[3], vmovl_high_s16(hi)), one);
    uint16x8_t n0 = vcombine_u16(vmovn_u32(b0), vmovn_u32(b1)), n1 = vcombine_u16(vmovn_u32(b2), vmovn_u32(b3));
    return vcombine_u8(vmovn_u16(n0), vmovn_u16(n1));
}

/* A group with hand in reach, through the table: 16 words by lane loads,
 * each pixel's bit of its word by vector shifts. Out of line, so that the
 * filter's loop keeps its tables in registers. */
static __attribute__((noinline)) void lookup_rgb16(uint8x16x3_t px, const hp_skin_lut *lut, uint8_t *flags)
{
    uint8x16_t r3 = vshrq_n_u8(px.val[0], 3), g3 = vshrq_n_u8(px.val[1], 3);
    uint16x8_t lo = vaddw_u8(vshll_n_u8(vget_low_u8(r3), 5), vget_low_u8(g3));
    uint16x8_t hi = vaddw_high_u8(vshll_high_n_u8(r3, 5), g3);
    uint32x4_t w[4];
    w[0] = words4(lut->rgb, lo, 0);
    w[1] = words4(lut->rgb, lo, 1);
    w[2] = words4(lut->rgb, hi, 0);
    w[3] = words4(lut->rgb, hi, 1);
    vst1q_u8(flags, bits16(w, vshrq_n_u8(px.val[2], 3)));
}

/* the same for 16 YUYV pairs: a word a pair, a bit for each of its pixels */
static __attribute__((noinline)) void lookup_yuyv16(uint8x16x4_t px, const hp_skin_lut *lut, uint8_t *flags)
{
    uint8x16_t b3 = vshrq_n_u8(px.val[1], 3), r3 = vshrq_n_u8(px.val[3], 3);
    uint16x8_t lo = vaddw_u8(vshll_n_u8(vget_low_u8(b3), 5), vget_low_u8(r3));
    uint16x8_t hi = vaddw_high_u8(vshll_high_n_u8(b3, 5), r3);
    uint32x4_t w[4];
    uint8x16x2_t out;
    w[0] = words4(lut->yuv, lo, 0);
    w[1] = words4(lut->yuv, lo, 1);
    w[2] = words4(lut->yuv, hi, 0);
    w[3] = words4(lut->yuv, hi, 1);
    out.val[0] = bits16(w, vshrq_n_u8(px.val[0], 3)); /* each pair's first pixel (Y0) */
    out.val[1] = bits16(w, vshrq_n_u8(px.val[2], 3)); /* and its second (Y1) */
    vst2q_u8(flags, out);                              /* side by side, as the pixels are */
}

static void learned_rgb_neon(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    const uint8x16x4_t t0 = load64(lut->rgb_any), t1 = load64(lut->rgb_any + 64);
    const uint8x16_t pow2 = vld1q_u8(POW2);
    int i;
    for (i = 0; i + 16 <= n; i += 16) {
        uint8x16x3_t px = vld3q_u8(p + 3 * i);
        if (vmaxvq_u8(any_hand(t0, t1, pow2, px.val[0], px.val[1])) == 0)
            vst1q_u8(flags + i, vdupq_n_u8(0));
        else
            lookup_rgb16(px, lut, flags + i);
    }
    hp_learned_rgb_body(p + 3 * i, n - i, lut, flags + i);
}

static void learned_yuyv_neon(const uint8_t *p, int n, const hp_skin_lut *lut, uint8_t *flags)
{
    const uint8x16x4_t t0 = load64(lut->yuv_any), t1 = load64(lut->yuv_any + 64);
    const uint8x16_t pow2 = vld1q_u8(POW2);
    int i;
    for (i = 0; i + 32 <= n; i += 32) {
        uint8x16x4_t px = vld4q_u8(p + 2 * i); /* Y0, Cb, Y1, Cr of 16 pairs */
        if (vmaxvq_u8(any_hand(t0, t1, pow2, px.val[1], px.val[3])) == 0) {
            vst1q_u8(flags + i, vdupq_n_u8(0));
            vst1q_u8(flags + i + 16, vdupq_n_u8(0));
        } else {
            lookup_yuyv16(px, lut, flags + i);
        }
    }
    hp_learned_yuyv_body(p + 2 * i, n - i, lut, flags + i);
}

static inline uint64x2_t full_add2(uint64x2_t a, uint64x2_t b, uint64x2_t c, uint64x2_t *s)
{
    uint64x2_t t = veorq_u64(a, b);
    *s = veorq_u64(t, c);
    return vorrq_u64(vandq_u64(a, b), vandq_u64(c, t));
}

/* words w, w + 1 of padded row r: their pixels' left neighbours, themselves and right neighbours summed */
static inline uint64x2_t row_sum2(const uint64_t *r, int w, uint64x2_t *s0)
{
    uint64x2_t m = vld1q_u64(r + w), l = vld1q_u64(r + w - 1), h = vld1q_u64(r + w + 1);
    return full_add2(vorrq_u64(vshlq_n_u64(m, 1), vshrq_n_u64(l, 63)), m,
                     vorrq_u64(vshrq_n_u64(m, 1), vshlq_n_u64(h, 63)), s0);
}

static void majority_row_neon(const uint64_t *up, const uint64_t *cur, const uint64_t *down, uint64_t *out, int n)
{
    int w;
    for (w = 0; w + 2 <= n; w += 2) {
        uint64x2_t a0, b0, c0, t0, u;
        uint64x2_t a1 = row_sum2(up, w, &a0), b1 = row_sum2(cur, w, &b0), c1 = row_sum2(down, w, &c0);
        uint64x2_t k1 = full_add2(a0, b0, c0, &t0), v = full_add2(a1, b1, c1, &u);
        uint64x2_t w2 = veorq_u64(u, k1), w4 = veorq_u64(v, vandq_u64(u, k1)), w8 = vandq_u64(vandq_u64(v, u), k1);
        vst1q_u64(out + w, vorrq_u64(w8, vandq_u64(w4, vorrq_u64(w2, t0))));
    }
    hp_majority_row_body(up, cur, down, out, w, n);
}

const hp_pixel_kernels hp_pixel_kernels_neon = {"neon", learned_rgb_neon, learned_yuyv_neon, majority_row_neon};

#endif

typedef int hp_pixel_neon_unused; /* ISO C: a translation unit is not empty */
