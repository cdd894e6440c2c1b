/* frame.c - validated views on GREY, RGB24 and YUYV frames. */
#include "hp_internal.h"

int hp_format_bytes_per_pixel(hp_format format)
{
    switch (format) {
    case HP_FORMAT_GREY: return 1;
    case HP_FORMAT_RGB24: return 3;
    case HP_FORMAT_YUYV: return 2;
    default: return 0;
    }
}

int hp_frame_init(hp_frame *f, hp_format format, const void *data, size_t size,
                  int width, int height, int stride)
{
    int bpp;
    size_t row, need;

    if (!f || !data)
        return HP_ERR_NULL;
    bpp = hp_format_bytes_per_pixel(format);
    if (bpp == 0)
        return HP_ERR_FORMAT;
    if (!hp_dims_ok(width, height))
        return HP_ERR_SIZE;
    if (!hp_dims_in_range(width, height))
        return HP_ERR_TOO_LARGE;
    if (format == HP_FORMAT_YUYV && (width & 1))
        return HP_ERR_SIZE; /* chroma comes in pixel pairs */
    row = (size_t)width * (size_t)bpp;
    if (stride < 0 || (size_t)stride < row)
        return HP_ERR_STRIDE;
    /* the last row needs only its pixels, not a whole stride */
    need = (size_t)stride * (size_t)(height - 1) + row;
    if (size < need)
        return HP_ERR_BUFFER;
    f->data = (const uint8_t *)data;
    f->size = size;
    f->width = width;
    f->height = height;
    f->stride = stride;
    f->format = format;
    return HP_OK;
}

/* A caller may fill hp_frame by hand: every consumer re-checks it. */
int hp_frame_check(const hp_frame *f)
{
    hp_frame tmp;
    if (!f)
        return HP_ERR_NULL;
    return hp_frame_init(&tmp, f->format, f->data, f->size, f->width, f->height, f->stride);
}
