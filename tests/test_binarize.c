/* test_binarize.c - luma, fixed and Otsu levels, and the skin classifier
 * against per-pixel references, on every format, odd widths and strides;
 * the learned skin's lookup kernels against the scalar one. */
#include "test_util.h"

#include "pixel_kernels.h"
#include "synth.h"

static int floor_div(int v, int d) /* floor(v / d) without relying on >> of negatives */
{
    return v >= 0 ? v / d : -((-v + d - 1) / d);
}

static int clamp255(int v) { return v < 0 ? 0 : v > 255 ? 255 : v; }

static int ref_luma(const hp_frame *f, int x, int y)
{
    const uint8_t *p = f->data + (size_t)y * (size_t)f->stride;
    switch (f->format) {
    case HP_FORMAT_GREY: return p[x];
    case HP_FORMAT_YUYV: return p[2 * x];
    default: return (9798 * p[3 * x] + 19235 * p[3 * x + 1] + 3735 * p[3 * x + 2] + 16384) >> 15;
    }
}

static int ref_skin(const hp_frame *f, const hp_skin_range *s, int x, int y)
{
    const uint8_t *p = f->data + (size_t)y * (size_t)f->stride;
    int Y, cb, cr;
    if (f->format == HP_FORMAT_YUYV) {
        Y = p[2 * x];
        cb = p[4 * (x / 2) + 1];
        cr = p[4 * (x / 2) + 3];
    } else {
        int r = p[3 * x], g = p[3 * x + 1], b = p[3 * x + 2];
        /* BT.601 full range, chroma as scaled B - Y and R - Y (docs/binarize.md) */
        int y7 = 38 * r + 75 * g + 15 * b;
        Y = clamp255(floor_div(y7 + 64, 128));
        cb = clamp255(floor_div((128 * b - y7) * 289 + 32768, 65536) + 128);
        cr = clamp255(floor_div((128 * r - y7) * 365 + 32768, 65536) + 128);
    }
    return Y >= s->y_min && Y <= s->y_max && cb >= s->cb_min && cb <= s->cb_max && cr >= s->cr_min &&
           cr <= s->cr_max;
}

typedef struct {
    hp_frame f;
    uint8_t *buf;
} test_frame;

static test_frame random_frame(hp_format fmt, int w, int h, int pad)
{
    test_frame t;
    int bpp = hp_format_bytes_per_pixel(fmt), stride = w * bpp + pad;
    size_t n = (size_t)stride * (size_t)h, i;
    t.buf = (uint8_t *)malloc(n);
    for (i = 0; i < n; i++)
        t.buf[i] = (uint8_t)tu_rand();
    assert_int_equal(hp_frame_init(&t.f, fmt, t.buf, n, w, h, stride), HP_OK);
    return t;
}

/* Binarize f with p into a fresh mask (random stale contents) and compare
 * with want(x, y); returns the threshold reported. */
static int check_mask(const hp_frame *f, const hp_binarize_params *p, int (*want)(const hp_frame *, const hp_binarize_params *, int, int, int),
                      int arg)
{
    size_t n = hp_mask_size(f->width, f->height), i;
    uint64_t *buf = (uint64_t *)tu_alloc(n);
    hp_mask m;
    int x, y, t = -2;
    for (i = 0; i < n / 8; i++)
        buf[i] = ~0ull;
    assert_int_equal(hp_mask_init(&m, buf, n, f->width, f->height), HP_OK);
    assert_int_equal(hp_binarize(f, p, &m, &t), HP_OK);
    if (want == NULL)
        arg = t;
    for (y = 0; y < f->height; y++) {
        for (x = 0; x < f->width; x++) {
            int w = want ? want(f, p, x, y, arg) : 0;
            if (!want) {
                int l = ref_luma(f, x, y);
                w = p->invert ? l <= t : l > t;
            }
            if (hp_mask_get(&m, x, y) != w)
                fail_msg("format %d %dx%d: pixel %d,%d got %d want %d", f->format, f->width,
                         f->height, x, y, hp_mask_get(&m, x, y), w);
        }
        if (f->width % 64) /* padding stays zero */
            assert_int_equal(buf[(size_t)y * (size_t)m.stride_words + (size_t)(f->width / 64)] >> (f->width % 64), 0);
    }
    free(buf);
    return t;
}

static int want_skin(const hp_frame *f, const hp_binarize_params *p, int x, int y, int arg)
{
    (void)arg;
    return ref_skin(f, &p->skin, x, y);
}

static void luma_matches_reference(void **state)
{
    hp_format fmts[3] = {HP_FORMAT_GREY, HP_FORMAT_RGB24, HP_FORMAT_YUYV};
    int k, x, y;
    (void)state;
    tu_seed(1);
    for (k = 0; k < 3; k++) {
        test_frame t = random_frame(fmts[k], 130, 7, 5);
        uint8_t *l = (uint8_t *)malloc(130 * 7);
        uint32_t hist[256], sum = 0;
        assert_int_equal(hp_frame_luma(&t.f, l, 130 * 7), HP_OK);
        for (y = 0; y < 7; y++)
            for (x = 0; x < 130; x++)
                assert_int_equal(l[y * 130 + x], ref_luma(&t.f, x, y));
        assert_int_equal(hp_frame_luma(&t.f, l, 130 * 7 - 1), HP_ERR_BUFFER);
        assert_int_equal(hp_luma_histogram(&t.f, hist), HP_OK);
        for (x = 0; x < 256; x++)
            sum += hist[x];
        assert_int_equal(sum, 130 * 7);
        free(l);
        free(t.buf);
    }
}

static void fixed_and_otsu_levels(void **state)
{
    hp_format fmts[3] = {HP_FORMAT_GREY, HP_FORMAT_RGB24, HP_FORMAT_YUYV};
    hp_binarize_params p;
    int i;
    (void)state;
    tu_seed(2);
    for (i = 0; i < 300; i++) {
        test_frame t = random_frame(fmts[i % 3], 2 * tu_range(1, 160), tu_range(1, 20), tu_range(0, 9));
        uint32_t hist[256];
        int otsu, got;
        hp_binarize_params_default(&p);
        p.method = HP_BINARIZE_FIXED;
        p.threshold = tu_range(0, 255);
        p.invert = i & 1;
        assert_int_equal(check_mask(&t.f, &p, NULL, 0), p.threshold);
        p.method = HP_BINARIZE_OTSU;
        got = check_mask(&t.f, &p, NULL, 0);
        assert_int_equal(hp_luma_histogram(&t.f, hist), HP_OK);
        assert_int_equal(hp_otsu_threshold(hist, &otsu), HP_OK);
        assert_int_equal(got, otsu);
        free(t.buf);
    }
}

static void skin_classifier(void **state)
{
    hp_format fmts[2] = {HP_FORMAT_RGB24, HP_FORMAT_YUYV};
    hp_binarize_params p;
    int i;
    (void)state;
    tu_seed(3);
    for (i = 0; i < 300; i++) {
        test_frame t = random_frame(fmts[i % 2], 2 * tu_range(1, 100), tu_range(1, 12), tu_range(0, 9));
        hp_binarize_params_default(&p);
        if (i % 3) { /* random ranges, including the extremes 0 and 255 */
            p.skin.y_min = (uint8_t)tu_range(0, 128); p.skin.y_max = (uint8_t)tu_range(p.skin.y_min, 255);
            p.skin.cb_min = (uint8_t)tu_range(0, 128); p.skin.cb_max = (uint8_t)tu_range(p.skin.cb_min, 255);
            p.skin.cr_min = (uint8_t)tu_range(0, 128); p.skin.cr_max = (uint8_t)tu_range(p.skin.cr_min, 255);
            if (i % 5 == 0) { p.skin.cb_min = 0; p.skin.cb_max = 255; p.skin.y_max = 255; }
        }
        p.method = i % 4 ? HP_BINARIZE_SKIN : HP_BINARIZE_AUTO;
        assert_int_equal(check_mask(&t.f, &p, want_skin, 0), -1);
        free(t.buf);
    }
}

static void skin_finds_the_synthetic_hand(void **state)
{
    enum { W = 720, H = 480 };
    uint8_t *rgb = (uint8_t *)malloc(W * H * 3), *yuyv = (uint8_t *)malloc(W * H * 2);
    size_t n = hp_mask_size(W, H);
    uint64_t *buf = (uint64_t *)tu_alloc(n);
    hp_frame f;
    hp_mask m;
    int tone, x, y, wrong, fmt;
    (void)state;
    assert_int_equal(hp_mask_init(&m, buf, n, W, H), HP_OK);
    for (tone = 0; tone < 3; tone++) {
        synth_hand_rgb(rgb, W, H, W * 3, 11u + (uint32_t)tone, tone);
        synth_rgb_to_yuyv(rgb, W, H, W * 3, yuyv, W * 2);
        for (fmt = 0; fmt < 2; fmt++) {
            if (fmt == 0)
                assert_int_equal(hp_frame_init(&f, HP_FORMAT_RGB24, rgb, W * H * 3, W, H, W * 3), HP_OK);
            else
                assert_int_equal(hp_frame_init(&f, HP_FORMAT_YUYV, yuyv, W * H * 2, W, H, W * 2), HP_OK);
            assert_int_equal(hp_binarize(&f, NULL, &m, NULL), HP_OK);
            wrong = 0;
            for (y = 0; y < H; y++)
                for (x = 0; x < W; x++)
                    wrong += hp_mask_get(&m, x, y) != synth_hand_at(x, y, W, H);
            print_message("tone %d format %d: %d pixels differ\n", tone, fmt, wrong);
            /* RGB: exact up to noise; YUYV: pairs straddling the edge share
             * their chroma, so some edge pixels go either way */
            assert_true(wrong < (fmt == 0 ? W * H / 1000 : W * H / 100));
        }
    }
    free(rgb);
    free(yuyv);
    free(buf);
}

/* The learned skin's lookup: every kernel this CPU runs against the
 * scalar one, pixel for pixel, on runs of lengths up to 256 (past
 * each vector step and the tails), with tables from empty to dense and
 * pixels that do and do not hit a word with hand. */
static void every_learned_kernel_gives_the_scalar_flags(void **state)
{
    static hp_skin_lut lut;
    static uint8_t px[300 * 3], want[300], got[300];
    int nk, k, dens, n, i, w;
    const hp_pixel_kernels *const *all = hp_pixel_kernels_all(&nk);
    (void)state;
    srand(11);
    for (dens = 0; dens < 4; dens++) {
        memset(&lut, 0, sizeof lut);
        for (w = 0; w < HP_SKIN_LUT_CELLS / 32; w++) {
            /* none, a few words, half, most: each word a random set of bits */
            int on = dens == 0 ? 0 : dens == 1 ? rand() % 64 == 0 : dens == 2 ? rand() % 2 : rand() % 8 != 0;
            lut.rgb[w] = on ? (uint32_t)rand() << 1 ^ (uint32_t)rand() : 0;
            lut.yuv[w] = on ? (uint32_t)rand() << 1 ^ (uint32_t)rand() : 0;
            lut.rgb_any[w >> 3] |= (uint8_t)((lut.rgb[w] != 0) << (w & 7));
            lut.yuv_any[w >> 3] |= (uint8_t)((lut.yuv[w] != 0) << (w & 7));
        }
        for (n = 2; n <= 256; n = n < 70 ? n + 2 : n == 240 ? 256 : n + 34) {
            for (i = 0; i < 3 * n; i++)
                px[i] = (uint8_t)rand();
            for (k = 0; k < nk; k++) {
                memset(want, 7, sizeof want);
                memset(got, 7, sizeof got);
                hp_pixel_kernels_scalar.learned_rgb(px, n, &lut, want);
                all[k]->learned_rgb(px, n, &lut, got);
                if (memcmp(want, got, sizeof want))
                    fail_msg("%s RGB24: %d pixels, tables %d", all[k]->name, n, dens);
                hp_pixel_kernels_scalar.learned_yuyv(px, n, &lut, want);
                all[k]->learned_yuyv(px, n, &lut, got);
                if (memcmp(want, got, sizeof want))
                    fail_msg("%s YUYV: %d pixels, tables %d", all[k]->name, n, dens);
            }
        }
    }
}

static void bad_arguments_are_refused(void **state)
{
    test_frame t;
    hp_binarize_params p;
    size_t n = hp_mask_size(64, 4);
    uint64_t *buf = (uint64_t *)tu_alloc(n), *small = (uint64_t *)tu_alloc(n);
    hp_mask m, m2;
    (void)state;
    t = random_frame(HP_FORMAT_GREY, 64, 4, 0);
    assert_int_equal(hp_mask_init(&m, buf, n, 64, 4), HP_OK);
    assert_int_equal(hp_mask_init(&m2, small, n, 64, 3), HP_OK);
    hp_binarize_params_default(&p);
    assert_int_equal(hp_binarize(NULL, &p, &m, NULL), HP_ERR_NULL);
    assert_int_equal(hp_binarize(&t.f, &p, NULL, NULL), HP_ERR_NULL);
    assert_int_equal(hp_binarize(&t.f, &p, &m2, NULL), HP_ERR_SIZE);
    assert_int_equal(hp_binarize(&t.f, NULL, &m, NULL), HP_OK); /* defaults */
    p.method = HP_BINARIZE_SKIN;
    assert_int_equal(hp_binarize(&t.f, &p, &m, NULL), HP_ERR_FORMAT);
    p.method = HP_BINARIZE_FIXED;
    p.threshold = 256;
    assert_int_equal(hp_binarize(&t.f, &p, &m, NULL), HP_ERR_PARAM);
    p.threshold = -1;
    assert_int_equal(hp_binarize(&t.f, &p, &m, NULL), HP_ERR_PARAM);
    p.method = (hp_binarize_method)42;
    assert_int_equal(hp_binarize(&t.f, &p, &m, NULL), HP_ERR_PARAM);
    free(t.buf);
    t = random_frame(HP_FORMAT_RGB24, 64, 4, 0);
    hp_binarize_params_default(&p);
    p.skin.cr_min = 200;
    p.skin.cr_max = 100;
    assert_int_equal(hp_binarize(&t.f, &p, &m, NULL), HP_ERR_PARAM);
    t.f.stride = 10; /* a frame damaged after init */
    assert_int_equal(hp_binarize(&t.f, NULL, &m, NULL), HP_ERR_STRIDE);
    m.words = (uint64_t *)((uint8_t *)buf + 2);
    t.f.stride = 64 * 3;
    assert_int_equal(hp_binarize(&t.f, NULL, &m, NULL), HP_ERR_ALIGN);
    free(t.buf);
    free(buf);
    free(small);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(luma_matches_reference),
        cmocka_unit_test(fixed_and_otsu_levels),
        cmocka_unit_test(skin_classifier),
        cmocka_unit_test(skin_finds_the_synthetic_hand),
        cmocka_unit_test(every_learned_kernel_gives_the_scalar_flags),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
