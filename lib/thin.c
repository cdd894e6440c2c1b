/* thin.c - Hilditch thinning of a 64x64 image: the ridge line.
 *
 * Sequential raster passes as Hilditch defined them: a pixel deleted in a
 * pass is only marked, stays foreground for every test in that pass, and
 * is removed when the pass ends; passes repeat until one marks nothing.
 * The whole per-pixel decision is one lookup in hp_hilditch_table, indexed
 * by the 8 neighbours and the marks of the 4 already-visited ones.
 *
 * Marking never changes what is foreground within a pass, so the pixels
 * that can be deleted at all (border pixels: a 4-neighbour is background)
 * are found for a whole row with word operations, and only they are
 * looked up.
 */
#include <string.h>

#include "hp_internal.h"

/* Bits x-1, x, x+1 of row as bits 0..2 (pixels outside are 0). */
static inline unsigned three(uint64_t row, int x)
{
    return (unsigned)((x ? row >> (x - 1) : row << 1) & 7u);
}

int hp_thin(const hp_bitmap64 *in, hp_bitmap64 *out, int *area, int *passes)
{
    uint64_t s[HP_SIL_SIZE], mark[HP_SIL_SIZE];
    int y, npass = 0, total = 0;
    uint64_t changed;

    if (!in || !out)
        return HP_ERR_NULL;
    memcpy(s, in->row, sizeof s);
    do {
        uint64_t mprev = 0;
        changed = 0;
        for (y = 0; y < HP_SIL_SIZE; y++) {
            uint64_t up = y ? s[y - 1] : 0, cur = s[y];
            uint64_t dn = y + 1 < HP_SIL_SIZE ? s[y + 1] : 0;
            uint64_t cand = cur & ~(up & dn & (cur << 1) & (cur >> 1));
            uint64_t mcur = 0;
            while (cand) {
                int x = hp_ctz64(cand);
                unsigned mid = three(cur, x);
                unsigned idx = three(up, x) | (mid & 1u) << 3 | (mid & 4u) << 2 |
                               three(dn, x) << 5 | three(mprev, x) << 8 |
                               (x ? (unsigned)(mcur >> (x - 1)) & 1u : 0u) << 11;
                cand &= cand - 1;
                if (hp_hilditch_table[idx])
                    mcur |= 1ull << x;
            }
            mark[y] = mcur;
            mprev = mcur;
            changed |= mcur;
        }
        for (y = 0; y < HP_SIL_SIZE; y++)
            s[y] &= ~mark[y];
        npass++;
    } while (changed);

    for (y = 0; y < HP_SIL_SIZE; y++)
        total += hp_popcount64(s[y]);
    memcpy(out->row, s, sizeof s);
    if (area)
        *area = total;
    if (passes)
        *passes = npass;
    return HP_OK;
}
