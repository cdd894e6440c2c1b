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
 */
#include <string.h>

#include "hp_internal.h"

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
    uint32_t n = 0;
    int y;
    for (y = 0; y < HP_SIL_SIZE; y++)
        n += (uint32_t)hp_popcount64(a[y] & ~notb[y]);
    return n;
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
    finish(&t, m, k, index, e_q8);
    return m->index < 0 ? HP_NO_MATCH : HP_OK;
}

int hp_search_exhaustive(const hp_db *db, const hp_features *q, hp_match *m)
{
    return hp_search_exhaustive_k(db, q, 2, m, NULL, NULL);
}

/* Instruction sets the scan can use, chosen once per search. */
enum { ISA_SCALAR, ISA_AVX2, ISA_AVX512 };

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__) && \
    !defined(HP_CONFIG_NO_TARGET_CLONES)
#include <immintrin.h>
#define HAVE_X86_SIMD 1

/* The C3 = C4 batch pass for 4 entries at a time (entries cnt4 = a multiple
 * of 4): per-lane popcounts by nibble lookup (VPSHUFB), summed per entry by
 * VPSADBW. The same counts as the scalar loop, so the same keep mask. */
__attribute__((target("avx2"))) static uint64_t pass_avx2(const hp_db *db, const query_t *qq, uint32_t base,
                                                          uint32_t cnt4, uint32_t most)
{
    const __m256i lut = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4,
                                         0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
    const __m256i low = _mm256_set1_epi8(0x0f), zero = _mm256_setzero_si256();
    const __m256i rb1 = _mm256_set1_epi64x((long long)qq->ridge_blocks);
    const __m256i rb2 = _mm256_set1_epi64x((long long)qq->ridge_blocks2);
    const __m256i se = _mm256_set1_epi64x((long long)qq->sil_empty);
    const __m256i lim = _mm256_set1_epi64x((long long)most + 1);
    uint64_t keep = 0;
    uint32_t k;
    for (k = 0; k < cnt4; k += 4) {
        __m256i sb = _mm256_loadu_si256((const __m256i *)(const void *)(db->sil_blocks + base + k));
        __m256i rb = _mm256_loadu_si256((const __m256i *)(const void *)(db->ridge_blocks + base + k));
        __m256i a = _mm256_andnot_si256(sb, rb1), b = _mm256_andnot_si256(sb, rb2), c = _mm256_and_si256(rb, se);
        __m256i ca = _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(a, low)),
                                     _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(a, 4), low)));
        __m256i cb = _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(b, low)),
                                     _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(b, 4), low)));
        __m256i cc = _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(c, low)),
                                     _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(c, 4), low)));
        __m256i n = _mm256_sad_epu8(_mm256_add_epi8(_mm256_add_epi8(ca, cb), cc), zero); /* bytes <= 24 */
        int m = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpgt_epi64(lim, n)));
        keep |= (uint64_t)(unsigned)m << k;
    }
    return keep;
}

#if HP_CONFIG_SEARCH_AVX512
#define AVX512 __attribute__((target("avx512f,avx512vpopcntdq")))

/* The same pass on 8 entries at a time with VPOPCNTQ; masked loads take the
 * batch's tail. */
AVX512 static uint64_t pass_avx512(const hp_db *db, const query_t *qq, uint32_t base, uint32_t cnt, uint32_t most)
{
    const __m512i rb1 = _mm512_set1_epi64((long long)qq->ridge_blocks);
    const __m512i rb2 = _mm512_set1_epi64((long long)qq->ridge_blocks2);
    const __m512i se = _mm512_set1_epi64((long long)qq->sil_empty);
    const __m512i lim = _mm512_set1_epi64((long long)most);
    uint64_t keep = 0;
    uint32_t k;
    for (k = 0; k < cnt; k += 8) {
        __mmask8 live = (__mmask8)(cnt - k >= 8 ? 0xffu : (1u << (cnt - k)) - 1);
        __m512i sb = _mm512_maskz_loadu_epi64(live, db->sil_blocks + base + k);
        __m512i rb = _mm512_maskz_loadu_epi64(live, db->ridge_blocks + base + k);
        __m512i c = _mm512_add_epi64(_mm512_popcnt_epi64(_mm512_andnot_si512(sb, rb1)),
                                     _mm512_popcnt_epi64(_mm512_andnot_si512(sb, rb2)));
        c = _mm512_add_epi64(c, _mm512_popcnt_epi64(_mm512_and_si512(rb, se)));
        keep |= (uint64_t)_mm512_mask_cmple_epu64_mask(live, c, lim) << k;
    }
    return keep;
}

/* |a & ~b| over 64 rows. */
AVX512 static uint32_t outside_avx512(const uint64_t *a, const uint64_t *notb)
{
    __m512i s = _mm512_setzero_si512();
    int y;
    for (y = 0; y < HP_SIL_SIZE; y += 8)
        s = _mm512_add_epi64(s, _mm512_popcnt_epi64(_mm512_andnot_si512(_mm512_loadu_si512(notb + y),
                                                                        _mm512_loadu_si512(a + y))));
    return (uint32_t)_mm512_reduce_add_epi64(s);
}
#endif
#endif

HP_INLINE uint32_t outside_isa(const uint64_t *a, const uint64_t *notb, int isa)
{
#if defined(HAVE_X86_SIMD) && HP_CONFIG_SEARCH_AVX512
    if (isa == ISA_AVX512)
        return outside_avx512(a, notb);
#endif
    (void)isa;
    return outside(a, notb);
}

enum { STAGE_DROP_P1, STAGE_DROP_P2, STAGE_PRUNED, STAGE_EVALUATED };

/* Each entry goes through the bounds, cheapest first; each returns which
 * stage decided it. */
#define STAGE_PASS (-1)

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
HP_INLINE int visit_rest(const hp_db *db, const query_t *qq, uint32_t i, topk_t *t, uint32_t reached[5], int isa)
{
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
    reached[3]++;
    p1 = outside_isa(qq->ridge, db->silhouettes + (size_t)i * HP_SIL_SIZE, isa);
    if (p1 > qq->th1)
        return STAGE_DROP_P1;
    p2 = outside_isa(db->ridges + (size_t)i * HP_SIL_SIZE, qq->sil, isa);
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
        d += sqdiff(qq->hlac + r * 200, hl + r * 200, 200);
        rest -= rowlb[r];
    }
    topk_add(t, 256 * (uint64_t)d + pen, (int32_t)i, p1, p2);
    return STAGE_EVALUATED;
}

typedef struct {
    uint32_t dropped_p1, dropped_p2, evaluated, reached[5];
} tally_t;

/* One entry; prunings are not counted here (they are what is left over). */
HP_INLINE void visit(const hp_db *db, const query_t *qq, uint32_t i, topk_t *t, tally_t *n, int isa)
{
    int st;
    n->reached[0]++;
    st = stage_blocks(db, qq, i, t->lim);
    if (st == STAGE_PASS)
        st = visit_rest(db, qq, i, t, n->reached, isa);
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
HP_INLINE void scan_range(const hp_db *db, const query_t *qq, uint32_t lo, uint32_t hi, topk_t *t, tally_t *n,
                          int isa, const uint32_t *skip, int nskip)
{
    uint32_t base;
    int s = 0;
    for (base = lo; base < hi; base += 64) {
        uint32_t k, cnt = hi - base < 64 ? hi - base : 64;
        uint64_t keep = 0, lim = t->lim->e;
        if (qq->c3 == qq->c4 && qq->c3 > 0) {
            /* C3 = C4 (the paper's): pen <= lim is a pixel count against lim / C */
            uint64_t q = lim / qq->c3;
            uint32_t most = q > 0xffffffffu ? 0xffffffffu : (uint32_t)q;
            k = 0;
#ifdef HAVE_X86_SIMD
#if HP_CONFIG_SEARCH_AVX512
            if (isa == ISA_AVX512) {
                keep = pass_avx512(db, qq, base, cnt, most);
                k = cnt;
            }
#endif
            if (isa == ISA_AVX2) {
                keep = pass_avx2(db, qq, base, cnt & ~3u, most);
                k = cnt & ~3u;
            }
#endif
            for (; k < cnt; k++) {
                uint32_t i = base + k;
                uint64_t out = ~db->sil_blocks[i];
                uint32_t c = (uint32_t)(hp_popcount64(qq->ridge_blocks & out) + hp_popcount64(qq->ridge_blocks2 & out) +
                                        hp_popcount64(db->ridge_blocks[i] & qq->sil_empty));
                keep |= (uint64_t)(c <= most) << k;
            }
        } else {
            for (k = 0; k < cnt; k++) {
                uint32_t i = base + k;
                uint64_t out = ~db->sil_blocks[i];
                uint64_t pen = qq->c3 * (uint64_t)(hp_popcount64(qq->ridge_blocks & out) +
                                                   hp_popcount64(qq->ridge_blocks2 & out)) +
                               qq->c4 * (uint64_t)hp_popcount64(db->ridge_blocks[i] & qq->sil_empty);
                keep |= (uint64_t)(pen <= lim) << k;
            }
        }
        for (; s < nskip && skip[s] < base + 64; s++) /* visited already */
            keep &= ~(1ull << (skip[s] - base));
        while (keep) {
            k = (uint32_t)hp_ctz64(keep);
            keep &= keep - 1;
            visit(db, qq, base + k, t, n, isa);
        }
    }
}

#if HP_CONFIG_SEARCH_PROBES > 0
/* The probes: the entries whose 8x8-block silhouette occupancy differs
 * from the input's in the fewest blocks, best first, ties to the lowest
 * index. pr_add() keeps them in v (the differences) and out (the indices). */
typedef struct {
    uint32_t v[HP_CONFIG_SEARCH_PROBES], *out;
    int n;
} probes_t;

HP_INLINE void pr_add(probes_t *p, uint32_t d, uint32_t i)
{
    int j;
    if (p->n == HP_CONFIG_SEARCH_PROBES && d >= p->v[p->n - 1])
        return;
    j = p->n < HP_CONFIG_SEARCH_PROBES ? p->n++ : p->n - 1;
    for (; j > 0 && p->v[j - 1] > d; j--) {
        p->v[j] = p->v[j - 1];
        p->out[j] = p->out[j - 1];
    }
    p->v[j] = d;
    p->out[j] = i;
}

#if defined(HAVE_X86_SIMD) && HP_CONFIG_SEARCH_AVX512
/* 8 differences at a time; only those that would enter go to pr_add(). */
AVX512 static void probes_avx512(const hp_db *db, uint64_t qsil, probes_t *p)
{
    const __m512i q = _mm512_set1_epi64((long long)qsil);
    uint64_t d[8];
    uint32_t i;
    for (i = 0; i < db->count; i += 8) {
        __mmask8 live = (__mmask8)(db->count - i >= 8 ? 0xffu : (1u << (db->count - i)) - 1), in;
        __m512i c = _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_maskz_loadu_epi64(live, db->sil_blocks + i), q));
        in = p->n < HP_CONFIG_SEARCH_PROBES
                 ? live
                 : _mm512_mask_cmplt_epu64_mask(live, c, _mm512_set1_epi64((long long)p->v[p->n - 1]));
        if (!in)
            continue;
        _mm512_storeu_si512(d, c);
        for (; in; in = (__mmask8)(in & (in - 1))) {
            int b = __builtin_ctz(in);
            pr_add(p, (uint32_t)d[b], i + (uint32_t)b);
        }
    }
}
#endif

HP_INLINE int probes(const hp_db *db, const query_t *qq, uint32_t *out, int isa)
{
    probes_t p;
    uint32_t i;
    p.out = out;
    p.n = 0;
#if defined(HAVE_X86_SIMD) && HP_CONFIG_SEARCH_AVX512
    if (isa == ISA_AVX512) {
        probes_avx512(db, ~qq->sil_empty, &p);
        return p.n;
    }
#endif
    (void)isa;
    for (i = 0; i < db->count; i++)
        pr_add(&p, (uint32_t)hp_popcount64(db->sil_blocks[i] ^ ~qq->sil_empty), i);
    return p.n;
}
#define NVISIT (HP_CONFIG_SEARCH_PROBES + 1)
#else
#define NVISIT 1
#endif

/* The best instruction set the CPU has and the build allows. */
static int best_isa(void)
{
#ifdef HAVE_X86_SIMD
#if HP_CONFIG_SEARCH_AVX512
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq"))
        return ISA_AVX512;
#endif
    if (__builtin_cpu_supports("avx2"))
        return ISA_AVX2;
#endif
    return ISA_SCALAR;
}

const char *hp_search_simd(void)
{
    static const char *const name[] = {"scalar", "avx2", "avx512"};
    return name[best_isa()];
}

/* The seed (or, without one, the probes) first, then every other entry in
 * index order. */
HP_TARGET_CLONES
static void scan(const hp_db *db, const query_t *qq, int32_t seed, topk_t *t, tally_t *n)
{
    uint32_t first[NVISIT];
    int nfirst = 0, j, m;
    int isa = best_isa();
    if (seed >= 0)
        first[nfirst++] = (uint32_t)seed;
#if HP_CONFIG_SEARCH_PROBES > 0
    else
        nfirst = probes(db, qq, first, isa);
#endif
    for (j = 0; j < nfirst; j++)
        visit(db, qq, first[j], t, n, isa);
    for (j = 1; j < nfirst; j++) /* index order, for the scan to skip them */
        for (m = j; m > 0 && first[m - 1] > first[m]; m--) {
            uint32_t x = first[m];
            first[m] = first[m - 1];
            first[m - 1] = x;
        }
    scan_range(db, qq, 0, db->count, t, n, isa, first, nfirst);
}

int hp_search_k(const hp_db *db, const hp_features *q, int32_t seed, int k, hp_match *m, int32_t *index,
                uint64_t *e_q8)
{
    query_t qq;
    topk_t t;
    tally_t n;
    int st;

    if ((st = begin(db, q, k, m, &qq, &t)) != HP_OK)
        return st;
    if (seed < -1 || (seed >= 0 && (uint32_t)seed >= db->count))
        return HP_ERR_PARAM;
    memset(&n, 0, sizeof n);
    scan(db, &qq, seed, &t, &n);
    m->dropped_p1 = n.dropped_p1;
    m->dropped_p2 = n.dropped_p2;
    m->evaluated = n.evaluated;
    m->pruned = db->count - n.dropped_p1 - n.dropped_p2 - n.evaluated;
    memcpy(m->reached, n.reached, sizeof m->reached);

    finish(&t, m, k, index, e_q8);
    return m->index < 0 ? HP_NO_MATCH : HP_OK;
}

int hp_search(const hp_db *db, const hp_features *q, int32_t seed, hp_match *m)
{
    return hp_search_k(db, q, seed, 2, m, NULL, NULL);
}

void hp_tracker_init(hp_tracker *t)
{
    if (t)
        t->last = -1;
}

int hp_tracker_search_k(hp_tracker *t, const hp_db *db, const hp_features *q, int k, hp_match *m,
                        int32_t *index, uint64_t *e_q8)
{
    int st;
    if (!t)
        return HP_ERR_NULL;
    if (db && (t->last < -1 || (t->last >= 0 && (uint32_t)t->last >= db->count)))
        t->last = -1; /* from another database */
    st = hp_search_k(db, q, t->last, k, m, index, e_q8);
    if (st == HP_OK)
        t->last = m->index;
    return st;
}

int hp_tracker_search(hp_tracker *t, const hp_db *db, const hp_features *q, hp_match *m)
{
    return hp_tracker_search_k(t, db, q, 2, m, NULL, NULL);
}
