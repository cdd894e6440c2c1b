/* test_downscale.c - source rectangles per normalization mode and the
 * nearest-neighbour downscale against a per-pixel reference of OpenCV's
 * INTER_NEAREST formula (tests/python checks it against cv2.resize). */
#include "test_util.h"

#include <math.h>

static int ref_src(int d, int len) /* OpenCV: cvFloor(d * (1. / (dw / sw))) */
{
    double fx = 64.0 / (double)len, ifx = 1.0 / fx;
    int s = (int)floor((double)d * ifx);
    return s < len - 1 ? s : len - 1;
}

static void check(const tu_img *im, int extra, hp_rect src)
{
    tu_mask m = tu_mask_from(im, extra);
    hp_bitmap64 got;
    int x, y;
    memset(&got, 0xaa, sizeof got);
    assert_int_equal(hp_downscale(&m.m, &src, &got), HP_OK);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            int want = tu_px(im, src.x + ref_src(x, src.width), src.y + ref_src(y, src.height));
            if (tu_bit(&got, x, y) != want)
                fail_msg("rect %d,%d %dx%d: pixel %d,%d got %d want %d", src.x, src.y, src.width,
                         src.height, x, y, tu_bit(&got, x, y), want);
        }
    free(m.buf);
}

static void integer_floor_is_not_opencvs_mapping(void **state)
{
    /* why the library evaluates the mapping in double: for width 186 the
     * exact floor(32 * 186 / 64) = 93 but OpenCV reads column 92 */
    (void)state;
    assert_int_equal((32 * 186) / 64, 93);
    assert_int_equal(ref_src(32, 186), 92);
}

static void crafted_rectangles(void **state)
{
    tu_img im = tu_img_new(720, 480);
    hp_rect r;
    (void)state;
    tu_seed(5);
    tu_img_random(&im, 50);
    r.x = 0; r.y = 0; r.width = 720; r.height = 480; check(&im, 0, r);   /* whole frame */
    r.x = 0; r.y = 0; r.width = 1; r.height = 1; check(&im, 1, r);       /* one pixel */
    r.x = 719; r.y = 479; r.width = 1; r.height = 1; check(&im, 0, r);   /* last pixel */
    r.x = 100; r.y = 50; r.width = 64; r.height = 64; check(&im, 0, r);  /* identity */
    r.x = 100; r.y = 50; r.width = 186; r.height = 186; check(&im, 0, r); /* OpenCV's rounding */
    r.x = 10; r.y = 10; r.width = 3; r.height = 200; check(&im, 0, r);   /* upscale one axis */
    r.x = -50; r.y = -30; r.width = 300; r.height = 300; check(&im, 2, r); /* past top left */
    r.x = 600; r.y = 400; r.width = 300; r.height = 300; check(&im, 0, r); /* past bottom right */
    r.x = 800; r.y = 0; r.width = 50; r.height = 50; check(&im, 0, r);   /* wholly outside */
    free(im.px);
}

static void random_rectangles(void **state)
{
    int i;
    (void)state;
    tu_seed(77);
    for (i = 0; i < 1500; i++) {
        tu_img im = tu_img_new(tu_range(1, 400), tu_range(1, 300));
        hp_rect r;
        tu_img_random(&im, tu_range(1, 99));
        r.width = tu_range(1, im.w + 40);
        r.height = tu_range(1, im.h + 40);
        r.x = tu_range(-20, im.w);
        r.y = tu_range(-20, im.h);
        check(&im, tu_range(0, 2), r);
        free(im.px);
    }
}

static void norm_rect_modes(void **state)
{
    hp_region reg;
    hp_rect out, fixed;
    (void)state;
    memset(&reg, 0, sizeof reg);
    reg.x = 100; reg.y = 40; reg.width = 51; reg.height = 200; reg.area = 1000;
    assert_int_equal(hp_norm_rect(HP_NORM_STRETCH, &reg, NULL, 720, 480, &out), HP_OK);
    assert_int_equal(out.x, 100); assert_int_equal(out.y, 40);
    assert_int_equal(out.width, 51); assert_int_equal(out.height, 200);
    assert_int_equal(hp_norm_rect(HP_NORM_SQUARE, &reg, NULL, 720, 480, &out), HP_OK);
    assert_int_equal(out.width, 200); assert_int_equal(out.height, 200);
    assert_int_equal(out.x, 100 - (200 - 51) / 2); assert_int_equal(out.y, 40);
    assert_int_equal(hp_norm_rect(HP_NORM_FIXED, &reg, NULL, 720, 480, &out), HP_OK);
    assert_int_equal(out.x, 0); assert_int_equal(out.width, 720); assert_int_equal(out.height, 480);
    fixed.x = 60; fixed.y = 0; fixed.width = 600; fixed.height = 480;
    assert_int_equal(hp_norm_rect(HP_NORM_FIXED, &reg, &fixed, 720, 480, &out), HP_OK);
    assert_int_equal(out.x, 60); assert_int_equal(out.width, 600);
    fixed.width = -5;
    assert_int_equal(hp_norm_rect(HP_NORM_FIXED, &reg, &fixed, 720, 480, &out), HP_ERR_PARAM);
    assert_int_equal(hp_norm_rect((hp_norm_mode)7, &reg, NULL, 720, 480, &out), HP_ERR_PARAM);
    assert_int_equal(hp_norm_rect(HP_NORM_STRETCH, NULL, NULL, 720, 480, &out), HP_ERR_NULL);
    assert_int_equal(hp_norm_rect(HP_NORM_STRETCH, &reg, NULL, 720, 480, NULL), HP_ERR_NULL);
    reg.width = 0;
    assert_int_equal(hp_norm_rect(HP_NORM_SQUARE, &reg, NULL, 720, 480, &out), HP_ERR_SIZE);
}

static void bad_arguments_are_refused(void **state)
{
    tu_img im = tu_img_new(10, 10);
    tu_mask m = tu_mask_from(&im, 0);
    hp_bitmap64 b;
    hp_rect r = {0, 0, 10, 10};
    (void)state;
    assert_int_equal(hp_downscale(NULL, &r, &b), HP_ERR_NULL);
    assert_int_equal(hp_downscale(&m.m, NULL, &b), HP_ERR_NULL);
    assert_int_equal(hp_downscale(&m.m, &r, NULL), HP_ERR_NULL);
    r.width = 0;
    assert_int_equal(hp_downscale(&m.m, &r, &b), HP_ERR_SIZE);
    r.width = 10; r.height = -1;
    assert_int_equal(hp_downscale(&m.m, &r, &b), HP_ERR_SIZE);
    r.height = 10; r.x = 1 << 30;
    assert_int_equal(hp_downscale(&m.m, &r, &b), HP_ERR_PARAM);
    r.x = 0; r.width = 1 << 30;
    assert_int_equal(hp_downscale(&m.m, &r, &b), HP_ERR_PARAM);
    free(m.buf);
    free(im.px);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(integer_floor_is_not_opencvs_mapping),
        cmocka_unit_test(crafted_rectangles),
        cmocka_unit_test(random_rectangles),
        cmocka_unit_test(norm_rect_modes),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
