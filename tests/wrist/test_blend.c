/* test_blend.c - app/blend.h, the pose from the best entries: the weights
 * (poses behind an entry times a kernel of its score) against exp() of the
 * formula, the weighted median against its definition checked value by
 * value (the smallest entry value whose weight at or below it reaches half
 * the total), the spread, the mean mode, the per-part layout and the edges
 * (one entry, a short list, none, an exact match). */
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
        weights[i] = (uint16_t)(1 + rand() % 300);
    memset(&db, 0, sizeof db);
    db.count = N_ENTRIES;
    db.joints = joints;
    db.weights = weights;
    return db;
}

/* the weight of the formula: poses * round(65535 exp(-x / 32)), x = floor(32 (s - s0) / max(s0, 1)), 0 from x = 256 */
static uint64_t ref_weight(const hp_db *db, int32_t e, uint64_t s, uint64_t s0)
{
    uint64_t x = (s - s0) * 32 / (s0 ? s0 : 1);
    return x >= 256 ? 0 : db->weights[e] * (uint64_t)floor(65535.0 * exp(-(double)x / 32.0) + 0.5);
}

static void ref_estimate(const hp_db *db, const int32_t *best, const uint64_t *score, int n, int j, double *median,
                         double *spread)
{
    uint64_t w[HP_SEARCH_MAX_K], total = 0;
    int i, c, found = 0;
    double s = 0;
    *median = 0;
    for (i = 0; i < n; i++)
        total += w[i] = ref_weight(db, best[i], score[i], score[0]);
    for (c = 0; c < n; c++) { /* the smallest value v with weight(values <= v) * 2 >= total */
        int16_t v = db->joints[best[c] * HP_JOINTS + j];
        uint64_t below = 0;
        if (!w[c])
            continue;
        for (i = 0; i < n; i++)
            if (db->joints[best[i] * HP_JOINTS + j] <= v)
                below += w[i];
        if (2 * below >= total && (!found || v < *median)) {
            *median = v;
            found = 1;
        }
    }
    for (i = 0; i < n; i++)
        s += (double)w[i] * fabs(db->joints[best[i] * HP_JOINTS + j] - *median);
    *spread = s / (double)total;
}

/* k entries, scores ascending from s0: spaced so that some fall past the kernel's end */
static void random_list(int32_t *best, uint64_t *score, int k, uint64_t s0)
{
    int i;
    score[0] = s0;
    best[0] = rand() % N_ENTRIES;
    for (i = 1; i < k; i++) {
        best[i] = rand() % N_ENTRIES;
        score[i] = score[i - 1] + (uint64_t)(rand() % 3 ? rand() % (s0 / 16 + 2) : 0); /* ties too */
    }
}

static void kernel_weights_follow_the_formula(void **state)
{
    hp_db db = make_db(3);
    int32_t best[2] = {4, 9};
    uint64_t score[2], s0;
    (void)state;
    for (s0 = 0; s0 < 3000; s0 += 7) {
        uint64_t d;
        score[0] = s0;
        for (d = 0; d < 10 * (s0 + 1); d += 1 + d / 5) {
            score[1] = s0 + d;
            if (blend_weight(&db, best, score, 1, BLEND_MEDIAN) != ref_weight(&db, 9, s0 + d, s0))
                fail_msg("s0 %llu, s %llu", (unsigned long long)s0, (unsigned long long)(s0 + d));
        }
    }
    /* large scores do not overflow: E of a whole frame times 256 times 256 */
    score[0] = 7000000000000ull;
    score[1] = score[0] + score[0] / 2;
    assert_true(blend_weight(&db, best, score, 1, BLEND_MEDIAN) == ref_weight(&db, 9, score[1], score[0]));
    assert_true(blend_weight(&db, best, score, 1, BLEND_MEDIAN) == (uint64_t)weights[9] * blend_kernel_q16[16]);
    /* the mean mode and a missing score list weigh the poses alone */
    assert_true(blend_weight(&db, best, score, 1, BLEND_MEAN) == weights[9]);
    assert_true(blend_weight(&db, best, NULL, 1, BLEND_MEDIAN) == weights[9]);
}

static void median_matches_its_definition(void **state)
{
    unsigned seed;
    (void)state;
    for (seed = 1; seed <= 300; seed++) {
        hp_db db = make_db(seed);
        int32_t best[HP_SEARCH_MAX_K];
        uint64_t score[HP_SEARCH_MAX_K];
        double out[HP_JOINTS], sd[HP_JOINTS], want, want_sd;
        int k = 1 + (int)(seed * 37 % HP_SEARCH_MAX_K), j;
        random_list(best, score, k, seed % 5 ? (uint64_t)(rand() % 100000) : 0);
        assert_int_equal(blend_angles_sd(&db, best, score, k, BLEND_MEDIAN, out, sd), k);
        for (j = 0; j < HP_JOINTS; j++) {
            ref_estimate(&db, best, score, k, j, &want, &want_sd);
            if (out[j] != want)
                fail_msg("seed %u, k %d, joint %d: median %.0f, reference %.0f", seed, k, j, out[j], want);
            assert_near(sd[j], want_sd, 1e-6 * (want_sd + 1));
        }
    }
}

static void mean_mode_is_the_weighted_mean(void **state)
{
    hp_db db = make_db(7);
    int32_t best[5] = {3, 9, 9, 40, 63};
    uint64_t score[5] = {10, 20, 30, 40, 1000};
    double out[HP_JOINTS], sd[HP_JOINTS];
    int i, j;
    (void)state;
    assert_int_equal(blend_angles_sd(&db, best, score, 5, BLEND_MEAN, out, sd), 5);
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
    int32_t one[1] = {5}, short_list[4] = {5, 6, -1, 8}, none[1] = {-1}, two[2] = {1, 2};
    uint64_t s1[1] = {500}, s4[4] = {100, 150, 0, 0}, exact[2] = {0, 256}, far[2] = {100, 901};
    double out[HP_JOINTS], sd[HP_JOINTS], want, want_sd;
    int j;
    (void)state;
    /* one entry: its angles, nothing spread */
    assert_int_equal(blend_angles_sd(&db, one, s1, 1, BLEND_MEDIAN, out, sd), 1);
    for (j = 0; j < HP_JOINTS; j++) {
        assert_near(out[j], joints[5 * HP_JOINTS + j], 0);
        assert_near(sd[j], 0, 0);
    }
    /* the list stops at the first -1 */
    assert_int_equal(blend_angles_sd(&db, short_list, s4, 4, BLEND_MEDIAN, out, sd), 2);
    for (j = 0; j < HP_JOINTS; j++) {
        ref_estimate(&db, short_list, s4, 2, j, &want, &want_sd);
        assert_near(out[j], want, 0);
    }
    /* none: zeros, and sd may be left out */
    assert_int_equal(blend_angles_sd(&db, none, s1, 1, BLEND_MEDIAN, out, NULL), 0);
    for (j = 0; j < HP_JOINTS; j++)
        assert_near(out[j], 0, 0);
    /* an exact match (score 0) leaves out every entry that is not one (scores
     * are Q8: 256 is the least difference); so
     * does a score past 9 times the best's, however heavy the entry */
    weights[1] = 1;
    weights[2] = 65535;
    assert_int_equal(blend_angles_sd(&db, two, exact, 2, BLEND_MEDIAN, out, sd), 2);
    for (j = 0; j < HP_JOINTS; j++) {
        assert_near(out[j], joints[1 * HP_JOINTS + j], 0);
        assert_near(sd[j], 0, 0);
    }
    assert_int_equal(blend_angles_sd(&db, two, far, 2, BLEND_MEDIAN, out, NULL), 2);
    for (j = 0; j < HP_JOINTS; j++)
        assert_near(out[j], joints[1 * HP_JOINTS + j], 0);
    /* within the kernel the heavier entry wins */
    far[1] = 150;
    assert_int_equal(blend_angles_sd(&db, two, far, 2, BLEND_MEDIAN, out, NULL), 2);
    for (j = 0; j < HP_JOINTS; j++)
        assert_near(out[j], joints[2 * HP_JOINTS + j], 0);
}

static void parts_take_their_own_entries(void **state)
{
    hp_db db = make_db(13);
    int32_t best[HP_PARTS * 3];
    uint64_t score[HP_PARTS * 3];
    double out[HP_JOINTS], sd[HP_JOINTS], part[HP_JOINTS], part_sd[HP_JOINTS];
    int p, i, j;
    (void)state;
    for (i = 0; i < HP_PARTS * 3; i++) {
        best[i] = (i * 7 + 3) % N_ENTRIES;
        score[i] = (uint64_t)(1000 + 200 * (i % 3) + 37 * i);
    }
    best[2 * 3 + 2] = -1; /* part 2 has two entries */
    assert_int_equal(blend_answer(&db, best, score, 3, 1, BLEND_MEDIAN, out, sd), 2);
    for (p = 0; p < HP_PARTS; p++) {
        blend_angles_sd(&db, best + 3 * p, score + 3 * p, 3, BLEND_MEDIAN, part, part_sd);
        for (j = 4 * p; j < 4 * p + 4; j++) {
            assert_near(out[j], part[j], 0);
            assert_near(sd[j], part_sd[j], 0);
        }
    }
    /* whole hand: the first list for every joint */
    assert_int_equal(blend_answer(&db, best, score, 3, 0, BLEND_MEDIAN, out, sd), 3);
    blend_angles_sd(&db, best, score, 3, BLEND_MEDIAN, part, NULL);
    for (j = 0; j < HP_JOINTS; j++)
        assert_near(out[j], part[j], 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(kernel_weights_follow_the_formula),
        cmocka_unit_test(median_matches_its_definition),
        cmocka_unit_test(mean_mode_is_the_weighted_mean),
        cmocka_unit_test(edges),
        cmocka_unit_test(parts_take_their_own_entries),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
