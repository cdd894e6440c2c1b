/* blend.h - the pose of a frame from its k best database entries: their
 * mean, joint by joint (hp_sim --blend, hp_wrist [pose] blend). */
#ifndef APP_BLEND_H
#define APP_BLEND_H

#include <math.h>

#include "handpose.h"

/* out[j] = mean over best[0..k) (stopping at the first -1) of entry
 * joint j, in the database's 0.01 degree, each entry weighted by the poses
 * behind it (db->weights: an entry is the mean of that many rendered poses
 * with the same view, so this is the mean of all the poses behind the K
 * best views). If sd is not NULL, sd[j] is the weighted standard deviation
 * of joint j over those entries (0.01 degree): how little the view says of
 * it. Returns how many entries were averaged (0: out is all zero). */
static inline int blend_angles_sd(const hp_db *db, const int32_t *best, int k, double out[HP_JOINTS],
                                  double sd[HP_JOINTS])
{
    int j, i, n = 0;
    double wsum = 0;
    for (j = 0; j < HP_JOINTS; j++)
        out[j] = 0;
    for (i = 0; i < k && best[i] >= 0; i++, n++) {
        double w = db->weights[best[i]];
        wsum += w;
        for (j = 0; j < HP_JOINTS; j++)
            out[j] += w * db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j];
    }
    for (j = 0; j < HP_JOINTS; j++)
        out[j] /= wsum > 0 ? wsum : 1;
    if (sd) { /* the spread of the entries about that mean: how little the view says of the joint */
        for (j = 0; j < HP_JOINTS; j++)
            sd[j] = 0;
        for (i = 0; i < n; i++) {
            double w = db->weights[best[i]];
            for (j = 0; j < HP_JOINTS; j++) {
                double d = db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j] - out[j];
                sd[j] += w * d * d;
            }
        }
        for (j = 0; j < HP_JOINTS; j++)
            sd[j] = sqrt(sd[j] / (wsum > 0 ? wsum : 1));
    }
    return n;
}

static inline int blend_angles(const hp_db *db, const int32_t *best, int k, double out[HP_JOINTS])
{
    return blend_angles_sd(db, best, k, out, NULL);
}

/* The same per part: the joints of part p (thumb 0-3, finger f 4+4f..7+4f)
 * are the mean of that joint over part p's entries best[p * k .. p * k + k)
 * (hp_parts_rank's layout). Returns the fewest entries any part averaged. */
static inline int blend_parts(const hp_db *db, const int32_t *best, int k, double out[HP_JOINTS],
                              double sd[HP_JOINTS])
{
    int p, j, fewest = k;
    for (p = 0; p < HP_PARTS; p++) {
        double part[HP_JOINTS], part_sd[HP_JOINTS];
        int n = blend_angles_sd(db, best + p * k, k, part, sd ? part_sd : NULL);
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
static inline int blend_answer(const hp_db *db, const int32_t *best, int k, int parts, double out[HP_JOINTS],
                               double sd[HP_JOINTS])
{
    return parts ? blend_parts(db, best, k, out, sd) : blend_angles_sd(db, best, k, out, sd);
}

#endif /* APP_BLEND_H */
