/* search_kernels.h - the search's and the part ranking's inner loops as a
 * table of kernels (not installed).
 *
 * search.c holds the scalar reference of each kernel; an instruction set's
 * file (search_x86.c: AVX2, AVX-512) holds its own versions and one table.
 * hp_db_open() puts the best table the CPU and the build allow into
 * hp_db's internal[0] (HP_DB_KERNELS), once; a hand-filled hp_db (NULL there) gets the scalar
 * one (search_neon.c: aarch64's NEON). Every table gives exactly the
 * scalar table's results. A new
 * instruction set is one more file and one more entry in
 * hp_search_kernels_select().
 */
#ifndef HP_SEARCH_KERNELS_H
#define HP_SEARCH_KERNELS_H

#include "hp_internal.h"

/* The probe list: the HP_CONFIG_SEARCH_PROBES entries whose 8x8-block
 * silhouette occupancy differs from the input's in the fewest blocks, best
 * first, ties to the lowest index. v: the differences, out: the indices. */
#define HP_PROBES_MAX (HP_CONFIG_SEARCH_PROBES > 0 ? HP_CONFIG_SEARCH_PROBES : 1)
typedef struct {
    uint32_t v[HP_PROBES_MAX], *out;
    int n;
} hp_probes;

HP_INLINE void hp_probes_add(hp_probes *p, uint32_t d, uint32_t i)
{
    int j;
    if (p->n == HP_CONFIG_SEARCH_PROBES && d >= p->v[p->n - 1])
        return;
    j = p->n < HP_CONFIG_SEARCH_PROBES ? p->n++ : p->n - 1;
    for (; j > 0 && p->v[j - 1] > d; j--) {
        p->v[j] = p->v[j - 1];
        p->out[j] = p->out[j - 1];
    }
    p->v[j] = d;
    p->out[j] = i;
}

/* The scalar bodies, inlined into each table's functions so that each is
 * compiled for its own instruction set (popcount instructions where the
 * table's CPU has them). */

/* The batch pass of C3 = C4 for entries [0, cnt), cnt <= 64: bit k set
 * when entry k's block-mask lower bound on P1 + P2 is at most `most`. */
HP_INLINE uint64_t hp_blocks_pass_body(const uint64_t *sil_blocks, const uint64_t *ridge_blocks, uint32_t from,
                                       uint32_t cnt, uint64_t ridge1, uint64_t ridge2, uint64_t sil_empty,
                                       uint32_t most)
{
    uint64_t keep = 0;
    uint32_t k;
    for (k = from; k < cnt; k++) {
        uint64_t out = ~sil_blocks[k];
        uint32_t c = (uint32_t)(hp_popcount64(ridge1 & out) + hp_popcount64(ridge2 & out) +
                                hp_popcount64(ridge_blocks[k] & sil_empty));
        keep |= (uint64_t)(c <= most) << k;
    }
    return keep;
}

/* |a & ~notb| over 64 rows. */
HP_INLINE uint32_t hp_outside_body(const uint64_t *a, const uint64_t *notb)
{
    uint32_t n = 0;
    int y;
    for (y = 0; y < HP_SIL_SIZE; y++)
        n += (uint32_t)hp_popcount64(a[y] & ~notb[y]);
    return n;
}

HP_INLINE void hp_probes_body(const uint64_t *sil_blocks, uint32_t count, uint64_t qsil, hp_probes *p)
{
    uint32_t i;
    for (i = 0; i < count; i++)
        hp_probes_add(p, (uint32_t)hp_popcount64(sil_blocks[i] ^ qsil), i);
}

/* One candidate's P1 and P2 against the query per 8x8 block: byte bx of
 * c1[by] counts q_ridge & ~sil over block (bx, by) (rows 8 by .. 8 by + 7,
 * bits 8 bx .. 8 bx + 7), c2 the same of rid & ~q_sil; at most 64 each.
 * A part's P1 is the sum over its blocks. */
HP_INLINE void hp_block_counts_body(const uint64_t *q_ridge, const uint64_t *q_sil, const uint64_t *sil,
                                    const uint64_t *rid, uint64_t c1[8], uint64_t c2[8])
{
    int by, y;
    for (by = 0; by < 8; by++) {
        uint64_t s1 = 0, s2 = 0;
        for (y = 8 * by; y < 8 * by + 8; y++) {
            s1 += hp_popcount_bytes(q_ridge[y] & ~sil[y]);
            s2 += hp_popcount_bytes(rid[y] & ~q_sil[y]);
        }
        c1[by] = s1;
        c2[by] = s2;
    }
}

/* The HLAC distance per block: d[b] = sum_j (q[25 b + j] - h[25 b + j])^2. */
HP_INLINE void hp_block_sqdiff_body(const uint8_t *q, const uint8_t *h, uint32_t d[64])
{
    int b, j;
    for (b = 0; b < 64; b++) {
        uint32_t s = 0;
        for (j = 0; j < HP_HLAC_PATTERNS; j++) {
            int v = (int)q[b * HP_HLAC_PATTERNS + j] - (int)h[b * HP_HLAC_PATTERNS + j];
            s += (uint32_t)(v * v);
        }
        d[b] = s;
    }
}

typedef struct hp_search_kernels {
    const char *name;                /* what hp_search_simd() reports */
    uint64_t (*blocks_pass)(const uint64_t *sil_blocks, const uint64_t *ridge_blocks, uint32_t cnt,
                            uint64_t ridge1, uint64_t ridge2, uint64_t sil_empty, uint32_t most);
    uint32_t (*outside)(const uint64_t *a, const uint64_t *notb);
    void (*probes)(const uint64_t *sil_blocks, uint32_t count, uint64_t qsil, hp_probes *p);
    void (*block_counts)(const uint64_t *q_ridge, const uint64_t *q_sil, const uint64_t *sil, const uint64_t *rid,
                         uint64_t c1[8], uint64_t c2[8]);
    void (*block_sqdiff)(const uint8_t *q, const uint8_t *h, uint32_t d[64]);
} hp_search_kernels;

extern const hp_search_kernels hp_search_kernels_scalar;
#if HP_X86_DISPATCH
extern const hp_search_kernels hp_search_kernels_avx2;
#if HP_CONFIG_SEARCH_AVX512
extern const hp_search_kernels hp_search_kernels_avx512;
#endif
/* The best x86 table this CPU runs (search_x86.c). */
const hp_search_kernels *hp_search_kernels_x86_best(void);
#endif

#if HP_NEON_KERNELS
extern const hp_search_kernels hp_search_kernels_neon;
#endif

/* The best table for this CPU and build (what hp_db_open() stores). */
const hp_search_kernels *hp_search_kernels_select(void);

/* A database's table: its own, or the scalar one for a hand-filled hp_db. */
static inline const hp_search_kernels *hp_db_kernels(const hp_db *db)
{
    return HP_DB_KERNELS(db) ? HP_DB_KERNELS(db) : &hp_search_kernels_scalar;
}

#endif /* HP_SEARCH_KERNELS_H */
