/* test_blend.c - app/blend.h, the pose from the K best entries: the
 * weighted median and its spread against a reference that repeats each
 * entry as many times as its weight and sorts the list, the mean mode,
 * the per-part layout and the edges (k = 1, a short list, none). */
#include "wrist_test.h"

#include <math.h>

#include "blend.h"

#define N_ENTRIES 64

static int16_t joints[N_ENTRIES * HP_JOINTS];
static uint16_t weights[N_ENTRIES];

static hp_db make_db(unsigned seed)
{
    hp_db db;
    int i;
    srand(seed);
    for (i = 0; i < N_ENTRIES * HP_JOINTS; i++)
        joints[i] = (int16_t)(rand() % 2001 - 500); /* a few equal values happen */
    for (i = 0; i < N_ENTRIES; i++)
        weights[i] = (uint16_t)(1 + rand() % 4);
    memset(&db, 0, sizeof db);
    db.count = N_ENTRIES;
    db.joints = joints;
    db.weights = weights;
    return db;
}

static double decay(int rank)
{
    return floor(256.0 * exp(-rank / 16.0) + 0.5);
}

static int cmp_i16(const void *a, const void *b)
{
    return *(const int16_t *)a - *(const int16_t *)b;
}

/* the median of the list with entry r repeated weight * decay(r) times:
 * its element ceil(total / 2) (1-based), and the mean |value - median| */
static void reference(const hp_db *db, const int32_t *best, int n, int j, double *median, double *spread)
{
    static int16_t list[HP_SEARCH_MAX_K * 4 * 256];
    size_t len = 0, m;
    int r, c;
    double s = 0;
    for (r = 0; r < n; r++)
        for (c = 0; c < (int)(db->weights[best[r]] * decay(r)); c++)
            list[len++] = db->joints[best[r] * HP_JOINTS + j];
    qsort(list, len, sizeof list[0], cmp_i16);
    *median = list[(len + 1) / 2 - 1];
    for (m = 0; m < len; m++)
        s += fabs(list[m] - *median);
    *spread = s / (double)len;
}

static void median_matches_reference(void **state)
{
    unsigned seed;
    (void)state;
    for (seed = 1; seed <= 300; seed++) {
        hp_db db = make_db(seed);
        int32_t best[HP_SEARCH_MAX_K];
        double out[HP_JOINTS], sd[HP_JOINTS], want, want_sd;
        int k = 1 + (int)(seed % HP_SEARCH_MAX_K), i, j;
        for (i = 0; i < k; i++)
            best[i] = rand() % N_ENTRIES;
        assert_int_equal(blend_angles_sd(&db, best, k, BLEND_MEDIAN, out, sd), k);
        for (j = 0; j < HP_JOINTS; j++) {
            reference(&db, best, k, j, &want, &want_sd);
            if (out[j] != want)
                fail_msg("seed %u, k %d, joint %d: median %.0f, reference %.0f", seed, k, j, out[j], want);
            assert_near(sd[j], want_sd, 1e-9);
        }
    }
}

static void mean_mode_is_the_weighted_mean(void **state)
{
    hp_db db = make_db(7);
    int32_t best[5] = {3, 9, 9, 40, 63};
    double out[HP_JOINTS], sd[HP_JOINTS];
    int i, j;
    (void)state;
    assert_int_equal(blend_angles_sd(&db, best, 5, BLEND_MEAN, out, sd), 5);
    for (j = 0; j < HP_JOINTS; j++) {
        double s = 0, ws = 0, d = 0;
        for (i = 0; i < 5; i++) {
            s += weights[best[i]] * (double)joints[best[i] * HP_JOINTS + j];
            ws += weights[best[i]];
        }
        for (i = 0; i < 5; i++)
            d += weights[best[i]] * fabs(joints[best[i] * HP_JOINTS + j] - s / ws);
        assert_near(out[j], s / ws, 1e-9);
        assert_near(sd[j], d / ws, 1e-9);
    }
}

static void edges(void **state)
{
    hp_db db = make_db(11);
    int32_t one[1] = {5}, short_list[4] = {5, 6, -1, 8}, none[1] = {-1};
    double out[HP_JOINTS], sd[HP_JOINTS], want, want_sd;
    int j;
    (void)state;
    /* one entry: its angles, nothing spread */
    assert_int_equal(blend_angles_sd(&db, one, 1, BLEND_MEDIAN, out, sd), 1);
    for (j = 0; j < HP_JOINTS; j++) {
        assert_near(out[j], joints[5 * HP_JOINTS + j], 0);
        assert_near(sd[j], 0, 0);
    }
    /* the list stops at the first -1 */
    assert_int_equal(blend_angles_sd(&db, short_list, 4, BLEND_MEDIAN, out, sd), 2);
    for (j = 0; j < HP_JOINTS; j++) {
        reference(&db, short_list, 2, j, &want, &want_sd);
        assert_near(out[j], want, 0);
    }
    /* none: zeros, and sd may be left out */
    assert_int_equal(blend_angles_sd(&db, none, 1, BLEND_MEDIAN, out, NULL), 0);
    for (j = 0; j < HP_JOINTS; j++)
        assert_near(out[j], 0, 0);
    /* the heavier of two entries wins when its weight is more than half */
    weights[1] = 1;
    weights[2] = 3;
    {
        int32_t two[2] = {1, 2};
        assert_int_equal(blend_angles_sd(&db, two, 2, BLEND_MEDIAN, out, NULL), 2);
        for (j = 0; j < HP_JOINTS; j++)
            assert_near(out[j], joints[2 * HP_JOINTS + j], 0);
    }
}

static void parts_take_their_own_entries(void **state)
{
    hp_db db = make_db(13);
    int32_t best[HP_PARTS * 3];
    double out[HP_JOINTS], sd[HP_JOINTS], part[HP_JOINTS], part_sd[HP_JOINTS];
    int p, i, j;
    (void)state;
    for (i = 0; i < HP_PARTS * 3; i++)
        best[i] = (i * 7 + 3) % N_ENTRIES;
    best[2 * 3 + 2] = -1; /* part 2 has two entries */
    assert_int_equal(blend_answer(&db, best, 3, 1, BLEND_MEDIAN, out, sd), 2);
    for (p = 0; p < HP_PARTS; p++) {
        blend_angles_sd(&db, best + 3 * p, 3, BLEND_MEDIAN, part, part_sd);
        for (j = 4 * p; j < 4 * p + 4; j++) {
            assert_near(out[j], part[j], 0);
            assert_near(sd[j], part_sd[j], 0);
        }
    }
    /* whole hand: the first list for every joint */
    assert_int_equal(blend_answer(&db, best, 3, 0, BLEND_MEDIAN, out, sd), 3);
    blend_angles_sd(&db, best, 3, BLEND_MEDIAN, part, NULL);
    for (j = 0; j < HP_JOINTS; j++)
        assert_near(out[j], part[j], 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(median_matches_reference),
        cmocka_unit_test(mean_mode_is_the_weighted_mean),
        cmocka_unit_test(edges),
        cmocka_unit_test(parts_take_their_own_entries),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
