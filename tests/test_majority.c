/* test_majority.c - the word-parallel 3 x 3 majority filter against a
 * pixel-by-pixel count, on random masks of widths across word boundaries
 * (padding words in the stride too), outside the mask counting as clear;
 * the padding bits stay clear; bad masks are refused; every row kernel
 * this CPU runs (pixel_kernels.h) gives the scalar one's words. */
#include "test_util.h"

#include "pixel_kernels.h"

static void equals_the_pixel_count(void **state)
{
    static const int widths[] = {1, 5, 63, 64, 65, 127, 128, 200, 720};
    size_t t;
    (void)state;
    tu_seed(17);
    for (t = 0; t < sizeof widths / sizeof widths[0]; t++) {
        int w = widths[t], h = 1 + (int)(t * 7 % 23), x, y, rep;
        for (rep = 0; rep < 4; rep++) {
            tu_img im = tu_img_new(w, h), ref = tu_img_new(w, h);
            tu_mask m;
            tu_img_random(&im, 20 + 20 * rep);
            m = tu_mask_from(&im, rep % 2);
            for (y = 0; y < h; y++)
                for (x = 0; x < w; x++) {
                    int n = 0, dx, dy;
                    for (dy = -1; dy <= 1; dy++)
                        for (dx = -1; dx <= 1; dx++)
                            n += tu_px(&im, x + dx, y + dy);
                    ref.px[y * w + x] = (uint8_t)(n >= 5);
                }
            assert_int_equal(hp_mask_majority(&m.m), HP_OK);
            for (y = 0; y < h; y++) {
                for (x = 0; x < w; x++)
                    if (hp_mask_get(&m.m, x, y) != ref.px[y * w + x])
                        fail_msg("width %d height %d: pixel %d,%d", w, h, x, y);
                if (w % 64) /* padding bits of the last word */
                    assert_int_equal(m.m.words[(size_t)y * m.m.stride_words + (w - 1) / 64] >> (w % 64), 0);
            }
            free(im.px);
            free(ref.px);
            free(m.buf);
        }
    }
}

static uint64_t rnd64(void)
{
    uint64_t v = 0;
    int k;
    for (k = 0; k < 4; k++)
        v = v << 16 | (uint64_t)(rand() & 0xffff);
    return v;
}

static void every_kernel_gives_the_scalar_rows(void **state)
{
    int nk, k, n, rep, r, w;
    const hp_pixel_kernels *const *all = hp_pixel_kernels_all(&nk);
    (void)state;
    srand(5);
    assert_true(nk >= 1);
    for (k = 0; k < nk; k++)
        for (n = 1; n <= 13; n++)
            for (rep = 0; rep < 20; rep++) {
                uint64_t rows[3][16], want[16], got[16];
                memset(rows, 0, sizeof rows);
                for (r = 0; r < 3; r++)
                    for (w = 1; w <= n; w++) /* [0] and [n + 1]: the zero padding */
                        rows[r][w] = rep % 5 == 0 ? ~0ull : rep % 5 == 1 ? 0 : rnd64() & (rep % 2 ? rnd64() : ~0ull);
                memset(want, 0xa5, sizeof want);
                memset(got, 0xa5, sizeof got);
                hp_pixel_kernels_scalar.majority_row(rows[0] + 1, rows[1] + 1, rows[2] + 1, want, n);
                all[k]->majority_row(rows[0] + 1, rows[1] + 1, rows[2] + 1, got, n);
                if (memcmp(want, got, sizeof want))
                    fail_msg("%s: %d words, case %d", all[k]->name, n, rep);
            }
}

static void bad_masks_are_refused(void **state)
{
    hp_mask m;
    (void)state;
    assert_int_equal(hp_mask_majority(NULL), HP_ERR_NULL);
    memset(&m, 0, sizeof m);
    assert_true(hp_mask_majority(&m) < 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(equals_the_pixel_count),
        cmocka_unit_test(every_kernel_gives_the_scalar_rows),
        cmocka_unit_test(bad_masks_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
