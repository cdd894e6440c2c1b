/* binarize.c - frame -> bit-packed mask: skin classifier, Otsu, fixed level.
 *
 * Each row is classified CHUNK pixels at a time into a byte array of 0/1 (a
 * loop the compiler vectorises), then packed 8 bytes to 8 bits with one
 * multiply. Integer arithmetic only; see docs/binarize.md for the formulas.
 */
#include <string.h>

#include "pixel_kernels.h"

#define CHUNK 256 /* pixels classified per pass: long vector loops, 1 KiB of stack */
#if CHUNK > 256
#error "the learned skin's kernels take runs of at most 256 pixels (pixel_kernels.h)"
#endif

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
    p->lut = NULL;
}

/* OpenCV's RGB2GRAY (OpenCV 5: Q15 weights 9798, 19235, 3735, rounded);
 * equal to cv2.cvtColor for all 2^24 colours (tests/python). */
static inline uint8_t luma_rgb(const uint8_t *p)
{
    return (uint8_t)((9798u * p[0] + 19235u * p[1] + 3735u * p[2] + 16384u) >> 15);
}

/* Pack flags[0..63] (each 0 or 1) into one word, flag i -> bit i, keeping
 * the first n. All 64 bytes are read: the buffer is CHUNK long and holds
 * only 0 or 1 (zeroed once, then written with flags). */
static inline uint64_t pack64(const uint8_t *flags, int n)
{
    uint64_t w = 0;
    int i;
    for (i = 0; i < 8; i++) {
        uint64_t v;
        memcpy(&v, flags + 8 * i, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
        v = __builtin_bswap64(v); /* the multiply below wants byte 0 lowest */
#endif
        w |= ((v * 0x0102040810204080ull) >> 56) << (8 * i);
    }
    return n < 64 ? w & ((1ull << n) - 1u) : w;
}

/* Skin test on RGB in 16-bit lanes (8 or 16 pixels per vector). Chroma is
 * taken as BT.601 defines it, a scaled difference from luma, so one luma
 * sum serves all three tests:
 *     y7 = 38 R + 75 G + 15 B                  (luma in Q7)
 *     Y  = (y7 + 64) >> 7
 *     Cb = ((128 B - y7) * 289 + 2^15 >> 16) + 128   (289/512 = 0.5 / (1 - 0.114))
 *     Cr = ((128 R - y7) * 365 + 2^15 >> 16) + 128   (365/512 = 0.5 / (1 - 0.299))
 * each clamped to 0..255. Every value is monotonic in its Q7 operand, so a
 * range lo..hi of the value is a range of the operand, found once per call;
 * per pixel only the operands are computed and compared. */
typedef struct { int16_t lo; uint16_t span; } num_range; /* empty: lo = INT16_MAX, span 0 */
typedef struct { int k, shift, offset; } scale_def;

static const scale_def Y_DEF = {1, 7, 0}, CB_DEF = {289, 16, 128}, CR_DEF = {365, 16, 128};

static int floor_div(long v, long d) /* d > 0 */
{
    return (int)(v >= 0 ? v / d : -((-v + d - 1) / d));
}

static int scaled_value(scale_def s, int d)
{
    int v = floor_div((long)d * s.k + (1L << (s.shift - 1)), 1L << s.shift) + s.offset;
    return v < 0 ? 0 : v > 255 ? 255 : v;
}

/* Operands d in [-32640, 32640] with lo <= value(d) <= hi, by bisection on
 * the monotonic value; an empty range gives lo > hi. */
static num_range range_of(scale_def s, int lo, int hi)
{
    num_range r;
    int a = -32641, b = 32640, first; /* value(a) < lo unless none is, value(b) >= lo */
    r.lo = INT16_MAX; /* nothing matches: operands never reach 32767 */
    r.span = 0;
    if (scaled_value(s, b) < lo)
        return r;
    while (b - a > 1) {
        int m = a + (b - a) / 2;
        if (scaled_value(s, m) >= lo) b = m; else a = m;
    }
    first = b;
    a = -32641; /* last d with value(d) <= hi */
    b = 32641;
    while (b - a > 1) {
        int m = a + (b - a) / 2;
        if (scaled_value(s, m) <= hi) a = m; else b = m;
    }
    if (a < first)
        return r;
    r.lo = (int16_t)first;
    r.span = (uint16_t)(a - first);
    return r;
}

typedef struct {
    num_range y, cb, cr;
    hp_skin_range s;
} skin_ctx;

static inline void skin_rgb_chunk(const uint8_t *p, int n, const skin_ctx *c, uint8_t *flags)
{
    /* Planar copies first: x86-64's baseline SIMD cannot load every third
     * byte, but vectorises the arithmetic on planes (NEON does both). */
    uint8_t pr[CHUNK], pg[CHUNK], pb[CHUNK];
    int i;
    /* lo <= v <= hi as one unsigned compare: (uint16)(v - lo) <= hi - lo */
    const int16_t ylo = c->y.lo, blo = c->cb.lo, rlo = c->cr.lo;
    const uint16_t ysp = c->y.span, bsp = c->cb.span, rsp = c->cr.span;
    for (i = 0; i < n; i++) {
        pr[i] = p[3 * i];
        pg[i] = p[3 * i + 1];
        pb[i] = p[3 * i + 2];
    }
    for (i = 0; i < n; i++) {
        int16_t r = pr[i], b = pb[i];
        int16_t y = (int16_t)(38 * r + 75 * pg[i] + 15 * b);
        int16_t db = (int16_t)(128 * b - y), dr = (int16_t)(128 * r - y);
        flags[i] = (uint8_t)(((uint16_t)(y - ylo) <= ysp) & ((uint16_t)(db - blo) <= bsp) &
                             ((uint16_t)(dr - rlo) <= rsp));
    }
}

static inline uint8_t in_u8(uint8_t v, uint8_t lo, uint8_t span)
{
    return (uint8_t)((uint8_t)(v - lo) <= span);
}

/* YUYV: Y0 Cb Y1 Cr per pixel pair; n is even. */
static inline void skin_yuyv_chunk(const uint8_t *p, int n, const skin_ctx *c, uint8_t *flags)
{
    int i;
    const uint8_t ylo = c->s.y_min, ysp = (uint8_t)(c->s.y_max - c->s.y_min);
    const uint8_t blo = c->s.cb_min, bsp = (uint8_t)(c->s.cb_max - c->s.cb_min);
    const uint8_t rlo = c->s.cr_min, rsp = (uint8_t)(c->s.cr_max - c->s.cr_min);
    for (i = 0; i < n / 2; i++) {
        uint8_t chroma = (uint8_t)(in_u8(p[4 * i + 1], blo, bsp) & in_u8(p[4 * i + 3], rlo, rsp));
        flags[2 * i] = (uint8_t)(in_u8(p[4 * i], ylo, ysp) & chroma);
        flags[2 * i + 1] = (uint8_t)(in_u8(p[4 * i + 2], ylo, ysp) & chroma);
    }
}

static inline void level_chunk(const uint8_t *p, hp_format fmt, int n, int t, int invert, uint8_t *flags)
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

/* The row loop is compiled once per x86-64 level and chosen at load time
 * (HP_TARGET_CLONES): SSSE3 (v2) and AVX2 (v3) shuffle the RGB planes apart
 * far faster than the SSE2 baseline. The aarch64 board's NEON loads planes
 * with ld3 in its one portable build. */
HP_TARGET_CLONES
static void binarize_row(const uint8_t *row, hp_format fmt, int width, hp_binarize_method method,
                         const skin_ctx *sc, const hp_skin_lut *lut, const hp_pixel_kernels *kern, int t,
                         int invert, uint64_t *out, int stride_words)
{
    uint8_t flags[CHUNK] = {0}; /* bytes past a short last chunk must be 0 or 1 for pack64 */
    int bpp = hp_format_bytes_per_pixel(fmt), x, k, wi = 0;
    for (x = 0; x < width; x += CHUNK) {
        int n = width - x < CHUNK ? width - x : CHUNK;
        const uint8_t *p0 = row + (size_t)x * (size_t)bpp;
        if (method == HP_BINARIZE_LEARNED && fmt == HP_FORMAT_RGB24)
            kern->learned_rgb(p0, n, lut, flags);
        else if (method == HP_BINARIZE_LEARNED)
            kern->learned_yuyv(p0, n, lut, flags);
        else if (method != HP_BINARIZE_SKIN)
            level_chunk(p0, fmt, n, t, invert, flags);
        else if (fmt == HP_FORMAT_RGB24)
            skin_rgb_chunk(p0, n, sc, flags);
        else
            skin_yuyv_chunk(p0, n, sc, flags);
        for (k = 0; k < n; k += 64)
            out[wi++] = pack64(flags + k, n - k < 64 ? n - k : 64);
    }
    for (; wi < stride_words; wi++)
        out[wi] = 0;
}

static int skin_range_ok(const hp_skin_range *s)
{
    return s->y_min <= s->y_max && s->cb_min <= s->cb_max && s->cr_min <= s->cr_max;
}

int hp_binarize(const hp_frame *f, const hp_binarize_params *p, hp_mask *m, int *threshold_out)
{
    hp_binarize_params def;
    hp_binarize_method method;
    skin_ctx sc = {{0, 0}, {0, 0}, {0, 0}, {0, 0, 0, 0, 0, 0}};
    const hp_pixel_kernels *kern = hp_pixel_kernels_select(); /* once a frame: a pointer read */
    int st, y, t = -1;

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
        sc.y = range_of(Y_DEF, p->skin.y_min, p->skin.y_max);
        sc.cb = range_of(CB_DEF, p->skin.cb_min, p->skin.cb_max);
        sc.cr = range_of(CR_DEF, p->skin.cr_min, p->skin.cr_max);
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
    case HP_BINARIZE_LEARNED:
        if (!p->lut)
            return HP_ERR_NULL;
        if (f->format == HP_FORMAT_GREY)
            return HP_ERR_FORMAT;
        break;
    default:
        return HP_ERR_PARAM;
    }

    for (y = 0; y < f->height; y++)
        binarize_row(f->data + (size_t)y * (size_t)f->stride, f->format, f->width, method, &sc, p->lut, kern,
                     t, p->invert, m->words + (size_t)y * (size_t)m->stride_words, m->stride_words);
    if (threshold_out)
        *threshold_out = method == HP_BINARIZE_SKIN || method == HP_BINARIZE_LEARNED ? -1 : t;
    return HP_OK;
}
