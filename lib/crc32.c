/* crc32.c - IEEE CRC-32 (the one of zlib, PNG and Python's zlib.crc32),
 * slice-by-8: eight table lookups per 8 bytes; on aarch64 with the ARMv8
 * CRC32 instructions (the same polynomial: crc32x takes 8 bytes in one
 * instruction), chosen once at run time from the kernel's HWCAP_CRC32. */
#include "hp_internal.h"

#if HP_ARM64_DISPATCH
#include <arm_acle.h>
#include <sys/auxv.h>
#ifndef HWCAP_CRC32
#define HWCAP_CRC32 (1 << 7) /* asm/hwcap.h's */
#endif

__attribute__((target("+crc"))) static uint32_t crc32_armv8(uint32_t crc, const uint8_t *p, size_t size)
{
    while (size >= 8) {
        crc = __crc32d(crc, hp_le64(p));
        p += 8;
        size -= 8;
    }
    while (size--)
        crc = __crc32b(crc, *p++);
    return crc;
}

/* The CPU has the instructions: asked once (a second thread asking too
 * writes the same answer). */
static int have_crc32(void)
{
    static int have = -1;
    if (have < 0)
        have = (getauxval(AT_HWCAP) & HWCAP_CRC32) != 0;
    return have;
}
#endif

uint32_t hp_crc32(uint32_t crc, const void *data, size_t size)
{
    const uint8_t *p = (const uint8_t *)data;
    crc = ~crc;
    if (!p)
        return ~crc;
#if HP_ARM64_DISPATCH
    if (have_crc32())
        return ~crc32_armv8(crc, p, size);
#endif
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
