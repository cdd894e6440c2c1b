/* calibrate.c - the operator's calibration (hp_calibrate_*): the mount
 * correction and the skin under this light from a calibration recording
 * (docs/hand-model.md, "The calibration recording"), by
 * analysis-by-synthesis against the database's own views of the flat hand
 * (docs/calibration.md).
 *
 * 1. Every frame's hand read through the camera's sampler without a
 *    correction; the longest stretch of frames that barely change (each
 *    within 1 % of its hand's pixels of the stretch's first, pixels
 *    within one of the other's outline not counted: sensor noise) is the
 *    flat hand held still, the only pose the recording holds.
 * 2. The database's flat hand: its entries within 10 deg of the spec's
 *    flat pose on every joint (the exact ones when it has them: db_tools
 *    renders the flat hand of every hand shape and of an atlas of more),
 *    the CAL_ATLAS_NEAREST nearest the still hand.
 * 3. For a correction c, the still frames read through the sampler of c;
 *    each frame's cost is its silhouette's distance (pixels differing) to
 *    the nearest reference; the fit minimizes their mean: a coarse grid
 *    (yaw and pitch -12..12 in steps of 3, roll -9..9), then a descent in
 *    steps of 1, 0.5 and 0.25 deg on each axis. The rays of the database
 *    camera's pixels are computed once; a correction costs a rotation and
 *    a projection per point.
 * 4. Four segmentations of the recording are fitted (the given
 *    binarization, luma above and below Otsu's level, and a colour model
 *    bootstrapped from the database's flat hand); the best fit wins, then
 *    the skin is learned from the still frames' pixels where the fitted
 *    view and the frame agree.
 *
 * Everything lives in the caller's workspace: the recording's masks, the
 * first frames' pixels, the fit's tables. The workspace holds no pointer
 * (they are made again on every call), so it may be moved between calls.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hp_internal.h"

#define CAL_MIN_STILL 20             /* frames of a still flat hand needed (2/3 s at 30 fps) */
#define CAL_STILL_PERMILLE 10        /* a still frame differs from the stretch's first by at most this share of
                                        its hand's pixels, those within a pixel of the other's outline not
                                        counted (sensor noise of sigma 20 flips 4-5 % of them frame to frame,
                                        at most 0.3 % beyond a pixel; the fist's second frame, MCP 4 deg, more
                                        than 1 %) */
#define CAL_MAX_RESIDUAL 0.28        /* still frames that differ by more from every flat hand, at the best
                                        correction, are not a flat hand in view (a camera turned on its strap) */
#define CAL_BENT_DEG 10.0            /* a still hand nearest an entry bent more than this, on average ... */
#define CAL_BENT_RATIO 2.2           /* ... and this much nearer than any flat hand, is not the flat hand */
#define CAL_MAX_REFERENCES HP_CALIBRATE_MAX_VIEWS /* database entries of the flat hand compared with */
#define CAL_MAX_TURN_DEG 20.0        /* the largest correction fitted on any axis */
#define CAL_STARTS 3                 /* the coarse grid's best corrections each refined: the atlas's views a few mm
                                        off can hold a descent from one start away from the true turn */
#define CAL_ATLAS_NEAREST 16         /* of those, the ones nearest the still hand the fit compares with: two
                                        hands' views at least (read uncorrected, a turned camera's hand can be
                                        nearer its own views a few mm off than its nominal one) */
#define CAL_FLAT_TOLERANCE_CDEG 1000 /* an entry within 10 deg of the flat hand on every joint is one */
#define CAL_EXACT_CDEG 50            /* within 0.5 deg: the flat hand itself */
#define CAL_SEGMENTATIONS 4          /* the given binarization, luma above Otsu's level, below it, and a
                                        colour model bootstrapped from the database's flat hand */
#define CAL_KEEP_FRAMES HP_CALIBRATE_KEEP_FRAMES
#define CAL_ALIKE_PERMILLE 800       /* a recording no segmentation fits, whose first colour model tells
                                        less apart: refused for its colours, not its other faults (a
                                        strap far off also blurs that model, to about 90 %) */
#define CAL_MIN_SKIN_PERMILLE 900    /* the skin model must tell this share of each class's samples apart
                                        (pixel by pixel: sensor noise's strays are the majority filter's) */
#define CAL_MAGIC 0x48504342u        /* "HPCB": a workspace hp_calibrate_begin set up */

/* The workspace's first bytes: the recording's shape and where its parts are. */
typedef struct {
    uint32_t magic;
    int width, height, max_frames, n, kept;
    hp_format format;
    hp_camera camera;
    int edge_min_area;               /* the labeling's, from the params of the last hp_calibrate_add */
    int majority;                    /* and whether the masks get hp_mask_majority */
    size_t mask_bytes, pixel_bytes, label_bytes;
    size_t off_work, off_hands, off_views, off_masks, off_pixels, off_label, total;
} cal_head;

/* The fit's tables and scratch (what a program would keep static). */
typedef struct {
    hp_sampler turned, plain, id, boot;
    hp_skin_counts counts;
    hp_skin_lut lut;
    double rays[HP_SAMPLER_POINTS][3];   /* the database camera's ray of each silhouette point */
    int32_t dist[CAL_MAX_REFERENCES];
    hp_frame frames[CAL_KEEP_FRAMES];    /* views on the workspace's kept pixels */
} cal_work;

/* The recording's parts, made from the workspace's offsets. */
typedef struct {
    cal_head *h;
    cal_work *w;
    hp_region *hands;                /* [segmentation * max_frames + frame] */
    hp_mask *masks;                  /* the same: views on mask_buf */
    uint8_t *mask_buf, *pixels;
    void *label;
} cal_rec;

#define MAX_USED 9                   /* still frames the fit reads: spread over the stretch */

typedef struct {
    const hp_db *db;
    const hp_camera *cam;
    cal_work *w;                     /* rays: the database camera's ray of each silhouette point */
    const hp_mask *used[MAX_USED];
    int nused;
    int32_t ref[CAL_MAX_REFERENCES];
    int nref;
} fit_t;

static int distance(const hp_bitmap64 *a, const uint64_t *b)
{
    int y, d = 0;
    for (y = 0; y < HP_SIL_SIZE; y++)
        d += hp_popcount64(a->row[y] ^ b[y]);
    return d;
}

/* Pixels differing where the camera sees (cov), and the reference's pixels there. */
static void covered_distance(const hp_bitmap64 *a, const uint64_t *b, const hp_bitmap64 *cov, int *d, int *ref)
{
    int y;
    *d = *ref = 0;
    for (y = 0; y < HP_SIL_SIZE; y++) {
        *d += hp_popcount64((a->row[y] ^ b[y]) & cov->row[y]);
        *ref += hp_popcount64(b[y] & cov->row[y]);
    }
}

/* a dilated by one pixel in each of the 8 directions */
static void dilate(const hp_bitmap64 *a, hp_bitmap64 *out)
{
    int y;
    for (y = 0; y < HP_SIL_SIZE; y++) {
        uint64_t r = a->row[y];
        if (y > 0)
            r |= a->row[y - 1];
        if (y + 1 < HP_SIL_SIZE)
            r |= a->row[y + 1];
        out->row[y] = r | r << 1 | r >> 1;
    }
}

/* Pixels of a or b that the other has not within one pixel (of b, its
 * dilation db): a hole or a step of the outline that sensor noise flips
 * frame to frame costs nothing, a hand moved by more than a pixel costs
 * its outline. */
static int tolerant_distance(const hp_bitmap64 *a, const hp_bitmap64 *b, const hp_bitmap64 *db)
{
    hp_bitmap64 da;
    int y, d = 0;
    dilate(a, &da);
    for (y = 0; y < HP_SIL_SIZE; y++)
        d += hp_popcount64(a->row[y] & ~db->row[y]) + hp_popcount64(b->row[y] & ~da.row[y]);
    return d;
}

static int area(const hp_bitmap64 *a)
{
    int y, n = 0;
    for (y = 0; y < HP_SIL_SIZE; y++)
        n += hp_popcount64(a->row[y]);
    return n;
}

/* The sampler of correction c from the precomputed rays. */
static int sampler_of(const fit_t *f, const hp_mount_correction *c, hp_sampler *s)
{
    double r[9];
    int k;
    if (hp_mount_rotation(c, r) != HP_OK)
        return -1;
    s->width = f->cam->width;
    s->height = f->cam->height;
    for (k = 0; k < HP_SAMPLER_POINTS; k++) {
        const double *v = f->w->rays[k];
        double w[3], uv[2];
        int x, y;
        s->x[k] = s->y[k] = -1;
        if (v[2] == 0 && v[0] == 0 && v[1] == 0)
            continue; /* no ray */
        w[0] = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
        w[1] = r[3] * v[0] + r[4] * v[1] + r[5] * v[2];
        w[2] = r[6] * v[0] + r[7] * v[1] + r[8] * v[2];
        if (hp_camera_project(f->cam, w, uv) != HP_OK)
            continue;
        x = (int)floor(uv[0] + 0.5);
        y = (int)floor(uv[1] + 0.5);
        if (x >= 0 && x < s->width && y >= 0 && y < s->height) {
            s->x[k] = (int16_t)x;
            s->y[k] = (int16_t)y;
        }
    }
    return 0;
}

/* The mean over the used frames of the share of the nearest reference's
 * pixels that differ, counted where the worn camera sees (a turned camera
 * loses an edge of the view: what it cannot see is not held against it);
 * a large cost for a correction out of range or one that loses more than
 * a third of a reference. */
static double cost(const fit_t *f, const hp_mount_correction *c)
{
    hp_sampler *const sp = &f->w->turned;
    hp_bitmap64 cov;
    double total = 0;
    int i, e, k;
    if (fabs(c->yaw) > CAL_MAX_TURN_DEG || fabs(c->pitch) > CAL_MAX_TURN_DEG || fabs(c->roll) > CAL_MAX_TURN_DEG ||
        sampler_of(f, c, sp))
        return 1e30; /* further turned is a strap to put back, not a correction */
    memset(&cov, 0, sizeof cov);
    for (k = 0; k < HP_SAMPLER_POINTS; k++)
        if (sp->x[k] >= 0)
            cov.row[k / HP_SIL_SIZE] |= 1ull << (k % HP_SIL_SIZE);
    for (i = 0; i < f->nused; i++) {
        hp_bitmap64 sil;
        double best = 1e30;
        if (hp_sample(f->used[i], sp, &sil) != HP_OK)
            return 1e30;
        for (e = 0; e < f->nref; e++) {
            const uint64_t *r = f->db->silhouettes + (size_t)f->ref[e] * HP_SIL_SIZE;
            int d, seen, whole = 0, y;
            covered_distance(&sil, r, &cov, &d, &seen);
            for (y = 0; y < HP_SIL_SIZE; y++)
                whole += hp_popcount64(r[y]);
            if (seen * 3 < whole * 2 || seen == 0)
                continue;
            if ((double)d / seen < best)
                best = (double)d / seen;
        }
        total += best;
    }
    return total / f->nused;
}

/* The reference entry nearest most of the used frames at correction c
 * (the first of them on a tie), or -1. */
static int32_t nearest_hand(const fit_t *f, const hp_mount_correction *c)
{
    hp_sampler *const sp = &f->w->turned;
    int votes[CAL_MAX_REFERENCES] = {0}, i, e, best = -1;
    if (sampler_of(f, c, sp))
        return -1;
    for (i = 0; i < f->nused; i++) {
        hp_bitmap64 sil;
        int bd = 1 << 30, be = -1;
        if (hp_sample(f->used[i], sp, &sil) != HP_OK)
            continue;
        for (e = 0; e < f->nref; e++) {
            int d = distance(&sil, f->db->silhouettes + (size_t)f->ref[e] * HP_SIL_SIZE);
            if (d < bd) {
                bd = d;
                be = e;
            }
        }
        if (be >= 0)
            votes[be]++;
    }
    for (e = 0; e < f->nref; e++)
        if (votes[e] && (best < 0 || votes[e] > votes[best]))
            best = e;
    return best < 0 ? -1 : f->ref[best];
}

/* The longest stretch of still frames - each within CAL_STILL_PERMILLE
 * of its hand's pixels of the stretch's first, a pixel's flicker
 * forgiven, so that a slow motion is not still - *first and its
 * length. */
static int still_stretch(const hp_mask *masks, int n, const hp_sampler *s, int *first)
{
    hp_bitmap64 head, grown, cur;
    int i, run = 0, best = 0, start = 0;
    *first = 0;
    for (i = 0; i < n; i++) {
        int a;
        if (hp_sample(&masks[i], s, &cur) != HP_OK) {
            run = 0;
            continue;
        }
        a = area(&cur);
        if (run > 0 && a >= 100 && tolerant_distance(&cur, &head, &grown) * 1000 <= CAL_STILL_PERMILLE * a) {
            run++;
        } else {
            run = a >= 100 ? 1 : 0;
            start = i;
            head = cur;
            dilate(&head, &grown);
        }
        if (run > best) {
            best = run;
            *first = start;
        }
    }
    return best;
}

/* Which edge a flat hand is cut off at, or NULL: more than a tenth of the
 * frame's height along the left or right edge, or a fiftieth of its
 * width along the top (the hand enters from the bottom; a fingertip
 * grazing a side is not a cut). */
static const char *cut_off(const hp_mask *m, const hp_region *h)
{
    int y, x, left = 0, right = 0, top = 0;
    if (h->area == 0)
        return NULL;
    for (y = 0; y < m->height; y++) {
        left += hp_mask_get(m, 0, y);
        right += hp_mask_get(m, m->width - 1, y);
    }
    for (x = 0; x < m->width; x++)
        top += hp_mask_get(m, x, 0);
    if (top * 50 > m->width)
        return "top";
    if (left * 10 > m->height)
        return "left";
    if (right * 10 > m->height)
        return "right";
    return NULL;
}

/* The database's entries nearest the spec's flat hand (every joint 0 but
 * thumb_cmc_abd 15), within CAL_FLAT_TOLERANCE_CDEG on every joint; when
 * it holds the flat hand itself (db_tools renders it for every hand shape
 * at the nominal mount), those alone: a near pose would pull the fit
 * towards the rotation that makes it look flat. */
static int flat_references(const hp_db *db, int32_t *ref, int32_t *dist)
{
    uint32_t e;
    int n = 0, j;
    for (e = 0; e < db->count; e++) {
        int32_t d = 0;
        int at;
        for (j = 0; j < HP_JOINTS; j++) {
            int32_t v = db->joints[(size_t)e * HP_JOINTS + (size_t)j] - (j == 1 ? 1500 : 0);
            if (v < 0)
                v = -v;
            if (v > d)
                d = v;
        }
        if (d > CAL_FLAT_TOLERANCE_CDEG || (n == CAL_MAX_REFERENCES && d >= dist[n - 1]))
            continue;
        at = n < CAL_MAX_REFERENCES ? n++ : n - 1; /* insertion into the sorted list */
        for (; at > 0 && dist[at - 1] > d; at--) {
            dist[at] = dist[at - 1];
            ref[at] = ref[at - 1];
        }
        dist[at] = d;
        ref[at] = (int32_t)e;
    }
    if (n && dist[0] <= CAL_EXACT_CDEG) {
        int exact = 0;
        while (exact < n && dist[exact] <= CAL_EXACT_CDEG)
            exact++;
        return exact;
    }
    return n;
}

static void refine(const fit_t *f, hp_mount_correction *c, double *best)
{
    static const double steps[] = {1.0, 0.5, 0.25};
    size_t s;
    for (s = 0; s < sizeof steps / sizeof steps[0]; s++) {
        int moved = 1, guard = 0;
        while (moved && guard++ < 40) {
            int axis, sign;
            moved = 0;
            for (axis = 0; axis < 3; axis++)
                for (sign = -1; sign <= 1; sign += 2) {
                    hp_mount_correction t = *c;
                    double *v = axis == 0 ? &t.yaw : axis == 1 ? &t.pitch : &t.roll, x;
                    *v += sign * steps[s];
                    if ((x = cost(f, &t)) < *best) {
                        *best = x;
                        *c = t;
                        moved = 1;
                    }
                }
        }
    }
}

/* The database camera's ray of each silhouette point, in the nominal
 * camera's axes (a personal database's camera is turned by its mount):
 * of the pixel the downscale reads (hp_sampler_identity's table), as
 * hp_sampler_make takes it (zero: none). */
static int db_rays(cal_work *w, const hp_db_header *h)
{
    double rd[9];
    hp_rect rect;
    int k, a;
    memset(w->rays, 0, sizeof w->rays);
    hp_sampler_db_view(h, &rect);
    if (hp_mount_rotation(&h->mount, rd) != HP_OK || /* hp_db_open checked both */
        hp_sampler_identity(&w->id, &rect, (int)h->frame_width, (int)h->frame_height) != HP_OK)
        return -1;
    for (k = 0; k < HP_SAMPLER_POINTS; k++) {
        double uv[2], v[3];
        if (w->id.x[k] < 0)
            continue; /* outside the database's frame: it reads background there */
        uv[0] = w->id.x[k];
        uv[1] = w->id.y[k];
        if (hp_camera_unproject(&h->camera, uv, v) != HP_OK)
            continue;
        for (a = 0; a < 3; a++) /* rd transposed: rd's rows are the database camera's axes */
            w->rays[k][a] = rd[a] * v[0] + rd[3 + a] * v[1] + rd[6 + a] * v[2];
    }
    return 0;
}

/* The coarse grid: its CAL_STARTS best corrections into c[], best first,
 * their costs into cost_of[] (1e30 where fewer). */
static void grid_search(const fit_t *f, hp_mount_correction c[CAL_STARTS], double cost_of[CAL_STARTS])
{
    double yaw, pitch, roll;
    int j;
    for (j = 0; j < CAL_STARTS; j++)
        cost_of[j] = 1e30;
    for (yaw = -12; yaw <= 12; yaw += 3)
        for (pitch = -12; pitch <= 12; pitch += 3)
            for (roll = -9; roll <= 9; roll += 3) {
                hp_mount_correction t;
                double x;
                t.yaw = yaw;
                t.pitch = pitch;
                t.roll = roll;
                x = cost(f, &t);
                for (j = CAL_STARTS; j > 0 && x < cost_of[j - 1]; j--) { /* insertion, best first */
                    if (j < CAL_STARTS) {
                        cost_of[j] = cost_of[j - 1];
                        c[j] = c[j - 1];
                    }
                }
                if (j < CAL_STARTS) {
                    cost_of[j] = x;
                    c[j] = t;
                }
            }
}

/* The grid's best starts each refined; the best of them into *c. */
static double fit_rotation(const fit_t *f, hp_mount_correction *c)
{
    hp_mount_correction start[CAL_STARTS];
    double at[CAL_STARTS], best = 1e30;
    int j;
    grid_search(f, start, at);
    for (j = 0; j < CAL_STARTS && at[j] < 1e30; j++) {
        refine(f, &start[j], &at[j]);
        if (at[j] < best) {
            best = at[j];
            *c = start[j];
        }
    }
    return best;
}

/* The CAL_ATLAS_NEAREST of the flat hands ref[0..n) nearest the still
 * hand read without a correction, moved to the front; how many are kept.
 * The atlas holds flat hands of many shapes: the ones unlike the
 * operator's cannot win the fit, and every one kept costs a comparison
 * per frame and correction tried. */
static int nearest_references(const hp_db *db, const hp_bitmap64 *sil, int32_t *ref, int n)
{
    int d[CAL_MAX_REFERENCES], i, j;
    if (n <= CAL_ATLAS_NEAREST)
        return n;
    for (i = 0; i < n; i++)
        d[i] = distance(sil, db->silhouettes + (size_t)ref[i] * HP_SIL_SIZE);
    for (i = 0; i < CAL_ATLAS_NEAREST; i++) /* selection: 16 passes over at most CAL_MAX_REFERENCES */
        for (j = i + 1; j < n; j++)
            if (d[j] < d[i]) {
                int td = d[i];
                int32_t tr = ref[i];
                d[i] = d[j];
                ref[i] = ref[j];
                d[j] = td;
                ref[j] = tr;
            }
    return CAL_ATLAS_NEAREST;
}

/* The mean MCP and PIP flexion of the four fingers of entry e, in degrees. */
static double finger_bend(const hp_db *db, uint32_t e)
{
    const int16_t *j = db->joints + (size_t)e * HP_JOINTS;
    int f;
    double sum = 0;
    for (f = 0; f < 4; f++)
        sum += j[4 + 4 * f] + j[6 + 4 * f];
    return sum / 800.0;
}

/* Is the still hand another pose than the flat hand? Its silhouette (read
 * without a correction) is compared with every entry's: when the nearest
 * is a hand whose fingers bend more than CAL_BENT_DEG on average and no
 * flat hand comes within CAL_BENT_RATIO of it, the operator held another
 * pose still (measured: a fist 66 deg and 24 times nearer, a pose of the
 * random motion 14 deg and 2.8 times). A flat hand unlike the database's
 * is still about as near the flat hands as anything (at most 1.70 times,
 * bent 11 deg, on the families' 36 held-out hands), which is why this,
 * not the fit's residual, tells the two apart. */
static int bent_hand(const hp_db *db, const hp_bitmap64 *sil, const int32_t *ref, int nref, double *bend)
{
    uint32_t e, best_e = 0;
    int best = 1 << 30, flat = 1 << 30, i;
    for (e = 0; e < db->count; e++) {
        int d = distance(sil, db->silhouettes + (size_t)e * HP_SIL_SIZE);
        if (d < best) {
            best = d;
            best_e = e;
        }
    }
    for (i = 0; i < nref; i++) {
        int d = distance(sil, db->silhouettes + (size_t)ref[i] * HP_SIL_SIZE);
        if (d < flat)
            flat = d;
    }
    *bend = finger_bend(db, best_e);
    return *bend > CAL_BENT_DEG && flat > CAL_BENT_RATIO * best;
}

/* The fit on one segmentation's masks[0..n) (hands: their regions): 0
 * with *out's fit filled, or -1 with one sentence in err saying what to
 * redo. */
static int fit_masks(cal_work *w, const hp_db *db, const hp_camera *cam, const hp_mask *masks,
                     const hp_region *hands, int n, hp_calibration *out, char *err, size_t cap)
{
    static const hp_mount_correction none = {0, 0, 0};
    hp_sampler *const plain = &w->plain;
    fit_t f;
    hp_bitmap64 still;
    int i, st, run, first, still_ok;
    double best, bend;

    memset(out, 0, sizeof *out);
    memset(&f, 0, sizeof f);
    if (db->header.norm_mode != HP_NORM_FIXED) {
        snprintf(err, cap, "the database is not of the fixed normalization: calibration reads its whole-frame view");
        return -1;
    }
    if ((st = hp_sampler_for_db(plain, &db->header, cam, NULL)) != HP_OK) {
        snprintf(err, cap, "no sampler for this camera: %s", hp_strerror(st));
        return -1;
    }
    run = still_stretch(masks, n, plain, &first);
    if (run < CAL_MIN_STILL) {
        snprintf(err, cap, "no still flat hand: the longest still stretch is %d frames, %d are needed; hold the flat "
                 "hand still for 1 s at the start of the recording", run, CAL_MIN_STILL);
        return -1;
    }
    for (i = first; i < first + run && !out->edge; i++)
        out->edge = cut_off(&masks[i], &hands[i]); /* fitted on what is in view: said, not refused */
    f.db = db;
    f.cam = cam;
    f.w = w;
    if ((f.nref = flat_references(db, f.ref, w->dist)) == 0) {
        snprintf(err, cap, "the database has no flat hand (no entry within %d deg of it): build it with db_tools",
                 CAL_FLAT_TOLERANCE_CDEG / 100);
        return -1;
    }
    /* the still hand read as the database's entries were rendered, without
     * a correction (the fit's can turn a fist towards a flat hand's outline) */
    still_ok = hp_sample(&masks[first], plain, &still) == HP_OK;
    if (still_ok)
        f.nref = nearest_references(db, &still, f.ref, f.nref);
    if (db_rays(w, &db->header)) {
        snprintf(err, cap, "the database's camera or mount is not one a sampler takes");
        return -1;
    }
    for (i = 0; i < MAX_USED && i < run; i++)
        f.used[f.nused++] = &masks[first + (int)((long)i * (run - 1) / (MAX_USED - 1 > 0 ? MAX_USED - 1 : 1))];
    out->residual_uncorrected = cost(&f, &none);
    best = fit_rotation(&f, &out->mount);
    out->residual = best;
    out->first_frame = first;
    out->frames = run;
    out->references = f.nref;
    memcpy(out->database, db->header.build_id, sizeof out->database);
    out->hand_entry = nearest_hand(&f, &out->mount);
    if (out->residual > CAL_MAX_RESIDUAL) {
        snprintf(err, cap, "the still frames are not a flat hand in view: they differ from every flat hand of the "
                 "database by %.0f %% of its pixels or more (a hand of another shape differs by at most %.0f %%): "
                 "hold the flat hand - fingers straight and together, thumb beside the palm - still in view; if you "
                 "did, the camera has turned on its strap: put it back over the back of the hand",
                 100 * out->residual, 100 * CAL_MAX_RESIDUAL);
        return -1;
    }
    if (still_ok && bent_hand(db, &still, f.ref, f.nref, &bend)) {
        snprintf(err, cap, "the hand held still is not the flat hand: it looks like the database's hands with the "
                 "fingers bent %.0f deg; start the recording with the flat hand - fingers straight and together, "
                 "thumb beside the palm - held still for 1 s", bend);
        return -1;
    }
    return 0;
}

static size_t up8(size_t n)
{
    return (n + 7) & ~(size_t)7;
}

/* *h laid out for a recording of these dimensions: its total bytes, or 0
 * when they are not valid. */
static size_t layout(cal_head *h, int width, int height, hp_format format, int max_frames)
{
    int bpp = hp_format_bytes_per_pixel(format), keep = max_frames < CAL_KEEP_FRAMES ? max_frames : CAL_KEEP_FRAMES;
    size_t o, frames = (size_t)CAL_SEGMENTATIONS * (size_t)max_frames;
    if (!hp_dims_ok(width, height) || !hp_dims_in_range(width, height) || bpp <= 0 || max_frames < 1 ||
        max_frames > HP_CALIBRATE_MAX_FRAMES)
        return 0;
    memset(h, 0, sizeof *h);
    h->width = width;
    h->height = height;
    h->format = format;
    h->max_frames = max_frames;
    h->mask_bytes = up8(hp_mask_size(width, height));
    h->pixel_bytes = up8((size_t)width * (size_t)height * (size_t)bpp);
    h->label_bytes = up8(hp_label_workspace_size(width, height));
    o = up8(sizeof *h);
    h->off_work = o;
    o += up8(sizeof(cal_work));
    h->off_hands = o;
    o += up8(sizeof(hp_region) * frames);
    h->off_views = o;
    o += up8(sizeof(hp_mask) * frames);
    h->off_masks = o;
    o += h->mask_bytes * frames;
    h->off_pixels = o;
    o += h->pixel_bytes * (size_t)keep;
    h->off_label = o;
    o += h->label_bytes;
    h->total = o;
    return o;
}

size_t hp_calibrate_workspace_size(int width, int height, hp_format format, int max_frames)
{
    cal_head h;
    return layout(&h, width, height, format, max_frames);
}

/* The recording in workspace ws: HP_OK with *r made from its offsets (with
 * views, the views on its masks and kept frames too: the fit's, not each
 * added frame's), or why not. */
static int bind(void *ws, size_t size, cal_rec *r, int views)
{
    cal_head *h = (cal_head *)ws;
    uint8_t *b = (uint8_t *)ws;
    int k, i;
    if (!ws)
        return HP_ERR_NULL;
    if (!HP_ALIGNED8(ws))
        return HP_ERR_ALIGN;
    if (size < sizeof *h || h->magic != CAL_MAGIC)
        return HP_ERR_PARAM; /* not set up by hp_calibrate_begin */
    if (size < h->total)
        return HP_ERR_BUFFER;
    r->h = h;
    r->w = (cal_work *)(b + h->off_work);
    r->hands = (hp_region *)(b + h->off_hands);
    r->masks = (hp_mask *)(b + h->off_views);
    r->mask_buf = b + h->off_masks;
    r->pixels = b + h->off_pixels;
    r->label = b + h->off_label;
    if (!views)
        return HP_OK;
    for (k = 0; k < CAL_SEGMENTATIONS; k++)
        for (i = 0; i < h->n; i++) {
            size_t at = (size_t)k * (size_t)h->max_frames + (size_t)i;
            if (hp_mask_init(&r->masks[at], r->mask_buf + at * h->mask_bytes, h->mask_bytes, h->width, h->height))
                return HP_ERR_PARAM;
        }
    for (i = 0; i < h->kept; i++) {
        hp_frame *f = &r->w->frames[i];
        f->data = r->pixels + (size_t)i * h->pixel_bytes;
        f->size = h->pixel_bytes;
        f->width = h->width;
        f->height = h->height;
        f->stride = h->width * hp_format_bytes_per_pixel(h->format);
        f->format = h->format;
    }
    return HP_OK;
}

static hp_mask *mask_of(const cal_rec *r, int seg, int i)
{
    return &r->masks[(size_t)seg * (size_t)r->h->max_frames + (size_t)i];
}

static hp_region *hand_of(const cal_rec *r, int seg, int i)
{
    return &r->hands[(size_t)seg * (size_t)r->h->max_frames + (size_t)i];
}

int hp_calibrate_begin(void *workspace, size_t size, const hp_camera *cam, hp_format format, int max_frames)
{
    cal_head h;
    int st;
    if (!workspace || !cam)
        return HP_ERR_NULL;
    if (!HP_ALIGNED8(workspace))
        return HP_ERR_ALIGN;
    if ((st = hp_camera_check(cam)) != HP_OK)
        return st;
    if (hp_format_bytes_per_pixel(format) <= 0)
        return HP_ERR_FORMAT;
    if (max_frames < 1 || max_frames > HP_CALIBRATE_MAX_FRAMES)
        return HP_ERR_PARAM;
    if (!layout(&h, cam->width, cam->height, format, max_frames))
        return HP_ERR_SIZE;
    if (size < h.total)
        return HP_ERR_BUFFER;
    h.camera = *cam;
    h.magic = CAL_MAGIC;
    memcpy(workspace, &h, sizeof h);
    return HP_OK;
}

int hp_calibrate_frames(const void *workspace, size_t size)
{
    const cal_head *h = (const cal_head *)workspace;
    if (!workspace)
        return HP_ERR_NULL;
    if (!HP_ALIGNED8(workspace))
        return HP_ERR_ALIGN;
    if (size < sizeof *h || h->magic != CAL_MAGIC)
        return HP_ERR_PARAM;
    return h->n;
}

int hp_calibrate_add(void *workspace, size_t size, const hp_params *p, const hp_frame *f)
{
    hp_params def;
    cal_rec r;
    cal_head *h;
    int st, k, y;
    if ((st = bind(workspace, size, &r, 0)) != HP_OK)
        return st;
    h = r.h;
    if (!f)
        return HP_ERR_NULL;
    if ((st = hp_frame_check(f)) != HP_OK)
        return st;
    if (f->width != h->width || f->height != h->height)
        return HP_ERR_SIZE;
    if (f->format != h->format)
        return HP_ERR_FORMAT;
    if (h->n == h->max_frames)
        return HP_ERR_BUFFER;
    if (!p) {
        hp_params_default(&def);
        p = &def;
    }
    if (p->edge_min_area < 0)
        return HP_ERR_PARAM;
    for (k = 0; k < CAL_SEGMENTATIONS - 1; k++) {
        hp_binarize_params b = p->binarize;
        size_t at = (size_t)k * (size_t)h->max_frames + (size_t)h->n;
        hp_mask *m = &r.masks[at];
        if (k > 0) { /* the hand brighter, then darker, than its background */
            b.method = HP_BINARIZE_OTSU;
            b.invert = k == 2;
        }
        if ((st = hp_mask_init(m, r.mask_buf + at * h->mask_bytes, h->mask_bytes, f->width, f->height)) != HP_OK ||
            (st = hp_binarize(f, &b, m, NULL)) != HP_OK || (p->majority && (st = hp_mask_majority(m)) != HP_OK) ||
            (st = hp_label_hand(m, m, r.label, h->label_bytes, p->edge_min_area, &r.hands[at], NULL)) != HP_OK)
            return st; /* the frame is not added */
    }
    if (h->n < CAL_KEEP_FRAMES) { /* its pixels, row by row (the caller's stride is its own) */
        size_t row = (size_t)f->width * (size_t)hp_format_bytes_per_pixel(f->format);
        uint8_t *to = r.pixels + (size_t)h->n * h->pixel_bytes;
        for (y = 0; y < f->height; y++)
            memcpy(to + (size_t)y * row, f->data + (size_t)y * (size_t)f->stride, row);
        h->kept++;
    }
    h->edge_min_area = p->edge_min_area;
    h->majority = p->majority;
    h->n++;
    return HP_OK;
}

static void overlap_message(const hp_skin_fit *fit, char *err, size_t cap)
{
    snprintf(err, cap, "the hand and the background look alike in colour under this light (%.1f %% of the hand's "
             "pixels and %.1f %% of the background's told apart, %.0f %% needed): use a background of another "
             "colour than the skin, light the hand evenly without clipping highlights, and cover the sleeve or "
             "wrist band", fit->hand_kept_permille / 10.0, fit->background_rejected_permille / 10.0,
             CAL_MIN_SKIN_PERMILLE / 10.0);
}

/* Every point of the (2 rad + 1)^2 neighbourhood of (i, j) in rows is v
 * (outside the silhouette counts as background). */
static int all_near(const uint64_t *rows, int i, int j, int rad, int v)
{
    int di, dj;
    for (dj = -rad; dj <= rad; dj++)
        for (di = -rad; di <= rad; di++) {
            int x = i + di, y = j + dj;
            int b = x >= 0 && y >= 0 && x < HP_SIL_SIZE && y < HP_SIL_SIZE ? (int)((rows[y] >> x) & 1u) : 0;
            if (b != v)
                return 0;
        }
    return 1;
}

/* The fourth segmentation: a skin model from the first CAL_MIN_STILL kept
 * frames, hand where every flat-hand reference at the nominal mount has
 * hand 3 points around, background where none has hand 6 points around
 * (a strap a few degrees off and another hand's proportions stay inside
 * those margins), then each kept frame binarized with it. 0, or -1 (no
 * colour, no model: the segmentation is left out). */
static int bootstrap_segmentation(const hp_db *db, const cal_rec *r, hp_skin_fit *fit)
{
    cal_work *w = r->w;
    int32_t ref[CAL_MAX_REFERENCES];
    hp_bitmap64 inner, outer;
    hp_skin_model m;
    hp_binarize_params b;
    int nref, i, k, e, j, kept = r->h->kept;
    if (!kept || r->h->format == HP_FORMAT_GREY ||
        hp_sampler_for_db(&w->boot, &db->header, &r->h->camera, NULL) != HP_OK ||
        (nref = flat_references(db, ref, w->dist)) == 0)
        return -1;
    for (j = 0; j < HP_SIL_SIZE; j++) {
        inner.row[j] = ~0ull;
        outer.row[j] = 0;
    }
    for (e = 0; e < nref; e++) { /* hand in every reference, background in none */
        const uint64_t *rr = db->silhouettes + (size_t)ref[e] * HP_SIL_SIZE;
        for (k = 0; k < HP_SAMPLER_POINTS; k++) {
            int x = k % HP_SIL_SIZE, y = k / HP_SIL_SIZE;
            if (!all_near(rr, x, y, 3, 1))
                inner.row[y] &= ~(1ull << x);
            if (!all_near(rr, x, y, 6, 0))
                outer.row[y] |= 1ull << x;
        }
    }
    hp_skin_counts_clear(&w->counts);
    for (i = 0; i < kept && i < CAL_MIN_STILL; i++)
        for (k = 0; k < HP_SAMPLER_POINTS; k++) {
            int x = k % HP_SIL_SIZE, y = k / HP_SIL_SIZE, hand = (int)((inner.row[y] >> x) & 1u);
            if (w->boot.x[k] >= 0 && (hand || !((outer.row[y] >> x) & 1u)))
                hp_skin_counts_add(&w->counts, &w->frames[i], w->boot.x[k], w->boot.y[k], hand);
        }
    if (hp_skin_model_fit(&m, &w->counts, fit) != HP_OK)
        return -1;
    hp_skin_lut_compile(&w->lut, &m);
    hp_binarize_params_default(&b);
    b.method = HP_BINARIZE_LEARNED;
    b.lut = &w->lut;
    for (i = 0; i < kept; i++) {
        hp_mask *mk = mask_of(r, CAL_SEGMENTATIONS - 1, i);
        if (hp_binarize(&w->frames[i], &b, mk, NULL) != HP_OK || (r->h->majority && hp_mask_majority(mk) != HP_OK) ||
            hp_label_hand(mk, mk, r->label, r->h->label_bytes, r->h->edge_min_area,
                          hand_of(r, CAL_SEGMENTATIONS - 1, i), NULL) != HP_OK)
            return -1;
    }
    return kept;
}

/* The fit on each of the recording's segmentations; the one that fits
 * best (lowest residual, out->segmentation says which). When all are
 * refused, the first's reason. */
static int fit_recording(const hp_db *db, const cal_rec *r, hp_calibration *out, char *err, size_t cap)
{
    hp_skin_fit bf;
    int k, found = 0, boot;
    memset(&bf, 0, sizeof bf);
    if (cap)
        err[0] = '\0';
    if (r->h->n == 0) {
        snprintf(err, cap, "the recording has no frames");
        return -1;
    }
    boot = bootstrap_segmentation(db, r, &bf);
    for (k = 0; k < CAL_SEGMENTATIONS; k++) {
        hp_calibration res;
        char why[600];
        int n = k == CAL_SEGMENTATIONS - 1 ? boot : r->h->n;
        if (n <= 0)
            continue;
        if (fit_masks(r->w, db, &r->h->camera, mask_of(r, k, 0), hand_of(r, k, 0), n, &res, why, sizeof why)) {
            if (k == 0)
                snprintf(err, cap, "%s", why);
            continue;
        }
        res.segmentation = k;
        /* the recording starts with the flat hand: a segmentation whose still
         * stretch starts later found another pose held (its skin could not
         * be learned either), however well it fits */
        if (!found || (res.first_frame < CAL_KEEP_FRAMES) > (out->first_frame < CAL_KEEP_FRAMES) ||
            ((res.first_frame < CAL_KEEP_FRAMES) == (out->first_frame < CAL_KEEP_FRAMES) &&
             res.residual < out->residual))
            *out = res;
        found = 1;
    }
    if (!found && boot > 0 && (bf.hand_kept_permille < CAL_ALIKE_PERMILLE ||
                               bf.background_rejected_permille < CAL_ALIKE_PERMILLE))
        overlap_message(&bf, err, cap); /* the likelier reason: nothing tells the hand from its background */
    if (!found && cap && !err[0])
        snprintf(err, cap, "no frame of the recording gave a hand to fit (%d frames)", r->h->n);
    return found ? 0 : -1;
}

/* Every point of the 5 x 5 neighbourhood of (i, j) in rows is v. */
static int interior(const uint64_t *rows, int i, int j, int v)
{
    int di, dj;
    if (i < 2 || j < 2 || i > HP_SIL_SIZE - 3 || j > HP_SIL_SIZE - 3)
        return 0;
    for (dj = -2; dj <= 2; dj++)
        for (di = -2; di <= 2; di++)
            if ((int)((rows[j + dj] >> (i + di)) & 1u) != v)
                return 0;
    return 1;
}

/* Count the pixels of frame f near each interior point whose class the
 * reference and the captured silhouette agree on. */
static void count_frame(hp_skin_counts *c, const hp_frame *f, const hp_sampler *s, const uint64_t *ref,
                        const hp_bitmap64 *sil)
{
    int k;
    for (k = 0; k < HP_SAMPLER_POINTS; k++) {
        int i = k % HP_SIL_SIZE, j = k / HP_SIL_SIZE, v = (int)((ref[j] >> i) & 1u), dx, dy;
        if (s->x[k] < 0 || v != (int)((sil->row[j] >> i) & 1u) || !interior(ref, i, j, v))
            continue;
        for (dy = -2; dy <= 2; dy++) /* a few pixels about the point: well inside its class */
            for (dx = -3; dx <= 3; dx++) {
                int x = s->x[k] + dx, y = s->y[k] + dy;
                if (x >= 0 && y >= 0 && x < f->width && y < f->height)
                    hp_skin_counts_add(c, f, x, y, v);
            }
    }
}

/* The operator's skin under this light (hp_skin_model) from the kept
 * frames of the still flat hand, after fit_recording: a pixel near a point
 * of the silhouette is hand or background where the database's nearest
 * flat hand, read through the fitted correction, and the frame's own mask
 * agree and its 5 x 5 neighbourhood of the silhouette is all of that class
 * (the boundary is left out). 0 (learned, or a GREY recording: nothing to
 * learn), -1 with one sentence saying what to change when the model does
 * not tell CAL_MIN_SKIN_PERMILLE of each class apart, or 1 (out->skin_note
 * says why) when the hand's outline agrees too little with every flat hand
 * of the database to take samples from: the correction stands, no model. */
static int learn_skin(const hp_db *db, const cal_rec *r, hp_calibration *out, char *err, size_t cap)
{
    cal_work *w = r->w;
    int32_t ref[CAL_MAX_REFERENCES];
    int nref, i, e, used = 0, seg = out->segmentation, last;
    hp_skin_model m;
    hp_skin_fit fit;
    out->has_skin = 0;
    if (r->h->n == 0 || r->h->format == HP_FORMAT_GREY)
        return 0; /* no colour to learn */
    if (hp_sampler_for_db(&w->turned, &db->header, &r->h->camera, &out->mount) != HP_OK ||
        (nref = flat_references(db, ref, w->dist)) == 0) {
        snprintf(err, cap, "no skin model: the database gives no flat hand to place it");
        return -1;
    }
    hp_skin_counts_clear(&w->counts);
    last = out->first_frame + out->frames < r->h->kept ? out->first_frame + out->frames : r->h->kept;
    for (i = out->first_frame; i < last; i++) {
        hp_bitmap64 sil;
        const uint64_t *best = NULL;
        int bestd = 1 << 30;
        if (hp_sample(mask_of(r, seg, i), &w->turned, &sil) != HP_OK)
            continue;
        for (e = 0; e < nref; e++) {
            const uint64_t *rr = db->silhouettes + (size_t)ref[e] * HP_SIL_SIZE;
            int d = distance(&sil, rr);
            if (d < bestd) {
                bestd = d;
                best = rr;
            }
        }
        count_frame(&w->counts, &w->frames[i], &w->turned, best, &sil);
        used++;
    }
    if (!used) {
        snprintf(err, cap, "no skin model: the still flat hand is not among the first %d frames of the recording: "
                 "start the recording with it", CAL_KEEP_FRAMES);
        return -1;
    }
    if (hp_skin_model_fit(&m, &w->counts, &fit) != HP_OK) {
        /* too few pixels where this hand and the database's flat hands agree
         * (a hand unlike all of them): the correction stands, the skin is not
         * learned */
        out->skin_note = "no skin learned: the hand's outline and the database's flat hands agree too little to "
                         "tell its pixels from the background's; the fixed binarization stays";
        return 1;
    }
    if (fit.hand_kept_permille < CAL_MIN_SKIN_PERMILLE || fit.background_rejected_permille < CAL_MIN_SKIN_PERMILLE) {
        overlap_message(&fit, err, cap);
        return -1;
    }
    out->skin = m;
    out->skin_fit = fit;
    out->has_skin = 1;
    return 0;
}

int hp_calibrate_fit(void *workspace, size_t size, const hp_db *db, unsigned flags, hp_calibration *out, char *why,
                     size_t why_size)
{
    char none[1];
    cal_rec r;
    int st;
    if (!db || !out || (!why && why_size))
        return HP_ERR_NULL;
    if (!why) {
        why = none;
        why_size = sizeof none;
    }
    why[0] = '\0';
    memset(out, 0, sizeof *out);
    if ((st = bind(workspace, size, &r, 1)) != HP_OK)
        return st;
    if (flags & ~(unsigned)HP_CALIBRATE_NO_SKIN)
        return HP_ERR_PARAM;
    if (!db->silhouettes || !db->joints || db->count == 0)
        return HP_ERR_PARAM;
    if (db->header.norm_mode != HP_NORM_FIXED) {
        snprintf(why, why_size, "the database is not of the fixed normalization: calibration reads its whole-frame "
                 "view");
        return HP_ERR_RECORDING;
    }
    if (fit_recording(db, &r, out, why, why_size))
        return HP_ERR_RECORDING;
    if (!(flags & HP_CALIBRATE_NO_SKIN) && learn_skin(db, &r, out, why, why_size) < 0)
        return HP_ERR_RECORDING;
    return HP_OK;
}
