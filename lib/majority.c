/* majority.c - a 3 x 3 majority filter on a bit-packed mask, in place.
 *
 * Sensor noise flips single pixels of the binarized frame; a pixel that
 * agrees with fewer than 5 of its 3 x 3 neighbourhood (itself included)
 * takes the neighbourhood's value. 64 pixels a word, bit-sliced (the row
 * kernel of pixel_kernels.h: two or four words a vector where the CPU has
 * them). Outside the frame counts as background. Three rows of the input
 * are kept on the stack, each padded with a zero word either side, so the
 * filter needs no workspace.
 */
#include <string.h>

#include "pixel_kernels.h"

#define MAX_WORDS ((HP_CONFIG_MAX_WIDTH + 63) / 64)

int hp_mask_majority(hp_mask *m)
{
    /* rows above, at and below the one written, each [0] and [n + 1] zero */
    uint64_t buf[3][MAX_WORDS + 2];
    uint64_t *up = buf[0], *cur = buf[1], *down = buf[2], *t;
    const hp_pixel_kernels *kern;
    int st, y, n;
    uint64_t last;
    if (!m)
        return HP_ERR_NULL;
    if ((st = hp_mask_check(m)) != HP_OK)
        return st;
    kern = hp_pixel_kernels_select();
    n = (m->width + 63) / 64;
    last = m->width % 64 ? (1ull << (m->width % 64)) - 1u : ~0ull; /* padding bits stay clear */
    memset(buf, 0, sizeof buf);
    memcpy(cur + 1, m->words, (size_t)n * sizeof *cur);
    for (y = 0; y < m->height; y++) {
        uint64_t *row = m->words + (size_t)y * (size_t)m->stride_words;
        if (y + 1 < m->height)
            memcpy(down + 1, row + m->stride_words, (size_t)n * sizeof *down);
        else
            memset(down + 1, 0, (size_t)n * sizeof *down);
        kern->majority_row(up + 1, cur + 1, down + 1, row, n);
        row[n - 1] &= last;
        t = up; /* the rows move up one */
        up = cur;
        cur = down;
        down = t;
    }
    return HP_OK;
}
