/* contour.c - boundary of a 64x64 silhouette: set pixels with at least one
 * unset 4-neighbour (outside the image counts as unset). Removing pixels
 * whose four neighbours are all set leaves an 8-connected boundary line. */
#include "hp_internal.h"

int hp_contour(const hp_bitmap64 *in, hp_bitmap64 *out)
{
    uint64_t prev = 0, cur, next;
    int y;

    if (!in || !out)
        return HP_ERR_NULL;
    cur = in->row[0];
    for (y = 0; y < HP_SIL_SIZE; y++) {
        uint64_t interior;
        next = y + 1 < HP_SIL_SIZE ? in->row[y + 1] : 0;
        /* row << 1 holds each pixel's left neighbour, row >> 1 its right */
        interior = prev & next & (cur << 1) & (cur >> 1);
        prev = cur;
        out->row[y] = cur & ~interior;
        cur = next;
    }
    return HP_OK;
}
