/* fuzz_frame_read.c - bytes as a frame file for hp_sim's reader
 * (app/frame_io.c): PGM, PPM and YUV4MPEG2 found by their first bytes, or,
 * when byte 0 is odd, raw YUYV of the size bytes 1-2 give (width, height
 * 2..64). Every frame it yields is a library view that hp_frame_init
 * accepted; its features are extracted. */
#include "fuzz_util.h"
#include "frame_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static uint64_t ws[(1u << 22) / sizeof(uint64_t)];
    fio_reader r;
    hp_frame f;
    hp_params p;
    hp_features ft;
    int w = 0, h = 0, k;
    if (size < 3)
        return 0;
    if (data[0] & 1) {
        w = 2 + data[1] % 63;
        h = 2 + data[2] % 63;
    }
    if (fio_open(&r, fuzz_file(data + 3, size - 3, ".frame"), w, h) != FIO_OK)
        return 0;
    hp_params_default(&p);
    for (k = 0; k < 8 && fio_next(&r, &f) == FIO_OK; k++) {
        size_t wsz = hp_features_workspace_size(f.width, f.height);
        if (wsz && wsz <= sizeof ws)
            hp_features_extract(&f, &p, ws, wsz, &ft);
    }
    fio_close(&r);
    return 0;
}
