/* test_profile.c - the operator profile: what cal_write_profile writes,
 * profile_load reads back exactly (camera, mount, the learned skin's every
 * cell); a [skin] that is incomplete or malformed is refused with its
 * file and line; profile_binarize gives the learned table only with a
 * [skin] (and the majority filter with it). */
#include "wrist_test.h"

#include "calibrate.h"
#include "profile.h"

static void written_profile_reads_back(void **state)
{
    hp_calibration res;
    profile p;
    hp_camera cam;
    char err[300], path[256];
    hp_params b;
    static hp_skin_lut lut;
    int band, w;
    (void)state;
    memset(&res, 0, sizeof res);
    hp_camera_default(&cam);
    cam.model = HP_CAMERA_FISHEYE;
    cam.fx = 401.25;
    cam.k[1] = -0.0125;
    res.mount.yaw = 1.5;
    res.mount.pitch = -7.25;
    res.mount.roll = 0.125;
    res.has_skin = 1;
    for (band = 0; band < HP_SKIN_BANDS; band++)
        for (w = 0; w < HP_SKIN_CHROMA * HP_SKIN_CHROMA / 64; w++)
            res.skin.hand[band][w] = 0x9e3779b97f4a7c15ull * (uint64_t)(band * 16 + w + 1);
    res.skin_fit.hand_kept_permille = 987;
    snprintf(path, sizeof path, "/tmp/hp_profile_test_%ld.ini", (long)getpid());
    assert_int_equal(cal_write_profile(path, &cam, &res, err, sizeof err), 0);
    assert_int_equal(profile_load(&p, path), 0);
    assert_memory_equal(&p.camera, &cam, sizeof cam);
    assert_true(p.mount.yaw == 1.5 && p.mount.pitch == -7.25 && p.mount.roll == 0.125);
    assert_int_equal(p.has_skin, 1);
    assert_memory_equal(&p.skin, &res.skin, sizeof res.skin);
    hp_params_default(&b);
    profile_binarize(&p, &lut, &b);
    assert_int_equal(b.binarize.method, HP_BINARIZE_LEARNED);
    assert_ptr_equal(b.binarize.lut, &lut);
    assert_int_equal(b.majority, 1);
    /* without [skin]: nothing changes */
    res.has_skin = 0;
    assert_int_equal(cal_write_profile(path, &cam, &res, err, sizeof err), 0);
    assert_int_equal(profile_load(&p, path), 0);
    assert_int_equal(p.has_skin, 0);
    hp_params_default(&b);
    profile_binarize(&p, &lut, &b);
    assert_int_equal(b.binarize.method, HP_BINARIZE_AUTO);
    assert_null(b.binarize.lut);
    assert_int_equal(b.majority, 0);
    remove(path);
}

static void bad_skin_sections_are_refused(void **state)
{
    static const char head[] = "[camera]\nmodel = pinhole\nwidth = 720\nheight = 480\nfx = 360\nfy = 360\n"
                               "cx = 359.5\ncy = 239.5\n[skin]\n";
    char text[8192];
    profile p;
    (void)state;
    snprintf(text, sizeof text, "%slit_00 = ################################\n", head);
    assert_int_equal(profile_load(&p, tmp_file("short.ini", text)), -1);
    assert_non_null(strstr(p.err, "lacks the row dark_00"));
    snprintf(text, sizeof text, "%slit_00 = ###\n", head);
    assert_int_equal(profile_load(&p, tmp_file("row.ini", text)), -1);
    assert_non_null(strstr(p.err, ":10: a [skin] row is 32 characters"));
    snprintf(text, sizeof text, "%slit_00 = ###############x################\n", head);
    assert_int_equal(profile_load(&p, tmp_file("char.ini", text)), -1);
    snprintf(text, sizeof text, "%slit_32 = ################################\n", head);
    assert_int_equal(profile_load(&p, tmp_file("idx.ini", text)), -1);
    assert_non_null(strstr(p.err, "unknown key in [skin]: lit_32"));
    snprintf(text, sizeof text, "%sgreen_00 = ################################\n", head);
    assert_int_equal(profile_load(&p, tmp_file("band.ini", text)), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(written_profile_reads_back),
        cmocka_unit_test(bad_skin_sections_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
