/* otsu.c - Otsu's threshold of a 256-bin histogram, in exact integers.
 *
 * The between-class variance at level t is, up to the constant 1/N^2,
 *     a^2 / b,  a = N*S1 - n1*S,  b = n1 * (N - n1)
 * with n1 / S1 the count / level sum of {<= t} and N / S those of all. With
 * N < 2^23: |a| < 2^52, a^2 < 2^104, b < 2^46, so a1^2*b2 vs a2^2*b1 is
 * compared in 192-bit integers. OpenCV (getThreshVal_Otsu) evaluates the
 * same quantity in double, skipping classes below FLT_EPSILON (never the
 * case for N < 2^23 and n1 >= 1) and keeping the first strict maximum, so
 * both agree except where double rounding breaks an exact tie.
 */
#include "hp_internal.h"

typedef struct { uint64_t w[3]; } u192; /* w[0] least significant */

static void mul_64x64(uint64_t a, uint64_t b, uint64_t *hi, uint64_t *lo)
{
    uint64_t a0 = a & 0xffffffffu, a1 = a >> 32, b0 = b & 0xffffffffu, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    *lo = (mid << 32) | (p00 & 0xffffffffu);
    *hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
}

/* a^2 * b for a < 2^64 (only < 2^52 used), b < 2^64. */
static u192 square_times(uint64_t a, uint64_t b)
{
    uint64_t sh, sl, h1, l1, h2, l2;
    u192 r;
    mul_64x64(a, a, &sh, &sl);
    mul_64x64(sl, b, &h1, &l1);
    mul_64x64(sh, b, &h2, &l2);
    r.w[0] = l1;
    r.w[1] = h1 + l2;
    r.w[2] = h2 + (r.w[1] < h1);
    return r;
}

static int u192_greater(u192 x, u192 y)
{
    if (x.w[2] != y.w[2]) return x.w[2] > y.w[2];
    if (x.w[1] != y.w[1]) return x.w[1] > y.w[1];
    return x.w[0] > y.w[0];
}

int hp_otsu_threshold(const uint32_t hist[256], int *t)
{
    uint64_t n = 0, s = 0, n1 = 0, s1 = 0;
    uint64_t best_a = 0, best_b = 1;  /* best ratio so far: 0 / 1 */
    int i, best = 0;

    if (!hist || !t)
        return HP_ERR_NULL;
    for (i = 0; i < 256; i++) {
        n += hist[i];
        s += (uint64_t)hist[i] * (uint64_t)i;
    }
    if (n >= 8388608u)
        return HP_ERR_TOO_LARGE;
    for (i = 0; i < 255; i++) {
        int64_t a;
        uint64_t ua, b;
        n1 += hist[i];
        s1 += (uint64_t)hist[i] * (uint64_t)i;
        if (n1 == 0 || n1 == n)
            continue;
        a = (int64_t)(n * s1) - (int64_t)(n1 * s);
        ua = (uint64_t)(a < 0 ? -a : a);
        b = n1 * (n - n1);
        /* ua^2 / b > best_a^2 / best_b  <=>  ua^2 * best_b > best_a^2 * b */
        if (u192_greater(square_times(ua, best_b), square_times(best_a, b))) {
            best_a = ua;
            best_b = b;
            best = i;
        }
    }
    *t = best;
    return HP_OK;
}
