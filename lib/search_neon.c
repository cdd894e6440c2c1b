/* search_neon.c - the search's kernels for aarch64 NEON (the board's
 * Cortex-A53): 128-bit vectors, popcounts per byte (CNT) widened by
 * pairwise adds (UADDLP, UADALP). NEON is part of every aarch64 CPU, so
 * the table is chosen whenever the build is for aarch64; the scalar
 * reference of each kernel is in search_kernels.h and search.c, and
 * tests/test_search.c compares them kernel by kernel. Elsewhere this file
 * is empty. */
#include "search_kernels.h"

#if HP_NEON_KERNELS
#include <arm_neon.h>

/* the popcount of each 64-bit lane */
static inline uint64x2_t popcount_lanes(uint8x16_t bytes)
{
    return vpaddlq_u32(vpaddlq_u16(vpaddlq_u8(bytes)));
}

/* The C3 = C4 batch pass, 2 entries a vector; an odd last entry by the scalar body. */
static uint64_t blocks_pass_neon(const uint64_t *sil_blocks, const uint64_t *ridge_blocks, uint32_t cnt,
                                 uint64_t ridge1, uint64_t ridge2, uint64_t sil_empty, uint32_t most)
{
    const uint64x2_t rb1 = vdupq_n_u64(ridge1), rb2 = vdupq_n_u64(ridge2), se = vdupq_n_u64(sil_empty);
    const uint64x2_t lim = vdupq_n_u64(most);
    uint64_t keep = 0;
    uint32_t k, cnt2 = cnt & ~1u;
    for (k = 0; k < cnt2; k += 2) {
        uint64x2_t sb = vld1q_u64(sil_blocks + k), rb = vld1q_u64(ridge_blocks + k);
        uint8x16_t c = vaddq_u8(vaddq_u8(vcntq_u8(vreinterpretq_u8_u64(vbicq_u64(rb1, sb))),
                                         vcntq_u8(vreinterpretq_u8_u64(vbicq_u64(rb2, sb)))),
                                vcntq_u8(vreinterpretq_u8_u64(vandq_u64(rb, se)))); /* bytes <= 24 */
        uint64x2_t ok = vcleq_u64(popcount_lanes(c), lim);
        keep |= (vgetq_lane_u64(ok, 0) & 1u) << k | (vgetq_lane_u64(ok, 1) & 1u) << (k + 1);
    }
    return keep | hp_blocks_pass_body(sil_blocks, ridge_blocks, cnt2, cnt, ridge1, ridge2, sil_empty, most);
}

/* |a & ~notb| over 64 rows, 2 rows a vector, byte counts summed in 16-bit lanes (at most 32 x 16). */
static uint32_t outside_neon(const uint64_t *a, const uint64_t *notb)
{
    uint16x8_t acc = vdupq_n_u16(0);
    int y;
    for (y = 0; y < HP_SIL_SIZE; y += 2)
        acc = vpadalq_u8(acc, vcntq_u8(vreinterpretq_u8_u64(vbicq_u64(vld1q_u64(a + y), vld1q_u64(notb + y)))));
    return (uint32_t)vaddlvq_u16(acc);
}

static void probes_neon(const uint64_t *sil_blocks, uint32_t count, uint64_t qsil, hp_probes *p)
{
    const uint64x2_t q = vdupq_n_u64(qsil);
    uint32_t i, count2 = count & ~1u;
    for (i = 0; i < count2; i += 2) {
        uint64x2_t d = popcount_lanes(vcntq_u8(vreinterpretq_u8_u64(veorq_u64(vld1q_u64(sil_blocks + i), q))));
        hp_probes_add(p, (uint32_t)vgetq_lane_u64(d, 0), i);
        hp_probes_add(p, (uint32_t)vgetq_lane_u64(d, 1), i + 1);
    }
    for (; i < count; i++)
        hp_probes_add(p, (uint32_t)hp_popcount64(sil_blocks[i] ^ qsil), i);
}

/* P1 and P2 per part and whole, 2 rows a vector, each count in its own 16-bit accumulator. */
/* Per 8x8 block: a block row is 8 rows, 4 vectors; their byte counts
 * (CNT) summed, then the two rows of each vector. */
static void block_counts_neon(const uint64_t *q_ridge, const uint64_t *q_sil, const uint64_t *sil, const uint64_t *rid,
                              uint64_t c1[8], uint64_t c2[8])
{
    int by, y;
    for (by = 0; by < 8; by++) {
        uint8x16_t s1 = vdupq_n_u8(0), s2 = vdupq_n_u8(0);
        for (y = 8 * by; y < 8 * by + 8; y += 2) {
            s1 = vaddq_u8(s1, vcntq_u8(vreinterpretq_u8_u64(vbicq_u64(vld1q_u64(q_ridge + y), vld1q_u64(sil + y)))));
            s2 = vaddq_u8(s2, vcntq_u8(vreinterpretq_u8_u64(vbicq_u64(vld1q_u64(rid + y), vld1q_u64(q_sil + y)))));
        }
        vst1_u64(c1 + by, vreinterpret_u64_u8(vadd_u8(vget_low_u8(s1), vget_high_u8(s1))));
        vst1_u64(c2 + by, vreinterpret_u64_u8(vadd_u8(vget_low_u8(s2), vget_high_u8(s2))));
    }
}

/* 25 counts a block: bytes 0..15 and 9..24 (9..15 masked off, so never
 * past the record's end), absolute differences squared (UMULL) and summed
 * in 32-bit lanes. */
static void block_sqdiff_neon(const uint8_t *q, const uint8_t *h, uint32_t d[64])
{
    static const uint8_t tail_bytes[16] = {0, 0, 0, 0, 0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 255};
    const uint8x16_t tail = vld1q_u8(tail_bytes);
    int b;
    for (b = 0; b < 64; b++) {
        const uint8_t *x = q + 25 * b, *y = h + 25 * b;
        uint8x16_t d0 = vabdq_u8(vld1q_u8(x), vld1q_u8(y));
        uint8x16_t d1 = vandq_u8(vabdq_u8(vld1q_u8(x + 9), vld1q_u8(y + 9)), tail);
        uint32x4_t s = vpaddlq_u16(vmull_u8(vget_low_u8(d0), vget_low_u8(d0)));
        s = vpadalq_u16(s, vmull_high_u8(d0, d0));
        s = vpadalq_u16(s, vmull_u8(vget_low_u8(d1), vget_low_u8(d1)));
        s = vpadalq_u16(s, vmull_high_u8(d1, d1));
        d[b] = vaddvq_u32(s);
    }
}

const hp_search_kernels hp_search_kernels_neon = {"neon",      blocks_pass_neon,  outside_neon,
                                                  probes_neon, block_counts_neon, block_sqdiff_neon};
#else
typedef int hp_search_neon_unused; /* ISO C: a translation unit is not empty */
#endif
