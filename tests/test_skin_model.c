/* test_skin_model.c - the learned skin model: fitted on a synthetic hand
 * and background under a colour cast it tells them apart where the fixed
 * box loses the hand; the same skin at half the exposure stays hand (the
 * chromaticity does not move); the compiled table gives the model's own
 * per-pixel verdict for every pixel of random RGB24 and YUYV frames, and
 * hp_binarize with it equals that verdict; classes that overlap give low
 * figures; bad arguments are refused. */
#include "test_util.h"

/* A w x h RGB24 frame: the left half the hand's colour, the right half the
 * background's, each with +-noise per channel. */
static uint8_t *two_colour_frame(hp_frame *f, int w, int h, const int hand[3], const int back[3], int noise)
{
    uint8_t *px = (uint8_t *)tu_alloc((size_t)w * (size_t)h * 3);
    int x, y, c;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            for (c = 0; c < 3; c++) {
                int v = (x < w / 2 ? hand[c] : back[c]) + tu_range(-noise, noise);
                px[((size_t)y * (size_t)w + (size_t)x) * 3 + (size_t)c] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
            }
    assert_int_equal(hp_frame_init(f, HP_FORMAT_RGB24, px, (size_t)w * (size_t)h * 3, w, h, w * 3), HP_OK);
    return px;
}

static void fit_two_colours(hp_skin_model *m, hp_skin_fit *fit, const int hand[3], const int back[3], int noise)
{
    static hp_skin_counts c;
    hp_frame f;
    uint8_t *px;
    int x, y;
    tu_seed(5);
    px = two_colour_frame(&f, 64, 48, hand, back, noise);
    hp_skin_counts_clear(&c);
    for (y = 0; y < f.height; y++)
        for (x = 0; x < f.width; x++)
            assert_int_equal(hp_skin_counts_add(&c, &f, x, y, x < f.width / 2), HP_OK);
    assert_int_equal(hp_skin_model_fit(m, &c, fit), HP_OK);
    free(px);
}

/* The share of hand (or background) pixels of a fresh frame the model calls right, in permille. */
static void verdicts(const hp_skin_model *m, const int hand[3], const int back[3], int noise, int *hand_ok,
                     int *back_ok)
{
    hp_frame f;
    uint8_t *px;
    int x, y, nh = 0, nb = 0;
    tu_seed(99);
    px = two_colour_frame(&f, 64, 48, hand, back, noise);
    for (y = 0; y < f.height; y++)
        for (x = 0; x < f.width; x++) {
            int v = hp_skin_model_classify(m, &f, x, y);
            assert_true(v == 0 || v == 1);
            if (x < f.width / 2)
                nh += v;
            else
                nb += !v;
        }
    *hand_ok = nh * 1000 / (f.width / 2 * f.height);
    *back_ok = nb * 1000 / (f.width / 2 * f.height);
    free(px);
}

static void cool_light_is_learned(void **state)
{
    /* a light skin (220, 170, 150) under cool light (R x 0.8, B x 1.25),
     * which the box refuses (Cr 130 < 133, Cb 135 > 127), on a bluish-grey
     * background */
    static const int skin[3] = {176, 170, 187}, back[3] = {70, 90, 110}, dim[3] = {88, 85, 94};
    hp_skin_model m;
    hp_skin_fit fit;
    hp_binarize_params box;
    hp_mask mask;
    hp_frame f;
    uint8_t *px, *buf;
    int hand_ok, back_ok, x, y, boxed = 0;
    (void)state;
    fit_two_colours(&m, &fit, skin, back, 6);
    assert_int_equal(fit.hand_samples, 32 * 48);
    assert_int_equal(fit.background_samples, 32 * 48);
    assert_true(fit.hand_kept_permille >= 990 && fit.background_rejected_permille >= 990);
    verdicts(&m, skin, back, 6, &hand_ok, &back_ok);
    assert_true(hand_ok >= 980 && back_ok >= 980);
    /* the box's verdict on the same skin: gone */
    tu_seed(7);
    px = two_colour_frame(&f, 64, 48, skin, back, 6);
    buf = (uint8_t *)tu_alloc(hp_mask_size(64, 48));
    assert_int_equal(hp_mask_init(&mask, buf, hp_mask_size(64, 48), 64, 48), HP_OK);
    hp_binarize_params_default(&box);
    box.method = HP_BINARIZE_SKIN;
    assert_int_equal(hp_binarize(&f, &box, &mask, NULL), HP_OK);
    for (y = 0; y < 48; y++)
        for (x = 0; x < 32; x++)
            boxed += hp_mask_get(&mask, x, y);
    assert_true(boxed < 32 * 48 / 10);
    free(px);
    free(buf);
    /* half the exposure: the same chromaticity, the same band */
    verdicts(&m, dim, back, 3, &hand_ok, &back_ok);
    assert_true(hand_ok >= 900);
}

static void overlapping_classes_score_low(void **state)
{
    static const int a[3] = {150, 120, 100};
    hp_skin_model m;
    hp_skin_fit fit;
    (void)state;
    fit_two_colours(&m, &fit, a, a, 10);
    assert_true(fit.hand_kept_permille < 800 || fit.background_rejected_permille < 800);
}

/* Random frames: the table's bit for each pixel is the model's verdict. */
static void table_is_the_model(void **state)
{
    static const int skin[3] = {190, 140, 120}, back[3] = {60, 80, 70};
    hp_skin_model m;
    hp_skin_fit fit;
    static hp_skin_lut lut;
    hp_binarize_params p;
    hp_mask mask;
    hp_frame f;
    int w = 130, h = 40, x, y, fmt, i, k, differ = 0, hand = 0;
    uint8_t *px = (uint8_t *)tu_alloc((size_t)(w * 3 + 3) * (size_t)h);
    uint8_t *buf = (uint8_t *)tu_alloc(hp_mask_size(w, h));
    (void)state;
    fit_two_colours(&m, &fit, skin, back, 40);
    assert_int_equal(hp_skin_lut_compile(&lut, &m), HP_OK);
    for (k = 0; k < HP_SKIN_LUT_CELLS / 32; k++) { /* the vector kernels' bitmaps: which words are not 0 */
        assert_int_equal((lut.rgb_any[k >> 3] >> (k & 7)) & 1, lut.rgb[k] != 0);
        assert_int_equal((lut.yuv_any[k >> 3] >> (k & 7)) & 1, lut.yuv[k] != 0);
    }
    hp_binarize_params_default(&p);
    p.method = HP_BINARIZE_LEARNED;
    p.lut = &lut;
    assert_int_equal(hp_mask_init(&mask, buf, hp_mask_size(w, h), w, h), HP_OK);
    for (fmt = 0; fmt < 2; fmt++) {
        int stride = fmt ? w * 2 + 4 : w * 3 + 3;
        tu_seed(11 + (uint64_t)fmt);
        for (i = 0; i < stride * h; i++) /* half near the skin's colour, half anything */
            px[i] = (uint8_t)(i % 7 < 3 ? tu_range(0, 255) : (fmt ? tu_range(60, 200) : skin[i % 3] + tu_range(-30, 30)));
        assert_int_equal(hp_frame_init(&f, fmt ? HP_FORMAT_YUYV : HP_FORMAT_RGB24, px, (size_t)(stride * h), w, h, stride),
                         HP_OK);
        assert_int_equal(hp_binarize(&f, &p, &mask, NULL), HP_OK);
        for (y = 0; y < h; y++)
            for (x = 0; x < w; x++) {
                int v = hp_skin_model_classify(&m, &f, x, y);
                differ += v != hp_mask_get(&mask, x, y);
                hand += v;
            }
    }
    assert_int_equal(differ, 0);
    assert_true(hand > 100 && hand < 2 * w * h - 100); /* both verdicts were tried */
    free(px);
    free(buf);
}

static void bad_arguments_are_refused(void **state)
{
    static hp_skin_counts c;
    static hp_skin_lut lut;
    hp_skin_model m;
    hp_binarize_params p;
    hp_frame f, g;
    hp_mask mask;
    uint8_t px[16 * 4 * 3] = {0}, buf[256];
    uint64_t *words = (uint64_t *)tu_alloc(256);
    (void)state;
    (void)buf;
    hp_skin_counts_clear(&c);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_RGB24, px, sizeof px, 16, 4, 48), HP_OK);
    assert_int_equal(hp_frame_init(&g, HP_FORMAT_GREY, px, sizeof px, 16, 4, 16), HP_OK);
    assert_int_equal(hp_skin_counts_add(NULL, &f, 0, 0, 1), HP_ERR_NULL);
    assert_int_equal(hp_skin_counts_add(&c, &f, 16, 0, 1), HP_ERR_PARAM);
    assert_int_equal(hp_skin_counts_add(&c, &f, 0, -1, 1), HP_ERR_PARAM);
    assert_int_equal(hp_skin_counts_add(&c, &g, 0, 0, 1), HP_ERR_FORMAT);
    assert_int_equal(hp_skin_counts_add(&c, &f, 3, 2, 1), HP_OK);
    assert_int_equal(hp_skin_model_fit(&m, &c, NULL), HP_ERR_PARAM); /* no background */
    assert_int_equal(hp_skin_model_fit(NULL, &c, NULL), HP_ERR_NULL);
    assert_int_equal(hp_skin_lut_compile(NULL, &m), HP_ERR_NULL);
    assert_int_equal(hp_skin_model_classify(&m, &g, 0, 0), HP_ERR_FORMAT);
    assert_int_equal(hp_mask_init(&mask, words, 256, 16, 4), HP_OK);
    hp_binarize_params_default(&p);
    p.method = HP_BINARIZE_LEARNED; /* without a table */
    assert_int_equal(hp_binarize(&f, &p, &mask, NULL), HP_ERR_NULL);
    p.lut = &lut;
    assert_int_equal(hp_binarize(&g, &p, &mask, NULL), HP_ERR_FORMAT);
    assert_int_equal(hp_binarize(&f, &p, &mask, NULL), HP_OK);
    free(words);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cool_light_is_learned),
        cmocka_unit_test(overlapping_classes_score_low),
        cmocka_unit_test(table_is_the_model),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
