/* test_calibrate.c - the operator's calibration (hp_calibrate_*): every
 * argument checked; a recording of the database's own flat-hand view,
 * which must give no correction at all, its entry and a zero residual;
 * the refusal of a recording with no still hand or a slowly drifting
 * one, a still hand under sensor noise accepted; an atlas of 308 flat
 * views read whole; a workspace moved
 * between calls. The fit on rendered hands of every family, worn turned,
 * is tests/e2e/test_hp_calibrate.py's. */
#include "db_util.h"
#include "synth.h"

#define W 720
#define H 480
#define OTHERS 15

typedef struct {
    uint8_t *pix;                    /* a grey frame: the synthetic hand, shifted */
    hp_frame f;
} frame_t;

static void frame_make(frame_t *fr, int shift)
{
    int x, y;
    fr->pix = (uint8_t *)tu_alloc((size_t)W * H);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            fr->pix[(size_t)y * W + (size_t)x] = synth_hand_at(x - shift, y, W, H) ? 200 : 30;
    assert_int_equal(hp_frame_init(&fr->f, HP_FORMAT_GREY, fr->pix, (size_t)W * H, W, H, W), HP_OK);
}

/* A database of OTHERS + 1 + others entries: entry own is the frame's
 * own view through the spec camera as the calibration reads it, the first
 * flats entries have the flat hand's joints (the rest's hand-like
 * silhouettes: an atlas of other hands' flat views), the others are bent
 * 50 deg everywhere. */
static tdb flat_db_of(const hp_frame *f, int others, int flats, int own)
{
    static hp_sampler plain;
    hp_db_header h;
    hp_db_source src;
    hp_params p;
    hp_features ft;
    tdb t = tdb_make_parts((uint32_t)(OTHERS + 1 + others), 5, 0, NULL);
    size_t n = hp_features_workspace_size(W, H);
    void *ws = tu_alloc(n);
    int j;
    hp_db_header_default(&h, t.n);
    assert_int_equal(hp_sampler_for_db(&plain, &h, &h.camera, NULL), HP_OK);
    hp_params_default(&p);
    p.sampler = &plain;
    assert_int_equal(hp_features_extract(f, &p, ws, n, &ft), HP_OK);
    t.sil[own] = ft.silhouette;
    t.ridge[own] = ft.ridge;
    memcpy(t.hlac + (size_t)own * HP_HLAC_SIZE, ft.hlac, HP_HLAC_SIZE);
    for (j = 0; j < HP_JOINTS * (int)t.n; j++)
        t.joints[j] = 5000; /* the others bent 50 deg everywhere */
    for (j = 0; j < HP_JOINTS * flats; j++)
        t.joints[j] = (int16_t)(j % HP_JOINTS == 1 ? 1500 : 0); /* the spec's flat hand */
    src = tdb_source(&t);
    assert_int_equal(hp_db_write(t.buf, t.size, &h, &src), HP_OK);
    assert_int_equal(hp_db_open(&t.db, t.buf, t.size, 0), HP_OK);
    free(ws);
    return t;
}

/* Entry 0 the frame's own view, the only flat hand; OTHERS bent hands. */
static tdb flat_db(const hp_frame *f)
{
    return flat_db_of(f, 0, 1, 0);
}

static void *workspace(size_t *size, int frames)
{
    *size = hp_calibrate_workspace_size(W, H, HP_FORMAT_GREY, frames);
    assert_true(*size > 0);
    return tu_alloc(*size);
}

static void test_workspace_size(void **state)
{
    size_t one = hp_calibrate_workspace_size(W, H, HP_FORMAT_GREY, 1),
           ninety = hp_calibrate_workspace_size(W, H, HP_FORMAT_GREY, 90);
    (void)state;
    assert_int_equal(hp_calibrate_workspace_size(0, H, HP_FORMAT_GREY, 90), 0);
    assert_int_equal(hp_calibrate_workspace_size(W, HP_CONFIG_MAX_HEIGHT + 1, HP_FORMAT_GREY, 90), 0);
    assert_int_equal(hp_calibrate_workspace_size(W, H, (hp_format)99, 90), 0);
    assert_int_equal(hp_calibrate_workspace_size(W, H, HP_FORMAT_GREY, 0), 0);
    assert_int_equal(hp_calibrate_workspace_size(W, H, HP_FORMAT_GREY, HP_CALIBRATE_MAX_FRAMES + 1), 0);
    /* four masks a frame at least, and the kept frames' pixels */
    assert_true(ninety - one >= 89 * 4 * hp_mask_size(W, H) + 47 * (size_t)W * H);
    assert_true(hp_calibrate_workspace_size(W, H, HP_FORMAT_RGB24, 90) - ninety >= 48 * 2 * (size_t)W * H);
}

static void test_begin_checks(void **state)
{
    hp_camera cam, bad;
    size_t size;
    uint8_t *ws = (uint8_t *)workspace(&size, 30);
    (void)state;
    hp_camera_default(&cam);
    bad = cam;
    bad.fx = -1;
    assert_int_equal(hp_calibrate_begin(NULL, size, &cam, HP_FORMAT_GREY, 30), HP_ERR_NULL);
    assert_int_equal(hp_calibrate_begin(ws, size, NULL, HP_FORMAT_GREY, 30), HP_ERR_NULL);
    assert_int_equal(hp_calibrate_begin(ws + 4, size - 8, &cam, HP_FORMAT_GREY, 30), HP_ERR_ALIGN);
    assert_int_equal(hp_calibrate_begin(ws, size - 1, &cam, HP_FORMAT_GREY, 30), HP_ERR_BUFFER);
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, HP_FORMAT_GREY, 0), HP_ERR_PARAM);
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, (hp_format)99, 30), HP_ERR_FORMAT);
    assert_int_equal(hp_calibrate_begin(ws, size, &bad, HP_FORMAT_GREY, 30), hp_camera_check(&bad));
    /* a workspace never begun is refused by every other call */
    memset(ws, 0, size);
    assert_int_equal(hp_calibrate_frames(ws, size), HP_ERR_PARAM);
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, HP_FORMAT_GREY, 30), HP_OK);
    assert_int_equal(hp_calibrate_frames(ws, size), 0);
    free(ws);
}

static void test_add_checks(void **state)
{
    hp_camera cam;
    frame_t fr;
    hp_frame small, rgb;
    static uint8_t rgbpix[W * H * 3];
    size_t size;
    void *ws = workspace(&size, 2);
    int i;
    (void)state;
    hp_camera_default(&cam);
    frame_make(&fr, 0);
    assert_int_equal(hp_frame_init(&small, HP_FORMAT_GREY, fr.pix, (size_t)W * H, W / 2, H / 2, W / 2), HP_OK);
    assert_int_equal(hp_frame_init(&rgb, HP_FORMAT_RGB24, rgbpix, sizeof rgbpix, W, H, W * 3), HP_OK);
    assert_int_equal(hp_calibrate_add(ws, size, NULL, &fr.f), HP_ERR_PARAM); /* not begun */
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, HP_FORMAT_GREY, 2), HP_OK);
    assert_int_equal(hp_calibrate_add(ws, size, NULL, NULL), HP_ERR_NULL);
    assert_int_equal(hp_calibrate_add(ws, size, NULL, &small), HP_ERR_SIZE);
    assert_int_equal(hp_calibrate_add(ws, size, NULL, &rgb), HP_ERR_FORMAT);
    assert_int_equal(hp_calibrate_add(ws, size - 1, NULL, &fr.f), HP_ERR_BUFFER);
    for (i = 0; i < 2; i++)
        assert_int_equal(hp_calibrate_add(ws, size, NULL, &fr.f), HP_OK);
    assert_int_equal(hp_calibrate_add(ws, size, NULL, &fr.f), HP_ERR_BUFFER); /* full: not added */
    assert_int_equal(hp_calibrate_frames(ws, size), 2);
    free(fr.pix);
    free(ws);
}

static void test_own_view_needs_no_correction(void **state)
{
    hp_camera cam;
    hp_calibration out, again;
    frame_t fr;
    tdb t;
    char why[600];
    size_t size;
    void *ws = workspace(&size, 40), *moved;
    int i;
    (void)state;
    hp_camera_default(&cam);
    frame_make(&fr, 0);
    t = flat_db(&fr.f);
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, HP_FORMAT_GREY, 40), HP_OK);
    for (i = 0; i < 30; i++)
        assert_int_equal(hp_calibrate_add(ws, size, NULL, &fr.f), HP_OK);
    assert_int_equal(hp_calibrate_fit(ws, size, &t.db, 0, &out, why, sizeof why), HP_OK);
    assert_true(out.mount.yaw == 0 && out.mount.pitch == 0 && out.mount.roll == 0);
    assert_true(out.residual == 0);
    assert_int_equal(out.first_frame, 0);
    assert_int_equal(out.frames, 30);
    assert_int_equal(out.hand_entry, 0);
    assert_int_equal(out.references, 1); /* the exact flat hand alone */
    assert_int_equal(out.has_skin, 0);   /* a grey recording: no colour */
    assert_null(out.skin_note);
    assert_null(out.edge);
    assert_memory_equal(out.database, t.db.header.build_id, 16);
    /* the workspace holds no pointer: moved, it fits the same */
    moved = tu_alloc(size);
    memcpy(moved, ws, size);
    memset(ws, 0xa5, size);
    assert_int_equal(hp_calibrate_fit(moved, size, &t.db, HP_CALIBRATE_NO_SKIN, &again, NULL, 0), HP_OK);
    assert_true(again.mount.yaw == 0 && again.mount.pitch == 0 && again.mount.roll == 0 && again.frames == 30);
    assert_int_equal(hp_calibrate_fit(moved, size, &t.db, 4u, &again, why, sizeof why), HP_ERR_PARAM);
    assert_int_equal(hp_calibrate_fit(moved, size, NULL, 0, &again, why, sizeof why), HP_ERR_NULL);
    assert_int_equal(hp_calibrate_fit(moved, size, &t.db, 0, NULL, why, sizeof why), HP_ERR_NULL);
    assert_int_equal(hp_calibrate_fit(moved, size, &t.db, 0, &again, NULL, sizeof why), HP_ERR_NULL);
    free(moved);
    free(ws);
    free(fr.pix);
    tdb_free(&t);
}

/* A recording of 30 frames of the hand moved step px a frame (from
 * -15 steps) is refused as having no still flat hand; the refusal fits
 * in a short buffer, cut and terminated. */
static void refused_moving(int step)
{
    hp_camera cam;
    hp_calibration out;
    frame_t still, fr;
    tdb t;
    char why[600];
    size_t size;
    void *ws = workspace(&size, 40);
    int i;
    hp_camera_default(&cam);
    frame_make(&still, 0);
    t = flat_db(&still.f);
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, HP_FORMAT_GREY, 40), HP_OK);
    for (i = 0; i < 30; i++) {
        frame_make(&fr, step * (i - 15));
        assert_int_equal(hp_calibrate_add(ws, size, NULL, &fr.f), HP_OK);
        free(fr.pix);
    }
    assert_int_equal(hp_calibrate_fit(ws, size, &t.db, 0, &out, why, sizeof why), HP_ERR_RECORDING);
    assert_non_null(strstr(why, "no still flat hand"));
    assert_int_equal(hp_calibrate_fit(ws, size, &t.db, 0, &out, why, 8), HP_ERR_RECORDING);
    assert_int_equal(strlen(why), 7);
    free(ws);
    free(still.pix);
    tdb_free(&t);
}

/* the hand moves 12 px a frame: never still */
static void test_no_still_hand_is_refused(void **state)
{
    (void)state;
    refused_moving(12);
}

/* A hand drifting a quarter of a silhouette pixel a frame (3 px of the
 * frame) is not still: by the fifth frame it is more than a pixel away
 * from the stretch's first. */
static void test_a_slow_drift_is_not_still(void **state)
{
    (void)state;
    refused_moving(3);
}

/* An atlas of 308 flat views (the default database's) is read whole:
 * the operator's own view as its last is matched. */
static void test_every_flat_view_is_read(void **state)
{
    enum { FLATS = 308 };
    hp_camera cam;
    hp_calibration out;
    frame_t fr;
    tdb t;
    char why[600];
    size_t size;
    void *ws = workspace(&size, 40);
    int i;
    (void)state;
    assert_true(FLATS <= HP_CALIBRATE_MAX_VIEWS);
    hp_camera_default(&cam);
    frame_make(&fr, 0);
    t = flat_db_of(&fr.f, FLATS, FLATS, FLATS - 1);
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, HP_FORMAT_GREY, 40), HP_OK);
    for (i = 0; i < 30; i++)
        assert_int_equal(hp_calibrate_add(ws, size, NULL, &fr.f), HP_OK);
    assert_int_equal(hp_calibrate_fit(ws, size, &t.db, HP_CALIBRATE_NO_SKIN, &out, why, sizeof why), HP_OK);
    assert_int_equal(out.hand_entry, FLATS - 1);
    assert_true(out.residual == 0);
    assert_true(out.mount.yaw == 0 && out.mount.pitch == 0 && out.mount.roll == 0);
    free(ws);
    free(fr.pix);
    tdb_free(&t);
}

/* A still hand whose pixels sensor noise breaks differently in every
 * frame (holes at 3 % of the hand's pixels, no majority filter to mend
 * them) is still: the holes differ frame to frame by more than the 1 % a
 * still frame may, but each is within a pixel of the other frame's hand. */
static void test_a_still_hand_under_noise_is_still(void **state)
{
    hp_camera cam;
    hp_calibration out;
    hp_params p;
    frame_t fr;
    tdb t;
    char why[600];
    size_t size, k;
    void *ws = workspace(&size, 40);
    uint32_t seed = 12345u;
    int i;
    (void)state;
    hp_camera_default(&cam);
    hp_params_default(&p);
    p.majority = 0;
    frame_make(&fr, 0);
    t = flat_db(&fr.f);
    free(fr.pix);
    assert_int_equal(hp_calibrate_begin(ws, size, &cam, HP_FORMAT_GREY, 40), HP_OK);
    for (i = 0; i < 30; i++) {
        frame_make(&fr, 0);
        for (k = 0; k < (size_t)W * H; k++) {
            seed = seed * 1664525u + 1013904223u;
            if (fr.pix[k] == 200 && (seed >> 8) % 100 < 3)
                fr.pix[k] = 30;
        }
        assert_int_equal(hp_calibrate_add(ws, size, &p, &fr.f), HP_OK);
        free(fr.pix);
    }
    assert_int_equal(hp_calibrate_fit(ws, size, &t.db, 0, &out, why, sizeof why), HP_OK);
    assert_int_equal(out.first_frame, 0);
    assert_int_equal(out.frames, 30);
    assert_true(fabs(out.mount.yaw) <= 1 && fabs(out.mount.pitch) <= 1 && fabs(out.mount.roll) <= 1);
    free(ws);
    tdb_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_workspace_size),
        cmocka_unit_test(test_begin_checks),
        cmocka_unit_test(test_add_checks),
        cmocka_unit_test(test_own_view_needs_no_correction),
        cmocka_unit_test(test_no_still_hand_is_refused),
        cmocka_unit_test(test_a_still_hand_under_noise_is_still),
        cmocka_unit_test(test_every_flat_view_is_read),
        cmocka_unit_test(test_a_slow_drift_is_not_still),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
