/* test_params.c - the feature settings a database fixes: hp_params_for_db
 * takes them from its header, hp_params_check_db refuses others naming
 * both values, and the defaults are the documented ones. */
#include "test_util.h"

#include <stdio.h>

static hp_db_header made_with(unsigned norm, int x, int y, int w, int h, uint32_t edge)
{
    hp_db_header hd;
    hp_db_header_default(&hd, 10);
    hd.norm_mode = norm;
    hd.fixed_rect.x = x;
    hd.fixed_rect.y = y;
    hd.fixed_rect.width = w;
    hd.fixed_rect.height = h;
    hd.edge_min_area = edge;
    return hd;
}

static void defaults_are_documented(void **state)
{
    hp_params p;
    (void)state;
    memset(&p, 0x5a, sizeof p);
    hp_params_default(&p);
    assert_int_equal(p.norm, HP_NORM_FIXED);
    assert_int_equal(p.fixed_rect.width, 0);
    assert_int_equal(p.min_area, HP_CONFIG_MIN_HAND_AREA);
    assert_int_equal(p.edge_min_area, HP_CONFIG_EDGE_REGION_AREA);
    assert_null(p.sampler);
    assert_int_equal(p.majority, 0);
}

static void for_db_takes_the_headers_settings_and_nothing_else(void **state)
{
    hp_db_header hd = made_with(HP_NORM_SQUARE, 3, 4, 50, 60, 250);
    hp_params p, before;
    (void)state;
    hp_params_default(&p);
    p.min_area = 77;
    p.majority = 1;
    p.binarize.method = HP_BINARIZE_OTSU;
    before = p;
    assert_int_equal(hp_params_for_db(&p, &hd), HP_OK);
    assert_int_equal(p.norm, HP_NORM_SQUARE);
    assert_int_equal(p.fixed_rect.x, 3);
    assert_int_equal(p.fixed_rect.height, 60);
    assert_int_equal(p.edge_min_area, 250);
    assert_int_equal(p.min_area, before.min_area);
    assert_int_equal(p.majority, 1);
    assert_int_equal(p.binarize.method, HP_BINARIZE_OTSU);
    assert_int_equal(hp_params_check_db(&p, &hd, NULL, 0), HP_OK);
    assert_int_equal(hp_params_for_db(NULL, &hd), HP_ERR_NULL);
    assert_int_equal(hp_params_for_db(&p, NULL), HP_ERR_NULL);
    hd.norm_mode = 7;
    assert_int_equal(hp_params_for_db(&p, &hd), HP_ERR_PARAM);
}

static void check_db_names_the_setting_and_both_values(void **state)
{
    hp_db_header hd = made_with(HP_NORM_FIXED, 0, 0, 0, 0, 1000);
    hp_params p;
    char why[160];
    (void)state;
    hp_params_default(&p);
    assert_int_equal(hp_params_check_db(&p, &hd, why, sizeof why), HP_OK);
    assert_string_equal(why, "");

    p.edge_min_area = 0;
    assert_int_equal(hp_params_check_db(&p, &hd, why, sizeof why), HP_ERR_DB_SETTINGS);
    assert_string_equal(why, "edge_min_area: the settings' 0 pixels, the database's 1000");

    hp_params_default(&p);
    p.norm = HP_NORM_STRETCH;
    assert_int_equal(hp_params_check_db(&p, &hd, why, sizeof why), HP_ERR_DB_SETTINGS);
    assert_string_equal(why, "normalization: the settings' stretch, the database's fixed");

    hp_params_default(&p);
    p.fixed_rect.width = 100;
    p.fixed_rect.height = 80;
    assert_int_equal(hp_params_check_db(&p, &hd, why, sizeof why), HP_ERR_DB_SETTINGS);
    assert_string_equal(why, "fixed rectangle: the settings' 0,0 100x80, the database's 0,0 0x0");

    /* a sampler replaces norm and fixed_rect: only the edge area counts */
    {
        static hp_sampler s;
        p.sampler = &s;
        assert_int_equal(hp_params_check_db(&p, &hd, why, sizeof why), HP_OK);
        p.edge_min_area = 999;
        assert_int_equal(hp_params_check_db(&p, &hd, why, sizeof why), HP_ERR_DB_SETTINGS);
    }
    /* a short buffer is cut, still terminated; no buffer is fine */
    hp_params_default(&p);
    p.edge_min_area = 5;
    assert_int_equal(hp_params_check_db(&p, &hd, why, 8), HP_ERR_DB_SETTINGS);
    assert_int_equal(strlen(why), 7);
    assert_int_equal(hp_params_check_db(&p, &hd, NULL, 0), HP_ERR_DB_SETTINGS);
    assert_int_equal(hp_params_check_db(&p, &hd, NULL, 5), HP_ERR_NULL);
    assert_int_equal(hp_params_check_db(NULL, &hd, why, sizeof why), HP_ERR_NULL);
    assert_string_equal(hp_strerror(HP_ERR_DB_SETTINGS), "feature settings contradict the database's");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(defaults_are_documented),
        cmocka_unit_test(for_db_takes_the_headers_settings_and_nothing_else),
        cmocka_unit_test(check_db_names_the_setting_and_both_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
