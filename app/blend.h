/* blend.h - the pose of a frame from its k best database entries: their
 * mean, joint by joint (hp_sim --blend, hp_wrist [pose] blend). */
#ifndef APP_BLEND_H
#define APP_BLEND_H

#include "handpose.h"

/* out[j] = mean over best[0..k) (stopping at the first -1) of entry
 * joint j, in the database's 0.01 degree. Returns how many were averaged
 * (0: out is all zero). */
static inline int blend_angles(const hp_db *db, const int32_t *best, int k, double out[HP_JOINTS])
{
    int j, i, n = 0;
    for (j = 0; j < HP_JOINTS; j++)
        out[j] = 0;
    for (i = 0; i < k && best[i] >= 0; i++, n++)
        for (j = 0; j < HP_JOINTS; j++)
            out[j] += db->joints[(size_t)best[i] * HP_JOINTS + (size_t)j];
    for (j = 0; j < HP_JOINTS; j++)
        out[j] /= n ? n : 1;
    return n;
}

#endif /* APP_BLEND_H */
