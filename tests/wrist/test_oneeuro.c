/* test_oneeuro.c - the One Euro filter against the authors' published
 * ground truth (tests/data/oneeuro_ground_truth.csv) and against the
 * paper's equations on crafted input. */
#include "wrist_test.h"

#include "wrist/oneeuro.h"

static void matches_published_ground_truth(void **state)
{
    FILE *f = fopen("tests/data/oneeuro_ground_truth.csv", "r");
    char line[256];
    wr_oneeuro e;
    int n = 0;
    double worst = 0;
    (void)state;
    assert_non_null(f);
    assert_non_null(fgets(line, sizeof line, f)); /* header */
    wr_oneeuro_init(&e, 120, 1.0, 0.1, 1.0);
    while (fgets(line, sizeof line, f)) {
        double t, signal, noisy, filtered, y;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf", &t, &signal, &noisy, &filtered), 4);
        y = wr_oneeuro_filter(&e, noisy, t);
        if (y - filtered > worst || filtered - y > worst)
            worst = y > filtered ? y - filtered : filtered - y;
        assert_near(y, filtered, 1e-4); /* the file has 6 significant digits */
        n++;
    }
    fclose(f);
    assert_int_equal(n, 1200);
    printf("1,200 samples, largest difference %.2g\n", worst);
}

/* With beta = 0 it is a plain exponential filter: alpha = 1 / (1 + tau / Te). */
static void beta_zero_is_the_low_pass_of_the_paper(void **state)
{
    wr_oneeuro e;
    double te = 1.0 / 50, tau = 1.0 / (2 * 3.14159265358979323846 * 2.0), a = 1.0 / (1.0 + tau / te), ref = 5;
    int k;
    (void)state;
    wr_oneeuro_init(&e, 50, 2.0, 0.0, 1.0);
    assert_near(wr_oneeuro_filter(&e, 5, 0), 5, 0); /* the first sample passes */
    for (k = 1; k < 100; k++) {
        double x = k % 2 ? 10 : 0;
        ref = a * x + (1 - a) * ref;
        assert_near(wr_oneeuro_filter(&e, x, k * te), ref, 1e-12);
    }
}

/* A fast move raises the cutoff: with beta > 0 the output lags less. */
static void speed_raises_the_cutoff(void **state)
{
    wr_oneeuro slow, fast;
    int k;
    double ys = 0, yf = 0;
    (void)state;
    wr_oneeuro_init(&slow, 30, 1.0, 0.0, 1.0);
    wr_oneeuro_init(&fast, 30, 1.0, 0.5, 1.0);
    for (k = 0; k < 15; k++) { /* a ramp of 300 deg/s */
        ys = wr_oneeuro_filter(&slow, 10.0 * k, k / 30.0);
        yf = wr_oneeuro_filter(&fast, 10.0 * k, k / 30.0);
    }
    assert_true(140 - yf < (140 - ys) / 2);
    /* a timestamp that does not advance keeps the rate: no division by zero */
    yf = wr_oneeuro_filter(&fast, 140, 14 / 30.0);
    assert_true(yf == yf && yf <= 140);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(matches_published_ground_truth),
        cmocka_unit_test(beta_zero_is_the_low_pass_of_the_paper),
        cmocka_unit_test(speed_raises_the_cutoff),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
