/* test_profile.c - the operator profile: every key lands where it should,
 * the numbers come back as the very doubles db_tools wrote, and each kind
 * of mistake is refused with the file and line named. */
#include "wrist_test.h"

#include "profile.h"

static void keys_land(void **state)
{
    profile p;
    const char *path = tmp_file("prof.ini", "# a comment\n[camera]\nmodel = pinhole\nwidth = 640\nheight = 480\n"
                                            "fx = 330.5\nfy = 331.19999999999999\ncx = 322.1\ncy = 236.7\n"
                                            "k = -0.21, 0.032, 0.0008, -0.0011, -0.0011\n"
                                            "[mount]\nyaw = 1.5\npitch = -6\nroll = 0.25\n");
    (void)state;
    assert_int_equal(profile_load(&p, path), 0);
    assert_int_equal(p.camera.model, HP_CAMERA_PINHOLE);
    assert_int_equal(p.camera.width, 640);
    assert_int_equal(p.camera.height, 480);
    assert_true(p.camera.fx == 330.5 && p.camera.fy == 331.2 && p.camera.cx == 322.1 && p.camera.cy == 236.7);
    assert_true(p.camera.k[0] == -0.21 && p.camera.k[1] == 0.032 && p.camera.k[2] == 0.0008 &&
                p.camera.k[3] == -0.0011 && p.camera.k[4] == -0.0011);
    assert_true(p.mount.yaw == 1.5 && p.mount.pitch == -6 && p.mount.roll == 0.25);
    path = tmp_file("fish.ini", "[camera]\nmodel = fisheye\nwidth = 1280\nheight = 720\nfx = 560\nfy = 559.2\n"
                                "cx = 641.3\ncy = 358.9\nk = 0.031,-0.012,0.004,-0.0009\n");
    assert_int_equal(profile_load(&p, path), 0);
    assert_int_equal(p.camera.model, HP_CAMERA_FISHEYE);
    assert_true(p.camera.k[3] == -0.0009 && p.camera.k[4] == 0);
    /* without k: no distortion */
    path = tmp_file("nok.ini", "[camera]\nmodel = pinhole\nwidth = 720\nheight = 480\nfx = 360\nfy = 360\n"
                               "cx = 359.5\ncy = 239.5\n");
    assert_int_equal(profile_load(&p, path), 0);
    assert_true(p.camera.k[0] == 0 && p.camera.k[4] == 0);
    assert_true(p.mount.yaw == 0 && p.mount.pitch == 0 && p.mount.roll == 0); /* no [mount]: none */
}

static void mistakes_are_refused(void **state)
{
    static const struct {
        const char *text, *msg;
    } cases[] = {
        {"[camera]\nmodel = pinhole\nwidth = 640\n", "needs model, width, height, fx, fy, cx and cy"},
        {"[camera]\nmodel = kannala\n", ":2: model wants pinhole or fisheye, not kannala"},
        {"[camera]\nmodel = pinhole\nwidth = 0\n", ":3: not a frame size in pixels: width"},
        {"[camera]\nfx = 3o0\n", ":2: not a number: fx"},
        {"[camera]\nfx = nan\n", ":2: not a number: fx"},
        {"[camera]\nk = 0.1; 0.2\n", ":2: k wants numbers separated by commas"},
        {"[camera]\nk = 1,2,3,4,5,6\n", ":2: k has more than 5 coefficients"},
        {"[camera]\nlens = wide\n", ":2: unknown key in [camera]: lens"},
        {"[mounting]\nyaw = 3\n", ":2: unknown section: mounting"},
        {"[mount]\ntilt = 3\n", ":2: unknown key in [mount]: tilt"},
        {"[mount]\npitch = 95\n", ":2: out of range"},
        {"[camera]\nthis is not ini\n", ":2: not a 'key = value' line"},
        {"[camera]\nmodel = fisheye\nwidth = 640\nheight = 480\nfx = 300\nfy = 300\ncx = 320\ncy = 240\nk = 0.1\n",
         "a fisheye camera has 4 coefficients (k), not 1"},
        {"[camera]\nmodel = pinhole\nwidth = 640\nheight = 480\nfx = -300\nfy = 300\ncx = 320\ncy = 240\n",
         "not a usable camera"},
        {"[camera]\nmodel = pinhole\nwidth = 64000\nheight = 480\nfx = 300\nfy = 300\ncx = 320\ncy = 240\n",
         "not a usable camera"},
    };
    size_t i;
    profile p;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *path = tmp_file("bad.ini", cases[i].text);
        assert_int_equal(profile_load(&p, path), -1);
        if (!strstr(p.err, cases[i].msg) || strncmp(p.err, path, strlen(path)))
            fail_msg("case %zu: '%s' does not say '%s'", i, p.err, cases[i].msg);
    }
    assert_int_equal(profile_load(&p, "/nonexistent/prof.ini"), -1);
    assert_non_null(strstr(p.err, "No such file"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(keys_land),
        cmocka_unit_test(mistakes_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
