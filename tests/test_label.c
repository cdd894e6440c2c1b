/* test_label.c - largest 8-connected component (and, for hp_label_hand,
 * the large regions touching the left, right or bottom edge) against a
 * flood-fill reference, on crafted and random masks of many widths and
 * strides. */
#include "test_util.h"

typedef struct {
    hp_region r;
    int count;
    tu_img keep;
} ref_result;

/* Flood fill every component in raster order; keep the first largest, and
 * with edge_min > 0 every component of >= edge_min pixels with a pixel in
 * the first or last column or the last row. */
static ref_result ref_label(const tu_img *im, int edge_min)
{
    ref_result res;
    size_t np = (size_t)im->w * (size_t)im->h;
    int *lab = (int *)calloc(np, sizeof(int));
    int *stack = (int *)malloc(np * sizeof(int) + sizeof(int));
    int *areas = (int *)calloc(np + 2, sizeof(int)), *edge = (int *)calloc(np + 2, sizeof(int));
    int x, y, best_lab = 0, best_area = 0, next = 0;
    memset(&res, 0, sizeof res);
    res.keep = tu_img_new(im->w, im->h);
    for (y = 0; y < im->h; y++)
        for (x = 0; x < im->w; x++) {
            int sp = 0, area = 0, x0 = x, x1 = x, y0 = y, y1 = y;
            if (!tu_px(im, x, y) || lab[y * im->w + x])
                continue;
            next++;
            lab[y * im->w + x] = next;
            stack[sp++] = y * im->w + x;
            while (sp) {
                int p = stack[--sp], px = p % im->w, py = p / im->w, dx, dy;
                area++;
                if (px == 0 || px == im->w - 1 || py == im->h - 1)
                    edge[next] = 1;
                if (px < x0) x0 = px;
                if (px > x1) x1 = px;
                if (py > y1) y1 = py;
                for (dy = -1; dy <= 1; dy++)
                    for (dx = -1; dx <= 1; dx++) {
                        int qx = px + dx, qy = py + dy;
                        if (tu_px(im, qx, qy) && !lab[qy * im->w + qx]) {
                            lab[qy * im->w + qx] = next;
                            stack[sp++] = qy * im->w + qx;
                        }
                    }
            }
            areas[next] = area;
            if (area > best_area) {
                best_area = area;
                best_lab = next;
                res.r.x = x0;
                res.r.y = y0;
                res.r.width = x1 - x0 + 1;
                res.r.height = y1 - y0 + 1;
                res.r.area = area;
                res.r.first_x = x;
                res.r.first_y = y;
            }
        }
    for (x = 0; x < im->w * im->h; x++)
        res.keep.px[x] = (uint8_t)(best_lab && (lab[x] == best_lab ||
                                                (lab[x] && edge_min > 0 && areas[lab[x]] >= edge_min && edge[lab[x]])));
    res.count = next;
    free(lab);
    free(stack);
    free(areas);
    free(edge);
    return res;
}

/* edge_min < 0: hp_label_largest; else hp_label_hand(edge_min). */
static void check_image_edges(const tu_img *im, int extra_words, int in_place, int edge_min)
{
    ref_result want = ref_label(im, edge_min);
    tu_mask in = tu_mask_from(im, extra_words);
    tu_img got = tu_img_new(im->w, im->h);
    size_t ws_size = hp_label_workspace_size(im->w, im->h);
    void *ws = tu_alloc(ws_size);
    hp_mask outm;
    void *outbuf = NULL;
    hp_region r;
    int count = -1;

    if (in_place) {
        outm = in.m;
    } else {
        size_t n = hp_mask_size(im->w, im->h);
        outbuf = tu_alloc(n);
        memset(outbuf, 0xff, n); /* stale contents must be cleared */
        assert_int_equal(hp_mask_init(&outm, outbuf, n, im->w, im->h), HP_OK);
    }
    if (edge_min < 0)
        assert_int_equal(hp_label_largest(&in.m, &outm, ws, ws_size, &r, &count), HP_OK);
    else
        assert_int_equal(hp_label_hand(&in.m, &outm, ws, ws_size, edge_min, &r, &count), HP_OK);
    assert_int_equal(count, want.count);
    assert_int_equal(r.area, want.r.area);
    if (want.r.area) {
        assert_int_equal(r.x, want.r.x);
        assert_int_equal(r.y, want.r.y);
        assert_int_equal(r.width, want.r.width);
        assert_int_equal(r.height, want.r.height);
        assert_int_equal(r.first_x, want.r.first_x);
        assert_int_equal(r.first_y, want.r.first_y);
    }
    tu_mask_to(&outm, &got);
    assert_memory_equal(got.px, want.keep.px, (size_t)im->w * (size_t)im->h);
    /* padding bits stay zero */
    if (im->w % 64) {
        int y;
        for (y = 0; y < im->h; y++)
            assert_int_equal(outm.words[(size_t)y * (size_t)outm.stride_words + (size_t)(im->w / 64)] >> (im->w % 64), 0);
    }
    free(ws);
    free(outbuf);
    free(in.buf);
    free(got.px);
    free(want.keep.px);
}

static void check_image(const tu_img *im, int extra_words, int in_place)
{
    check_image_edges(im, extra_words, in_place, -1);
}

static void crafted_masks(void **state)
{
    tu_img im;
    int x, y;
    (void)state;
    im = tu_img_new(1, 1); /* empty, one pixel */
    check_image(&im, 0, 0);
    im.px[0] = 1;
    check_image(&im, 0, 0);
    free(im.px);
    im = tu_img_new(130, 5); /* full, wider than two words */
    memset(im.px, 1, 130 * 5);
    check_image(&im, 1, 0);
    free(im.px);
    im = tu_img_new(100, 100); /* diagonal chains are one component */
    for (x = 0; x < 100; x++) {
        im.px[x * 100 + x] = 1;
        im.px[x * 100 + 99 - x] = 1;
    }
    check_image(&im, 0, 1);
    free(im.px);
    im = tu_img_new(200, 150); /* rings nested, and a spot inside */
    for (y = 0; y < 150; y++)
        for (x = 0; x < 200; x++) {
            int d = (x - 100) * (x - 100) + (y - 75) * (y - 75);
            im.px[y * 200 + x] = (uint8_t)((d >= 60 * 60 && d <= 65 * 65) || (d >= 30 * 30 && d <= 31 * 31) || d < 9);
        }
    check_image(&im, 3, 0);
    free(im.px);
    im = tu_img_new(70, 20); /* two equal areas: the first in raster order wins */
    for (y = 2; y < 6; y++)
        for (x = 40; x < 44; x++)
            im.px[y * 70 + x] = 1;
    for (y = 8; y < 12; y++)
        for (x = 2; x < 6; x++)
            im.px[y * 70 + x] = 1;
    check_image(&im, 0, 0);
    free(im.px);
    im = tu_img_new(128, 3); /* runs crossing word boundaries, touching diagonally */
    for (x = 60; x < 68; x++)
        im.px[x] = 1;
    im.px[128 + 68] = 1;
    im.px[256 + 69] = 1;
    im.px[256 + 127] = 1;
    check_image(&im, 0, 0);
    free(im.px);
}

static void random_masks(void **state)
{
    int i;
    (void)state;
    tu_seed(2024);
    for (i = 0; i < 1500; i++) {
        tu_img im = tu_img_new(tu_range(1, 300), tu_range(1, 80));
        tu_img_random(&im, tu_range(0, 100));
        check_image(&im, tu_range(0, 2), i & 1);
        free(im.px);
    }
}

static void edge_regions_are_kept_with_the_largest(void **state)
{
    int i, x, y;
    tu_img im = tu_img_new(200, 60);
    tu_mask in;
    void *ws = tu_alloc(hp_label_workspace_size(200, 60));
    hp_region r;
    (void)state;
    /* crafted: the palm in the middle, a thumb blob in the bottom-left
     * corner (kept), a blob at the top edge (not kept), a small blob on the
     * right edge (below the area) */
    for (y = 10; y < 60; y++)
        for (x = 60; x < 140; x++)
            im.px[y * im.w + x] = 1;
    for (y = 40; y < 60; y++)
        for (x = 0; x < 20; x++)
            im.px[y * im.w + x] = 1;
    for (y = 0; y < 5; y++)
        for (x = 150; x < 190; x++)
            im.px[y * im.w + x] = 1;
    for (y = 20; y < 25; y++)
        for (x = 195; x < 200; x++)
            im.px[y * im.w + x] = 1;
    check_image_edges(&im, 0, 0, 100);
    check_image_edges(&im, 1, 1, 26); /* the small right blob (25 pixels) is still below */
    check_image_edges(&im, 0, 0, 25); /* and now kept */
    check_image_edges(&im, 0, 0, 0);  /* 0: the largest only */
    in = tu_mask_from(&im, 0);
    assert_int_equal(hp_label_hand(&in.m, &in.m, ws, hp_label_workspace_size(200, 60), 100, &r, NULL), HP_OK);
    assert_int_equal(r.area, 80 * 50); /* the region reported is the largest */
    assert_int_equal(hp_label_hand(&in.m, &in.m, ws, hp_label_workspace_size(200, 60), -1, &r, NULL), HP_ERR_PARAM);
    free(in.buf);
    free(ws);
    free(im.px);
    tu_seed(77);
    for (i = 0; i < 800; i++) {
        tu_img rim = tu_img_new(tu_range(1, 300), tu_range(1, 80));
        tu_img_random(&rim, tu_range(0, 100));
        check_image_edges(&rim, tu_range(0, 2), i & 1, tu_range(0, 60));
        free(rim.px);
    }
}

static void workspace_size_is_bounded_by_frame(void **state)
{
    (void)state;
    assert_true(hp_label_workspace_size(720, 480) > 0);
    /* 20 bytes per possible run, at most one run per two pixels */
    assert_true(hp_label_workspace_size(720, 480) <= 720u * 480u * 10u + 4u * 481u + 8u);
    assert_true(hp_label_workspace_size(720, 480) > hp_label_workspace_size(720, 479));
    assert_int_equal(hp_label_workspace_size(0, 10), 0);
    assert_int_equal(hp_label_workspace_size(10, -1), 0);
    assert_int_equal(hp_label_workspace_size(HP_CONFIG_MAX_WIDTH + 1, 10), 0);
}

static void bad_arguments_are_refused(void **state)
{
    tu_img im = tu_img_new(70, 10);
    tu_mask in = tu_mask_from(&im, 0), other;
    size_t n = hp_label_workspace_size(70, 10);
    uint8_t *ws = (uint8_t *)tu_alloc(n + 8);
    hp_region r;
    tu_img small = tu_img_new(69, 10);
    (void)state;
    other = tu_mask_from(&small, 0);
    assert_int_equal(hp_label_largest(NULL, &in.m, ws, n, &r, NULL), HP_ERR_NULL);
    assert_int_equal(hp_label_largest(&in.m, NULL, ws, n, &r, NULL), HP_ERR_NULL);
    assert_int_equal(hp_label_largest(&in.m, &in.m, NULL, n, &r, NULL), HP_ERR_NULL);
    assert_int_equal(hp_label_largest(&in.m, &in.m, ws, n, NULL, NULL), HP_ERR_NULL);
    assert_int_equal(hp_label_largest(&in.m, &in.m, ws, n - 1, &r, NULL), HP_ERR_BUFFER);
    assert_int_equal(hp_label_largest(&in.m, &in.m, ws + 4, n, &r, NULL), HP_ERR_ALIGN);
    assert_int_equal(hp_label_largest(&in.m, &other.m, ws, n, &r, NULL), HP_ERR_SIZE);
    in.m.stride_words = 1;
    assert_int_equal(hp_label_largest(&in.m, &in.m, ws, n, &r, NULL), HP_ERR_STRIDE);
    in.m.stride_words = 2;
    in.m.width = -3;
    assert_int_equal(hp_label_largest(&in.m, &in.m, ws, n, &r, NULL), HP_ERR_SIZE);
    free(ws);
    free(in.buf);
    free(other.buf);
    free(im.px);
    free(small.px);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(crafted_masks),
        cmocka_unit_test(random_masks),
        cmocka_unit_test(edge_regions_are_kept_with_the_largest),
        cmocka_unit_test(workspace_size_is_bounded_by_frame),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
