/* synth.h - a synthetic back-of-hand frame for tests and benchmarks: a
 * skin-toned hand (palm ellipse, five capsule fingers) over a textured,
 * non-skin background with sensor noise. Deterministic for a seed. */
#ifndef SYNTH_H
#define SYNTH_H

#include <stdint.h>

static inline uint32_t synth_rng(uint32_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 17;
    *s ^= *s << 5;
    return *s;
}

static inline int synth_in_capsule(int px, int py, int ax, int ay, int bx, int by, int r)
{
    long dx = bx - ax, dy = by - ay, qx = px - ax, qy = py - ay;
    long len2 = dx * dx + dy * dy, t = qx * dx + qy * dy;
    double u, ex, ey;
    if (len2 == 0 || t <= 0)
        return qx * qx + qy * qy <= (long)r * r;
    if (t >= len2) {
        qx = px - bx;
        qy = py - by;
        return qx * qx + qy * qy <= (long)r * r;
    }
    u = (double)t / (double)len2;
    ex = (double)qx - u * (double)dx;
    ey = (double)qy - u * (double)dy;
    return ex * ex + ey * ey <= (double)r * r;
}

/* Is (x, y) on the hand, for a frame of w x h (geometry scales with it)? */
static inline int synth_hand_at(int x, int y, int w, int h)
{
    static const int fingers[5][5] = {
        /* base x, base y, tip x, tip y, radius: per mille of the frame */
        {390, 640, 300, 120, 40}, {500, 620, 500, 60, 42}, {610, 640, 690, 110, 40},
        {700, 690, 820, 260, 34}, {290, 800, 120, 560, 48}};
    int i;
    long ex = (long)(x * 1000 / w) - 520, ey = (long)(y * 1000 / h) - 860;
    if (ex * ex * 100 / (250 * 250) + ey * ey * 100 / (230 * 230) <= 100)
        return 1;
    for (i = 0; i < 5; i++)
        if (synth_in_capsule(x * 1000 / w, y * 1000 / h, fingers[i][0], fingers[i][1],
                             fingers[i][2], fingers[i][3], fingers[i][4]))
            return 1;
    return 0;
}

/* RGB24 frame; tone 0 light .. 2 dark skin. */
static inline void synth_hand_rgb(uint8_t *rgb, int w, int h, int stride, uint32_t seed, int tone)
{
    static const uint8_t skin[3][3] = {{224, 172, 140}, {190, 130, 95}, {120, 75, 52}};
    uint32_t s = seed ? seed : 1;
    int x, y, c;
    for (y = 0; y < h; y++) {
        uint8_t *row = rgb + (long)y * stride;
        for (x = 0; x < w; x++) {
            int v[3];
            if (synth_hand_at(x, y, w, h)) {
                int shade = 12 - (x * 24) / w; /* light from the left */
                for (c = 0; c < 3; c++)
                    v[c] = skin[tone][c] + shade;
            } else {
                /* blue-green stripes and checks: textured, never skin */
                int t = (((x / 24) + (y / 24)) & 1) * 30 + ((x + 2 * y) % 40 < 20 ? 20 : 0);
                v[0] = 30 + t / 2;
                v[1] = 90 + t;
                v[2] = 140 + t;
            }
            for (c = 0; c < 3; c++) {
                int n = v[c] + (int)(synth_rng(&s) % 13u) - 6;
                row[3 * x + c] = (uint8_t)(n < 0 ? 0 : n > 255 ? 255 : n);
            }
        }
    }
}

/* RGB24 -> YUYV (BT.601 full range, chroma of the pair averaged). */
static inline void synth_rgb_to_yuyv(const uint8_t *rgb, int w, int h, int rgb_stride, uint8_t *yuyv,
                              int yuyv_stride)
{
    int x, y;
    for (y = 0; y < h; y++) {
        const uint8_t *p = rgb + (long)y * rgb_stride;
        uint8_t *o = yuyv + (long)y * yuyv_stride;
        for (x = 0; x + 1 < w; x += 2) {
            int r = (p[3 * x] + p[3 * x + 3]) / 2, g = (p[3 * x + 1] + p[3 * x + 4]) / 2,
                b = (p[3 * x + 2] + p[3 * x + 5]) / 2;
            o[2 * x] = (uint8_t)((19595 * p[3 * x] + 38470 * p[3 * x + 1] + 7471 * p[3 * x + 2] + 32768) >> 16);
            o[2 * x + 2] = (uint8_t)((19595 * p[3 * x + 3] + 38470 * p[3 * x + 4] + 7471 * p[3 * x + 5] + 32768) >> 16);
            o[2 * x + 1] = (uint8_t)(((-11058 * r - 21710 * g + 32768 * b + 32768) >> 16) + 128);
            o[2 * x + 3] = (uint8_t)(((32768 * r - 27439 * g - 5329 * b + 32768) >> 16) + 128);
        }
    }
}

#endif /* SYNTH_H */
