/* pose.c - the product's answer for a frame: features in, 20 joint angles
 * with a per-joint spread out (hp_pose_estimate).
 *
 * The search gives the k best entries of the whole hand (tracked: seeded
 * with the previous frame's whole list, which changes its speed, never its
 * answer). Per part (thumb, each finger), hp_parts_rank ranks the search's
 * candidates again on the part's region of the image, and each part takes
 * its four joints from its own k best. A joint's value is a weighted
 * median of those entries' values. Entry i, with score s_i (its E, or its
 * part's score; s_0 the best), weighs the poses behind it (db->weights: an
 * entry is the mean of that many rendered poses with the same view) times
 * a kernel of how much worse it matches:
 *
 *   w_i = poses_i * round(65535 exp(-x / 32)),  x = floor(32 (s_i - s_0) / max(s_0, 1))
 *
 * and 0 once x reaches 256 (s_i > 9 s_0). Why a kernel of the score and
 * not the rank: the views of a finger curled behind the knuckles are all
 * alike, so the database merged them into a few heavy entries, while the
 * views just before it disappears are many distinct light ones; a held-out
 * hand matches both about equally (its shape differs from every database
 * shape), and a list cut at rank k keeps the many light ones and drops the
 * heavy ones. Why a median: a joint the camera cannot see leaves entries
 * that disagree widely, often in two clusters; their median is the answer
 * with the least absolute error, their mean lands between the clusters.
 * HP_POSE_MEAN is the earlier estimate (the mean, weighted by the poses
 * alone), kept for comparison.
 *
 * A robot hand's joints (hp_pose_params.robot, a robot section of the
 * database: every entry's pose retargeted at build time) are blended the
 * same way from the same lists and weights: each robot joint over the list
 * of the part it belongs to (its finger), a joint of several fingers (a
 * wrist) over the whole hand's k best. So the robot's answer costs the
 * frame only its blend, not an optimisation (docs/retargeting.md).
 *
 * Everything is integer, so every machine gives the same bytes: weights
 * below 2^32, a joint below 2^16 in 0.01 degree, 1024 entries at most -
 * sums below 2^58.
 */
#include <string.h>

#include "hp_internal.h"

/* round(65535 exp(-i / 32)), i = 0..255 */
static const uint16_t kernel_q16[256] = {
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

#define POSE_MAGIC 0x48505053u /* "HPPS": a workspace hp_pose_workspace_init() has set up */

typedef struct {
    int16_t v;
    uint64_t w;
} pair_t;

/* The workspace: the previous frame's list (the next search's seeds), then
 * the lists and the blend's scratch. */
typedef struct {
    uint32_t magic;
    int nseeds;
    int32_t seeds[HP_SEARCH_MAX_K];
    int32_t cand[HP_SEARCH_MAX_K];
    uint64_t cand_score[HP_SEARCH_MAX_K]; /* the whole hand's scores of cand (a wrist's joints) */
    int32_t best[HP_SEARCH_MAX_K * HP_PARTS];
    uint64_t score[HP_SEARCH_MAX_K * HP_PARTS];
    uint64_t w[HP_SEARCH_MAX_K];
    pair_t pr[HP_SEARCH_MAX_K], tmp[HP_SEARCH_MAX_K];
} pose_ws;

void hp_pose_params_default(hp_pose_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->k = HP_CONFIG_POSE_K;
    p->parts = -1;
    p->candidates = HP_CONFIG_PARTS_CANDIDATES;
    p->parts_mix_q8 = HP_CONFIG_PARTS_OTHERS_Q8;
    p->blend = HP_POSE_MEDIAN;
    p->track = 1;
    p->paper = 0;
    p->robot = -1;
    p->budget = HP_CONFIG_POSE_BUDGET;
}

size_t hp_pose_workspace_size(void)
{
    return sizeof(pose_ws);
}

static int ws_check(void *workspace, size_t size)
{
    if (!workspace)
        return HP_ERR_NULL;
    if (!HP_ALIGNED8(workspace))
        return HP_ERR_ALIGN;
    if (size < sizeof(pose_ws))
        return HP_ERR_BUFFER;
    return HP_OK;
}

int hp_pose_workspace_init(void *workspace, size_t size)
{
    pose_ws *w = (pose_ws *)workspace;
    int st = ws_check(workspace, size);
    if (st != HP_OK)
        return st;
    w->magic = POSE_MAGIC;
    w->nseeds = 0;
    return HP_OK;
}

const char *hp_pose_params_reason(const hp_pose_params *p, const hp_db *db)
{
    if (!p || !db)
        return "no settings or no database (a NULL pointer)";
    if (p->paper != 0 && p->paper != 1)
        return "paper wants 0 or 1";
    if (!p->paper) {
        if (p->k < 1 || p->k > HP_SEARCH_MAX_K)
            return "k (the entries blended) wants 1..HP_SEARCH_MAX_K";
        if (p->parts < -1 || p->parts > 1)
            return "parts wants -1 (auto), 0 or 1";
        if (p->candidates < 1 || p->candidates > HP_SEARCH_MAX_K)
            return "candidates wants 1..HP_SEARCH_MAX_K";
        if (p->parts_mix_q8 > 256)
            return "parts_mix_q8 wants 0..256";
        if (p->blend != HP_POSE_MEDIAN && p->blend != HP_POSE_MEAN)
            return "blend wants HP_POSE_MEDIAN or HP_POSE_MEAN";
        if (p->parts == 1 && !(db->header.flags & HP_DB_FLAG_PARTS))
            return "parts = 1, but the database has no part table (db_tools builds one with the fixed "
                   "normalization)";
    }
    if (p->track != 0 && p->track != 1)
        return "track wants 0 or 1";
    if (p->robot < -1 || (p->robot >= 0 && (uint32_t)p->robot >= db->header.robot_count))
        return "robot is not one of the database's robots (hp_db_find_robot)";
    return NULL;
}

int hp_pose_params_check(const hp_pose_params *p, const hp_db *db, int *parts)
{
    if (!p || !db)
        return HP_ERR_NULL;
    if (hp_pose_params_reason(p, db))
        return HP_ERR_PARAM;
    if (parts)
        *parts = !p->paper && p->parts != 0 && (db->header.flags & HP_DB_FLAG_PARTS);
    return HP_OK;
}

/* Entry i's weight: its poses times the kernel of score[i] against
 * score[0] (mean: the poses alone). */
static uint64_t weight(const hp_db *db, const int32_t *best, const uint64_t *score, int i, hp_pose_blend blend)
{
    uint64_t poses = db->weights[best[i]], s0, x;
    if (blend == HP_POSE_MEAN)
        return poses;
    s0 = score[0] ? score[0] : 1;
    x = score[i] <= score[0] ? 0 : (score[i] - score[0]) / s0 * 32 + (score[i] - score[0]) % s0 * 32 / s0;
    return x >= 256 ? 0 : poses * kernel_q16[x];
}

/* One pass of the radix sort: a[0..n) into b by byte `shift` of the key
 * (the value with its sign bit flipped, so that unsigned order is signed
 * order), stable. */
static void radix_pass(const pair_t *a, pair_t *b, int n, int shift)
{
    uint16_t count[256];
    int i, c, sum = 0;
    memset(count, 0, sizeof count);
    for (i = 0; i < n; i++)
        count[((uint16_t)a[i].v ^ 0x8000u) >> shift & 0xffu]++;
    for (c = 0; c < 256; c++) {
        int x = count[c];
        count[c] = (uint16_t)sum;
        sum += x;
    }
    for (i = 0; i < n; i++)
        b[count[((uint16_t)a[i].v ^ 0x8000u) >> shift & 0xffu]++] = a[i];
}

/* a[0..n) in ascending value order, through tmp: two byte passes, a few
 * thousand instructions for 256 pairs where a comparison sort through a
 * callback took tens of thousands; a short list by insertion (the passes'
 * 256 buckets would cost more than the list). */
static void sort_pairs(pair_t *a, pair_t *tmp, int n)
{
    int i, j;
    if (n <= 24) {
        for (i = 1; i < n; i++) {
            pair_t x = a[i];
            for (j = i; j > 0 && a[j - 1].v > x.v; j--)
                a[j] = a[j - 1];
            a[j] = x;
        }
        return;
    }
    radix_pass(a, tmp, n, 0);
    radix_pass(tmp, a, n, 8);
}

/* n / d rounded to nearest, halves away from zero (d > 0). */
static int32_t div_round(int64_t n, uint64_t d)
{
    uint64_t m = n < 0 ? (uint64_t)(-n) : (uint64_t)n, q = (m + d / 2) / d;
    return n < 0 ? -(int32_t)q : (int32_t)q;
}

/* The weights of best[0..k) (stopping at the first -1) with their scores
 * in the same, ascending order, into ws->w. Returns how many entries are
 * listed; *total their weights' sum. */
static int list_weights(const hp_db *db, pose_ws *ws, const int32_t *best, const uint64_t *score, int k,
                        hp_pose_blend blend, uint64_t *total)
{
    int i;
    *total = 0;
    for (i = 0; i < k && best[i] >= 0; i++) {
        ws->w[i] = weight(db, best, score, i, blend);
        *total += ws->w[i];
    }
    return i;
}

/* One joint, column j of vals (stride values an entry), blended over
 * best[0..n) with the weights list_weights left: its value and spread
 * (both 0 without weight). */
static void blend_column(pose_ws *ws, const int16_t *vals, size_t stride, size_t j, const int32_t *best, int n,
                         uint64_t total, hp_pose_blend blend, int32_t *value, int32_t *spread)
{
    uint64_t dev = 0;
    int32_t v;
    int i;
    if (n == 0 || total == 0) {
        *value = *spread = 0;
        return;
    }
    if (blend == HP_POSE_MEAN) {
        int64_t s = 0;
        for (i = 0; i < n; i++)
            s += (int64_t)ws->w[i] * vals[(size_t)best[i] * stride + j];
        v = div_round(s, total);
    } else { /* the first value, in ascending order, at which the weight reaches half the total */
        uint64_t cum = 0;
        int m = 0;
        for (i = 0; i < n; i++)
            if (ws->w[i]) {
                ws->pr[m].v = vals[(size_t)best[i] * stride + j];
                ws->pr[m++].w = ws->w[i];
            }
        /* equal values are interchangeable: any order among them picks the same value */
        sort_pairs(ws->pr, ws->tmp, m);
        for (i = 0; i < m - 1; i++) {
            cum += ws->pr[i].w;
            if (2 * cum >= total)
                break;
        }
        v = ws->pr[i].v;
    }
    for (i = 0; i < n; i++) { /* the weighted mean distance from the answer: how little the view says */
        int32_t d = vals[(size_t)best[i] * stride + j] - v;
        dev += ws->w[i] * (uint64_t)(d < 0 ? -d : d);
    }
    *value = v;
    *spread = div_round((int64_t)dev, total);
}

/* What one list answers: human joints j0 <= j < j1, and the robot's
 * joints whose part is `part` (HP_ROBOT_WHOLE_HAND: those of no one
 * finger; -1: all of them). Returns how many entries were listed. */
static int blend_list(const hp_db *db, pose_ws *ws, const int32_t *best, const uint64_t *score, int k,
                      hp_pose_blend blend, int j0, int j1, const hp_robot *robot, int part, hp_pose *out)
{
    uint64_t total;
    int n = list_weights(db, ws, best, score, k, blend, &total), j;
    for (j = j0; j < j1; j++)
        blend_column(ws, db->joints, HP_JOINTS, (size_t)j, best, n, total, blend, &out->joint_cdeg[j],
                     &out->spread_cdeg[j]);
    if (robot) {
        for (j = 0; j < out->robot_joints; j++)
            if (part < 0 || robot->part[j] == part)
                blend_column(ws, robot->values, (size_t)out->robot_joints, (size_t)j, best, n, total, blend,
                             &out->robot_cdeg[j], &out->robot_spread_cdeg[j]);
    }
    return n;
}

int hp_pose_estimate(const hp_db *db, const hp_pose_params *p, const hp_features *ft, void *workspace,
                     size_t workspace_size, hp_pose *out)
{
    hp_pose_params def;
    pose_ws *ws = (pose_ws *)workspace;
    hp_robot robot_joints;
    const hp_robot *robot = NULL;
    int32_t *list;
    uint64_t *score;
    int st, parts, k, n, fewest, q;

    if (!db || !ft || !out)
        return HP_ERR_NULL;
    if ((st = ws_check(workspace, workspace_size)) != HP_OK)
        return st;
    if (ws->magic != POSE_MAGIC)
        return HP_ERR_PARAM; /* not set up by hp_pose_workspace_init() */
    if (!p) {
        hp_pose_params_default(&def);
        p = &def;
    }
    if ((st = hp_pose_params_check(p, db, &parts)) != HP_OK)
        return st;
    memset(out, 0, sizeof *out);
    out->match.index = out->match.runner_up = -1;

    k = p->paper ? 1 : p->k;
    n = parts ? p->candidates : k;
    list = parts ? ws->cand : ws->best;
    score = parts ? ws->cand_score : ws->score;
    if (p->track) {
        for (q = 0; q < ws->nseeds; q++) /* a list from another database seeds nothing */
            if (ws->seeds[q] < -1 || (ws->seeds[q] >= 0 && (uint32_t)ws->seeds[q] >= db->count))
                ws->seeds[q] = -1;
        st = hp_search_seeded_k(db, ft, ws->seeds, ws->nseeds, n, p->budget, &out->match, list, score);
    } else {
        static const int32_t none = -1;
        st = hp_search_seeded_k(db, ft, &none, 1, n, p->budget, &out->match, list, score);
    }
    if (st != HP_OK)
        return st; /* HP_NO_MATCH (the pose is zero, index -1) or an error */
    memcpy(ws->seeds, list, (size_t)n * sizeof list[0]);
    ws->nseeds = n;
    if (p->robot >= 0 && hp_db_robot(db, p->robot, &robot_joints) == HP_OK)
        robot = &robot_joints; /* the index was checked with the settings */
    out->robot_joints = robot ? robot->joints : 0;
    if (parts) {
        if ((st = hp_parts_rank(db, ft, ws->cand, n, k, p->parts_mix_q8, ws->best, ws->score)) != HP_OK)
            return st;
        fewest = k;
        for (q = 0; q < HP_PARTS; q++) {
            int got = blend_list(db, ws, ws->best + q * k, ws->score + q * k, k, p->blend, 4 * q, 4 * q + 4,
                                 robot, q, out);
            if (got < fewest)
                fewest = got;
        }
        out->entries = fewest;
        if (robot) /* a wrist's joints: the whole hand's k best, as the search ranked them */
            blend_list(db, ws, ws->cand, ws->cand_score, k < n ? k : n, p->blend, 0, 0, robot, HP_ROBOT_WHOLE_HAND,
                       out);
    } else {
        out->entries = blend_list(db, ws, ws->best, ws->score, k, p->paper ? HP_POSE_MEDIAN : p->blend, 0,
                                  HP_JOINTS, robot, -1, out);
    }
    return HP_OK;
}
