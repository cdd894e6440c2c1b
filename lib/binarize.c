/* binarize.c - frame -> bit-packed mask: skin classifier, Otsu, fixed level.
 *
 * Each row is classified 64 pixels at a time into a byte array of 0/1 (a
 * loop the compiler vectorises), then packed 8 bytes to 8 bits with one
 * multiply. Integer arithmetic only; see docs/binarize.md for the formulas.
 */
#include <string.h>

#include "hp_internal.h"

void hp_binarize_params_default(hp_binarize_params *p)
{
    if (!p)
        return;
    p->method = HP_BINARIZE_AUTO;
    p->threshold = 128;
    p->invert = 0;
    p->skin.y_min = 40;
    p->skin.y_max = 250;
    p->skin.cb_min = 77;
    p->skin.cb_max = 127;
    p->skin.cr_min = 133;
    p->skin.cr_max = 173;
}

/* OpenCV's RGB2GRAY (OpenCV 5: Q15 weights 9798, 19235, 3735, rounded);
 * equal to cv2.cvtColor for all 2^24 colours (tests/python). */
static inline uint8_t luma_rgb(const uint8_t *p)
{
    return (uint8_t)((9798u * p[0] + 19235u * p[1] + 3735u * p[2] + 16384u) >> 15);
}

/* Pack 64 flags (each 0 or 1) into one word, flag i -> bit i. */
static uint64_t pack64(const uint8_t *flags, int n)
{
    uint64_t w = 0;
    int i;
    for (i = 0; i < 8; i++) {
        uint64_t v;
        if (n <= 8 * i)
            break;
        memcpy(&v, flags + 8 * i, 8);
        /* little-endian load assumed below; fixed up for big-endian */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
        v = __builtin_bswap64(v);
#endif
        w |= ((v * 0x0102040810204080ull) >> 56) << (8 * i);
    }
    if (n < 64)
        w &= (1ull << n) - 1u;
    return w;
}

/* Skin bounds on the Q16 numerators: value in [lo, hi] <=> (uint32)(num - L)
 * <= R, where num is the unrounded, unoffset Q16 sum. */
typedef struct { int32_t l; uint32_t r; } q16_range;

static q16_range range_q16(int lo, int hi, int offset)
{
    q16_range q;
    int64_t l = (int64_t)(lo - offset) * 65536 - 32768;
    int64_t h = hi >= 255 ? INT32_MAX / 2 : (int64_t)(hi - offset + 1) * 65536 - 32768 - 1;
    if (lo <= 0)
        l = INT32_MIN / 2;
    q.l = (int32_t)l;
    q.r = h >= l ? (uint32_t)(h - l) : 0u;
    if (h < l) { q.l = INT32_MAX / 2; q.r = 0; } /* empty range: nothing matches */
    return q;
}

static inline int in_q16(int32_t num, q16_range q)
{
    return (uint32_t)(num - q.l) <= q.r;
}

static inline int in_u8(int v, int lo, int hi)
{
    return v >= lo && v <= hi;
}

typedef struct {
    q16_range y, cb, cr;
    hp_skin_range s;
} skin_ctx;

static void skin_rgb_chunk(const uint8_t *p, int n, const skin_ctx *c, uint8_t *flags)
{
    int i;
    for (i = 0; i < n; i++) {
        int32_t r = p[3 * i], g = p[3 * i + 1], b = p[3 * i + 2];
        int32_t y = 19595 * r + 38470 * g + 7471 * b;
        int32_t cb = -11058 * r - 21710 * g + 32768 * b;
        int32_t cr = 32768 * r - 27439 * g - 5329 * b;
        flags[i] = (uint8_t)(in_q16(y, c->y) & in_q16(cb, c->cb) & in_q16(cr, c->cr));
    }
}

static void skin_yuyv_chunk(const uint8_t *p, int n, const skin_ctx *c, uint8_t *flags)
{
    int i;
    const hp_skin_range *s = &c->s;
    for (i = 0; i < n; i++) {
        const uint8_t *q = p + 4 * (i >> 1);
        int y = p[2 * i], cb = q[1], cr = q[3];
        flags[i] = (uint8_t)(in_u8(y, s->y_min, s->y_max) & in_u8(cb, s->cb_min, s->cb_max) &
                             in_u8(cr, s->cr_min, s->cr_max));
    }
}

static void level_chunk(const uint8_t *p, hp_format fmt, int n, int t, int invert, uint8_t *flags)
{
    int i;
    uint8_t on = (uint8_t)(invert ? 0 : 1);
    switch (fmt) {
    case HP_FORMAT_GREY:
        for (i = 0; i < n; i++) flags[i] = (uint8_t)((p[i] > t) == on);
        break;
    case HP_FORMAT_YUYV:
        for (i = 0; i < n; i++) flags[i] = (uint8_t)((p[2 * i] > t) == on);
        break;
    default:
        for (i = 0; i < n; i++) flags[i] = (uint8_t)((luma_rgb(p + 3 * i) > t) == on);
        break;
    }
}

int hp_frame_luma(const hp_frame *f, uint8_t *out, size_t out_size)
{
    int st, x, y;
    if (!f || !out)
        return HP_ERR_NULL;
    if ((st = hp_frame_check(f)) != HP_OK)
        return st;
    if (out_size < (size_t)f->width * (size_t)f->height)
        return HP_ERR_BUFFER;
    for (y = 0; y < f->height; y++) {
        const uint8_t *p = f->data + (size_t)y * (size_t)f->stride;
        uint8_t *o = out + (size_t)y * (size_t)f->width;
        for (x = 0; x < f->width; x++)
            o[x] = f->format == HP_FORMAT_GREY ? p[x]
                 : f->format == HP_FORMAT_YUYV ? p[2 * x] : luma_rgb(p + 3 * x);
    }
    return HP_OK;
}

int hp_luma_histogram(const hp_frame *f, uint32_t hist[256])
{
    int st, x, y;
    if (!f || !hist)
        return HP_ERR_NULL;
    if ((st = hp_frame_check(f)) != HP_OK)
        return st;
    memset(hist, 0, 256 * sizeof hist[0]);
    for (y = 0; y < f->height; y++) {
        const uint8_t *p = f->data + (size_t)y * (size_t)f->stride;
        switch (f->format) {
        case HP_FORMAT_GREY:
            for (x = 0; x < f->width; x++) hist[p[x]]++;
            break;
        case HP_FORMAT_YUYV:
            for (x = 0; x < f->width; x++) hist[p[2 * x]]++;
            break;
        default:
            for (x = 0; x < f->width; x++) hist[luma_rgb(p + 3 * x)]++;
            break;
        }
    }
    return HP_OK;
}

static int skin_range_ok(const hp_skin_range *s)
{
    return s->y_min <= s->y_max && s->cb_min <= s->cb_max && s->cr_min <= s->cr_max;
}

int hp_binarize(const hp_frame *f, const hp_binarize_params *p, hp_mask *m, int *threshold_out)
{
    hp_binarize_params def;
    hp_binarize_method method;
    skin_ctx sc;
    uint8_t flags[64] = {0}; /* bytes past a short last chunk must be 0 or 1 for pack64 */
    int st, x, y, t = -1, bpp;

    if (!f || !m)
        return HP_ERR_NULL;
    if ((st = hp_frame_check(f)) != HP_OK)
        return st;
    if ((st = hp_mask_check(m)) != HP_OK)
        return st;
    if (m->width != f->width || m->height != f->height)
        return HP_ERR_SIZE;
    if (!p) {
        hp_binarize_params_default(&def);
        p = &def;
    }
    method = p->method;
    if (method == HP_BINARIZE_AUTO)
        method = f->format == HP_FORMAT_GREY ? HP_BINARIZE_OTSU : HP_BINARIZE_SKIN;

    switch (method) {
    case HP_BINARIZE_SKIN:
        if (f->format == HP_FORMAT_GREY)
            return HP_ERR_FORMAT;
        if (!skin_range_ok(&p->skin))
            return HP_ERR_PARAM;
        sc.s = p->skin;
        sc.y = range_q16(p->skin.y_min, p->skin.y_max, 0);
        sc.cb = range_q16(p->skin.cb_min, p->skin.cb_max, 128);
        sc.cr = range_q16(p->skin.cr_min, p->skin.cr_max, 128);
        break;
    case HP_BINARIZE_OTSU: {
        uint32_t hist[256];
        if ((st = hp_luma_histogram(f, hist)) != HP_OK)
            return st;
        if ((st = hp_otsu_threshold(hist, &t)) != HP_OK)
            return st;
        break;
    }
    case HP_BINARIZE_FIXED:
        if (p->threshold < 0 || p->threshold > 255)
            return HP_ERR_PARAM;
        t = p->threshold;
        break;
    default:
        return HP_ERR_PARAM;
    }

    bpp = hp_format_bytes_per_pixel(f->format);
    for (y = 0; y < f->height; y++) {
        const uint8_t *row = f->data + (size_t)y * (size_t)f->stride;
        uint64_t *out = m->words + (size_t)y * (size_t)m->stride_words;
        int wi;
        for (x = 0, wi = 0; x < f->width; x += 64, wi++) {
            int n = f->width - x < 64 ? f->width - x : 64;
            const uint8_t *p0 = row + (size_t)x * (size_t)bpp;
            if (method == HP_BINARIZE_SKIN) {
                if (f->format == HP_FORMAT_RGB24)
                    skin_rgb_chunk(p0, n, &sc, flags);
                else
                    skin_yuyv_chunk(p0, n, &sc, flags);
            } else {
                level_chunk(p0, f->format, n, t, p->invert, flags);
            }
            out[wi] = pack64(flags, n);
        }
        for (; wi < m->stride_words; wi++)
            out[wi] = 0;
    }
    if (threshold_out)
        *threshold_out = method == HP_BINARIZE_SKIN ? -1 : t;
    return HP_OK;
}
