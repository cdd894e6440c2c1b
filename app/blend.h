/* blend.h - the pose of a frame from its k best database entries, joint by
 * joint (hp_sim --blend, hp_wrist [pose] blend).
 *
 * The default estimate is a weighted median: each entry weighs the poses
 * behind it (db->weights: an entry is the mean of that many rendered poses
 * with the same view) times a decay with its rank, decay_q8[r] =
 * round(256 exp(-r / 16)), so closer matches count more and K can be large
 * without the tail taking over. A median because a joint the camera cannot
 * see (a PIP past the proximal phalanx, a finger curled behind the
 * knuckles) leaves entries that disagree widely and often in two clusters;
 * their median is the answer with the least absolute error, their mean
 * lands between the clusters. Weights are integers so that every machine
 * picks the same entry. BLEND_MEAN keeps the earlier estimate (weights
 * without decay, mean) for comparison. */
#ifndef APP_BLEND_H
#define APP_BLEND_H

#include <math.h>
#include <stdint.h>

#include "handpose.h"

enum { BLEND_MEDIAN = 0, BLEND_MEAN = 1 };

typedef char blend_decay_covers_max_k[HP_SEARCH_MAX_K == 32 ? 1 : -1]; /* decay_q8 has 32 ranks */

/* out[j] = the estimate of joint j over best[0..k) (stopping at the first
 * -1), in the database's 0.01 degree. If sd is not NULL, sd[j] is the
 * spread: the weighted mean absolute deviation of the entries' joint j
 * from out[j] (0.01 degree), how little the view says of the joint.
 * Returns how many entries were used (0: out and sd are all zero). */
static inline int blend_angles_sd(const hp_db *db, const int32_t *best, int k, int mode, double out[HP_JOINTS],
                                  double sd[HP_JOINTS])
{
    /* round(256 exp(-r / 16)), r = 0..HP_SEARCH_MAX_K - 1 */
    static const uint16_t decay_q8[HP_SEARCH_MAX_K] = {256, 240, 226, 212, 199, 187, 176, 165, 155, 146, 137,
                                                       129, 121, 114, 107, 100, 94,  88,  83,  78,  73,  69,
                                                       65,  61,  57,  54,  50,  47,  44,  42,  39,  37};
    uint64_t w[HP_SEARCH_MAX_K], total = 0;
    int j, i, n = 0;
    if (k > HP_SEARCH_MAX_K)
        k = HP_SEARCH_MAX_K;
    for (i = 0; i < k && best[i] >= 0; i++, n++) {
        w[i] = (uint64_t)db->weights[best[i]] * (mode == BLEND_MEAN ? 1u : decay_q8[i]);
        total += w[i];
    }
    for (j = 0; j < HP_JOINTS; j++) {
        if (n == 0) {
            out[j] = 0;
        } else if (mode == BLEND_MEAN) {
            double s = 0;
            for (i = 0; i < n; i++)
                s += (double)w[i] * db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j];
            out[j] = s / (double)total;
        } else { /* the first value, in ascending order, at which the weight reaches half the total */
            int16_t v[HP_SEARCH_MAX_K];
            uint64_t vw[HP_SEARCH_MAX_K], cum = 0;
            for (i = 0; i < n; i++) { /* insertion sort by value: n <= HP_SEARCH_MAX_K */
                int16_t x = db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j];
                int p = i;
                while (p > 0 && v[p - 1] > x) {
                    v[p] = v[p - 1];
                    vw[p] = vw[p - 1];
                    p--;
                }
                v[p] = x;
                vw[p] = w[i];
            }
            for (i = 0; i < n - 1; i++) {
                cum += vw[i];
                if (2 * cum >= total)
                    break;
            }
            out[j] = v[i];
        }
        if (sd) {
            double s = 0;
            for (i = 0; i < n; i++)
                s += (double)w[i] * fabs(db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j] - out[j]);
            sd[j] = n ? s / (double)total : 0;
        }
    }
    return n;
}

/* The same per part: the joints of part p (thumb 0-3, finger f 4+4f..7+4f)
 * are estimated from part p's entries best[p * k .. p * k + k)
 * (hp_parts_rank's layout). Returns the fewest entries any part used. */
static inline int blend_parts(const hp_db *db, const int32_t *best, int k, int mode, double out[HP_JOINTS],
                              double sd[HP_JOINTS])
{
    int p, j, fewest = k;
    for (p = 0; p < HP_PARTS; p++) {
        double part[HP_JOINTS], part_sd[HP_JOINTS];
        int n = blend_angles_sd(db, best + p * k, k, mode, part, sd ? part_sd : NULL);
        for (j = 4 * p; j < 4 * p + 4; j++) {
            out[j] = part[j];
            if (sd)
                sd[j] = part_sd[j];
        }
        if (n < fewest)
            fewest = n;
    }
    return fewest;
}

/* The programs' answer: per part (best in hp_parts_rank's layout) or for
 * the whole hand (best: the search's k best). */
static inline int blend_answer(const hp_db *db, const int32_t *best, int k, int parts, int mode,
                               double out[HP_JOINTS], double sd[HP_JOINTS])
{
    return parts ? blend_parts(db, best, k, mode, out, sd) : blend_angles_sd(db, best, k, mode, out, sd);
}

#endif /* APP_BLEND_H */
