/* fuzz_config.c - bytes as hp_wrist's INI configuration (wr_config_load,
 * inih underneath): refused with a message naming the line, or loaded;
 * never a crash, never a channel outside its table. */
#include "fuzz_util.h"
#include "wrist/config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static wr_config c;
    static wr_channel_cfg ch;
    char text[512];
    size_t n = size < sizeof text - 1 ? size : sizeof text - 1;
    if (wr_config_load(&c, fuzz_file(data, size, ".ini")) == 0 && (c.nch < 0 || c.nch > WR_MAX_CHANNELS))
        abort();
    memcpy(text, data, n); /* the joint list parser on its own */
    text[n] = '\0';
    wr_config_parse_joints(&ch, text);
    return 0;
}
