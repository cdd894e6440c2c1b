/* hands64.h - random hand-like 64x64 silhouettes and their features, for
 * database and search tests and benchmarks: a palm and five fingers as
 * capsules, each finger with its own flexion (foreshortening) and spread,
 * the hand shifted and scaled a little, as a camera on the back of the hand
 * would see a pose. Deterministic for a seed. */
#ifndef HANDS64_H
#define HANDS64_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "handpose_stages.h"

typedef struct { uint32_t s; } h64_rng;

static inline uint32_t h64_next(h64_rng *r)
{
    r->s ^= r->s << 13;
    r->s ^= r->s >> 17;
    r->s ^= r->s << 5;
    return r->s;
}

static inline double h64_uniform(h64_rng *r, double lo, double hi)
{
    return lo + (hi - lo) * (double)(h64_next(r) % 100000u) / 100000.0;
}

static inline void h64_capsule(hp_bitmap64 *b, double ax, double ay, double bx, double by, double rad)
{
    int x, y;
    double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            double t = len2 > 0 ? ((x - ax) * dx + (y - ay) * dy) / len2 : 0, ex, ey;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            ex = x - (ax + t * dx);
            ey = y - (ay + t * dy);
            if (ex * ex + ey * ey <= rad * rad)
                b->row[y] |= 1ull << x;
        }
}

/* A pose as the camera sees it: per finger flexion 0..1 (0 straight) and a
 * small angle offset, the fingers' spread, the hand's shift and scale. */
typedef struct {
    double flex[5], wobble[5];
    double spread, sx, sy, scale;
} h64_pose;

static inline void h64_random_pose(h64_pose *p, h64_rng *r)
{
    int f;
    for (f = 0; f < 5; f++) {
        p->flex[f] = h64_uniform(r, 0, 1);
        p->wobble[f] = h64_uniform(r, -0.1, 0.1);
    }
    p->spread = h64_uniform(r, 0.6, 1.4);
    p->sx = h64_uniform(r, -3, 3);
    p->sy = h64_uniform(r, -3, 3);
    p->scale = h64_uniform(r, 0.9, 1.1);
}

/* a + t (b - a), field by field: a smooth motion between two poses. */
static inline void h64_lerp(const h64_pose *a, const h64_pose *b, double t, h64_pose *out)
{
    int f;
    for (f = 0; f < 5; f++) {
        out->flex[f] = a->flex[f] + t * (b->flex[f] - a->flex[f]);
        out->wobble[f] = a->wobble[f] + t * (b->wobble[f] - a->wobble[f]);
    }
    out->spread = a->spread + t * (b->spread - a->spread);
    out->sx = a->sx + t * (b->sx - a->sx);
    out->sy = a->sy + t * (b->sy - a->sy);
    out->scale = a->scale + t * (b->scale - a->scale);
}

static inline void h64_draw(hp_bitmap64 *b, const h64_pose *p)
{
    static const double base_x[5] = {14, 24, 33, 42, 50}, len[5] = {22, 34, 38, 35, 27};
    static const double dir[5] = {-0.9, -0.25, 0.0, 0.2, 0.45};
    int f, y, x;
    memset(b, 0, sizeof *b);
    for (y = 0; y < 64; y++) /* palm: the lower part of the frame */
        for (x = 0; x < 64; x++) {
            double ex = (x - 32 - p->sx) / (22 * p->scale), ey = (y - 56 - p->sy) / (16 * p->scale);
            if (ex * ex + ey * ey <= 1)
                b->row[y] |= 1ull << x;
        }
    for (f = 0; f < 5; f++) {
        double a = f ? dir[f] * p->spread + p->wobble[f] : -1.1 + 0.8 * p->flex[0]; /* the thumb swings across */
        double l = len[f] * p->scale * (1.0 - 0.75 * p->flex[f]);
        double x0 = base_x[f] + p->sx, y0 = (f ? 46 : 54) + p->sy;
        h64_capsule(b, x0, y0, x0 + l * sin(a), y0 - l * cos(a), 3.2 * p->scale);
    }
}

static inline void h64_hand(hp_bitmap64 *b, h64_rng *r)
{
    h64_pose p;
    h64_random_pose(&p, r);
    h64_draw(b, &p);
}

/* Features of a 64x64 silhouette as hp_features_extract would give them. */
static inline void h64_features(const hp_bitmap64 *sil, hp_features *out)
{
    memset(out, 0, sizeof *out);
    out->silhouette = *sil;
    hp_contour(sil, &out->contour);
    hp_hlac(&out->contour, out->hlac);
    hp_thin(sil, &out->ridge, &out->ridge_area, NULL);
}

#endif /* HANDS64_H */
