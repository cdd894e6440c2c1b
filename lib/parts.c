/* parts.c - the best entries for each part of the hand, among candidates.
 *
 * A camera strapped to the back of the hand sees each finger and the thumb
 * in a region of its own (the database's part table, 8x8 blocks). A part's
 * score of an entry is the paper's rule restricted to the part's region -
 * the HLAC distance over its blocks and P1, P2 counted over its pixels -
 * mixed with the whole hand's E:
 *
 *   S_p = (256 - w) E_p + w E      (w = others_q8, Q8; both E in Q8)
 *
 * The whole-hand term keeps a part that shows nothing (a finger curled
 * behind the knuckles, the thumb out of view) from being answered by an
 * entry that matches the rest of the hand badly. Each part then takes its
 * joints from its own best entries, so a database of N views answers
 * combinations of fingers it never rendered together.
 *
 * Exact integer arithmetic; ties go to the earlier candidate. Nothing is
 * allocated: the lists are built in the caller's best and score; about
 * 1.2 KiB of stack.
 */
#include "search_kernels.h"

/* Insert (s, pos) into the sorted top list of length *len (at most k). */
HP_INLINE void keep_best(uint64_t *score, int32_t *who, int *len, int k, uint64_t s, int32_t id)
{
    int i = *len;
    if (i == k) {
        if (s >= score[k - 1])
            return; /* ties stay with the earlier candidate */
        i = k - 1;
    } else {
        (*len)++;
    }
    while (i > 0 && score[i - 1] > s) {
        score[i] = score[i - 1];
        who[i] = who[i - 1];
        i--;
    }
    score[i] = s;
    who[i] = id;
}

/* The ranking itself, on checked arguments. Every term of a score is a
 * sum over blocks, so each candidate gets one value per block - 256 times
 * its HLAC distance there plus C3, C4 times its P1, P2 pixels there, from
 * the database's per-block kernels (search_kernels.h) - and a part's E_p
 * is the sum of its blocks' values, the whole hand's E the sum of all. */
HP_TARGET_CLONES
static void rank(const hp_db *db, const hp_features *q, const int32_t *cand, int n, int k, uint32_t others_q8,
                 int32_t *best, uint64_t *score)
{
    const hp_search_kernels *kt = hp_db_kernels(db);
    const uint64_t c3 = db->header.c3_q8, c4 = db->header.c4_q8;
    uint8_t blocks[HP_PARTS][64];
    int nblocks[HP_PARTS], len[HP_PARTS] = {0}, p, i, j, b;

    for (p = 0; p < HP_PARTS; p++) /* each part's blocks, as a list */
        for (b = nblocks[p] = 0; b < 64; b++)
            if (db->header.part_blocks[p] >> b & 1u)
                blocks[p][nblocks[p]++] = (uint8_t)b;

    for (i = 0; i < n && cand[i] >= 0; i++) {
        size_t e = (size_t)cand[i];
        uint64_t c1[8], c2[8], v[64], e_all = 0;
        uint32_t d[64];
        kt->block_sqdiff(q->hlac, db->hlac + e * HP_HLAC_SIZE, d);
        kt->block_counts(q->ridge.row, q->silhouette.row, db->silhouettes + e * HP_SIL_SIZE,
                         db->ridges + e * HP_SIL_SIZE, c1, c2);
        for (b = 0; b < 64; b++) {
            v[b] = 256 * (uint64_t)d[b] + c3 * (c1[b / 8] >> (8 * (b % 8)) & 0xffu) +
                   c4 * (c2[b / 8] >> (8 * (b % 8)) & 0xffu);
            e_all += v[b];
        }
        for (p = 0; p < HP_PARTS; p++) {
            uint64_t e_p = 0;
            for (j = 0; j < nblocks[p]; j++)
                e_p += v[blocks[p][j]];
            keep_best(score + p * k, best + p * k, &len[p], k, (256 - others_q8) * e_p + others_q8 * e_all,
                      cand[i]);
        }
    }
    for (p = 0; p < HP_PARTS; p++)
        for (j = len[p]; j < k; j++) {
            best[p * k + j] = -1;
            score[p * k + j] = 0;
        }
}

int hp_parts_rank(const hp_db *db, const hp_features *q, const int32_t *cand, int n, int k, uint32_t others_q8,
                  int32_t *best, uint64_t *score)
{
    int i;
    if (!db || !q || !best || !score || (n > 0 && !cand))
        return HP_ERR_NULL;
    if (k < 1 || k > HP_SEARCH_MAX_K || n < 0 || others_q8 > 256)
        return HP_ERR_PARAM;
    if (!(db->header.flags & HP_DB_FLAG_PARTS))
        return HP_ERR_PARAM; /* a database without a part table */
    for (i = 0; i < n; i++)
        if (cand[i] < -1 || (cand[i] >= 0 && (uint32_t)cand[i] >= db->count))
            return HP_ERR_PARAM;
    rank(db, q, cand, n, k, others_q8, best, score);
    return HP_OK;
}
