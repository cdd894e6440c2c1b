/* downscale.c - source rectangle per normalization mode, and the
 * nearest-neighbour 64x64 downscale with OpenCV's INTER_NEAREST mapping.
 *
 * OpenCV computes sx = floor(x * (1 / (dw / sw))) in double. The integer
 * floor(x * sw / dw) differs from it for some widths (186 is the first for
 * dw = 64: 1 / (64 / 186.0) rounds below 186 / 64), so the mapping is
 * evaluated exactly as OpenCV does: 64 + 64 correctly rounded operations,
 * the same on every IEEE-754 machine (no fused multiply-add is possible in
 * x * s, and the file is compiled with -ffp-contract=off anyway).
 */
#include <math.h>

#include "hp_internal.h"

#define MAX_SRC_W (4 * HP_CONFIG_MAX_WIDTH)
#define MAX_SRC_H (4 * HP_CONFIG_MAX_HEIGHT)

int hp_norm_rect(hp_norm_mode mode, const hp_region *r, const hp_rect *fixed,
                 int mask_width, int mask_height, hp_rect *out)
{
    if (!out)
        return HP_ERR_NULL;
    if (!hp_dims_ok(mask_width, mask_height))
        return HP_ERR_SIZE;
    switch (mode) {
    case HP_NORM_STRETCH:
    case HP_NORM_SQUARE:
        if (!r)
            return HP_ERR_NULL;
        if (r->width <= 0 || r->height <= 0)
            return HP_ERR_SIZE;
        out->x = r->x;
        out->y = r->y;
        out->width = r->width;
        out->height = r->height;
        if (mode == HP_NORM_SQUARE) {
            int side = r->width > r->height ? r->width : r->height;
            out->x = r->x - (side - r->width) / 2;
            out->y = r->y - (side - r->height) / 2;
            out->width = out->height = side;
        }
        return HP_OK;
    case HP_NORM_FIXED:
        if (!fixed || fixed->width == 0 || fixed->height == 0) {
            out->x = out->y = 0;
            out->width = mask_width;
            out->height = mask_height;
            return HP_OK;
        }
        if (fixed->width < 0 || fixed->height < 0 || fixed->width > MAX_SRC_W ||
            fixed->height > MAX_SRC_H || fixed->x < -MAX_SRC_W || fixed->x > MAX_SRC_W ||
            fixed->y < -MAX_SRC_H || fixed->y > MAX_SRC_H)
            return HP_ERR_PARAM;
        *out = *fixed;
        return HP_OK;
    default:
        return HP_ERR_PARAM;
    }
}

int hp_downscale(const hp_mask *m, const hp_rect *src, hp_bitmap64 *out)
{
    int st, x, y;
    int col_word[HP_SIL_SIZE], col_bit[HP_SIL_SIZE];
    uint64_t col_valid = 0;
    double ifx, ify;

    if (!m || !src || !out)
        return HP_ERR_NULL;
    if ((st = hp_mask_check(m)) != HP_OK)
        return st;
    if (src->width <= 0 || src->height <= 0)
        return HP_ERR_SIZE;
    if (src->width > MAX_SRC_W || src->height > MAX_SRC_H || src->x < -MAX_SRC_W ||
        src->x > MAX_SRC_W || src->y < -MAX_SRC_H || src->y > MAX_SRC_H)
        return HP_ERR_PARAM;

    ifx = 1.0 / ((double)HP_SIL_SIZE / (double)src->width);
    ify = 1.0 / ((double)HP_SIL_SIZE / (double)src->height);
    for (x = 0; x < HP_SIL_SIZE; x++) {
        int sx = src->x + hp_nn_index(x, ifx, src->width);
        col_word[x] = 0;
        col_bit[x] = 0;
        if (sx >= 0 && sx < m->width) {
            col_word[x] = sx >> 6;
            col_bit[x] = sx & 63;
            col_valid |= 1ull << x;
        }
    }
    for (y = 0; y < HP_SIL_SIZE; y++) {
        int sy = src->y + hp_nn_index(y, ify, src->height);
        uint64_t w = 0;
        if (sy >= 0 && sy < m->height) {
            const uint64_t *row = m->words + (size_t)sy * (size_t)m->stride_words;
            for (x = 0; x < HP_SIL_SIZE; x++)
                w |= ((row[col_word[x]] >> col_bit[x]) & 1u) << x;
            w &= col_valid;
        }
        out->row[y] = w;
    }
    return HP_OK;
}
