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
 * allocated: the lists are built in the caller's best and score; 3.3 KiB
 * of stack (gcc -fstack-usage).
 */
#include "search_kernels.h"

/* Row y's pixel mask of the blocks in m (bit by*8+bx). */
static uint64_t row_mask(uint64_t m, int y)
{
    uint64_t bits = (m >> (8 * (y / 8))) & 0xffu, r = 0;
    int bx;
    for (bx = 0; bx < 8; bx++)
        if (bits & (1u << bx))
            r |= 0xffull << (8 * bx);
    return r;
}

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

/* The ranking itself, on checked arguments. The popcounts (2 x 6 x 64
 * per candidate) are the database's kernel (search_kernels.h); the HLAC
 * differences are cloned per ISA for their vector instructions. */
HP_TARGET_CLONES
static void rank(const hp_db *db, const hp_features *q, const int32_t *cand, int n, int k, uint32_t others_q8,
                 int32_t *best, uint64_t *score)
{
    const hp_search_kernels *kt = hp_db_kernels(db);
    uint64_t rows[HP_PARTS][HP_SIL_SIZE];
    int len[HP_PARTS] = {0}, p, i, j, y;

    for (p = 0; p < HP_PARTS; p++)
        for (y = 0; y < HP_SIL_SIZE; y++)
            rows[p][y] = row_mask(db->header.part_blocks[p], y);

    for (i = 0; i < n && cand[i] >= 0; i++) {
        size_t e = (size_t)cand[i];
        const uint8_t *h = db->hlac + e * HP_HLAC_SIZE;
        const uint64_t *sil = db->silhouettes + e * HP_SIL_SIZE, *rid = db->ridges + e * HP_SIL_SIZE;
        uint64_t d_block[HP_HLAC_BLOCKS * HP_HLAC_BLOCKS], d_all = 0, p1[HP_PARTS + 1], p2[HP_PARTS + 1], e_all;
        int b;
        for (b = 0; b < HP_HLAC_BLOCKS * HP_HLAC_BLOCKS; b++) {
            uint64_t d = 0;
            for (j = 0; j < HP_HLAC_PATTERNS; j++) {
                int v = (int)q->hlac[b * HP_HLAC_PATTERNS + j] - (int)h[b * HP_HLAC_PATTERNS + j];
                d += (uint64_t)(v * v);
            }
            d_block[b] = d;
            d_all += d;
        }
        kt->part_counts(q->ridge.row, q->silhouette.row, sil, rid, (const uint64_t(*)[HP_SIL_SIZE])rows, p1, p2);
        e_all = 256 * d_all + (uint64_t)db->header.c3_q8 * p1[HP_PARTS] + (uint64_t)db->header.c4_q8 * p2[HP_PARTS];
        for (p = 0; p < HP_PARTS; p++) {
            uint64_t m = db->header.part_blocks[p], d = 0, e_p;
            for (b = 0; b < HP_HLAC_BLOCKS * HP_HLAC_BLOCKS; b++)
                if (m >> b & 1u)
                    d += d_block[b];
            e_p = 256 * d + (uint64_t)db->header.c3_q8 * p1[p] + (uint64_t)db->header.c4_q8 * p2[p];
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
