/* test_hlac.c - HLAC counts against a per-pixel reference read straight
 * from the mask strings. */
#include "test_util.h"

static void ref_hlac(const hp_bitmap64 *in, uint8_t out[HP_HLAC_SIZE])
{
    int k, x, y, p;
    memset(out, 0, HP_HLAC_SIZE);
    for (k = 0; k < HP_HLAC_PATTERNS; k++)
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                int match = 1;
                for (p = 0; p < 9; p++)
                    if (hp_hlac_masks[k][p] == '1' && !tu_bit(in, x + p % 3 - 1, y + p / 3 - 1))
                        match = 0;
                if (match)
                    out[((y / 8) * 8 + x / 8) * HP_HLAC_PATTERNS + k]++;
            }
}

static void assert_same_as_reference(const hp_bitmap64 *b)
{
    uint8_t got[HP_HLAC_SIZE], want[HP_HLAC_SIZE];
    ref_hlac(b, want);
    memset(got, 0xee, sizeof got);
    assert_int_equal(hp_hlac(b, got), HP_OK);
    assert_memory_equal(got, want, HP_HLAC_SIZE);
}

static void masks_are_the_documented_25(void **state)
{
    static const char *doc =
        "000010000 000011000 001010000 010010000 100010000 000111000 001010100 010010010 "
        "100010001 001110000 010010100 100010010 000110001 000011100 001010010 010010001 "
        "100011000 010110000 100010100 000110010 000010101 000011010 001010001 010011000 "
        "101010000";
    int k, j;
    (void)state;
    for (k = 0; k < HP_HLAC_PATTERNS; k++) {
        assert_int_equal(strlen(hp_hlac_masks[k]), 9);
        assert_memory_equal(hp_hlac_masks[k], doc + 10 * k, 9);
        assert_int_equal(hp_hlac_masks[k][4], '1');
        for (j = 0; j < k; j++)
            assert_string_not_equal(hp_hlac_masks[k], hp_hlac_masks[j]);
    }
}

static void crafted_images(void **state)
{
    hp_bitmap64 b;
    uint8_t out[HP_HLAC_SIZE];
    int y, k;
    (void)state;
    memset(&b, 0, sizeof b);
    assert_same_as_reference(&b);
    assert_int_equal(hp_hlac(&b, out), HP_OK);
    for (k = 0; k < HP_HLAC_SIZE; k++)
        assert_int_equal(out[k], 0);
    memset(&b, 0xff, sizeof b); /* full: every pattern 64 in inner blocks */
    assert_same_as_reference(&b);
    assert_int_equal(hp_hlac(&b, out), HP_OK);
    for (k = 0; k < HP_HLAC_PATTERNS; k++)
        assert_int_equal(out[(3 * 8 + 3) * HP_HLAC_PATTERNS + k], 64);
    assert_int_equal(out[0 * HP_HLAC_PATTERNS + 3], 56); /* pattern "up": top row has none */
    memset(&b, 0, sizeof b); /* one pixel: only pattern 0, in its block */
    b.row[9] = 1ull << 17;
    assert_same_as_reference(&b);
    assert_int_equal(hp_hlac(&b, out), HP_OK);
    assert_int_equal(out[(1 * 8 + 2) * HP_HLAC_PATTERNS + 0], 1);
    memset(&b, 0, sizeof b); /* borders and block edges */
    b.row[0] = b.row[63] = b.row[7] = b.row[8] = ~0ull;
    for (y = 0; y < 64; y++)
        b.row[y] |= 1ull | 1ull << 63 | 1ull << 7 | 1ull << 8;
    assert_same_as_reference(&b);
    memset(&b, 0, sizeof b); /* diagonals both ways */
    for (y = 0; y < 64; y++)
        b.row[y] = 1ull << y | 1ull << (63 - y);
    assert_same_as_reference(&b);
}

static void random_images(void **state)
{
    hp_bitmap64 b;
    int i, y;
    (void)state;
    tu_seed(99);
    for (i = 0; i < 2000; i++) {
        if (i & 1) {
            tu_bitmap_blobs(&b, tu_range(0, 6), tu_range(0, 10));
            hp_contour(&b, &b);
        } else {
            for (y = 0; y < 64; y++)
                b.row[y] = ((uint64_t)tu_rand() << 32 | tu_rand()) & ((uint64_t)tu_rand() << 32 | tu_rand());
        }
        assert_same_as_reference(&b);
    }
}

static void null_arguments_are_refused(void **state)
{
    hp_bitmap64 b;
    uint8_t out[HP_HLAC_SIZE];
    (void)state;
    memset(&b, 0, sizeof b);
    assert_int_equal(hp_hlac(NULL, out), HP_ERR_NULL);
    assert_int_equal(hp_hlac(&b, NULL), HP_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(masks_are_the_documented_25),
        cmocka_unit_test(crafted_images),
        cmocka_unit_test(random_images),
        cmocka_unit_test(null_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
