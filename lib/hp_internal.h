/* hp_internal.h - helpers shared by the library's source files (not installed). */
#ifndef HP_INTERNAL_H
#define HP_INTERNAL_H

#include <math.h>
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

/* OpenCV's INTER_NEAREST source index for destination index d (the
 * downscale's and the sampler's): floor(d * inv_scale) in double, at most
 * src_len - 1 (downscale.c says why in double). */
static inline int hp_nn_index(int d, double inv_scale, int src_len)
{
    int s = (int)floor((double)d * inv_scale);
    return s < src_len - 1 ? s : src_len - 1;
}

extern const uint32_t hp_crc32_table[8][256];

/* Little-endian loads and stores, whatever the host. */
static inline uint16_t hp_le16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
static inline uint32_t hp_le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t hp_le64(const uint8_t *p) { return hp_le32(p) | (uint64_t)hp_le32(p + 4) << 32; }
static inline void hp_put_le32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}
static inline void hp_put_le64(uint8_t *p, uint64_t v)
{
    hp_put_le32(p, (uint32_t)v);
    hp_put_le32(p + 4, (uint32_t)(v >> 32));
}

/* The one platform guard: on x86-64 Linux with GCC (ifunc and
 * __builtin_cpu_supports), unless HP_CONFIG_NO_TARGET_CLONES, hot
 * functions get copies per instruction set chosen at load time
 * (HP_TARGET_CLONES) and the search's kernel table has AVX2 and AVX-512
 * entries (search_x86.c). Elsewhere (the aarch64 board: its popcount is
 * baseline) one portable build. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__) && \
    !defined(HP_CONFIG_NO_TARGET_CLONES)
#define HP_X86_DISPATCH 1
#define HP_TARGET_CLONES __attribute__((target_clones("arch=x86-64-v3", "arch=x86-64-v2", "default")))
#else
#define HP_X86_DISPATCH 0
#define HP_TARGET_CLONES
#endif

/* aarch64 Linux with GCC or Clang (getauxval): the ARMv8 CRC32
 * instructions where the CPU has them (crc32.c), chosen at run time. */
#if defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__)) && defined(__linux__) && \
    !defined(HP_CONFIG_NO_TARGET_CLONES)
#define HP_ARM64_DISPATCH 1
#else
#define HP_ARM64_DISPATCH 0
#endif

/* aarch64: the search's NEON kernel table (search_neon.c); NEON is in
 * every aarch64 CPU, so no run-time choice is needed. */
#if defined(__aarch64__) && defined(__ARM_NEON)
#define HP_NEON_KERNELS 1
#else
#define HP_NEON_KERNELS 0
#endif

/* Inlined into every per-ISA copy of its caller, whatever its size (a
 * helper left out of line would run with the baseline instruction set). */
#if defined(__GNUC__) || defined(__clang__)
#define HP_INLINE static inline __attribute__((always_inline))
#else
#define HP_INLINE static inline
#endif

/* A robot section (format 4, docs/db-format.md): a descriptor, then the
 * entries' joints; offsets in it. */
enum {
    ROB_NAME = 0, ROB_JOINTS = 32, ROB_TEXT = 64, ROB_SLOTS = 320, ROB_SLOT = 40,
    SLOT_LOWER = 32, SLOT_UPPER = 34, SLOT_PART = 36,
    ROB_VALUES = ROB_SLOTS + ROB_SLOT * HP_ROBOT_MAX_JOINTS /* 2880, a multiple of 64 */
};

/* Robot index's section of an opened database (db.c), NULL for an index
 * out of range. */
const uint8_t *hp_db_robot_section(const hp_db *db, int index);

#endif /* HP_INTERNAL_H */
