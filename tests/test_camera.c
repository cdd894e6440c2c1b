/* test_camera.c - the camera models (the projections themselves are
 * checked against OpenCV's in tests/python/test_opencv_scipy.py): the
 * spec's camera, the undistorted pinhole against its formula, the
 * inverse against the forward model over the whole image of real-world
 * cameras of both kinds (within 1e-6 px), and every refusal. */
#include "test_util.h"

#include <math.h>

#include "cameras.h"

/* A 1280x720 fisheye of about 146 deg diagonal: the kind of coefficients
 * users bring, invertible over its whole image. */
static hp_camera fisheye(void)
{
    hp_camera c;
    hp_camera_default(&c);
    c.model = HP_CAMERA_FISHEYE;
    c.width = 1280;
    c.height = 720;
    c.fx = 560.0;
    c.fy = 559.2;
    c.cx = 641.3;
    c.cy = 358.9;
    c.k[0] = 0.031;
    c.k[1] = -0.012;
    c.k[2] = 0.004;
    c.k[3] = -0.0009;
    return c;
}

static void spec_camera(void **state)
{
    hp_camera c;
    double uv[2], p[3] = {0, 0, 1}, ray[3];
    (void)state;
    hp_camera_default(&c);
    assert_int_equal(c.model, HP_CAMERA_PINHOLE);
    assert_int_equal(c.width, 720);
    assert_int_equal(c.height, 480);
    assert_true(c.fx == 360.0 && c.fy == 360.0 && c.cx == 359.5 && c.cy == 239.5);
    assert_int_equal(hp_camera_check(&c), HP_OK);
    /* the optical axis at the image centre; 45 deg to the right at the right edge */
    assert_int_equal(hp_camera_project(&c, p, uv), HP_OK);
    assert_true(uv[0] == 359.5 && uv[1] == 239.5);
    p[0] = 1;
    assert_int_equal(hp_camera_project(&c, p, uv), HP_OK);
    assert_near(uv[0], 719.5, 1e-12);
    uv[0] = 359.5 - 360;
    uv[1] = 239.5;
    assert_int_equal(hp_camera_unproject(&c, uv, ray), HP_OK);
    assert_near(ray[0], -sqrt(0.5), 1e-12);
    assert_near(ray[2], sqrt(0.5), 1e-12);
}

/* The undistorted pinhole is u = fx X / Z + cx. */
static void pinhole_without_distortion(void **state)
{
    hp_camera c = test_uvc_camera();
    int i;
    (void)state;
    memset(c.k, 0, sizeof c.k);
    tu_seed(3);
    for (i = 0; i < 1000; i++) {
        double p[3] = {tu_range(-2000, 2000) / 1000.0, tu_range(-2000, 2000) / 1000.0, tu_range(1, 3000) / 1000.0};
        double uv[2];
        assert_int_equal(hp_camera_project(&c, p, uv), HP_OK);
        assert_near(uv[0], c.fx * p[0] / p[2] + c.cx, 1e-9);
        assert_near(uv[1], c.fy * p[1] / p[2] + c.cy, 1e-9);
    }
}

/* unproject then project gives the pixel back, over the whole image. */
static void inverse_of_forward(hp_camera c)
{
    int x, y, done = 0;
    for (y = 0; y < c.height; y += 7)
        for (x = 0; x < c.width; x += 7) {
            double uv[2] = {x + 0.25, y + 0.75}, ray[3], back[2];
            if (hp_camera_unproject(&c, uv, ray) != HP_OK)
                fail_msg("pixel (%g, %g) has no ray", uv[0], uv[1]);
            assert_near(ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2], 1.0, 1e-12);
            assert_int_equal(hp_camera_project(&c, ray, back), HP_OK);
            if (fabs(back[0] - uv[0]) > 1e-6 || fabs(back[1] - uv[1]) > 1e-6)
                fail_msg("pixel (%g, %g) came back at (%.9f, %.9f)", uv[0], uv[1], back[0], back[1]);
            done++;
        }
    assert_true(done > 5000);
}

static void inverse_pinhole(void **state)
{
    hp_camera c;
    (void)state;
    inverse_of_forward(test_uvc_camera());
    hp_camera_default(&c);
    inverse_of_forward(c);
}

static void inverse_fisheye(void **state)
{
    hp_camera c = fisheye();
    double uv[2] = {c.cx, c.cy}, ray[3];
    (void)state;
    inverse_of_forward(c);
    /* the centre is the optical axis */
    assert_int_equal(hp_camera_unproject(&c, uv, ray), HP_OK);
    assert_true(ray[0] == 0 && ray[1] == 0 && ray[2] == 1);
}

static void refusals(void **state)
{
    hp_camera c = test_uvc_camera(), bad;
    double p[3] = {0, 0, 1}, uv[2], ray[3];
    (void)state;
    assert_int_equal(hp_camera_check(NULL), HP_ERR_NULL);
    assert_int_equal(hp_camera_project(NULL, p, uv), HP_ERR_NULL);
    assert_int_equal(hp_camera_project(&c, NULL, uv), HP_ERR_NULL);
    assert_int_equal(hp_camera_project(&c, p, NULL), HP_ERR_NULL);
    assert_int_equal(hp_camera_unproject(&c, NULL, ray), HP_ERR_NULL);
    assert_int_equal(hp_camera_unproject(&c, uv, NULL), HP_ERR_NULL);
    bad = c;
    bad.model = (hp_camera_model)7;
    assert_int_equal(hp_camera_check(&bad), HP_ERR_FORMAT);
    bad = c;
    bad.width = 0;
    assert_int_equal(hp_camera_check(&bad), HP_ERR_SIZE);
    bad.width = HP_CONFIG_MAX_WIDTH + 1;
    assert_int_equal(hp_camera_check(&bad), HP_ERR_TOO_LARGE);
    bad = c;
    bad.fx = 0;
    assert_int_equal(hp_camera_project(&bad, p, uv), HP_ERR_PARAM);
    bad = c;
    bad.k[1] = NAN;
    assert_int_equal(hp_camera_check(&bad), HP_ERR_PARAM);
    bad = fisheye();
    bad.k[4] = 0.1;
    assert_int_equal(hp_camera_check(&bad), HP_ERR_PARAM);
    /* behind the camera */
    p[2] = 0;
    assert_int_equal(hp_camera_project(&c, p, uv), HP_ERR_PARAM);
    p[2] = -1;
    assert_int_equal(hp_camera_project(&c, p, uv), HP_ERR_PARAM);
    /* where strong barrel distortion folds over there is no inverse */
    bad = c;
    bad.k[0] = -0.9;
    bad.k[1] = bad.k[2] = bad.k[3] = bad.k[4] = 0;
    uv[0] = c.cx + 4 * c.fx; /* far past the fold, r = 1 / sqrt(3 * 0.9) */
    uv[1] = c.cy;
    assert_int_equal(hp_camera_unproject(&bad, uv, ray), HP_ERR_PARAM);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(spec_camera),
        cmocka_unit_test(pinhole_without_distortion),
        cmocka_unit_test(inverse_pinhole),
        cmocka_unit_test(inverse_fisheye),
        cmocka_unit_test(refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
