/* test_features.c - the whole chain equals its stages run one by one, on
 * the synthetic hand in every format and normalization mode; no-hand and
 * bad-argument cases. */
#include "test_util.h"

#include "synth.h"

enum { W = 720, H = 480 };

static uint8_t rgb[W * H * 3], yuyv[W * H * 2], grey[W * H];

static void make_frames(int tone)
{
    int i;
    synth_hand_rgb(rgb, W, H, W * 3, 100u + (uint32_t)tone, tone);
    synth_rgb_to_yuyv(rgb, W, H, W * 3, yuyv, W * 2);
    for (i = 0; i < W * H; i++) /* a bright hand on a dark background */
        grey[i] = (uint8_t)(synth_hand_at(i % W, i / W, W, H) ? 180 + (i % 7) : 40 + (i % 11));
}

/* The chain by hand, stage by stage. */
static int chain_by_stages(const hp_frame *f, const hp_params *p, hp_features *out)
{
    size_t n = hp_mask_size(f->width, f->height), lw = hp_label_workspace_size(f->width, f->height);
    void *mb = tu_alloc(n), *ws = tu_alloc(lw);
    hp_mask m;
    int st;
    memset(out, 0, sizeof *out);
    assert_int_equal(hp_mask_init(&m, mb, n, f->width, f->height), HP_OK);
    assert_int_equal(hp_binarize(f, &p->binarize, &m, &out->threshold), HP_OK);
    assert_int_equal(hp_label_hand(&m, &m, ws, lw, p->edge_min_area, &out->hand, NULL), HP_OK);
    st = HP_NO_HAND;
    if (out->hand.area >= p->min_area) {
        assert_int_equal(hp_norm_rect(p->norm, &out->hand, &p->fixed_rect, f->width, f->height, &out->source), HP_OK);
        assert_int_equal(hp_downscale(&m, &out->source, &out->silhouette), HP_OK);
        assert_int_equal(hp_contour(&out->silhouette, &out->contour), HP_OK);
        assert_int_equal(hp_hlac(&out->contour, out->hlac), HP_OK);
        assert_int_equal(hp_thin(&out->silhouette, &out->ridge, &out->ridge_area, NULL), HP_OK);
        st = HP_OK;
    }
    free(mb);
    free(ws);
    return st;
}

static void assert_same_features(const hp_features *a, const hp_features *b)
{
    assert_memory_equal(&a->silhouette, &b->silhouette, sizeof a->silhouette);
    assert_memory_equal(&a->contour, &b->contour, sizeof a->contour);
    assert_memory_equal(&a->ridge, &b->ridge, sizeof a->ridge);
    assert_memory_equal(a->hlac, b->hlac, sizeof a->hlac);
    assert_memory_equal(&a->hand, &b->hand, sizeof a->hand);
    assert_memory_equal(&a->source, &b->source, sizeof a->source);
    assert_int_equal(a->ridge_area, b->ridge_area);
    assert_int_equal(a->threshold, b->threshold);
}

static void chain_equals_its_stages(void **state)
{
    size_t n = hp_features_workspace_size(W, H);
    void *ws = tu_alloc(n);
    hp_params p;
    hp_frame f;
    hp_features got, want;
    int tone, fmt, mode;
    (void)state;
    for (tone = 0; tone < 3; tone++) {
        make_frames(tone);
        for (fmt = 0; fmt < 3; fmt++) {
            if (fmt == 0) assert_int_equal(hp_frame_init(&f, HP_FORMAT_RGB24, rgb, sizeof rgb, W, H, W * 3), HP_OK);
            if (fmt == 1) assert_int_equal(hp_frame_init(&f, HP_FORMAT_YUYV, yuyv, sizeof yuyv, W, H, W * 2), HP_OK);
            if (fmt == 2) assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, grey, sizeof grey, W, H, W), HP_OK);
            for (mode = 0; mode < 3; mode++) {
                hp_params_default(&p);
                p.norm = (hp_norm_mode)mode;
                memset(&got, 0x5a, sizeof got);
                assert_int_equal(hp_features_extract(&f, &p, ws, n, &got), HP_OK);
                assert_int_equal(chain_by_stages(&f, &p, &want), HP_OK);
                assert_same_features(&got, &want);
                /* the hand is found: most of the silhouette, a ridge, HLAC counts */
                assert_true(got.hand.area > W * H / 8);
                assert_true(got.ridge_area > 20);
                assert_true(got.hlac[(4 * 8 + 4) * 25] > 0 || got.hlac[(5 * 8 + 4) * 25] > 0 ||
                            got.hlac[(3 * 8 + 4) * 25] > 0);
            }
        }
    }
    free(ws);
}

static void silhouette_follows_the_hand(void **state)
{
    size_t n = hp_features_workspace_size(W, H);
    void *ws = tu_alloc(n);
    hp_frame f;
    hp_features out;
    int x, y, wrong = 0;
    (void)state;
    make_frames(1);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_RGB24, rgb, sizeof rgb, W, H, W * 3), HP_OK);
    assert_int_equal(hp_features_extract(&f, NULL, ws, n, &out), HP_OK); /* whole frame */
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++)
            wrong += tu_bit(&out.silhouette, x, y) != synth_hand_at((x * W) / 64, (y * H) / 64, W, H);
    assert_true(wrong <= 8);
    free(ws);
}

static void no_hand_and_small_regions(void **state)
{
    size_t n = hp_features_workspace_size(W, H);
    void *ws = tu_alloc(n);
    hp_frame f;
    hp_features out;
    hp_params p;
    int i;
    (void)state;
    memset(grey, 0, sizeof grey);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, grey, sizeof grey, W, H, W), HP_OK);
    assert_int_equal(hp_features_extract(&f, NULL, ws, n, &out), HP_NO_HAND);
    assert_int_equal(out.hand.area, 0);
    assert_int_equal(out.ridge_area, 0);
    for (i = 0; i < 100; i++) /* a 10x10 spot */
        grey[(200 + i / 10) * W + 300 + i % 10] = 255;
    hp_params_default(&p);
    assert_int_equal(hp_features_extract(&f, &p, ws, n, &out), HP_NO_HAND);
    assert_int_equal(out.hand.area, 100);
    p.min_area = 100;
    assert_int_equal(hp_features_extract(&f, &p, ws, n, &out), HP_OK);
    p.min_area = 0;
    assert_int_equal(hp_features_extract(&f, &p, ws, n, &out), HP_ERR_PARAM);
    p.min_area = 100;
    p.edge_min_area = -1;
    assert_int_equal(hp_features_extract(&f, &p, ws, n, &out), HP_ERR_PARAM);
    free(ws);
}

/* A thumb entering from the bottom-left corner apart from the palm is part
 * of the hand by default; with edge_min_area 0 (the paper) it is dropped. */
static void edge_region_joins_the_hand(void **state)
{
    hp_frame f;
    hp_params p;
    hp_features with, without;
    size_t n = hp_features_workspace_size(W, H);
    void *ws = tu_alloc(n);
    int x, y, left_with = 0, left_without = 0;
    (void)state;
    memset(grey, 0, sizeof grey);
    for (y = 200; y < H; y++)
        for (x = 200; x < 520; x++)
            grey[y * W + x] = 255; /* the palm and fingers */
    for (y = 400; y < H; y++)
        for (x = 0; x < 60; x++)
            grey[y * W + x] = 255; /* the thumb: 4,800 pixels, at the edge */
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, grey, sizeof grey, W, H, W), HP_OK);
    hp_params_default(&p);
    p.binarize.method = HP_BINARIZE_FIXED;
    p.binarize.threshold = 127;
    assert_int_equal(HP_CONFIG_EDGE_REGION_AREA <= 4800, 1);
    assert_int_equal(hp_features_extract(&f, &p, ws, n, &with), HP_OK);
    p.edge_min_area = 0;
    assert_int_equal(hp_features_extract(&f, &p, ws, n, &without), HP_OK);
    for (y = 56; y < 64; y++) { /* the thumb's 64x64 pixels: columns 0..5 of the bottom rows */
        left_with += __builtin_popcountll(with.silhouette.row[y] & 0x1f);
        left_without += __builtin_popcountll(without.silhouette.row[y] & 0x1f);
    }
    assert_true(left_with > 20);
    assert_int_equal(left_without, 0);
    assert_int_equal(with.hand.area, without.hand.area); /* the region reported is the palm's */
    free(ws);
}

static void bad_arguments_are_refused(void **state)
{
    size_t n = hp_features_workspace_size(W, H);
    uint8_t *ws = (uint8_t *)tu_alloc(n + 8);
    hp_frame f;
    hp_features out;
    hp_params p;
    (void)state;
    assert_int_equal(hp_features_workspace_size(0, 5), 0);
    assert_int_equal(hp_features_workspace_size(5, HP_CONFIG_MAX_HEIGHT + 1), 0);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, grey, sizeof grey, W, H, W), HP_OK);
    assert_int_equal(hp_features_extract(NULL, NULL, ws, n, &out), HP_ERR_NULL);
    assert_int_equal(hp_features_extract(&f, NULL, NULL, n, &out), HP_ERR_NULL);
    assert_int_equal(hp_features_extract(&f, NULL, ws, n, NULL), HP_ERR_NULL);
    assert_int_equal(hp_features_extract(&f, NULL, ws, n - 1, &out), HP_ERR_BUFFER);
    assert_int_equal(hp_features_extract(&f, NULL, ws + 1, n, &out), HP_ERR_ALIGN);
    hp_params_default(&p);
    p.norm = (hp_norm_mode)9;
    memset(grey, 200, sizeof grey / 2);
    assert_int_equal(hp_features_extract(&f, &p, ws, n, &out), HP_ERR_PARAM);
    f.height = H + 1; /* damaged after init: the buffer is too small */
    assert_int_equal(hp_features_extract(&f, NULL, ws, n, &out), HP_ERR_BUFFER);
    free(ws);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(edge_region_joins_the_hand),
        cmocka_unit_test(chain_equals_its_stages),
        cmocka_unit_test(silhouette_follows_the_hand),
        cmocka_unit_test(no_hand_and_small_regions),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
