/* fuzz_session_log.c - bytes as a session log: the record decoder on the
 * bytes themselves (each record it accepts re-encodes to the same bytes,
 * but for the reserved two),
 * and the replay of the file to CSV (a damaged tail ends it, reported). */
#include "fuzz_util.h"
#include "wrist/record.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const names[3] = {"a", "b", NULL};
    uint8_t again[512];
    size_t off = size < WR_REC_HEADER_SIZE ? size : WR_REC_HEADER_SIZE;
    wr_record rec;
    FILE *out;
    long n;
    while ((n = wr_record_decode(data + off, size - off, &rec)) > 0) {
        size_t m = wr_record_encode(&rec, again, sizeof again);
        /* bytes 6-7 are reserved: written 0, not looked at */
        if (m != (size_t)n || memcmp(again, data + off, 6) || memcmp(again + 8, data + off + 8, m - 8))
            abort(); /* a record read back is not the record written */
        off += (size_t)n;
    }
    if ((out = fopen("/dev/null", "w")) != NULL) {
        wr_record_replay(fuzz_file(data, size, ".hplog"), out, names);
        fclose(out);
    }
    return 0;
}
