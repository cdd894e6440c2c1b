/* majority.c - a 3 x 3 majority filter on a bit-packed mask, in place.
 *
 * Sensor noise flips single pixels of the binarized frame; a pixel that
 * agrees with fewer than 5 of its 3 x 3 neighbourhood (itself included)
 * takes the neighbourhood's value. 64 pixels at a time: each row is
 * shifted one pixel each way (carrying across words), and the nine
 * neighbour planes are added bit-sliced with full adders, so the count of
 * every pixel of a word is four words of bits. Outside the frame counts
 * as background. Two rows of the input are kept on the stack, so the
 * filter needs no workspace.
 */
#include <string.h>

#include "hp_internal.h"

#define MAX_WORDS ((HP_CONFIG_MAX_WIDTH + 63) / 64)

/* s = a + b + c: the sum's bit 0 in *s, its bit 1 returned */
static inline uint64_t full_add(uint64_t a, uint64_t b, uint64_t c, uint64_t *s)
{
    uint64_t t = a ^ b;
    *s = t ^ c;
    return (a & b) | (c & t);
}

/* word w of row r shifted to bring pixel x - 1 (left) or x + 1 (right) to x */
static inline uint64_t from_left(const uint64_t *r, int w)
{
    return (r[w] << 1) | (w > 0 ? r[w - 1] >> 63 : 0);
}

static inline uint64_t from_right(const uint64_t *r, int w, int n)
{
    return (r[w] >> 1) | (w + 1 < n ? r[w + 1] << 63 : 0);
}

int hp_mask_majority(hp_mask *m)
{
    uint64_t prev[MAX_WORDS], cur[MAX_WORDS];
    static const uint64_t zero[MAX_WORDS];
    int st, y, w, n;
    uint64_t last;
    if (!m)
        return HP_ERR_NULL;
    if ((st = hp_mask_check(m)) != HP_OK)
        return st;
    n = (m->width + 63) / 64;
    last = m->width % 64 ? (1ull << (m->width % 64)) - 1u : ~0ull; /* padding bits stay clear */
    memset(prev, 0, sizeof prev);
    for (y = 0; y < m->height; y++) {
        uint64_t *row = m->words + (size_t)y * (size_t)m->stride_words;
        const uint64_t *below = y + 1 < m->height ? row + m->stride_words : zero;
        memcpy(cur, row, (size_t)n * sizeof *cur);
        for (w = 0; w < n; w++) {
            uint64_t a0, a1, b0, b1, c0, c1, t0, k1, u, v, w2, w4, w8;
            a1 = full_add(from_left(prev, w), prev[w], from_right(prev, w, n), &a0);
            b1 = full_add(from_left(cur, w), cur[w], from_right(cur, w, n), &b0);
            c1 = full_add(from_left(below, w), below[w], from_right(below, w, n), &c0);
            k1 = full_add(a0, b0, c0, &t0);      /* ones: t0, and a carry of weight 2 */
            v = full_add(a1, b1, c1, &u);        /* twos: u, and v of weight 4 */
            w2 = u ^ k1;
            w4 = v ^ (u & k1);
            w8 = v & u & k1;
            row[w] = w8 | (w4 & (w2 | t0));      /* count >= 5 */
        }
        row[n - 1] &= last;
        memcpy(prev, cur, (size_t)n * sizeof *cur);
    }
    return HP_OK;
}
