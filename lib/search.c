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
 *     bound E. Then the same on 4x4-pixel cells (64 bytes), much tighter.
 *  2. HLAC block sums by order (1, 4 and 20 patterns): by Cauchy-Schwarz
 *     on each group, D >= sum_b sum_g (S_bg(x) - S_bg(q))^2 / |g|.
 *  3. Exact P1, P2 by popcount; exact drops, exact penalty.
 *  4. D one block row (200 counts) at a time, stopping as soon as the
 *     partial sum plus the bound of the rows left cannot beat the
 *     runner-up.
 *
 * A seed (the previous frame's match) is evaluated first, so the bounds
 * bite from the first entry on. See docs/search.md.
 *
 * The loops that have SIMD versions (the batch pass, the probes, the
 * exact popcounts) go through db->kernels (search_kernels.h); this file
 * holds the scalar table, the reference every other is tested against.
 */
#include <string.h>

#include "search_kernels.h"

typedef struct {
    const uint64_t *ridge, *sil;
    const uint8_t *hlac;
    uint64_t th1;                /* drop if P1 > th1 */
    uint16_t bsum[64 * 3];       /* HLAC sums per block and order, as the database's */
    uint64_t planes[7];          /* bit b of plane j: bit j of the ridge count of block b */
    int nplanes;                 /* planes up to the top bit of the largest count */
    uint64_t ridge_blocks;       /* blocks with a ridge pixel: each is at least one pixel */
    uint64_t ridge_blocks2;      /* blocks with at least two: one more each */
    uint64_t sil_empty;          /* blocks where the input silhouette has no pixel */
    uint64_t cplanes[5][4];      /* the same for 4x4 cells: bit c of plane j, bit j of the count */
    int ncplanes;                /* cell planes up to the top bit of the largest count */
    uint64_t cell_empty[4];      /* cells where the input silhouette has no pixel */
    uint64_t c3, c4;
} query_t;

typedef struct {
    uint64_t e;                  /* UINT64_MAX: none yet */
    int32_t i;
    uint32_t p1, p2;
} cand_t;

/* The k best so far, as a max-heap in (E, index) order: c[0] is the k-th
 * best (slots not filled yet hold UINT64_MAX and sort last), lim points to
 * it: an entry whose bound comes after it cannot enter. A heap because k
 * goes to HP_SEARCH_MAX_K (256): an insertion costs log k moves, not k.
 * finish() sorts it. */
typedef struct {
    cand_t c[HP_SEARCH_MAX_K];
    int k;
    const cand_t *lim;
} topk_t;

/* (e, i) lexicographic order: is (e, i) after the candidate c? */
HP_INLINE int after(uint64_t e, int32_t i, const cand_t *c)
{
    return e > c->e || (e == c->e && i > c->i);
}

static void topk_init(topk_t *t, int k)
{
    int j;
    t->k = k;
    for (j = 0; j < k; j++) {
        t->c[j].e = UINT64_MAX;
        t->c[j].i = INT32_MAX;
        t->c[j].p1 = t->c[j].p2 = 0;
    }
    t->lim = &t->c[0];
}

/* Put x at slot j of the heap c[0..n) and move it down to its place. */
HP_INLINE void sift_down(cand_t *c, int n, int j, cand_t x)
{
    for (;;) {
        int l = 2 * j + 1, m;
        if (l >= n)
            break;
        m = l + 1 < n && after(c[l + 1].e, c[l + 1].i, &c[l]) ? l + 1 : l; /* the later child */
        if (!after(c[m].e, c[m].i, &x))
            break;
        c[j] = c[m];
        j = m;
    }
    c[j] = x;
}

HP_INLINE void topk_add(topk_t *t, uint64_t e, int32_t i, uint32_t p1, uint32_t p2)
{
    cand_t x;
    if (after(e, i, &t->c[0]))
        return;
    x.e = e;
    x.i = i;
    x.p1 = p1;
    x.p2 = p2;
    sift_down(t->c, t->k, 0, x); /* replaces the k-th best */
}

/* The heap in ascending (E, index) order (heapsort, in place). */
static void topk_sort(topk_t *t)
{
    int n;
    for (n = t->k - 1; n > 0; n--) {
        cand_t last = t->c[n];
        t->c[n] = t->c[0];
        sift_down(t->c, n, 0, last);
    }
}

/* Cloned per ISA for its popcounts (1,600 of them). */
HP_TARGET_CLONES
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
    qq->nplanes = 0;
    qq->ridge_blocks = qq->ridge_blocks2 = 0;
    qq->sil_empty = 0;
    for (b = 0; b < 64; b++) {
        int k;
        for (k = 0; k < HP_HLAC_PATTERNS; k++)
            if (q->hlac[b * HP_HLAC_PATTERNS + k] > 64)
                return HP_ERR_PARAM;
        qq->bsum[3 * b] = q->hlac[b * HP_HLAC_PATTERNS];
        qq->bsum[3 * b + 1] = (uint16_t)(q->hlac[b * HP_HLAC_PATTERNS + 1] + q->hlac[b * HP_HLAC_PATTERNS + 2] +
                                         q->hlac[b * HP_HLAC_PATTERNS + 3] + q->hlac[b * HP_HLAC_PATTERNS + 4]);
        qq->bsum[3 * b + 2] = 0;
        for (k = 5; k < HP_HLAC_PATTERNS; k++)
            qq->bsum[3 * b + 2] = (uint16_t)(qq->bsum[3 * b + 2] + q->hlac[b * HP_HLAC_PATTERNS + k]);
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
            while (qq->nplanes < 7 && (cnt >> qq->nplanes))
                qq->nplanes++;
            if (cnt)
                qq->ridge_blocks |= 1ull << b;
            if (cnt >= 2)
                qq->ridge_blocks2 |= 1ull << b;
            if (!sil_any)
                qq->sil_empty |= 1ull << b;
        }
    memset(qq->cplanes, 0, sizeof qq->cplanes);
    qq->ncplanes = 0;
    memset(qq->cell_empty, 0, sizeof qq->cell_empty);
    for (by = 0; by < 16; by++)
        for (bx = 0; bx < 16; bx++) {
            int cnt = 0, sil_any = 0, c = by * 16 + bx;
            for (y = by * 4; y < by * 4 + 4; y++) {
                cnt += hp_popcount64((q->ridge.row[y] >> (4 * bx)) & 0xfu);
                sil_any |= ((q->silhouette.row[y] >> (4 * bx)) & 0xfu) != 0;
            }
            for (j = 0; j < 5; j++)
                if ((cnt >> j) & 1)
                    qq->cplanes[j][c / 64] |= 1ull << (c % 64);
            while (qq->ncplanes < 5 && (cnt >> qq->ncplanes))
                qq->ncplanes++;
            if (!sil_any)
                qq->cell_empty[c / 64] |= 1ull << (c % 64);
        }
    return HP_OK;
}

HP_INLINE uint32_t outside(const uint64_t *a, const uint64_t *notb) /* |a & ~b| */
{
    return hp_outside_body(a, notb);
}

HP_INLINE uint32_t sqdiff(const uint8_t *a, const uint8_t *b, int n)
{
    uint32_t s = 0;
    int k;
    for (k = 0; k < n; k++) {
        int d = (int)a[k] - (int)b[k];
        s += (uint32_t)(d * d);
    }
    return s;
}

/* Checks and preparation shared by the searches. */
static int begin(const hp_db *db, const hp_features *q, int k, hp_match *m, query_t *qq, topk_t *t)
{
    int st;
    if (!m)
        return HP_ERR_NULL;
    if (k < 1 || k > HP_SEARCH_MAX_K)
        return HP_ERR_PARAM;
    if ((st = prepare(db, q, qq)) != HP_OK)
        return st;
    memset(m, 0, sizeof *m);
    topk_init(t, k < 2 ? 2 : k); /* the runner-up is always kept */
    return HP_OK;
}

static void finish(topk_t *t, hp_match *m, int k, int32_t *index, uint64_t *e_q8)
{
    int j;
    topk_sort(t);
    m->index = t->c[0].e == UINT64_MAX ? -1 : t->c[0].i;
    m->e_q8 = t->c[0].e == UINT64_MAX ? 0 : t->c[0].e;
    m->p1 = t->c[0].p1;
    m->p2 = t->c[0].p2;
    m->runner_up = t->c[1].e == UINT64_MAX ? -1 : t->c[1].i;
    m->runner_up_e_q8 = t->c[1].e == UINT64_MAX ? 0 : t->c[1].e;
    for (j = 0; j < k; j++) {
        if (index)
            index[j] = t->c[j].e == UINT64_MAX ? -1 : t->c[j].i;
        if (e_q8)
            e_q8[j] = t->c[j].e == UINT64_MAX ? 0 : t->c[j].e;
    }
}

int hp_search_exhaustive_k(const hp_db *db, const hp_features *q, int k, hp_match *m, int32_t *index,
                           uint64_t *e_q8)
{
    query_t qq;
    topk_t t;
    uint32_t i;
    int st;

    if ((st = begin(db, q, k, m, &qq, &t)) != HP_OK)
        return st;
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
        topk_add(&t, 256 * d + qq.c3 * p1 + qq.c4 * p2, (int32_t)i, p1, p2);
    }
    m->scanned = db->count;
    finish(&t, m, k, index, e_q8);
    return m->index < 0 ? HP_NO_MATCH : HP_OK;
}

int hp_search_exhaustive(const hp_db *db, const hp_features *q, hp_match *m)
{
    return hp_search_exhaustive_k(db, q, 2, m, NULL, NULL);
}

/* The scalar table: the reference for every other (search_x86.c). */
static uint64_t blocks_pass_scalar(const uint64_t *sil_blocks, const uint64_t *ridge_blocks, uint32_t cnt,
                                   uint64_t ridge1, uint64_t ridge2, uint64_t sil_empty, uint32_t most)
{
    return hp_blocks_pass_body(sil_blocks, ridge_blocks, 0, cnt, ridge1, ridge2, sil_empty, most);
}

static uint32_t outside_scalar(const uint64_t *a, const uint64_t *notb)
{
    return hp_outside_body(a, notb);
}

static void probes_scalar(const uint64_t *sil_blocks, uint32_t count, uint64_t qsil, hp_probes *p)
{
    hp_probes_body(sil_blocks, count, qsil, p);
}

static void block_counts_scalar(const uint64_t *q_ridge, const uint64_t *q_sil, const uint64_t *sil,
                                const uint64_t *rid, uint64_t c1[8], uint64_t c2[8])
{
    hp_block_counts_body(q_ridge, q_sil, sil, rid, c1, c2);
}

static void block_sqdiff_scalar(const uint8_t *q, const uint8_t *h, uint32_t d[64])
{
    hp_block_sqdiff_body(q, h, d);
}

const hp_search_kernels hp_search_kernels_scalar = {"scalar",      blocks_pass_scalar,  outside_scalar,
                                                    probes_scalar, block_counts_scalar, block_sqdiff_scalar};

const hp_search_kernels *hp_search_kernels_select(void)
{
#if HP_X86_DISPATCH
    return hp_search_kernels_x86_best();
#elif HP_NEON_KERNELS
    return &hp_search_kernels_neon;
#else
    return &hp_search_kernels_scalar;
#endif
}

const char *hp_search_simd(void)
{
    return hp_search_kernels_select()->name;
}

enum { STAGE_DROP_P1, STAGE_DROP_P2, STAGE_PRUNED, STAGE_EVALUATED, STAGE_CUT };

/* Each entry goes through the bounds, cheapest first; each returns which
 * stage decided it. */
#define STAGE_PASS (-1)

/* What the search did, and the work it may still do: left counts down the
 * budget's units (docs/search.md, "The budget"): a candidate's block sums
 * (stage 2), its exact P1 and P2 (stage 3) and each block row of its
 * distance (stage 4) are one unit each, about 200 operations; the cheaper
 * stages before them are bounded by the database's size and not counted. */
typedef struct {
    uint32_t dropped_p1, dropped_p2, evaluated, reached[5];
    uint32_t left, work;
    uint32_t ruled;              /* entries ruled on: visited, or out of a bound */
    int cut;                     /* the budget ran out: the entry being visited is not ruled on */
} tally_t;

/* One unit of work, or 0 when none is left (the search is then cut). */
HP_INLINE int spend(tally_t *n)
{
    if (n->left == 0) {
        n->cut = 1;
        return 0;
    }
    n->left--;
    n->work++;
    return 1;
}

/* 1: 8x8 block masks, for every entry: kept small, it runs inline in the scan. */
HP_INLINE int stage_blocks(const hp_db *db, const query_t *qq, uint32_t i, const cand_t *lim)
{
    uint64_t sb = ~db->sil_blocks[i];
    uint32_t lb1, lb2 = (uint32_t)hp_popcount64(db->ridge_blocks[i] & qq->sil_empty);
    /* planes above the largest count are zero: skip them */
    lb1 = 0;
    switch (qq->nplanes) {
    case 7: lb1 += (uint32_t)hp_popcount64(qq->planes[6] & sb) << 6; /* fall through */
    case 6: lb1 += (uint32_t)hp_popcount64(qq->planes[5] & sb) << 5; /* fall through */
    case 5: lb1 += (uint32_t)hp_popcount64(qq->planes[4] & sb) << 4; /* fall through */
    case 4: lb1 += (uint32_t)hp_popcount64(qq->planes[3] & sb) << 3; /* fall through */
    case 3: lb1 += (uint32_t)hp_popcount64(qq->planes[2] & sb) << 2; /* fall through */
    case 2: lb1 += (uint32_t)hp_popcount64(qq->planes[1] & sb) << 1; /* fall through */
    case 1: lb1 += (uint32_t)hp_popcount64(qq->planes[0] & sb); /* fall through */
    default: break;
    }
    if (lb1 > qq->th1)
        return STAGE_DROP_P1;
    if (lb2 > db->th2[i])
        return STAGE_DROP_P2;
    if (after(qq->c3 * lb1 + qq->c4 * lb2, (int32_t)i, lim))
        return STAGE_PRUNED;
    return STAGE_PASS;
}

/* 1b..4 for an entry that passed stage 1; returns which stage decided it. */
HP_INLINE int visit_rest(const hp_db *db, const query_t *qq, uint32_t i, topk_t *t, tally_t *n,
                         const hp_search_kernels *kt)
{
    uint32_t *const reached = n->reached;
    const cand_t *lim = t->lim;
    uint64_t pen, lb;
    uint32_t lb1 = 0, lb2 = 0, p1, p2, th2 = db->th2[i], d;
    uint64_t rowlb[8], rest;
    const uint16_t *bs = db->block_sums + (size_t)i * 192;
    const uint8_t *hl = db->hlac + (size_t)i * HP_HLAC_SIZE;
    int r;

    /* 1b: the same bounds on 4x4 cells, tighter */
    reached[1]++;
    {
        const uint64_t *sc = db->sil_cells + 4 * (size_t)i, *rc = db->ridge_cells + 4 * (size_t)i;
        int w;
        for (w = 0; w < 4; w++) {
            uint64_t out = ~sc[w];
            switch (qq->ncplanes) { /* planes above the largest count are zero */
            case 5: lb1 += (uint32_t)hp_popcount64(qq->cplanes[4][w] & out) << 4; /* fall through */
            case 4: lb1 += (uint32_t)hp_popcount64(qq->cplanes[3][w] & out) << 3; /* fall through */
            case 3: lb1 += (uint32_t)hp_popcount64(qq->cplanes[2][w] & out) << 2; /* fall through */
            case 2: lb1 += (uint32_t)hp_popcount64(qq->cplanes[1][w] & out) << 1; /* fall through */
            case 1: lb1 += (uint32_t)hp_popcount64(qq->cplanes[0][w] & out); /* fall through */
            default: break;
            }
            lb2 += (uint32_t)hp_popcount64(rc[w] & qq->cell_empty[w]);
        }
    }
    if (lb1 > qq->th1)
        return STAGE_DROP_P1;
    if (lb2 > th2)
        return STAGE_DROP_P2;
    pen = qq->c3 * lb1 + qq->c4 * lb2;
    if (after(pen, (int32_t)i, lim))
        return STAGE_PRUNED;

    /* 2: block sums by order, kept per block row for step 4. Cauchy-Schwarz
     * on each group of 1, 4 and 20 counts: 20 D >= sum 20 d0^2 + 5 d1^2 + d2^2. */
    if (!spend(n))
        return STAGE_CUT;
    reached[2]++;
    rest = 0;
    for (r = 0; r < 8; r++) {
        /* sums above their valid maximum (a trusted but damaged database)
         * are clamped, which keeps every product within 32 bits */
        static const int32_t wt[24] = {20, 5, 1, 20, 5, 1, 20, 5, 1, 20, 5, 1,
                                       20, 5, 1, 20, 5, 1, 20, 5, 1, 20, 5, 1};
        const uint16_t *x = bs + r * 24, *y = qq->bsum + r * 24;
        uint32_t s = 0;
        int b;
        for (b = 0; b < 24; b++) {
            int32_t dd = (int32_t)(x[b] < 1600 ? x[b] : 1600) - (int32_t)y[b];
            s += (uint32_t)(wt[b] * dd * dd);
        }
        rowlb[r] = s;
        rest += s;
    }
    /* D >= ceil(rest / 20) */
    if (after(256 * ((rest + 19) / 20) + pen, (int32_t)i, lim))
        return STAGE_PRUNED;

    /* 3: exact P1, P2 */
    if (!spend(n))
        return STAGE_CUT;
    reached[3]++;
    p1 = kt->outside(qq->ridge, db->silhouettes + (size_t)i * HP_SIL_SIZE);
    if (p1 > qq->th1)
        return STAGE_DROP_P1;
    p2 = kt->outside(db->ridges + (size_t)i * HP_SIL_SIZE, qq->sil);
    if (p2 > th2)
        return STAGE_DROP_P2;
    pen = qq->c3 * p1 + qq->c4 * p2;

    /* 4: D by block rows, with the bound of the rows left */
    reached[4]++;
    d = 0;
    for (r = 0; r < 8; r++) {
        lb = 256 * (d + (rest + 19) / 20) + pen;
        if (after(lb, (int32_t)i, lim))
            return STAGE_PRUNED;
        if (!spend(n))
            return STAGE_CUT;
        d += sqdiff(qq->hlac + r * 200, hl + r * 200, 200);
        rest -= rowlb[r];
    }
    topk_add(t, 256 * (uint64_t)d + pen, (int32_t)i, p1, p2);
    return STAGE_EVALUATED;
}


/* One entry; prunings are not counted here (they are what is left over). */
HP_INLINE void visit(const hp_db *db, const query_t *qq, uint32_t i, topk_t *t, tally_t *n,
                     const hp_search_kernels *kt)
{
    int st;
    n->reached[0]++;
    st = stage_blocks(db, qq, i, t->lim);
    if (st == STAGE_PASS)
        st = visit_rest(db, qq, i, t, n, kt);
    if (st == STAGE_CUT)
        return;
    if (st == STAGE_DROP_P1)
        n->dropped_p1++;
    else if (st == STAGE_DROP_P2)
        n->dropped_p2++;
    else if (st == STAGE_EVALUATED)
        n->evaluated++;
}


/* Entries [lo, hi) in batches of 64. A first, branch-free pass over the
 * batch bounds each entry by one popcount per mask (a block holding ridge
 * counts at least one pixel) against the runner-up as it was when the batch
 * started (it only ever decreases, so that is looser, never wrong); the
 * survivors, a few in each batch, go through all the stages. */
/* A pixel count against e / C (C3 = C4 = C), saturated. */
HP_INLINE uint32_t pixels_of(uint64_t e, uint64_t c)
{
    uint64_t q = e / c;
    return q > 0xffffffffu ? 0xffffffffu : (uint32_t)q;
}

/* The batch bound of entries [base, base + cnt) against e: bit k set when
 * entry base + k's is at most e. */
HP_INLINE uint64_t batch_within(const hp_db *db, const query_t *qq, const hp_search_kernels *kt, uint32_t base,
                                uint32_t cnt, uint64_t e)
{
    uint64_t keep = 0;
    uint32_t k;
    if (e == UINT64_MAX)
        return cnt == 64 ? ~0ull : (1ull << cnt) - 1;
    if (qq->c3 == qq->c4 && qq->c3 > 0) /* C3 = C4 (the paper's): pen <= e is a pixel count against e / C */
        return kt->blocks_pass(db->sil_blocks + base, db->ridge_blocks + base, cnt, qq->ridge_blocks,
                               qq->ridge_blocks2, qq->sil_empty, pixels_of(e, qq->c3));
    for (k = 0; k < cnt; k++) {
        uint32_t i = base + k;
        uint64_t out = ~db->sil_blocks[i];
        uint64_t pen = qq->c3 * (uint64_t)(hp_popcount64(qq->ridge_blocks & out) +
                                           hp_popcount64(qq->ridge_blocks2 & out)) +
                       qq->c4 * (uint64_t)hp_popcount64(db->ridge_blocks[i] & qq->sil_empty);
        keep |= (uint64_t)(pen <= e) << k;
    }
    return keep;
}

/* The first pass's masks of entries within near, kept for the second
 * (a stack bitmap: 4 KB, databases of up to 32,768 entries; a larger one's
 * second pass computes them again). */
#define NEAR_WORDS 512

/* One pass over entries [lo, hi): the first (second = 0) visits those
 * whose batch bound is within near and the k-th best, the second those
 * above near and within the k-th best (near = UINT64_MAX: one pass, every
 * entry). Each batch's entries of the pass are then ruled on (visited, or
 * out of the bound: pruned), counted in n->ruled. near_mask (NULL: not
 * kept): batch j's entries within near, written by the first pass, read
 * by the second. */
HP_INLINE void scan_range(const hp_db *db, const query_t *qq, uint32_t lo, uint32_t hi, topk_t *t, tally_t *n,
                          const hp_search_kernels *kt, const uint32_t *skip, int nskip, uint64_t near, int second,
                          uint64_t *near_mask)
{
    uint32_t base;
    int s = 0;
    for (base = lo; base < hi; base += 64) {
        uint32_t k, cnt = hi - base < 64 ? hi - base : 64;
        uint64_t lim = t->lim->e, mine, keep, seen = 0;
        if (!second) { /* this pass's entries: within near */
            mine = batch_within(db, qq, kt, base, cnt, near);
            if (near_mask)
                near_mask[(base - lo) / 64] = mine;
            keep = lim < near ? batch_within(db, qq, kt, base, cnt, lim) : mine;
        } else { /* the rest; none of them is within a k-th best at or below near */
            mine = batch_within(db, qq, kt, base, cnt, UINT64_MAX) &
                   ~(near_mask ? near_mask[(base - lo) / 64] : batch_within(db, qq, kt, base, cnt, near));
            keep = mine && lim > near ? mine & batch_within(db, qq, kt, base, cnt, lim) : 0;
        }
        for (; s < nskip && skip[s] < base + 64; s++) /* visited already */
            seen |= 1ull << (skip[s] - base);
        mine &= ~seen;
        keep &= mine;
        while (keep) {
            k = (uint32_t)hp_ctz64(keep);
            keep &= keep - 1;
            visit(db, qq, base + k, t, n, kt);
            if (n->cut) { /* ruled on: this pass's entries before it */
                n->ruled += (uint32_t)hp_popcount64(mine & ((1ull << k) - 1));
                return;
            }
        }
        n->ruled += (uint32_t)hp_popcount64(mine);
    }
}

#if HP_CONFIG_SEARCH_PROBES > HP_SEARCH_MAX_K
#define NVISIT HP_CONFIG_SEARCH_PROBES
#else
#define NVISIT HP_SEARCH_MAX_K
#endif

/* Put x at slot j of the max-heap a[0..n) and move it down to its place. */
static void sift_u32(uint32_t *a, int n, int j, uint32_t x)
{
    for (;;) {
        int c = 2 * j + 1;
        if (c >= n)
            break;
        if (c + 1 < n && a[c + 1] > a[c])
            c++;
        if (a[c] <= x)
            break;
        a[j] = a[c];
        j = c;
    }
    a[j] = x;
}

/* a[0..n) in ascending order (heapsort: no recursion, no allocation). */
static void sort_u32(uint32_t *a, int n)
{
    int i;
    for (i = n / 2 - 1; i >= 0; i--)
        sift_u32(a, n, i, a[i]);
    for (i = n - 1; i > 0; i--) {
        uint32_t x = a[i];
        a[i] = a[0];
        sift_u32(a, i, 0, x);
    }
}

/* The seeds (checked: -1 or an entry; or, without any, the probes) first,
 * in their order (the previous frame's best first, the most alike probe
 * first: the bounds tighten soonest), each once, then every other entry
 * in index order. */
HP_TARGET_CLONES
static void scan(const hp_db *db, const query_t *qq, const int32_t *seeds, int nseeds, topk_t *t, tally_t *n)
{
    const hp_search_kernels *kt = hp_db_kernels(db);
    uint32_t order[NVISIT], first[NVISIT];
    uint8_t done[NVISIT];
    int nfirst = 0, j, m;
    for (j = 0; j < nseeds; j++)
        if (seeds[j] >= 0)
            order[nfirst++] = (uint32_t)seeds[j];
    if (nfirst == 0 && HP_CONFIG_SEARCH_PROBES > 0) {
        hp_probes p;
        p.out = order;
        p.n = 0;
        kt->probes(db->sil_blocks, db->count, ~qq->sil_empty, &p);
        nfirst = p.n;
    }
    /* index order, each once, for the scan to skip them: an entry visited
     * twice would take two places among the k best */
    memcpy(first, order, (size_t)nfirst * sizeof first[0]);
    sort_u32(first, nfirst);
    for (j = m = 0; j < nfirst; j++)
        if (m == 0 || first[j] != first[m - 1])
            first[m++] = first[j];
    memset(done, 0, (size_t)m);
    for (j = 0; j < nfirst; j++) {
        int lo = 0, hi = m - 1; /* order[j]'s place in first */
        while (lo < hi) {
            int mid = (lo + hi) / 2;
            if (first[mid] < order[j])
                lo = mid + 1;
            else
                hi = mid;
        }
        if (!done[lo]) {
            done[lo] = 1;
            visit(db, qq, order[j], t, n, kt);
            if (n->cut)
                return;
            n->ruled++;
        }
    }
    {
        /* the nearest first: entries whose batch bound is within a sixteenth
         * of the k-th best after the seeds, then the rest; the answer is the
         * same, and a budget that runs out has spent itself on the likeliest
         * (measured: docs/search.md, "The budget") */
        uint64_t near = t->lim->e == UINT64_MAX ? UINT64_MAX : t->lim->e >> 4;
        uint64_t near_mask[NEAR_WORDS], *nm = db->count <= 64u * NEAR_WORDS ? near_mask : NULL;
        scan_range(db, qq, 0, db->count, t, n, kt, first, m, near, 0, nm);
        if (!n->cut && near != UINT64_MAX)
            scan_range(db, qq, 0, db->count, t, n, kt, first, m, near, 1, nm);
    }
}

int hp_search_seeded_k(const hp_db *db, const hp_features *q, const int32_t *seeds, int nseeds, int k,
                       uint32_t budget, hp_match *m, int32_t *index, uint64_t *e_q8)
{
    query_t qq;
    topk_t t;
    tally_t n;
    int st, j;

    if ((st = begin(db, q, k, m, &qq, &t)) != HP_OK)
        return st;
    if (nseeds < 0 || nseeds > HP_SEARCH_MAX_K)
        return HP_ERR_PARAM;
    if (nseeds > 0 && !seeds)
        return HP_ERR_NULL;
    for (j = 0; j < nseeds; j++)
        if (seeds[j] < -1 || (seeds[j] >= 0 && (uint32_t)seeds[j] >= db->count))
            return HP_ERR_PARAM;
    memset(&n, 0, sizeof n);
    n.left = budget ? budget : UINT32_MAX;
    scan(db, &qq, seeds, nseeds, &t, &n);
    m->dropped_p1 = n.dropped_p1;
    m->dropped_p2 = n.dropped_p2;
    m->evaluated = n.evaluated;
    m->pruned = n.ruled - n.dropped_p1 - n.dropped_p2 - n.evaluated;
    m->work = n.work;
    m->scanned = n.ruled;
    m->cut = n.cut;
    memcpy(m->reached, n.reached, sizeof m->reached);

    finish(&t, m, k, index, e_q8);
    return m->index < 0 ? HP_NO_MATCH : HP_OK;
}

int hp_search_k(const hp_db *db, const hp_features *q, int32_t seed, int k, hp_match *m, int32_t *index,
                uint64_t *e_q8)
{
    return hp_search_seeded_k(db, q, &seed, 1, k, 0, m, index, e_q8);
}

int hp_search(const hp_db *db, const hp_features *q, int32_t seed, hp_match *m)
{
    return hp_search_k(db, q, seed, 2, m, NULL, NULL);
}
