/* test_thin.c - Hilditch thinning: the table against the rule, the
 * bit-parallel pass against a per-pixel reference, and crafted shapes. */
#include "test_util.h"
#include "hp_internal.h" /* hp_hilditch_table */

/* ---- the obviously correct reference ----------------------------------- */

/* Yokoi's 8-connectivity number; b[1..8] = 1 foreground, 0 background, in
 * Hilditch's order x1 = E, x2 = NE, x3 = N, x4 = NW, x5 = W, x6 = SW,
 * x7 = S, x8 = SE. */
static int yokoi8(const int b[9])
{
    int k, n = 0, c[10];
    for (k = 1; k <= 8; k++)
        c[k] = 1 - b[k];
    c[9] = c[1];
    for (k = 1; k <= 7; k += 2)
        n += c[k] - c[k] * c[k + 1] * c[(k + 2 > 8) ? k + 2 - 8 : k + 2];
    return n;
}

/* Hilditch's conditions on neighbour values v[1..8] in {1, 0, -1 marked}. */
static int hilditch_deletes(const int v[9])
{
    int i, b[9], border = 0, count = 0, unmarked = 0;
    for (i = 1; i <= 8; i++) {
        b[i] = v[i] != 0;
        count += b[i];
        unmarked += v[i] == 1;
    }
    for (i = 1; i <= 7; i += 2)
        border += b[i] == 0;
    if (!border || count < 2 || unmarked < 1 || yokoi8(b) != 1)
        return 0;
    for (i = 1; i <= 8; i++) {
        if (v[i] == -1) {
            int alt[9];
            memcpy(alt, b, sizeof alt);
            alt[i] = 0;
            if (yokoi8(alt) != 1)
                return 0;
        }
    }
    return 1;
}

/* Hilditch order offsets (dx, dy), y down. */
static const int hx[9] = {0, 1, 1, 0, -1, -1, -1, 0, 1};
static const int hy[9] = {0, 0, -1, -1, -1, 0, 1, 1, 1};

static int ref_get(int8_t im[64][64], int x, int y)
{
    return (x < 0 || y < 0 || x >= 64 || y >= 64) ? 0 : im[y][x];
}

static int ref_thin(const hp_bitmap64 *in, hp_bitmap64 *out)
{
    int8_t im[64][64];
    int x, y, i, changed, passes = 0;
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++)
            im[y][x] = (int8_t)tu_bit(in, x, y);
    do {
        changed = 0;
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++) {
                int v[9];
                if (im[y][x] != 1)
                    continue;
                for (i = 1; i <= 8; i++)
                    v[i] = ref_get(im, x + hx[i], y + hy[i]);
                if (hilditch_deletes(v)) {
                    im[y][x] = -1;
                    changed = 1;
                }
            }
        for (y = 0; y < 64; y++)
            for (x = 0; x < 64; x++)
                if (im[y][x] == -1)
                    im[y][x] = 0;
        passes++;
    } while (changed);
    memset(out, 0, sizeof *out);
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++)
            if (im[y][x])
                out->row[y] |= 1ull << x;
    return passes;
}

/* ---- tests -------------------------------------------------------------- */

/* Index bit of each Hilditch neighbour (docs/thinning.md), and of its mark. */
static const int nb_bit[9] = {-1, 4, 2, 1, 0, 3, 5, 6, 7};
static const int mark_bit[9] = {-1, -1, 10, 9, 8, 11, -1, -1, -1};

static void table_is_hilditchs_rule(void **state)
{
    int idx, i, checked = 0;
    (void)state;
    for (idx = 0; idx < 4096; idx++) {
        int v[9], possible = 1;
        for (i = 1; i <= 8; i++) {
            int fg = (idx >> nb_bit[i]) & 1;
            int marked = mark_bit[i] >= 0 && ((idx >> mark_bit[i]) & 1);
            if (marked && !fg)
                possible = 0;
            v[i] = marked ? -1 : fg;
        }
        if (!possible) {
            assert_int_equal(hp_hilditch_table[idx], 0);
            continue;
        }
        assert_int_equal(hp_hilditch_table[idx], hilditch_deletes(v));
        checked++;
    }
    assert_int_equal(checked, 256 * 81 / 16); /* 3 states for each of the 4 visited */
}

static void assert_same_as_reference(const hp_bitmap64 *in)
{
    hp_bitmap64 got, want;
    int area = -1, passes = -1, ref_passes, y, n = 0;
    ref_passes = ref_thin(in, &want);
    assert_int_equal(hp_thin(in, &got, &area, &passes), HP_OK);
    for (y = 0; y < 64; y++) {
        if (got.row[y] != want.row[y])
            fail_msg("row %d: got %016llx want %016llx", y, (unsigned long long)got.row[y],
                     (unsigned long long)want.row[y]);
        n += __builtin_popcountll(want.row[y]);
    }
    assert_int_equal(area, n);
    assert_int_equal(passes, ref_passes);
}

static void crafted_shapes_match_reference(void **state)
{
    hp_bitmap64 b;
    int x, y;
    (void)state;
    memset(&b, 0, sizeof b); /* empty */
    assert_same_as_reference(&b);
    memset(&b, 0xff, sizeof b); /* full */
    assert_same_as_reference(&b);
    memset(&b, 0, sizeof b); /* one pixel in each corner */
    b.row[0] = 1ull | 1ull << 63;
    b.row[63] = 1ull | 1ull << 63;
    assert_same_as_reference(&b);
    memset(&b, 0, sizeof b); /* 2x2 block */
    b.row[10] = b.row[11] = 3ull << 20;
    assert_same_as_reference(&b);
    memset(&b, 0, sizeof b); /* diagonal chain, border rows and columns */
    for (y = 0; y < 64; y++)
        b.row[y] = 1ull << y | 1ull | 1ull << 63;
    assert_same_as_reference(&b);
    memset(&b, 0, sizeof b); /* thick ring */
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            int d = (x - 32) * (x - 32) + (y - 32) * (y - 32);
            if (d <= 28 * 28 && d >= 14 * 14)
                b.row[y] |= 1ull << x;
        }
    assert_same_as_reference(&b);
    memset(&b, 0, sizeof b); /* two-pixel-wide lines, horizontal and vertical */
    b.row[5] = b.row[6] = 0x0000ffffffff0000ull;
    for (y = 10; y < 60; y++)
        b.row[y] |= 3ull << 40;
    assert_same_as_reference(&b);
    memset(&b, 0, sizeof b); /* checkerboard */
    for (y = 0; y < 64; y++)
        b.row[y] = (y & 1) ? 0xaaaaaaaaaaaaaaaaull : 0x5555555555555555ull;
    assert_same_as_reference(&b);
}

static void random_shapes_match_reference(void **state)
{
    hp_bitmap64 b;
    int i;
    (void)state;
    tu_seed(12345);
    for (i = 0; i < 3000; i++) {
        tu_bitmap_blobs(&b, tu_range(0, 8), i % 3 == 0 ? tu_range(0, 30) : 0);
        assert_same_as_reference(&b);
    }
    for (i = 0; i < 500; i++) { /* plain noise at every density */
        int y;
        for (y = 0; y < 64; y++) {
            uint64_t a = ((uint64_t)tu_rand() << 32) | tu_rand(), c = ((uint64_t)tu_rand() << 32) | tu_rand();
            b.row[y] = (i & 1) ? (a | c) : (a & c);
        }
        assert_same_as_reference(&b);
    }
}

static void known_results(void **state)
{
    hp_bitmap64 b, r;
    int area, passes, y;
    (void)state;
    memset(&b, 0, sizeof b); /* a 2x2 block thins to one pixel */
    b.row[10] = b.row[11] = 3ull << 20;
    assert_int_equal(hp_thin(&b, &r, &area, &passes), HP_OK);
    assert_int_equal(area, 1);
    memset(&b, 0, sizeof b); /* a one-pixel line is already thin */
    b.row[30] = 0x00ffffffffffff00ull;
    assert_int_equal(hp_thin(&b, &r, &area, &passes), HP_OK);
    assert_memory_equal(&b, &r, sizeof b);
    assert_int_equal(passes, 1);
    memset(&b, 0, sizeof b); /* a 5-wide bar becomes a line of one pixel */
    for (y = 20; y < 25; y++)
        b.row[y] = 0x0000ffffffff0000ull;
    assert_int_equal(hp_thin(&b, &r, &area, &passes), HP_OK);
    for (y = 0; y < 64; y++)
        assert_true(y == 22 || r.row[y] == 0 || (y >= 20 && y < 25));
    assert_true(area >= 28 && area <= 34);
    /* in place, and a second thinning changes nothing */
    memcpy(&r, &b, sizeof b);
    assert_int_equal(hp_thin(&r, &r, NULL, NULL), HP_OK);
    memcpy(&b, &r, sizeof b);
    assert_int_equal(hp_thin(&b, &b, NULL, &passes), HP_OK);
    assert_memory_equal(&b, &r, sizeof b);
    assert_int_equal(passes, 1);
}

static void null_arguments_are_refused(void **state)
{
    hp_bitmap64 b;
    (void)state;
    memset(&b, 0, sizeof b);
    assert_int_equal(hp_thin(NULL, &b, NULL, NULL), HP_ERR_NULL);
    assert_int_equal(hp_thin(&b, NULL, NULL, NULL), HP_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table_is_hilditchs_rule),
        cmocka_unit_test(crafted_shapes_match_reference),
        cmocka_unit_test(random_shapes_match_reference),
        cmocka_unit_test(known_results),
        cmocka_unit_test(null_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
