/* blend.h - the pose of a frame from its k best database entries, joint by
 * joint (hp_sim --blend, hp_wrist [pose] blend and estimate).
 *
 * The default estimate (BLEND_MEDIAN) is a weighted median. Entry i, with
 * score s_i (its E, or its part's score; s_0 the best), weighs the poses
 * behind it (db->weights: an entry is the mean of that many rendered poses
 * with the same view) times a kernel of how much worse it matches:
 *
 *   w_i = poses_i * round(65535 exp(-x / 32)),  x = floor(32 (s_i - s_0) / max(s_0, 1))
 *
 * and 0 once x reaches 256 (s_i > 9 s_0). Why a kernel of the score and not
 * the rank: the views of a finger curled behind the knuckles are all alike,
 * so the database merged them into a few heavy entries, while the views
 * just before it disappears are many distinct light ones; a held-out hand
 * matches both about equally (its shape differs from every database
 * shape), and a list cut at rank K keeps the many light ones and drops the
 * heavy ones. Why a median: a joint the camera cannot see leaves entries
 * that disagree widely, often in two clusters; their median is the answer
 * with the least absolute error, their mean lands between the clusters.
 * Weights are integers so that every machine picks the same entry.
 * BLEND_MEAN is the earlier estimate (the mean, weighted by the poses
 * alone), kept for comparison. */
#ifndef APP_BLEND_H
#define APP_BLEND_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "handpose.h"

enum { BLEND_MEDIAN = 0, BLEND_MEAN = 1 };

/* round(65535 exp(-i / 32)), i = 0..255 */
static const uint16_t blend_kernel_q16[256] = {
    65535, 63519, 61564, 59670, 57834, 56055, 54330, 52659, 51039, 49468, 47946, 46471, 45042, 43656, 42313,
    41011, 39749, 38526, 37341, 36192, 35078, 33999, 32953, 31939, 30957, 30004, 29081, 28186, 27319, 26479,
    25664, 24874, 24109, 23367, 22648, 21951, 21276, 20622, 19987, 19372, 18776, 18198, 17639, 17096, 16570,
    16060, 15566, 15087, 14623, 14173, 13737, 13314, 12905, 12508, 12123, 11750, 11388, 11038, 10698, 10369,
    10050, 9741, 9441, 9151, 8869, 8596, 8332, 8075, 7827, 7586, 7353, 7127, 6907, 6695, 6489,
    6289, 6096, 5908, 5726, 5550, 5379, 5214, 5054, 4898, 4747, 4601, 4460, 4323, 4190, 4061,
    3936, 3815, 3697, 3583, 3473, 3366, 3263, 3162, 3065, 2971, 2879, 2791, 2705, 2622, 2541,
    2463, 2387, 2314, 2242, 2173, 2107, 2042, 1979, 1918, 1859, 1802, 1746, 1693, 1641, 1590,
    1541, 1494, 1448, 1403, 1360, 1318, 1278, 1238, 1200, 1163, 1128, 1093, 1059, 1027, 995,
    964, 935, 906, 878, 851, 825, 800, 775, 751, 728, 706, 684, 663, 642, 623,
    604, 585, 567, 550, 533, 516, 500, 485, 470, 456, 442, 428, 415, 402, 390,
    378, 366, 355, 344, 333, 323, 313, 303, 294, 285, 276, 268, 260, 252, 244,
    236, 229, 222, 215, 209, 202, 196, 190, 184, 178, 173, 168, 162, 157, 153,
    148, 143, 139, 135, 131, 127, 123, 119, 115, 112, 108, 105, 102, 99, 95,
    93, 90, 87, 84, 82, 79, 77, 74, 72, 70, 68, 66, 64, 62, 60,
    58, 56, 54, 53, 51, 50, 48, 47, 45, 44, 42, 41, 40, 39, 37,
    36, 35, 34, 33, 32, 31, 30, 29, 28, 27, 27, 26, 25, 24, 23,
    23};

/* Entry i's weight: its poses times the kernel of score[i] against
 * score[0] (score NULL: the poses alone). */
static inline uint64_t blend_weight(const hp_db *db, const int32_t *best, const uint64_t *score, int i, int mode)
{
    uint64_t poses = db->weights[best[i]], s0, x;
    if (mode == BLEND_MEAN || !score)
        return poses;
    s0 = score[0] ? score[0] : 1;
    x = score[i] <= score[0] ? 0 : (score[i] - score[0]) / s0 * 32 + (score[i] - score[0]) % s0 * 32 / s0;
    return x >= 256 ? 0 : poses * blend_kernel_q16[x];
}

typedef struct {
    int16_t v;
    uint64_t w;
} blend_pair;

static inline int blend_cmp_pair(const void *a, const void *b)
{
    int16_t x = ((const blend_pair *)a)->v, y = ((const blend_pair *)b)->v;
    return (x > y) - (x < y);
}

/* out[j] for j0 <= j < j1 = the estimate of joint j over best[0..k)
 * (stopping at the first -1) with their scores score[0..k) in the same
 * order (ascending), in the database's 0.01 degree. If sd is not NULL,
 * sd[j] is the spread: the weighted mean absolute deviation of the
 * entries' joint j from out[j] (0.01 degree), how little the view says of
 * the joint. Returns how many entries were listed (0: out and sd are all
 * zero). */
static inline int blend_joints(const hp_db *db, const int32_t *best, const uint64_t *score, int k, int mode,
                               int j0, int j1, double out[HP_JOINTS], double sd[HP_JOINTS])
{
    uint64_t w[HP_SEARCH_MAX_K], total = 0;
    blend_pair pr[HP_SEARCH_MAX_K];
    int j, i, n = 0;
    if (k > HP_SEARCH_MAX_K)
        k = HP_SEARCH_MAX_K;
    for (i = 0; i < k && best[i] >= 0; i++, n++) {
        w[i] = blend_weight(db, best, score, i, mode);
        total += w[i];
    }
    for (j = j0; j < j1; j++) {
        if (n == 0 || total == 0) {
            out[j] = 0;
        } else if (mode == BLEND_MEAN) {
            double s = 0;
            for (i = 0; i < n; i++)
                s += (double)w[i] * db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j];
            out[j] = s / (double)total;
        } else { /* the first value, in ascending order, at which the weight reaches half the total */
            uint64_t cum = 0;
            int m = 0;
            for (i = 0; i < n; i++)
                if (w[i]) {
                    pr[m].v = db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j];
                    pr[m++].w = w[i];
                }
            qsort(pr, (size_t)m, sizeof pr[0], blend_cmp_pair);
            for (i = 0; i < m - 1; i++) {
                cum += pr[i].w;
                if (2 * cum >= total)
                    break;
            }
            out[j] = pr[i].v;
        }
        if (sd) {
            double s = 0;
            for (i = 0; i < n; i++)
                s += (double)w[i] * fabs(db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j] - out[j]);
            sd[j] = total ? s / (double)total : 0;
        }
    }
    return n;
}

/* All 20 joints from one list. */
static inline int blend_angles_sd(const hp_db *db, const int32_t *best, const uint64_t *score, int k, int mode,
                                  double out[HP_JOINTS], double sd[HP_JOINTS])
{
    return blend_joints(db, best, score, k, mode, 0, HP_JOINTS, out, sd);
}

/* The same per part: the joints of part p (thumb 0-3, finger f 4+4f..7+4f)
 * are estimated from part p's entries best[p * k .. p * k + k) and their
 * scores score[p * k ..] (hp_parts_rank's layout). Returns the fewest
 * entries any part listed. */
static inline int blend_parts(const hp_db *db, const int32_t *best, const uint64_t *score, int k, int mode,
                              double out[HP_JOINTS], double sd[HP_JOINTS])
{
    int p, fewest = k;
    for (p = 0; p < HP_PARTS; p++) {
        int n = blend_joints(db, best + p * k, score ? score + p * k : NULL, k, mode, 4 * p, 4 * p + 4, out, sd);
        if (n < fewest)
            fewest = n;
    }
    return fewest;
}

/* The lists blend_answer estimates from, made the same way by both
 * programs: the search's k best (seeded by tr when it is not NULL) into
 * best and score; with parts, the search's HP_CONFIG_PARTS_CANDIDATES best
 * into cand, then each part's k best of them (hp_parts_rank, the whole
 * hand's share parts_mix / 256) into best and score. The caller owns cand
 * (HP_SEARCH_MAX_K), best and score (HP_SEARCH_MAX_K * HP_PARTS each).
 * Returns the search's or hp_parts_rank's status. */
static inline int blend_lists(const hp_db *db, hp_tracker *tr, const hp_features *ft, int k, int parts,
                              uint32_t parts_mix, hp_match *m, int32_t *cand, int32_t *best, uint64_t *score)
{
    int n = parts ? HP_CONFIG_PARTS_CANDIDATES : k, st;
    int32_t *found = parts ? cand : best;
    st = tr ? hp_tracker_search_k(tr, db, ft, n, m, found, score) : hp_search_k(db, ft, -1, n, m, found, score);
    if (st == HP_OK && parts)
        st = hp_parts_rank(db, ft, cand, n, k, parts_mix, best, score);
    return st;
}

/* The programs' answer: per part (best and score in hp_parts_rank's
 * layout) or for the whole hand (best and score: the search's k best and
 * their E). */
static inline int blend_answer(const hp_db *db, const int32_t *best, const uint64_t *score, int k, int parts,
                               int mode, double out[HP_JOINTS], double sd[HP_JOINTS])
{
    return parts ? blend_parts(db, best, score, k, mode, out, sd)
                 : blend_angles_sd(db, best, score, k, mode, out, sd);
}

#endif /* APP_BLEND_H */
