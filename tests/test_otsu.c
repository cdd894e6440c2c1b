/* test_otsu.c - Otsu's threshold: against an exact reference (128-bit
 * cross-multiplication, lowest level on ties) and against OpenCV's double
 * formulation, which it must equal except on exact ties. */
#include "test_util.h"

#include <float.h>

__extension__ typedef unsigned __int128 u128;

/* Exact: argmax over t of a^2 / b, a = N*S1 - n1*S, b = n1 * (N - n1).
 * Needs N < 2^16 so that a^2 * b fits 128 bits. */
static int exact_otsu(const uint32_t h[256], u128 *best_num, uint64_t *best_den)
{
    uint64_t n = 0, s = 0, n1 = 0, s1 = 0, bd = 1;
    u128 bn = 0;
    int t, best = 0;
    for (t = 0; t < 256; t++) {
        n += h[t];
        s += (uint64_t)h[t] * (uint64_t)t;
    }
    for (t = 0; t < 256; t++) {
        int64_t a;
        u128 num;
        uint64_t den;
        n1 += h[t];
        s1 += (uint64_t)h[t] * (uint64_t)t;
        if (n1 == 0 || n1 == n)
            continue;
        a = (int64_t)(n * s1) - (int64_t)(n1 * s);
        num = (u128)(a < 0 ? -a : a) * (u128)(a < 0 ? -a : a);
        den = n1 * (n - n1);
        if (num * bd > bn * den) {
            bn = num;
            bd = den;
            best = t;
        }
    }
    if (best_num) *best_num = bn;
    if (best_den) *best_den = bd;
    return best;
}

static int exact_ties(const uint32_t h[256], int t1, int t2) /* same variance? */
{
    uint64_t n = 0, s = 0, n1, s1;
    u128 num[2];
    uint64_t den[2];
    int k, i, ts[2];
    ts[0] = t1;
    ts[1] = t2;
    for (i = 0; i < 256; i++) {
        n += h[i];
        s += (uint64_t)h[i] * (uint64_t)i;
    }
    for (k = 0; k < 2; k++) {
        int64_t a;
        n1 = s1 = 0;
        for (i = 0; i <= ts[k]; i++) {
            n1 += h[i];
            s1 += (uint64_t)h[i] * (uint64_t)i;
        }
        a = (int64_t)(n * s1) - (int64_t)(n1 * s);
        num[k] = (u128)(a < 0 ? -a : a) * (u128)(a < 0 ? -a : a);
        den[k] = n1 * (n - n1);
        if (den[k] == 0)
            return 0;
    }
    return num[0] * den[1] == num[1] * den[0];
}

/* OpenCV's getThreshVal_Otsu, as its source computes it. */
static int opencv_otsu(const uint32_t h[256])
{
    double mu = 0, scale, mu1 = 0, q1 = 0, max_sigma = 0;
    int i, max_val = 0;
    uint64_t n = 0;
    for (i = 0; i < 256; i++) n += h[i];
    scale = 1.0 / (double)n;
    for (i = 0; i < 256; i++) mu += i * (double)h[i];
    mu *= scale;
    for (i = 0; i < 256; i++) {
        double p_i = h[i] * scale, q2, mu2, sigma;
        mu1 *= q1;
        q1 += p_i;
        q2 = 1. - q1;
        if ((q1 < q2 ? q1 : q2) < FLT_EPSILON || (q1 > q2 ? q1 : q2) > 1. - FLT_EPSILON)
            continue;
        mu1 = (mu1 + i * p_i) / q1;
        mu2 = (mu - q1 * mu1) / q2;
        sigma = q1 * q2 * (mu1 - mu2) * (mu1 - mu2);
        if (sigma > max_sigma) {
            max_sigma = sigma;
            max_val = i;
        }
    }
    return max_val;
}

static void random_histogram(uint32_t h[256], int total, int levels)
{
    int i;
    memset(h, 0, 256 * sizeof h[0]);
    if (levels == 256) { /* dense */
        for (i = 0; i < total; i++)
            h[(tu_rand() % 128u) + (tu_rand() % 129u)]++;
    } else {
        int used[256], k;
        for (k = 0; k < levels; k++)
            used[k] = tu_range(0, 255);
        for (i = 0; i < total; i++)
            h[used[tu_rand() % (uint32_t)levels]]++;
    }
}

static void equals_exact_reference(void **state)
{
    uint32_t h[256];
    int i, t, ocv_same = 0, ocv_tie = 0;
    (void)state;
    tu_seed(31337);
    for (i = 0; i < 20000; i++) {
        int levels = (i % 4 == 0) ? 256 : tu_range(1, 40);
        random_histogram(h, tu_range(1, 65535), levels);
        assert_int_equal(hp_otsu_threshold(h, &t), HP_OK);
        assert_int_equal(t, exact_otsu(h, NULL, NULL));
        if (t == opencv_otsu(h)) {
            ocv_same++;
        } else {
            /* OpenCV's rounding may pick another level of an exact tie */
            assert_true(exact_ties(h, t, opencv_otsu(h)));
            ocv_tie++;
        }
    }
    print_message("otsu: %d of %d equal OpenCV's level, %d exact ties broken otherwise\n", ocv_same,
                  ocv_same + ocv_tie, ocv_tie);
    assert_true(ocv_same > 19000);
}

static void large_dense_histograms_equal_opencv(void **state)
{
    uint32_t h[256];
    int i, k, t;
    (void)state;
    tu_seed(4);
    for (i = 0; i < 50; i++) {
        for (k = 0; k < 256; k++) /* 1..2^14 per level: about 2^21 in all */
            h[k] = 1u + (tu_rand() % 16384u);
        assert_int_equal(hp_otsu_threshold(h, &t), HP_OK);
        assert_int_equal(t, opencv_otsu(h));
    }
}

static void crafted_histograms(void **state)
{
    uint32_t h[256];
    int t;
    (void)state;
    memset(h, 0, sizeof h); /* empty and single level: 0, like OpenCV */
    assert_int_equal(hp_otsu_threshold(h, &t), HP_OK);
    assert_int_equal(t, 0);
    h[77] = 1000;
    assert_int_equal(hp_otsu_threshold(h, &t), HP_OK);
    assert_int_equal(t, 0);
    h[200] = 1000; /* two levels: the lower one, the lowest of the exact tie */
    assert_int_equal(hp_otsu_threshold(h, &t), HP_OK);
    assert_int_equal(t, 77);
    memset(h, 0, sizeof h);
    h[0] = 1;
    h[255] = 1;
    assert_int_equal(hp_otsu_threshold(h, &t), HP_OK);
    assert_int_equal(t, 0);
    h[0] = 8388608u; /* 2^23 pixels: above what the exact form supports */
    assert_int_equal(hp_otsu_threshold(h, &t), HP_ERR_TOO_LARGE);
    assert_int_equal(hp_otsu_threshold(NULL, &t), HP_ERR_NULL);
    assert_int_equal(hp_otsu_threshold(h, NULL), HP_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(equals_exact_reference),
        cmocka_unit_test(large_dense_histograms_equal_opencv),
        cmocka_unit_test(crafted_histograms),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
