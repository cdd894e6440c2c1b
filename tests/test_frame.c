/* test_frame.c - frame views, mask views and status strings: every bad
 * argument gets its own status, never a crash. */
#include "test_util.h"

static uint8_t pixels[64 * 1024];

static void frame_accepts_valid_views(void **state)
{
    hp_frame f;
    (void)state;
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 100 * 10, 100, 10, 100), HP_OK);
    assert_int_equal(f.width, 100);
    assert_int_equal(f.stride, 100);
    assert_ptr_equal(f.data, pixels);
    /* odd stride, last row without padding */
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_RGB24, pixels, 301 * 9 + 300, 100, 10, 301), HP_OK);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_YUYV, pixels, 200 * 10, 100, 10, 200), HP_OK);
    assert_int_equal(hp_frame_check(&f), HP_OK);
}

static void frame_rejects_each_bad_argument(void **state)
{
    hp_frame f;
    (void)state;
    assert_int_equal(hp_frame_init(NULL, HP_FORMAT_GREY, pixels, 100, 10, 10, 10), HP_ERR_NULL);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, NULL, 100, 10, 10, 10), HP_ERR_NULL);
    assert_int_equal(hp_frame_init(&f, (hp_format)0, pixels, 100, 10, 10, 10), HP_ERR_FORMAT);
    assert_int_equal(hp_frame_init(&f, (hp_format)99, pixels, 100, 10, 10, 10), HP_ERR_FORMAT);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 100, 0, 10, 10), HP_ERR_SIZE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 100, 10, 0, 10), HP_ERR_SIZE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 100, -10, 10, 10), HP_ERR_SIZE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 100, 10, -1, 10), HP_ERR_SIZE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_YUYV, pixels, 1000, 11, 10, 22), HP_ERR_SIZE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 100, 10, 10, 9), HP_ERR_STRIDE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 100, 10, 10, -10), HP_ERR_STRIDE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_RGB24, pixels, 1000, 10, 10, 29), HP_ERR_STRIDE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 99, 10, 10, 10), HP_ERR_BUFFER);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, 10 * 9 + 9, 10, 10, 10), HP_ERR_BUFFER);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, (size_t)-1, HP_CONFIG_MAX_WIDTH + 1, 1,
                                   HP_CONFIG_MAX_WIDTH + 1), HP_ERR_TOO_LARGE);
    assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, pixels, (size_t)-1, 1, HP_CONFIG_MAX_HEIGHT + 1, 1),
                     HP_ERR_TOO_LARGE);
    /* a frame filled by hand is re-checked */
    f.data = pixels;
    f.size = 10;
    f.width = 10;
    f.height = 10;
    f.stride = 10;
    f.format = HP_FORMAT_GREY;
    assert_int_equal(hp_frame_check(&f), HP_ERR_BUFFER);
    assert_int_equal(hp_frame_check(NULL), HP_ERR_NULL);
}

static void mask_views_are_checked(void **state)
{
    hp_mask m;
    uint64_t *buf = (uint64_t *)tu_alloc(4096);
    (void)state;
    assert_int_equal(hp_mask_size(64, 2), 16);
    assert_int_equal(hp_mask_size(65, 2), 32);
    assert_int_equal(hp_mask_size(0, 2), 0);
    assert_int_equal(hp_mask_size(HP_CONFIG_MAX_WIDTH + 1, 2), 0);
    assert_int_equal(hp_mask_init(&m, buf, 32, 65, 2), HP_OK);
    assert_int_equal(m.stride_words, 2);
    assert_int_equal(hp_mask_init(&m, buf, 31, 65, 2), HP_ERR_BUFFER);
    assert_int_equal(hp_mask_init(&m, (uint8_t *)buf + 4, 64, 65, 2), HP_ERR_ALIGN);
    assert_int_equal(hp_mask_init(&m, NULL, 64, 65, 2), HP_ERR_NULL);
    assert_int_equal(hp_mask_init(&m, buf, 64, 65, 0), HP_ERR_SIZE);
    assert_int_equal(hp_mask_init(&m, buf, 64, 65, HP_CONFIG_MAX_HEIGHT + 1), HP_ERR_TOO_LARGE);
    assert_int_equal(hp_mask_init(&m, buf, 32, 65, 2), HP_OK);
    m.stride_words = 1;
    assert_int_equal(hp_mask_check(&m), HP_ERR_STRIDE);
    m.stride_words = 2;
    m.words = (uint64_t *)((uint8_t *)buf + 1);
    assert_int_equal(hp_mask_check(&m), HP_ERR_ALIGN);
    m.words = buf;
    buf[1] = 1; /* pixel (64, 0) */
    assert_int_equal(hp_mask_get(&m, 64, 0), 1);
    assert_int_equal(hp_mask_get(&m, 63, 0), 0);
    assert_int_equal(hp_mask_get(&m, -1, 0), 0);
    assert_int_equal(hp_mask_get(&m, 65, 0), 0);
    free(buf);
}

static void every_status_has_its_own_sentence(void **state)
{
    int codes[] = {HP_OK, HP_NO_HAND, HP_ERR_NULL, HP_ERR_SIZE, HP_ERR_STRIDE, HP_ERR_TOO_LARGE,
                   HP_ERR_ALIGN, HP_ERR_BUFFER, HP_ERR_FORMAT, HP_ERR_PARAM, HP_NO_MATCH, HP_ERR_DB_MAGIC,
                   HP_ERR_DB_VERSION, HP_ERR_DB_TRUNCATED, HP_ERR_DB_CORRUPT, HP_ERR_DB_CRC, HP_ERR_RECORDING};
    size_t i, j, n = sizeof codes / sizeof codes[0];
    (void)state;
    for (i = 0; i < n; i++) {
        assert_non_null(hp_strerror(codes[i]));
        assert_string_not_equal(hp_strerror(codes[i]), hp_strerror(-1000));
        for (j = 0; j < i; j++)
            assert_string_not_equal(hp_strerror(codes[i]), hp_strerror(codes[j]));
    }
    assert_non_null(hp_strerror(12345));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(frame_accepts_valid_views),
        cmocka_unit_test(frame_rejects_each_bad_argument),
        cmocka_unit_test(mask_views_are_checked),
        cmocka_unit_test(every_status_has_its_own_sentence),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
