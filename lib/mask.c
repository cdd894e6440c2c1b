/* mask.c - bit-packed binary images: sizing, views, checks. */
#include "hp_internal.h"

size_t hp_mask_size(int width, int height)
{
    if (!hp_dims_ok(width, height) || !hp_dims_in_range(width, height))
        return 0;
    return (size_t)((width + 63) / 64) * (size_t)height * sizeof(uint64_t);
}

int hp_mask_init(hp_mask *m, void *buf, size_t size, int width, int height)
{
    size_t need;

    if (!m || !buf)
        return HP_ERR_NULL;
    if (!hp_dims_ok(width, height))
        return HP_ERR_SIZE;
    if (!hp_dims_in_range(width, height))
        return HP_ERR_TOO_LARGE;
    if (!HP_ALIGNED8(buf))
        return HP_ERR_ALIGN;
    need = hp_mask_size(width, height);
    if (size < need)
        return HP_ERR_BUFFER;
    m->words = (uint64_t *)buf;
    m->width = width;
    m->height = height;
    m->stride_words = (width + 63) / 64;
    return HP_OK;
}

int hp_mask_check(const hp_mask *m)
{
    if (!m || !m->words)
        return HP_ERR_NULL;
    if (!hp_dims_ok(m->width, m->height))
        return HP_ERR_SIZE;
    if (!hp_dims_in_range(m->width, m->height))
        return HP_ERR_TOO_LARGE;
    if (m->stride_words < (m->width + 63) / 64)
        return HP_ERR_STRIDE;
    if (!HP_ALIGNED8(m->words))
        return HP_ERR_ALIGN;
    return HP_OK;
}

int hp_mask_get(const hp_mask *m, int x, int y)
{
    if (x < 0 || y < 0 || x >= m->width || y >= m->height)
        return 0;
    return (int)((m->words[(size_t)y * (size_t)m->stride_words + (size_t)(x >> 6)] >> (x & 63)) & 1u);
}
