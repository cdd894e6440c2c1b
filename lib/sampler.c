/* sampler.c - the 64x64 silhouette as 4,096 fixed points of the camera's
 * frame, one source pixel per silhouette pixel.
 *
 * With the whole-frame (fixed) normalization the downscale reads the same
 * 4,096 pixels of every frame. A table of them can as well read the
 * pixels of another camera, or of the same camera worn turned: silhouette
 * pixel (i, j) reads the database camera's pixel the downscale would read,
 * that pixel's ray (hp_camera_unproject), turned into the worn camera's
 * axes by the mount correction, projected by the worn camera's model, and
 * rounded to the nearest pixel. A ray that misses the worn camera's frame
 * reads background. A pure rotation about the optical centre moves no
 * point of view, so for it the table is exact up to that rounding; an
 * offset of the centre is not a warp and is not corrected here.
 *
 * Making a table costs 4,096 model evaluations (double, once); reading
 * through it costs one bit test per silhouette pixel, as the downscale.
 */
#include <math.h>
#include <string.h>

#include "hp_internal.h"

#define PI 3.14159265358979323846

static int rect_ok(const hp_rect *r)
{
    return r->width > 0 && r->height > 0 && r->width <= 4 * HP_CONFIG_MAX_WIDTH &&
           r->height <= 4 * HP_CONFIG_MAX_HEIGHT && r->x >= -4 * HP_CONFIG_MAX_WIDTH &&
           r->x <= 4 * HP_CONFIG_MAX_WIDTH && r->y >= -4 * HP_CONFIG_MAX_HEIGHT && r->y <= 4 * HP_CONFIG_MAX_HEIGHT;
}

/* The pixel of src the downscale reads for silhouette pixel (i, j). */
static void src_pixel(const hp_rect *src, int i, int j, int *x, int *y)
{
    double ifx = 1.0 / ((double)HP_SIL_SIZE / (double)src->width);
    double ify = 1.0 / ((double)HP_SIL_SIZE / (double)src->height);
    *x = src->x + hp_nn_index(i, ifx, src->width);
    *y = src->y + hp_nn_index(j, ify, src->height);
}

int hp_sampler_identity(hp_sampler *s, const hp_rect *src, int width, int height)
{
    int i, j;
    if (!s || !src)
        return HP_ERR_NULL;
    if (!hp_dims_ok(width, height))
        return HP_ERR_SIZE;
    if (!hp_dims_in_range(width, height))
        return HP_ERR_TOO_LARGE;
    if (!rect_ok(src))
        return HP_ERR_PARAM;
    s->width = width;
    s->height = height;
    for (j = 0; j < HP_SIL_SIZE; j++)
        for (i = 0; i < HP_SIL_SIZE; i++) {
            int x, y, k = j * HP_SIL_SIZE + i;
            src_pixel(src, i, j, &x, &y);
            if (x < 0 || x >= width || y < 0 || y >= height)
                x = y = -1;
            s->x[k] = (int16_t)x;
            s->y[k] = (int16_t)y;
        }
    return HP_OK;
}

/* Rotation about the unit axis a by deg, right-handed (db_tools' hm.rot). */
static void rot(const double a[3], double deg, double m[9])
{
    double r = deg * PI / 180.0, c = cos(r), s = sin(r), t = 1 - c, x = a[0], y = a[1], z = a[2];
    m[0] = t * x * x + c;
    m[1] = t * x * y - s * z;
    m[2] = t * x * z + s * y;
    m[3] = t * x * y + s * z;
    m[4] = t * y * y + c;
    m[5] = t * y * z - s * x;
    m[6] = t * x * z - s * y;
    m[7] = t * y * z + s * x;
    m[8] = t * z * z + c;
}

static void apply(const double m[9], const double v[3], double out[3])
{
    double r[3];
    r[0] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
    r[1] = m[3] * v[0] + m[4] * v[1] + m[5] * v[2];
    r[2] = m[6] * v[0] + m[7] * v[1] + m[8] * v[2];
    memcpy(out, r, sizeof r);
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The camera's axes in H after the spec's nominal mount turned by c:
 * yaw about H's +z, then pitch about the resulting image right (positive
 * looks further down), then roll about the resulting optical axis. */
static void mount_axes(const hp_mount_correction *c, double right[3], double down[3], double fwd[3])
{
    static const double z[3] = {0, 0, 1};
    double m[9];
    fwd[0] = cos(40.0 * PI / 180.0);
    fwd[1] = 0;
    fwd[2] = -sin(40.0 * PI / 180.0);
    right[0] = 0;
    right[1] = -1;
    right[2] = 0;
    rot(z, c->yaw, m);
    apply(m, fwd, fwd);
    apply(m, right, right);
    rot(right, -c->pitch, m);
    apply(m, fwd, fwd);
    rot(fwd, c->roll, m);
    apply(m, right, right);
    cross(fwd, right, down);
}

int hp_mount_rotation(const hp_mount_correction *c, double r[9])
{
    static const hp_mount_correction none = {0, 0, 0};
    double n[3][3], w[3][3];
    int a, b;
    if (!c || !r)
        return HP_ERR_NULL;
    if (!isfinite(c->yaw) || !isfinite(c->pitch) || !isfinite(c->roll) || fabs(c->yaw) > 90 ||
        fabs(c->pitch) > 90 || fabs(c->roll) > 180)
        return HP_ERR_PARAM;
    mount_axes(&none, n[0], n[1], n[2]);
    mount_axes(c, w[0], w[1], w[2]);
    for (a = 0; a < 3; a++) /* row a: the worn camera's axis a in the nominal camera's coordinates */
        for (b = 0; b < 3; b++)
            r[3 * a + b] = dot(w[a], n[b]);
    return HP_OK;
}

/* The table of database camera db over db_rect, read by cam whose axes
 * are r's rows in db's coordinates. */
static void make_table(hp_sampler *s, const hp_camera *db, const hp_rect *db_rect, const hp_camera *cam,
                       const double r[9])
{
    int i, j;
    s->width = cam->width;
    s->height = cam->height;
    for (j = 0; j < HP_SIL_SIZE; j++)
        for (i = 0; i < HP_SIL_SIZE; i++) {
            int k = j * HP_SIL_SIZE + i, x, y;
            double uv[2], ray[3], worn[3];
            s->x[k] = s->y[k] = -1;
            src_pixel(db_rect, i, j, &x, &y);
            uv[0] = x;
            uv[1] = y;
            if (hp_camera_unproject(db, uv, ray) != HP_OK)
                continue; /* a pixel the database's camera has no ray for reads background */
            apply(r, ray, worn);
            if (hp_camera_project(cam, worn, uv) != HP_OK)
                continue; /* behind the worn camera */
            /* seen outside the worn camera's frame: the border's nearest pixel (the hand that reaches the
             * border goes on beyond it, as in the database's view; reading background there made every
             * corrected frame unlike every entry - search work doubled, calibrated answers worse) */
            x = (int)floor(uv[0] + 0.5);
            y = (int)floor(uv[1] + 0.5);
            s->x[k] = (int16_t)(x < 0 ? 0 : x >= cam->width ? cam->width - 1 : x);
            s->y[k] = (int16_t)(y < 0 ? 0 : y >= cam->height ? cam->height - 1 : y);
        }
}

int hp_sampler_make(hp_sampler *s, const hp_camera *db, const hp_rect *db_rect, const hp_camera *cam,
                    const hp_mount_correction *c)
{
    static const hp_mount_correction none = {0, 0, 0};
    double r[9];
    int st;
    if (!s || !db || !db_rect || !cam)
        return HP_ERR_NULL;
    if ((st = hp_camera_check(db)) != HP_OK || (st = hp_camera_check(cam)) != HP_OK)
        return st;
    if (!rect_ok(db_rect))
        return HP_ERR_PARAM;
    if ((st = hp_mount_rotation(c ? c : &none, r)) != HP_OK)
        return st;
    make_table(s, db, db_rect, cam, r);
    return HP_OK;
}

void hp_sampler_db_view(const hp_db_header *h, hp_rect *rect)
{
    if (!h || !rect)
        return;
    *rect = h->fixed_rect;
    if (rect->width == 0 || rect->height == 0) {
        rect->x = rect->y = 0;
        rect->width = (int)h->frame_width;
        rect->height = (int)h->frame_height;
    }
}

int hp_sampler_for_db(hp_sampler *s, const hp_db_header *h, const hp_camera *cam, const hp_mount_correction *c)
{
    static const hp_mount_correction none = {0, 0, 0};
    double rc[9], rd[9], r[9];
    hp_rect rect;
    int st, a, b;
    if (!s || !h || !cam)
        return HP_ERR_NULL;
    if (h->norm_mode != HP_NORM_FIXED)
        return HP_ERR_FORMAT;
    if ((st = hp_camera_check(&h->camera)) != HP_OK || (st = hp_camera_check(cam)) != HP_OK)
        return st;
    hp_sampler_db_view(h, &rect);
    if (!rect_ok(&rect))
        return HP_ERR_PARAM;
    if ((st = hp_mount_rotation(c ? c : &none, rc)) != HP_OK || (st = hp_mount_rotation(&h->mount, rd)) != HP_OK)
        return st;
    /* a ray in the database camera's axes, into the nominal camera's
     * (rd transposed), then into the worn camera's (rc) */
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++)
            r[3 * a + b] = rc[3 * a] * rd[3 * b] + rc[3 * a + 1] * rd[3 * b + 1] + rc[3 * a + 2] * rd[3 * b + 2];
    make_table(s, &h->camera, &rect, cam, r);
    return HP_OK;
}

/* x of every point that reads the frame, mirrored */
static void mirror_table(hp_sampler *s)
{
    int k;
    for (k = 0; k < HP_SAMPLER_POINTS; k++)
        if (s->x[k] >= 0)
            s->x[k] = (int16_t)(s->width - 1 - s->x[k]);
}

int hp_sampler_for_left_hand(hp_sampler *s, const hp_db_header *h, const hp_camera *cam,
                             const hp_mount_correction *c)
{
    hp_camera m;
    hp_rect rect;
    int st;
    if (!s || !h)
        return HP_ERR_NULL;
    if (!cam) {
        if (h->norm_mode != HP_NORM_FIXED)
            return HP_ERR_FORMAT;
        hp_sampler_db_view(h, &rect);
        if ((st = hp_sampler_identity(s, &rect, (int)h->frame_width, (int)h->frame_height)) != HP_OK)
            return st;
    } else {
        m = *cam;
        m.cx = cam->width - 1 - cam->cx;
        if (cam->model == HP_CAMERA_PINHOLE)
            m.k[3] = -cam->k[3]; /* p2: x'' has p2 (r^2 + 2 x'^2), even in x; the rest of x'' is odd */
        if ((st = hp_sampler_for_db(s, h, &m, c)) != HP_OK)
            return st;
    }
    mirror_table(s);
    return HP_OK;
}

/* The reading itself, on checked arguments; cloned per ISA (AVX2's
 * gathers). 1 if a point of the table is damaged. */
HP_TARGET_CLONES
static int sample_rows(const hp_mask *m, const hp_sampler *s, hp_bitmap64 *out)
{
    int i, j, bad = 0;
    /* branch-free: a point outside the frame reads word 0 and is masked
     * off; one that is neither inside nor (-1, -1) marks the table bad */
    for (j = 0; j < HP_SIL_SIZE; j++) {
        const int16_t *xs = s->x + j * HP_SIL_SIZE, *ys = s->y + j * HP_SIL_SIZE;
        uint64_t w = 0;
        for (i = 0; i < HP_SIL_SIZE; i++) {
            unsigned ux = (unsigned)(int)xs[i], uy = (unsigned)(int)ys[i];
            uint64_t in = (uint64_t)((ux < (unsigned)m->width) & (uy < (unsigned)m->height));
            size_t at = in ? (size_t)uy * (size_t)m->stride_words + (ux >> 6) : 0;
            bad |= !in & !(xs[i] == -1 && ys[i] == -1);
            w |= ((m->words[at] >> (ux & 63)) & in) << i;
        }
        out->row[j] = w;
    }
    return bad;
}

int hp_sample(const hp_mask *m, const hp_sampler *s, hp_bitmap64 *out)
{
    int st;
    if (!m || !s || !out)
        return HP_ERR_NULL;
    if ((st = hp_mask_check(m)) != HP_OK)
        return st;
    if (s->width != m->width || s->height != m->height)
        return HP_ERR_SIZE; /* made for another frame size */
    return sample_rows(m, s, out) ? HP_ERR_PARAM : HP_OK; /* a damaged table: never read outside the mask */
}
