/* fuzz_chain.c - the whole chain on any bytes: a frame of any size,
 * stride and format from the input (the library must refuse what does not
 * fit, never read past it), its features with the binarization, the norm
 * and the majority filter the input picks, then hp_pose_estimate on the
 * small database.
 *
 * Input: byte 0 format (1..3, others refused), bytes 1-2 width, 3-4
 * height (1..160 each, others tried as they are), byte 5 the stride's
 * padding, byte 6 the method and flags; the rest are the pixels, as many
 * as there are. */
#include "fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static uint64_t ws[(1u << 20) / sizeof(uint64_t)];
    hp_frame f;
    hp_params p;
    hp_features ft;
    int w, h, stride, bpp;
    size_t need;
    hp_format fmt;
    uint8_t *px;
    if (size < 7)
        return 0;
    fmt = (hp_format)data[0];
    w = data[1] | data[2] << 8;
    h = data[3] | data[4] << 8;
    if (w > 160 || h > 160) { /* big frames: the refusal of sizes only */
        hp_frame_init(&f, fmt, data + 7, size - 7, w, h, w);
        return 0;
    }
    bpp = fmt == HP_FORMAT_RGB24 ? 3 : fmt == HP_FORMAT_YUYV ? 2 : 1;
    stride = w * bpp + (data[5] & 15) - (data[5] & 16 ? 3 : 0); /* sometimes too short */
    /* the pixels in a buffer of exactly their size */
    need = size - 7;
    if (!(px = (uint8_t *)malloc(need ? need : 1)))
        return 0;
    memcpy(px, data + 7, need);
    if (hp_frame_init(&f, fmt, px, need, w, h, stride) == HP_OK) {
        size_t wsz = hp_features_workspace_size(w, h);
        hp_params_default(&p);
        p.binarize.method = (hp_binarize_method)(data[6] % 4); /* the learned skin needs a table: its own target */
        p.binarize.threshold = data[6];
        p.binarize.invert = data[6] >> 7;
        p.majority = data[6] >> 6 & 1;
        p.norm = (hp_norm_mode)(data[6] >> 4 & 3);
        p.min_area = data[5] >> 5;
        if (wsz && wsz <= sizeof ws && hp_features_extract(&f, &p, ws, wsz, &ft) == HP_OK)
            fuzz_search(fuzz_small_db(), &ft);
    }
    free(px);
    return 0;
}
