/* hp_internal.h - helpers shared by the library's source files (not installed). */
#ifndef HP_INTERNAL_H
#define HP_INTERNAL_H

#include <stdint.h>
#include <stddef.h>

#include "handpose.h"

#define HP_ALIGNED8(p) ((((uintptr_t)(p)) & 7u) == 0)

static inline int hp_ctz64(uint64_t v) /* v != 0 */
{
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(v);
#else
    int n = 0;
    while (!(v & 1u)) { v >>= 1; n++; }
    return n;
#endif
}

static inline int hp_popcount64(uint64_t v)
{
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_popcountll(v);
#else
    v = v - ((v >> 1) & 0x5555555555555555ull);
    v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
    v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0full;
    return (int)((v * 0x0101010101010101ull) >> 56);
#endif
}

/* Per-byte population count: byte i of the result counts the set bits of
 * byte i of v (each 0..8). */
static inline uint64_t hp_popcount_bytes(uint64_t v)
{
    v = v - ((v >> 1) & 0x5555555555555555ull);
    v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
    return (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0full;
}

static inline int hp_dims_ok(int width, int height)
{
    return width > 0 && height > 0;
}

static inline int hp_dims_in_range(int width, int height)
{
    return width <= HP_CONFIG_MAX_WIDTH && height <= HP_CONFIG_MAX_HEIGHT;
}

#endif /* HP_INTERNAL_H */
