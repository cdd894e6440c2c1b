/* fuzz_db_open.c - bytes as a database file: hp_db_open, plain and
 * trusted; what opens is searched every way the product searches.
 *
 * The first byte chooses how: bit 0 makes the copy's CRCs right before it
 * is opened (so that the fuzzer reaches the field and derived-section
 * checks and the search behind them, not only the checksum), bit 1 opens
 * it trusted (HP_DB_TRUSTED: the structure checked, the contents not - it
 * must still never crash). */
#include "fuzz_util.h"

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* The header's data CRC (bytes 20..23) and header CRC (16..19), as the writer makes them. */
static void fix_crcs(uint8_t *p, size_t size)
{
    if (size < HP_DB_HEADER_SIZE)
        return;
    put32(p + 20, hp_crc32(0, p + HP_DB_HEADER_SIZE, size - HP_DB_HEADER_SIZE));
    memset(p + 16, 0, 4);
    put32(p + 16, hp_crc32(0, p, HP_DB_HEADER_SIZE));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    hp_db db;
    hp_features q;
    hp_bitmap64 sil;
    h64_rng r;
    uint8_t *copy;
    unsigned how;
    if (size < 1)
        return 0;
    how = data[0];
    /* its own buffer, exactly the file's size (malloc: 8-byte aligned), so
     * a read past the end is the sanitizer's to see */
    if (!(copy = (uint8_t *)malloc(size - 1 ? size - 1 : 1)))
        return 0;
    memcpy(copy, data + 1, size - 1);
    if (how & 1)
        fix_crcs(copy, size - 1);
    r.s = 3;
    h64_hand(&sil, &r);
    h64_features(&sil, &q);
    if (hp_db_open(&db, copy, size - 1, how & 2 ? HP_DB_TRUSTED : 0) == HP_OK)
        fuzz_search(&db, &q);
    free(copy);
    return 0;
}
