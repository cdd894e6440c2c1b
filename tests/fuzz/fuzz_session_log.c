/* fuzz_session_log.c - bytes as a session log: the record and event
 * decoders on the bytes themselves (each version 2 record and each event
 * they accept re-encodes to the same bytes, but for the reserved two; a
 * version 1 record is read, and written as version 2), and the replay of
 * the file to CSV (a damaged tail ends it, reported). */
#include "fuzz_util.h"
#include "wrist/record.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const names[3] = {"a", "b", NULL};
    uint8_t again[512];
    size_t off = size < WR_REC_HEADER_SIZE ? size : WR_REC_HEADER_SIZE;
    wr_record rec;
    wr_event ev;
    FILE *out;
    long n;
    for (;;) {
        size_t m;
        if ((n = wr_record_decode(data + off, size - off, &rec)) > 0)
            m = rec.v2 ? wr_record_encode(&rec, again, sizeof again) : 0;
        else if ((n = wr_event_decode(data + off, size - off, &ev)) > 0)
            m = wr_event_encode(&ev, again, sizeof again);
        else
            break;
        /* bytes 6-7 are reserved: written 0, not looked at */
        if (m && (m != (size_t)n || memcmp(again, data + off, 6) || memcmp(again + 8, data + off + 8, m - 8)))
            abort(); /* a record read back is not the record written */
        off += (size_t)n;
    }
    if ((out = fopen("/dev/null", "w")) != NULL) {
        wr_record_replay(fuzz_file(data, size, ".hplog"), out, names);
        fclose(out);
    }
    return 0;
}
