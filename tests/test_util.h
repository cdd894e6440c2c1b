/* test_util.h - helpers for the cmocka tests: a deterministic random
 * generator, byte images (one byte per pixel, the obviously correct form
 * every reference works on) and conversions to and from the packed forms. */
#ifndef TEST_UTIL_H
#define TEST_UTIL_H

#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200112L /* posix_memalign */
#endif

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "assert_near.h"
#include "handpose_stages.h"

static uint64_t tu_rng_state = 0x9e3779b97f4a7c15ull;

static inline void tu_seed(uint64_t s) { tu_rng_state = s ? s : 1; }

static inline uint32_t tu_rand(void) /* xorshift64* */
{
    tu_rng_state ^= tu_rng_state >> 12;
    tu_rng_state ^= tu_rng_state << 25;
    tu_rng_state ^= tu_rng_state >> 27;
    return (uint32_t)((tu_rng_state * 0x2545f4914f6cdd1dull) >> 32);
}

static inline int tu_range(int lo, int hi) /* inclusive */
{
    return lo + (int)(tu_rand() % (uint32_t)(hi - lo + 1));
}

/* Aligned, zeroed allocation of n bytes (tests may allocate freely). */
static inline void *tu_alloc(size_t n)
{
    void *p = NULL;
    if (posix_memalign(&p, 64, n ? n : 1) != 0)
        return NULL;
    memset(p, 0, n ? n : 1);
    return p;
}

/* A byte image: w x h bytes, 0 or 1. */
typedef struct {
    int w, h;
    uint8_t *px;
} tu_img;

static inline tu_img tu_img_new(int w, int h)
{
    tu_img im;
    im.w = w;
    im.h = h;
    im.px = (uint8_t *)calloc((size_t)w * (size_t)h, 1);
    return im;
}

static inline int tu_px(const tu_img *im, int x, int y)
{
    if (x < 0 || y < 0 || x >= im->w || y >= im->h)
        return 0;
    return im->px[(size_t)y * (size_t)im->w + (size_t)x];
}

/* Random image with density percent of set pixels. */
static inline void tu_img_random(tu_img *im, int percent)
{
    size_t i;
    for (i = 0; i < (size_t)im->w * (size_t)im->h; i++)
        im->px[i] = (uint8_t)((int)(tu_rand() % 100u) < percent);
}

/* Mask with a deliberately wide stride, filled from a byte image. */
typedef struct {
    hp_mask m;
    void *buf;
} tu_mask;

static inline tu_mask tu_mask_from(const tu_img *im, int extra_words)
{
    tu_mask t;
    int x, y;
    t.m.width = im->w;
    t.m.height = im->h;
    t.m.stride_words = (im->w + 63) / 64 + extra_words;
    t.buf = tu_alloc((size_t)t.m.stride_words * (size_t)im->h * 8);
    t.m.words = (uint64_t *)t.buf;
    for (y = 0; y < im->h; y++)
        for (x = 0; x < im->w; x++)
            if (tu_px(im, x, y))
                t.m.words[(size_t)y * (size_t)t.m.stride_words + (size_t)(x >> 6)] |= 1ull << (x & 63);
    return t;
}

static inline void tu_mask_to(const hp_mask *m, tu_img *im)
{
    int x, y;
    for (y = 0; y < im->h; y++)
        for (x = 0; x < im->w; x++)
            im->px[(size_t)y * (size_t)im->w + (size_t)x] = (uint8_t)hp_mask_get(m, x, y);
}

static inline void tu_bitmap_from(const tu_img *im, hp_bitmap64 *b)
{
    int x, y;
    memset(b, 0, sizeof *b);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++)
            if (tu_px(im, x, y))
                b->row[y] |= 1ull << x;
}

static inline int tu_bit(const hp_bitmap64 *b, int x, int y)
{
    if (x < 0 || y < 0 || x >= 64 || y >= 64)
        return 0;
    return (int)((b->row[y] >> x) & 1u);
}

/* Random 64x64 bitmap: blobs of random discs, so thinning and contours see
 * shapes, plus salt noise. */
static inline void tu_bitmap_blobs(hp_bitmap64 *b, int discs, int noise_percent)
{
    int i, x, y;
    memset(b, 0, sizeof *b);
    for (i = 0; i < discs; i++) {
        int cx = tu_range(-4, 67), cy = tu_range(-4, 67), r = tu_range(1, 14);
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++)
                if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r)
                    b->row[y] |= 1ull << x;
    }
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++)
            if ((int)(tu_rand() % 100u) < noise_percent)
                b->row[y] ^= 1ull << x;
}

#endif /* TEST_UTIL_H */
