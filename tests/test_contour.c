/* test_contour.c - boundary pixels against a per-pixel reference. */
#include "test_util.h"

static void ref_contour(const hp_bitmap64 *in, hp_bitmap64 *out)
{
    int x, y;
    memset(out, 0, sizeof *out);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++)
            if (tu_bit(in, x, y) && (!tu_bit(in, x - 1, y) || !tu_bit(in, x + 1, y) ||
                                     !tu_bit(in, x, y - 1) || !tu_bit(in, x, y + 1)))
                out->row[y] |= 1ull << x;
}

static void assert_same_as_reference(const hp_bitmap64 *b)
{
    hp_bitmap64 got, want, inplace;
    ref_contour(b, &want);
    assert_int_equal(hp_contour(b, &got), HP_OK);
    assert_memory_equal(&got, &want, sizeof got);
    inplace = *b;
    assert_int_equal(hp_contour(&inplace, &inplace), HP_OK);
    assert_memory_equal(&inplace, &want, sizeof got);
}

static void crafted_images(void **state)
{
    hp_bitmap64 b, c;
    int y;
    (void)state;
    memset(&b, 0, sizeof b);
    assert_same_as_reference(&b);
    memset(&b, 0xff, sizeof b); /* full: the frame of the image */
    assert_same_as_reference(&b);
    assert_int_equal(hp_contour(&b, &c), HP_OK);
    assert_int_equal(c.row[0], ~0ull);
    assert_int_equal(c.row[63], ~0ull);
    for (y = 1; y < 63; y++)
        assert_int_equal(c.row[y], 1ull | 1ull << 63);
    memset(&b, 0, sizeof b);
    b.row[30] = 1ull << 5;
    assert_same_as_reference(&b);
    for (y = 0; y < 64; y++)
        b.row[y] = (y & 1) ? 0xaaaaaaaaaaaaaaaaull : 0x5555555555555555ull;
    assert_same_as_reference(&b);
}

static void random_images(void **state)
{
    hp_bitmap64 b;
    int i;
    (void)state;
    tu_seed(7);
    for (i = 0; i < 3000; i++) {
        tu_bitmap_blobs(&b, tu_range(0, 8), tu_range(0, 20));
        assert_same_as_reference(&b);
    }
}

static void null_arguments_are_refused(void **state)
{
    hp_bitmap64 b;
    (void)state;
    memset(&b, 0, sizeof b);
    assert_int_equal(hp_contour(NULL, &b), HP_ERR_NULL);
    assert_int_equal(hp_contour(&b, NULL), HP_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(crafted_images),
        cmocka_unit_test(random_images),
        cmocka_unit_test(null_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
