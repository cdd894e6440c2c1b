/* crc32.c - IEEE CRC-32 (the one of zlib, PNG and Python's zlib.crc32),
 * slice-by-8: eight table lookups per 8 bytes. */
#include "hp_internal.h"

uint32_t hp_crc32(uint32_t crc, const void *data, size_t size)
{
    const uint8_t *p = (const uint8_t *)data;
    crc = ~crc;
    if (!p)
        return ~crc;
    while (size >= 8) {
        uint32_t a = hp_le32(p) ^ crc, b = hp_le32(p + 4);
        crc = hp_crc32_table[7][a & 0xff] ^ hp_crc32_table[6][(a >> 8) & 0xff] ^
              hp_crc32_table[5][(a >> 16) & 0xff] ^ hp_crc32_table[4][a >> 24] ^
              hp_crc32_table[3][b & 0xff] ^ hp_crc32_table[2][(b >> 8) & 0xff] ^
              hp_crc32_table[1][(b >> 16) & 0xff] ^ hp_crc32_table[0][b >> 24];
        p += 8;
        size -= 8;
    }
    while (size--)
        crc = (crc >> 8) ^ hp_crc32_table[0][(crc ^ *p++) & 0xff];
    return ~crc;
}
