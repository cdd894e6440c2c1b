/* search.c - the paper's pruned nearest-neighbour search, exactly.
 *
 * The rule (Sugimura & Hoshino 2017): entry i is dropped if
 * P1 = |ridge_in & ~sil_i| > th1 = C * A_in, then if
 * P2 = |ridge_i & ~sil_in| > th2[i]; the rest are ranked by
 * E = sum_k (hlac_in,k - hlac_i,k)^2 + C3 P1 + C4 P2, ties to the lowest
 * index. Everything is integer: E is kept in Q8 (256 D + c3_q8 P1 +
 * c4_q8 P2); th1 = floor(C A_in) since P1 is an integer.
 *
 * hp_search_exhaustive() evaluates that on every entry and is the
 * reference. hp_search() gives the same best and runner-up with exact
 * lower bounds, cheapest first, each compared with the runner-up so far
 * (an entry whose bound cannot beat it cannot be in the top two):
 *
 *  1. 8x8 block masks (16 bytes per entry): input ridge pixels in blocks
 *     where the entry's silhouette is empty are outside it, so they bound
 *     P1 from below; entry ridge blocks where the input silhouette is empty
 *     bound P2. Either may already drop the entry, and C3, C4 times them
 *     bound E.
 *  2. HLAC block sums: by Cauchy-Schwarz on each block's 25 counts,
 *     D >= sum_b (S_b(x) - S_b(q))^2 / 25.
 *  3. Exact P1, P2 by popcount; exact drops, exact penalty.
 *  4. D one block row (200 counts) at a time, stopping as soon as the
 *     partial sum plus the bound of the rows left cannot beat the
 *     runner-up.
 *
 * A seed (the previous frame's match) is evaluated first, so the bounds
 * bite from the first entry on. See docs/search.md.
 */
#include <string.h>

#include "hp_internal.h"

typedef struct {
    const uint64_t *ridge, *sil;
    const uint8_t *hlac;
    uint64_t th1;                /* drop if P1 > th1 */
    uint16_t bsum[64];           /* HLAC sum per block */
    uint64_t planes[7];          /* bit b of plane j: bit j of the ridge count of block b */
    uint64_t sil_empty;          /* blocks where the input silhouette has no pixel */
    uint64_t c3, c4;
} query_t;

typedef struct {
    uint64_t e;                  /* UINT64_MAX: none yet */
    int32_t i;
    uint32_t p1, p2;
} cand_t;

typedef struct {
    cand_t best, second;
} top2_t;

/* (e, i) lexicographic order: is (e, i) after the candidate c? */
static inline int after(uint64_t e, int32_t i, const cand_t *c)
{
    return e > c->e || (e == c->e && i > c->i);
}

static void top2_init(top2_t *t)
{
    t->best.e = t->second.e = UINT64_MAX;
    t->best.i = t->second.i = INT32_MAX;
    t->best.p1 = t->best.p2 = t->second.p1 = t->second.p2 = 0;
}

static void top2_add(top2_t *t, uint64_t e, int32_t i, uint32_t p1, uint32_t p2)
{
    cand_t c;
    c.e = e;
    c.i = i;
    c.p1 = p1;
    c.p2 = p2;
    if (!after(e, i, &t->best)) {
        t->second = t->best;
        t->best = c;
    } else if (!after(e, i, &t->second)) {
        t->second = c;
    }
}

static int prepare(const hp_db *db, const hp_features *q, query_t *qq)
{
    int b, by, bx, y, j;
    uint32_t area = 0;
    if (!db || !q)
        return HP_ERR_NULL;
    qq->ridge = q->ridge.row;
    qq->sil = q->silhouette.row;
    qq->hlac = q->hlac;
    for (y = 0; y < HP_SIL_SIZE; y++)
        area += (uint32_t)hp_popcount64(q->ridge.row[y]);
    qq->th1 = ((uint64_t)db->header.c_q16 * area) >> 16;
    qq->c3 = db->header.c3_q8;
    qq->c4 = db->header.c4_q8;
    memset(qq->planes, 0, sizeof qq->planes);
    qq->sil_empty = 0;
    for (b = 0; b < 64; b++) {
        uint16_t s = 0;
        int k;
        for (k = 0; k < HP_HLAC_PATTERNS; k++) {
            if (q->hlac[b * HP_HLAC_PATTERNS + k] > 64)
                return HP_ERR_PARAM;
            s = (uint16_t)(s + q->hlac[b * HP_HLAC_PATTERNS + k]);
        }
        qq->bsum[b] = s;
    }
    for (by = 0; by < 8; by++)
        for (bx = 0; bx < 8; bx++) {
            int cnt = 0, sil_any = 0;
            b = by * 8 + bx;
            for (y = by * 8; y < by * 8 + 8; y++) {
                cnt += hp_popcount64((q->ridge.row[y] >> (8 * bx)) & 0xffu);
                sil_any |= ((q->silhouette.row[y] >> (8 * bx)) & 0xffu) != 0;
            }
            for (j = 0; j < 7; j++)
                if ((cnt >> j) & 1)
                    qq->planes[j] |= 1ull << b;
            if (!sil_any)
                qq->sil_empty |= 1ull << b;
        }
    return HP_OK;
}

static inline uint32_t outside(const uint64_t *a, const uint64_t *notb) /* |a & ~b| */
{
    uint32_t n = 0;
    int y;
    for (y = 0; y < HP_SIL_SIZE; y++)
        n += (uint32_t)hp_popcount64(a[y] & ~notb[y]);
    return n;
}

static inline uint32_t sqdiff(const uint8_t *a, const uint8_t *b, int n)
{
    uint32_t s = 0;
    int k;
    for (k = 0; k < n; k++) {
        int d = (int)a[k] - (int)b[k];
        s += (uint32_t)(d * d);
    }
    return s;
}

static void finish(const top2_t *t, hp_match *m)
{
    m->index = t->best.e == UINT64_MAX ? -1 : t->best.i;
    m->e_q8 = t->best.e == UINT64_MAX ? 0 : t->best.e;
    m->p1 = t->best.p1;
    m->p2 = t->best.p2;
    m->runner_up = t->second.e == UINT64_MAX ? -1 : t->second.i;
    m->runner_up_e_q8 = t->second.e == UINT64_MAX ? 0 : t->second.e;
}

int hp_search_exhaustive(const hp_db *db, const hp_features *q, hp_match *m)
{
    query_t qq;
    top2_t t;
    uint32_t i;
    int st;

    if (!m)
        return HP_ERR_NULL;
    if ((st = prepare(db, q, &qq)) != HP_OK)
        return st;
    memset(m, 0, sizeof *m);
    top2_init(&t);
    for (i = 0; i < db->count; i++) {
        uint32_t p1 = outside(qq.ridge, db->silhouettes + (size_t)i * HP_SIL_SIZE), p2;
        uint64_t d;
        if (p1 > qq.th1) {
            m->dropped_p1++;
            continue;
        }
        p2 = outside(db->ridges + (size_t)i * HP_SIL_SIZE, qq.sil);
        if (p2 > db->th2[i]) {
            m->dropped_p2++;
            continue;
        }
        d = sqdiff(qq.hlac, db->hlac + (size_t)i * HP_HLAC_SIZE, HP_HLAC_SIZE);
        m->evaluated++;
        top2_add(&t, 256 * d + qq.c3 * p1 + qq.c4 * p2, (int32_t)i, p1, p2);
    }
    finish(&t, m);
    return m->index < 0 ? HP_NO_MATCH : HP_OK;
}

enum { STAGE_DROP_P1, STAGE_DROP_P2, STAGE_PRUNED, STAGE_EVALUATED };

/* One entry through the bounds; returns which stage decided it. */
HP_TARGET_CLONES
static int visit(const hp_db *db, const query_t *qq, uint32_t i, top2_t *t)
{
    const cand_t *lim = &t->second;
    uint64_t sb = db->sil_blocks[i], pen, lb;
    uint32_t lb1 = 0, lb2, p1, p2, th2 = db->th2[i], rowlb[8], rest, d;
    const uint16_t *bs = db->block_sums + (size_t)i * 64;
    const uint8_t *hl = db->hlac + (size_t)i * HP_HLAC_SIZE;
    int j, r;

    /* 1: block masks */
    for (j = 0; j < 7; j++)
        lb1 += (uint32_t)hp_popcount64(qq->planes[j] & ~sb) << j;
    if (lb1 > qq->th1)
        return STAGE_DROP_P1;
    lb2 = (uint32_t)hp_popcount64(db->ridge_blocks[i] & qq->sil_empty);
    if (lb2 > th2)
        return STAGE_DROP_P2;
    pen = qq->c3 * lb1 + qq->c4 * lb2;
    if (after(pen, (int32_t)i, lim))
        return STAGE_PRUNED;

    /* 2: block sums, kept per block row for step 4 */
    rest = 0;
    for (r = 0; r < 8; r++) {
        uint32_t s = 0;
        int b;
        for (b = r * 8; b < r * 8 + 8; b++) {
            int dd = (int)bs[b] - (int)qq->bsum[b];
            s += (uint32_t)(dd * dd);
        }
        rowlb[r] = s;
        rest += s;
    }
    /* D >= ceil(rest / 25) */
    if (after(256 * (uint64_t)((rest + 24) / 25) + pen, (int32_t)i, lim))
        return STAGE_PRUNED;

    /* 3: exact P1, P2 */
    p1 = outside(qq->ridge, db->silhouettes + (size_t)i * HP_SIL_SIZE);
    if (p1 > qq->th1)
        return STAGE_DROP_P1;
    p2 = outside(db->ridges + (size_t)i * HP_SIL_SIZE, qq->sil);
    if (p2 > th2)
        return STAGE_DROP_P2;
    pen = qq->c3 * p1 + qq->c4 * p2;

    /* 4: D by block rows, with the bound of the rows left */
    d = 0;
    for (r = 0; r < 8; r++) {
        lb = 256 * (uint64_t)(d + (rest + 24) / 25) + pen;
        if (after(lb, (int32_t)i, lim))
            return STAGE_PRUNED;
        d += sqdiff(qq->hlac + r * 200, hl + r * 200, 200);
        rest -= rowlb[r];
    }
    top2_add(t, 256 * (uint64_t)d + pen, (int32_t)i, p1, p2);
    return STAGE_EVALUATED;
}

static void count_stage(hp_match *m, int stage)
{
    switch (stage) {
    case STAGE_DROP_P1: m->dropped_p1++; break;
    case STAGE_DROP_P2: m->dropped_p2++; break;
    case STAGE_PRUNED: m->pruned++; break;
    default: m->evaluated++; break;
    }
}

int hp_search(const hp_db *db, const hp_features *q, int32_t seed, hp_match *m)
{
    query_t qq;
    top2_t t;
    uint32_t i;
    int st;

    if (!m)
        return HP_ERR_NULL;
    if ((st = prepare(db, q, &qq)) != HP_OK)
        return st;
    if (seed < -1 || (seed >= 0 && (uint32_t)seed >= db->count))
        return HP_ERR_PARAM;
    memset(m, 0, sizeof *m);
    top2_init(&t);
    if (seed >= 0)
        count_stage(m, visit(db, &qq, (uint32_t)seed, &t));
    for (i = 0; i < db->count; i++)
        if ((int32_t)i != seed)
            count_stage(m, visit(db, &qq, i, &t));
    finish(&t, m);
    return m->index < 0 ? HP_NO_MATCH : HP_OK;
}

void hp_tracker_init(hp_tracker *t)
{
    if (t)
        t->last = -1;
}

int hp_tracker_search(hp_tracker *t, const hp_db *db, const hp_features *q, hp_match *m)
{
    int st;
    if (!t)
        return HP_ERR_NULL;
    if (db && (t->last < -1 || (t->last >= 0 && (uint32_t)t->last >= db->count)))
        t->last = -1; /* from another database */
    st = hp_search(db, q, t->last, m);
    if (st == HP_OK)
        t->last = m->index;
    return st;
}
