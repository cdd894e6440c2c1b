/* test_sampler.c - the sampler: the identity table reads exactly what the
 * downscale reads (random masks and rectangles, partly outside the frame
 * too), and so does a table made from two equal cameras without a
 * correction; hp_features_extract through the identity table equals it
 * without; a turned camera's table against the ray of each point worked
 * out here; the mount rotation is a rotation, with the spec's signs; a
 * database's sampler composes its mount with the worn one (a personal
 * database read by its own camera at its own mount is the identity); bad
 * tables and arguments are refused; a left hand's table reads a frame
 * as the downscale reads its mirror image, bit for bit, and through
 * another camera each point sees the mirrored ray. (tests/python checks
 * the rotation against the renderer's camera; tests/e2e a rendered left
 * hand against the right.) */
#include "test_util.h"

#include <math.h>

#include "cameras.h"

static void sample_equals_downscale(const tu_img *im, int extra, hp_rect src)
{
    tu_mask m = tu_mask_from(im, extra);
    hp_sampler s;
    hp_bitmap64 a, b;
    assert_int_equal(hp_sampler_identity(&s, &src, im->w, im->h), HP_OK);
    assert_int_equal(hp_downscale(&m.m, &src, &a), HP_OK);
    memset(&b, 0x55, sizeof b);
    assert_int_equal(hp_sample(&m.m, &s, &b), HP_OK);
    if (memcmp(&a, &b, sizeof a))
        fail_msg("rect %d,%d %dx%d on %dx%d: the sampler differs from the downscale", src.x, src.y, src.width,
                 src.height, im->w, im->h);
    free(m.buf);
}

static void identity_is_the_downscale(void **state)
{
    int i;
    (void)state;
    tu_seed(11);
    for (i = 0; i < 600; i++) {
        tu_img im = tu_img_new(tu_range(1, 800), tu_range(1, 500));
        hp_rect r;
        tu_img_random(&im, tu_range(1, 99));
        if (i % 3 == 0) { /* the whole frame: what the database's fixed normalization reads */
            r.x = r.y = 0;
            r.width = im.w;
            r.height = im.h;
        } else {
            r.width = tu_range(1, im.w + 60);
            r.height = tu_range(1, im.h + 60);
            r.x = tu_range(-30, im.w);
            r.y = tu_range(-30, im.h);
        }
        sample_equals_downscale(&im, tu_range(0, 2), r);
        free(im.px);
    }
}

static void equal_cameras_give_the_identity(void **state)
{
    hp_camera spec, u = test_uvc_camera();
    hp_sampler a, b;
    hp_rect whole = {0, 0, 720, 480}, uwhole = {0, 0, 640, 480};
    hp_mount_correction none = {0, 0, 0};
    (void)state;
    hp_camera_default(&spec);
    assert_int_equal(hp_sampler_identity(&a, &whole, 720, 480), HP_OK);
    assert_int_equal(hp_sampler_make(&b, &spec, &whole, &spec, NULL), HP_OK);
    assert_memory_equal(&a, &b, sizeof a);
    assert_int_equal(hp_sampler_make(&b, &spec, &whole, &spec, &none), HP_OK);
    assert_memory_equal(&a, &b, sizeof a);
    assert_int_equal(hp_sampler_identity(&a, &uwhole, 640, 480), HP_OK);
    assert_int_equal(hp_sampler_make(&b, &u, &uwhole, &u, NULL), HP_OK);
    assert_memory_equal(&a, &b, sizeof a);
}

static void features_through_the_identity(void **state)
{
    hp_params p, q;
    hp_sampler s;
    hp_rect whole = {0, 0, 320, 240};
    size_t n = hp_features_workspace_size(320, 240);
    void *ws = tu_alloc(n);
    int i;
    (void)state;
    hp_params_default(&p);
    p.binarize.method = HP_BINARIZE_FIXED;
    q = p;
    assert_int_equal(hp_sampler_identity(&s, &whole, 320, 240), HP_OK);
    q.sampler = &s;
    tu_seed(4);
    for (i = 0; i < 40; i++) {
        tu_img im = tu_img_new(320, 240);
        hp_frame f;
        hp_features a, b;
        int k, sa, sb;
        tu_img_random(&im, tu_range(20, 80));
        for (k = 0; k < 320 * 240; k++)
            im.px[k] = (uint8_t)(im.px[k] ? 200 : 20);
        assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, im.px, 320 * 240, 320, 240, 320), HP_OK);
        sa = hp_features_extract(&f, &p, ws, n, &a);
        sb = hp_features_extract(&f, &q, ws, n, &b);
        assert_int_equal(sa, sb);
        assert_memory_equal(&a, &b, sizeof a);
        free(im.px);
    }
    /* a table for another frame size is refused */
    whole.width = 321;
    assert_int_equal(hp_sampler_identity(&s, &whole, 321, 240), HP_OK);
    {
        tu_img im = tu_img_new(320, 240);
        hp_frame f;
        hp_features a;
        memset(im.px, 200, 320 * 240);
        assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, im.px, 320 * 240, 320, 240, 320), HP_OK);
        assert_int_equal(hp_features_extract(&f, &q, ws, n, &a), HP_ERR_SIZE);
        free(im.px);
    }
    free(ws);
}

static double det3(const double r[9])
{
    return r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) + r[2] * (r[3] * r[7] - r[4] * r[6]);
}

static void mount_rotation_has_the_spec_signs(void **state)
{
    hp_mount_correction c = {0, 0, 0};
    double r[9];
    int a, b;
    (void)state;
    assert_int_equal(hp_mount_rotation(&c, r), HP_OK);
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++)
            assert_near(r[3 * a + b], a == b, 1e-12);
    /* a rotation: orthonormal rows, determinant 1 */
    c.yaw = 7;
    c.pitch = -4;
    c.roll = 3;
    assert_int_equal(hp_mount_rotation(&c, r), HP_OK);
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++)
            assert_near(r[3 * a] * r[3 * b] + r[3 * a + 1] * r[3 * b + 1] + r[3 * a + 2] * r[3 * b + 2], a == b, 1e-12);
    assert_near(det3(r), 1.0, 1e-12);
    /* pitch +6: the camera looks further down, so what was at the image
     * centre moves up the image (its ray has a negative y in the worn camera) */
    c.yaw = c.roll = 0;
    c.pitch = 6;
    assert_int_equal(hp_mount_rotation(&c, r), HP_OK);
    assert_near(r[5], -sin(6 * 3.14159265358979323846 / 180), 1e-12); /* y of the nominal axis (0, 0, 1) */
    /* roll alone turns about the optical axis: the axis stays put */
    c.pitch = 0;
    c.roll = 10;
    assert_int_equal(hp_mount_rotation(&c, r), HP_OK);
    assert_near(r[8], 1.0, 1e-12);
    assert_near(r[2], 0.0, 1e-12);
    assert_near(r[5], 0.0, 1e-12);
    c.roll = 181;
    assert_int_equal(hp_mount_rotation(&c, r), HP_ERR_PARAM);
    c.roll = 0;
    c.yaw = NAN;
    assert_int_equal(hp_mount_rotation(&c, r), HP_ERR_PARAM);
}

/* Each point of a turned camera's table is the nearest pixel to where the
 * worn camera sees the ray of the database camera's pixel; a ray it sees
 * outside its frame reads the nearest pixel of the frame's border. */
static void turned_camera_table(void **state)
{
    hp_camera spec, u = test_uvc_camera();
    hp_sampler s;
    hp_rect whole = {0, 0, 720, 480};
    hp_mount_correction c = {3, 6, -2};
    double r[9];
    int i, j, outside = 0;
    (void)state;
    hp_camera_default(&spec);
    assert_int_equal(hp_sampler_make(&s, &spec, &whole, &u, &c), HP_OK);
    assert_int_equal(hp_mount_rotation(&c, r), HP_OK);
    assert_int_equal(s.width, 640);
    assert_int_equal(s.height, 480);
    for (j = 0; j < 64; j++)
        for (i = 0; i < 64; i++) {
            int k = 64 * j + i, sx = (int)floor(i * (1.0 / (64.0 / 720.0))), sy = (int)floor(j * (1.0 / (64.0 / 480.0)));
            /* the spec camera's ray of (sx, sy), by its formula */
            double v[3] = {(sx - 359.5) / 360.0, (sy - 239.5) / 360.0, 1.0}, w[3], uv[2];
            int a, x, y;
            for (a = 0; a < 3; a++)
                w[a] = r[3 * a] * v[0] + r[3 * a + 1] * v[1] + r[3 * a + 2] * v[2];
            assert_int_equal(hp_camera_project(&u, w, uv), HP_OK);
            x = (int)floor(uv[0] + 0.5);
            y = (int)floor(uv[1] + 0.5);
            if (x < 0 || x >= 640 || y < 0 || y >= 480) {
                x = x < 0 ? 0 : x >= 640 ? 639 : x;
                y = y < 0 ? 0 : y >= 480 ? 479 : y;
                outside++;
            }
            if (s.x[k] != x || s.y[k] != y)
                fail_msg("point %d,%d: table (%d, %d), expected (%d, %d)", i, j, s.x[k], s.y[k], x, y);
        }
    assert_true(outside > 0 && outside < 4096); /* the 90 deg view is wider than this camera's */
}

/* A database header rendered for camera cam at mount m (a personal
 * database's) over the whole frame. */
static hp_db_header personal_header(const hp_camera *cam, const hp_mount_correction *m)
{
    hp_db_header h;
    hp_db_header_default(&h, 0);
    h.camera = *cam;
    h.frame_width = (uint32_t)cam->width;
    h.frame_height = (uint32_t)cam->height;
    h.mount = *m;
    return h;
}

static void database_sampler_composes_the_mounts(void **state)
{
    hp_camera spec, u = test_uvc_camera();
    hp_mount_correction none = {0, 0, 0}, c = {3, 6, -2}, near = {3.5, 5, -1};
    hp_db_header h;
    hp_rect whole = {0, 0, 720, 480}, uwhole = {0, 0, 640, 480};
    hp_sampler a, b;
    int k, moved = 0;
    (void)state;
    hp_camera_default(&spec);
    /* the spec's database: what hp_sampler_make gives from the spec's camera */
    hp_db_header_default(&h, 0);
    assert_int_equal(hp_sampler_for_db(&a, &h, &u, &c), HP_OK);
    assert_int_equal(hp_sampler_make(&b, &spec, &whole, &u, &c), HP_OK);
    assert_memory_equal(&a, &b, sizeof a);
    /* a personal database rendered for the worn camera at its mount: the identity */
    h = personal_header(&u, &c);
    assert_int_equal(hp_sampler_for_db(&a, &h, &u, &c), HP_OK);
    assert_int_equal(hp_sampler_identity(&b, &uwhole, 640, 480), HP_OK);
    for (k = 0; k < HP_SAMPLER_POINTS; k++)
        if (a.x[k] != b.x[k] || a.y[k] != b.y[k])
            fail_msg("point %d: (%d, %d), the identity reads (%d, %d)", k, a.x[k], a.y[k], b.x[k], b.y[k]);
    /* and worn 1 deg from it, a table that moves points, but little */
    assert_int_equal(hp_sampler_for_db(&a, &h, &u, &near), HP_OK);
    for (k = 0; k < HP_SAMPLER_POINTS; k++) {
        if (a.x[k] < 0 || b.x[k] < 0)
            continue;
        moved += a.x[k] != b.x[k] || a.y[k] != b.y[k];
        assert_true(abs(a.x[k] - b.x[k]) <= 12 && abs(a.y[k] - b.y[k]) <= 12);
    }
    assert_true(moved > 1000);
    /* only the fixed normalization's silhouettes are fixed points */
    h.norm_mode = HP_NORM_SQUARE;
    assert_int_equal(hp_sampler_for_db(&a, &h, &u, &none), HP_ERR_FORMAT);
    h.norm_mode = HP_NORM_FIXED;
    assert_int_equal(hp_sampler_for_db(NULL, &h, &u, &none), HP_ERR_NULL);
    assert_int_equal(hp_sampler_for_db(&a, NULL, &u, &none), HP_ERR_NULL);
    h.mount.roll = 200;
    assert_int_equal(hp_sampler_for_db(&a, &h, &u, &none), HP_ERR_PARAM);
}

/* a frame's mirror image (x -> width - 1 - x) */
static void mirror_px(const uint8_t *in, uint8_t *out, int w, int h)
{
    int x, y;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++)
            out[y * w + x] = in[y * w + (w - 1 - x)];
}

static void left_hand_reads_the_mirror_image(void **state)
{
    hp_db_header h;
    hp_params right, left;
    hp_sampler s;
    size_t n = hp_features_workspace_size(720, 480);
    void *ws = tu_alloc(n);
    uint8_t *flipped = (uint8_t *)malloc(720 * 480);
    int i, posed = 0;
    (void)state;
    hp_db_header_default(&h, 0);
    assert_int_equal(hp_sampler_for_left_hand(&s, &h, NULL, NULL), HP_OK);
    hp_params_default(&right);
    right.binarize.method = HP_BINARIZE_FIXED;
    right.fixed_rect = h.fixed_rect;
    left = right;
    left.sampler = &s;
    tu_seed(29);
    for (i = 0; i < 30; i++) {
        tu_img im = tu_img_new(720, 480);
        hp_frame f, g;
        hp_features a, b;
        int k, sa, sb;
        tu_img_random(&im, tu_range(20, 80));
        for (k = 0; k < 720 * 480; k++)
            im.px[k] = (uint8_t)(im.px[k] ? 200 : 20);
        mirror_px(im.px, flipped, 720, 480);
        assert_int_equal(hp_frame_init(&f, HP_FORMAT_GREY, im.px, 720 * 480, 720, 480, 720), HP_OK);
        assert_int_equal(hp_frame_init(&g, HP_FORMAT_GREY, flipped, 720 * 480, 720, 480, 720), HP_OK);
        sa = hp_features_extract(&g, &right, ws, n, &a); /* the mirror image, as a right hand's */
        sb = hp_features_extract(&f, &left, ws, n, &b);  /* the frame, as a left hand's */
        assert_int_equal(sa, sb);
        if (sa == HP_OK) {
            posed++;
            assert_memory_equal(&a.silhouette, &b.silhouette, sizeof a.silhouette);
            assert_memory_equal(&a.ridge, &b.ridge, sizeof a.ridge);
            assert_memory_equal(a.hlac, b.hlac, sizeof a.hlac);
        }
        free(im.px);
    }
    assert_true(posed > 20);
    free(flipped);
    free(ws);
}

/* Through another camera (off-centre, with tangential distortion): each
 * point reads where that camera sees the mirror image of the database
 * camera's ray for it. */
static void left_hand_through_another_camera(void **state)
{
    hp_camera spec, u = test_uvc_camera();
    hp_db_header h;
    hp_sampler s, id;
    hp_rect view;
    int k, checked = 0;
    (void)state;
    u.k[3] = 0.004; /* p2: the term a mirror changes */
    hp_camera_default(&spec);
    hp_db_header_default(&h, 0);
    hp_sampler_db_view(&h, &view);
    assert_int_equal(hp_sampler_identity(&id, &view, 720, 480), HP_OK);
    assert_int_equal(hp_sampler_for_left_hand(&s, &h, &u, NULL), HP_OK);
    for (k = 0; k < HP_SAMPLER_POINTS; k++) {
        double uv[2] = {id.x[k], id.y[k]}, ray[3], p[3], got[2];
        if (id.x[k] < 0 || hp_camera_unproject(&spec, uv, ray) != HP_OK)
            continue;
        p[0] = -ray[0];
        p[1] = ray[1];
        p[2] = ray[2];
        if (hp_camera_project(&u, p, got) != HP_OK || got[0] < 2 || got[0] > u.width - 3 || got[1] < 2 ||
            got[1] > u.height - 3)
            continue;
        checked++;
        if (fabs(s.x[k] - got[0]) > 1.0 || fabs(s.y[k] - got[1]) > 1.0)
            fail_msg("point %d reads (%d, %d); the mirrored ray is seen at (%.2f, %.2f)", k, s.x[k], s.y[k], got[0],
                     got[1]);
    }
    assert_true(checked > 2000);
    assert_int_equal(hp_sampler_for_left_hand(NULL, &h, &u, NULL), HP_ERR_NULL);
    h.norm_mode = HP_NORM_SQUARE;
    assert_int_equal(hp_sampler_for_left_hand(&s, &h, NULL, NULL), HP_ERR_FORMAT);
    assert_int_equal(hp_sampler_for_left_hand(&s, &h, &u, NULL), HP_ERR_FORMAT);
}

static void bad_arguments_are_refused(void **state)
{
    hp_sampler s;
    hp_camera spec, bad;
    hp_rect whole = {0, 0, 720, 480}, empty = {0, 0, 0, 480};
    tu_img im = tu_img_new(720, 480);
    tu_mask m;
    hp_bitmap64 out;
    (void)state;
    hp_camera_default(&spec);
    assert_int_equal(hp_sampler_identity(NULL, &whole, 720, 480), HP_ERR_NULL);
    assert_int_equal(hp_sampler_identity(&s, NULL, 720, 480), HP_ERR_NULL);
    assert_int_equal(hp_sampler_identity(&s, &whole, 0, 480), HP_ERR_SIZE);
    assert_int_equal(hp_sampler_identity(&s, &whole, HP_CONFIG_MAX_WIDTH + 1, 480), HP_ERR_TOO_LARGE);
    assert_int_equal(hp_sampler_identity(&s, &empty, 720, 480), HP_ERR_PARAM);
    assert_int_equal(hp_sampler_make(&s, NULL, &whole, &spec, NULL), HP_ERR_NULL);
    bad = spec;
    bad.fx = -1;
    assert_int_equal(hp_sampler_make(&s, &spec, &whole, &bad, NULL), HP_ERR_PARAM);
    m = tu_mask_from(&im, 0);
    assert_int_equal(hp_sampler_identity(&s, &whole, 720, 480), HP_OK);
    assert_int_equal(hp_sample(NULL, &s, &out), HP_ERR_NULL);
    assert_int_equal(hp_sample(&m.m, NULL, &out), HP_ERR_NULL);
    assert_int_equal(hp_sample(&m.m, &s, NULL), HP_ERR_NULL);
    s.x[100] = 720; /* a damaged table never reads outside the mask */
    assert_int_equal(hp_sample(&m.m, &s, &out), HP_ERR_PARAM);
    s.x[100] = -1; /* half outside */
    assert_int_equal(hp_sample(&m.m, &s, &out), HP_ERR_PARAM);
    s.x[100] = 5;
    s.y[100] = 480;
    assert_int_equal(hp_sample(&m.m, &s, &out), HP_ERR_PARAM);
    s.y[100] = 5;
    s.width = 640;
    assert_int_equal(hp_sample(&m.m, &s, &out), HP_ERR_SIZE);
    free(m.buf);
    free(im.px);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(identity_is_the_downscale),
        cmocka_unit_test(equal_cameras_give_the_identity),
        cmocka_unit_test(features_through_the_identity),
        cmocka_unit_test(mount_rotation_has_the_spec_signs),
        cmocka_unit_test(turned_camera_table),
        cmocka_unit_test(database_sampler_composes_the_mounts),
        cmocka_unit_test(left_hand_reads_the_mirror_image),
        cmocka_unit_test(left_hand_through_another_camera),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
