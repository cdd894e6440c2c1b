/* test_search.c - the pruned search equals the exhaustive reference: on
 * random databases, crafted ties, every entry queried with its own
 * features, seeded or not, and through the tracker; every kernel table
 * this CPU runs gives the scalar table's results, kernel by kernel and
 * as whole searches and part rankings. */
#include "db_util.h"

#include "search_check.h"
#include "search_kernels.h"

#include <stdio.h>

/* The tables this build has that this CPU runs, the scalar one first. */
static int tables(const hp_search_kernels *out[4])
{
    int n = 0;
    out[n++] = &hp_search_kernels_scalar;
#if HP_X86_DISPATCH
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt"))
        out[n++] = &hp_search_kernels_avx2;
#if HP_CONFIG_SEARCH_AVX512
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq"))
        out[n++] = &hp_search_kernels_avx512;
#endif
#endif
#if HP_NEON_KERNELS
    out[n++] = &hp_search_kernels_neon;
#endif
    return n;
}

static uint64_t sparse64(void) /* random words of every density */
{
    uint64_t v = (uint64_t)tu_rand() << 32 | tu_rand();
    switch (tu_rand() % 4) {
    case 0: return v & ((uint64_t)tu_rand() << 32 | tu_rand());
    case 1: return v | ((uint64_t)tu_rand() << 32 | tu_rand());
    case 2: return tu_rand() % 2 ? 0 : ~0ull;
    default: return v;
    }
}

static void kernels_equal_the_scalar_table(void **state)
{
    const hp_search_kernels *kt[4];
    int n = tables(kt), t, it;
    uint64_t a[64 + 8], b[64 + 8], c[64], d[64];
    uint8_t hq[HP_HLAC_SIZE], hh[HP_HLAC_SIZE];
    (void)state;
    tu_seed(77);
    /* the database's table is the one hp_db_open chose, and it is the best this CPU runs */
    assert_string_equal(hp_search_simd(), kt[n - 1]->name);
    for (it = 0; it < 4000; it++) {
        uint32_t cnt = 1 + tu_rand() % 64, most = tu_rand() % 40, y;
        uint64_t r1 = sparse64(), r2 = r1 & sparse64(), se = sparse64(), qsil = sparse64();
        uint64_t g1[8], g2[8], w1[8], w2[8];
        uint32_t gd[64], wd[64];
        uint32_t got_out[HP_PROBES_MAX], want_out[HP_PROBES_MAX];
        hp_probes pw, pg;
        int j;
        for (y = 0; y < 64 + 8; y++) {
            a[y] = sparse64();
            b[y] = sparse64();
        }
        for (y = 0; y < 64; y++) {
            c[y] = sparse64();
            d[y] = sparse64();
        }
        for (j = 0; j < HP_HLAC_SIZE; j++) { /* HLAC counts (0..64), and now and then any byte */
            hq[j] = (uint8_t)(it % 50 ? tu_rand() % 65 : tu_rand() % 256);
            hh[j] = (uint8_t)(it % 50 ? tu_rand() % 65 : tu_rand() % 256);
        }
        pw.out = want_out;
        pw.n = 0;
        hp_search_kernels_scalar.probes(a, cnt + 8, qsil, &pw);
        hp_search_kernels_scalar.block_counts(a, b, c, d, w1, w2);
        hp_search_kernels_scalar.block_sqdiff(hq, hh, wd);
        for (t = 1; t < n; t++) {
            assert_true(kt[t]->blocks_pass(a, b, cnt, r1, r2, se, most) ==
                        hp_search_kernels_scalar.blocks_pass(a, b, cnt, r1, r2, se, most));
            assert_int_equal(kt[t]->outside(a, b), hp_search_kernels_scalar.outside(a, b));
            pg.out = got_out;
            pg.n = 0;
            kt[t]->probes(a, cnt + 8, qsil, &pg);
            assert_int_equal(pg.n, pw.n);
            assert_memory_equal(got_out, want_out, sizeof(uint32_t) * (size_t)pw.n);
            kt[t]->block_counts(a, b, c, d, g1, g2);
            assert_memory_equal(g1, w1, sizeof g1);
            assert_memory_equal(g2, w2, sizeof g2);
            kt[t]->block_sqdiff(hq, hh, gd);
            assert_memory_equal(gd, wd, sizeof gd);
        }
    }
    /* the scalar kernels against their definitions */
    {
        uint32_t k, want = 0;
        uint64_t keep = hp_search_kernels_scalar.blocks_pass(a, b, 64, a[70], b[70], c[5], 20);
        for (k = 0; k < 64; k++) {
            int bits = hp_popcount64(a[70] & ~a[k]) + hp_popcount64(b[70] & ~a[k]) + hp_popcount64(b[k] & c[5]);
            assert_int_equal((int)(keep >> k & 1u), bits <= 20);
            want += (uint32_t)hp_popcount64(a[k] & ~b[k]);
        }
        assert_int_equal(hp_search_kernels_scalar.outside(a, b), want);
    }
    { /* per block: pixel by pixel, count by count */
        uint64_t w1[8], w2[8];
        uint32_t wd[64];
        int bx, by, x, y, j;
        hp_search_kernels_scalar.block_counts(a, b, c, d, w1, w2);
        hp_search_kernels_scalar.block_sqdiff(hq, hh, wd);
        for (by = 0; by < 8; by++)
            for (bx = 0; bx < 8; bx++) {
                uint32_t n1 = 0, n2 = 0, sq = 0;
                for (y = 8 * by; y < 8 * by + 8; y++)
                    for (x = 8 * bx; x < 8 * bx + 8; x++) {
                        n1 += (a[y] >> x & 1u) && !(c[y] >> x & 1u);
                        n2 += (d[y] >> x & 1u) && !(b[y] >> x & 1u);
                    }
                for (j = 0; j < HP_HLAC_PATTERNS; j++) {
                    int v = hq[(8 * by + bx) * HP_HLAC_PATTERNS + j] - hh[(8 * by + bx) * HP_HLAC_PATTERNS + j];
                    sq += (uint32_t)(v * v);
                }
                assert_int_equal(w1[by] >> (8 * bx) & 0xffu, n1);
                assert_int_equal(w2[by] >> (8 * bx) & 0xffu, n2);
                assert_int_equal(wd[8 * by + bx], sq);
            }
    }
    printf("kernel tables checked against the scalar one:");
    for (t = 0; t < n; t++)
        printf(" %s", kt[t]->name);
    printf("\n");
}

/* Whole searches and part rankings through each table give the same answers. */
static void searches_equal_through_every_table(void **state)
{
    static const uint64_t parts[HP_PARTS] = {0x0303030303030303ull, 0x0c0c0c0c0c0c0c0cull, 0x1818181818181818ull,
                                             0x3030303030303030ull, 0xc0c0c0c0c0c0c0c0ull};
    const hp_search_kernels *kt[4];
    int n = tables(kt), t, it;
    tdb db = tdb_make_parts(700, 8, 0, parts);
    h64_rng r;
    (void)state;
    r.s = 41;
    for (it = 0; it < 60; it++) {
        hp_bitmap64 sil;
        hp_features q;
        hp_match mw, mg;
        int32_t iw[64], ig[64], bw[HP_PARTS * 8], bg[HP_PARTS * 8];
        uint64_t ew[64], eg[64], sw[HP_PARTS * 8], sg[HP_PARTS * 8];
        hp_db one = db.db;
        int k = tu_range(1, 64), sw_st;
        h64_hand(&sil, &r);
        h64_features(&sil, &q);
        one.internal[0] = &hp_search_kernels_scalar;
        sw_st = hp_search_k(&one, &q, it % 2 ? -1 : (int32_t)(tu_rand() % db.n), k, &mw, iw, ew);
        if (sw_st == HP_OK)
            assert_int_equal(hp_parts_rank(&one, &q, iw, k, 8, 20, bw, sw), HP_OK);
        for (t = 1; t < n; t++) {
            one.internal[0] = kt[t];
            assert_int_equal(hp_search_k(&one, &q, it % 2 ? -1 : iw[0], k, &mg, ig, eg), sw_st);
            assert_memory_equal(ig, iw, sizeof(int32_t) * (size_t)k);
            assert_memory_equal(eg, ew, sizeof(uint64_t) * (size_t)k);
            if (sw_st != HP_OK)
                continue;
            assert_int_equal(hp_parts_rank(&one, &q, iw, k, 8, 20, bg, sg), HP_OK);
            assert_memory_equal(bg, bw, sizeof bw);
            assert_memory_equal(sg, sw, sizeof sw);
        }
    }
    /* a hand-filled hp_db (no table) searches with the scalar kernels */
    {
        hp_db bare = db.db;
        hp_features q;
        bare.internal[0] = NULL;
        h64_features(&db.sil[3], &q);
        check_search_equal(&bare, &q, -1);
    }
    tdb_free(&db);
}

static void random_queries_equal_reference(void **state)
{
    int kind, k;
    (void)state;
    for (kind = 0; kind < 2; kind++) {
        tdb t = tdb_make(kind ? 300 : 1500, 100u + (uint32_t)kind, kind);
        h64_rng r;
        r.s = 999u + (uint32_t)kind;
        tu_seed(5);
        for (k = 0; k < 300; k++) {
            hp_bitmap64 sil;
            hp_features q;
            if (k % 3 == 0) { /* a near copy of an entry: a few pixels toggled */
                int y;
                sil = t.sil[tu_rand() % t.n];
                for (y = 0; y < 6; y++)
                    sil.row[tu_rand() % 64] ^= 1ull << (tu_rand() % 64);
            } else if (kind == 0) {
                h64_hand(&sil, &r);
            } else {
                tu_bitmap_blobs(&sil, tu_range(1, 5), 0);
            }
            h64_features(&sil, &q);
            check_search_equal(&t.db, &q, k % 4 == 0 ? -1 : (int32_t)(tu_rand() % t.n));
        }
        tdb_free(&t);
    }
}

/* Fewer entries than the search probes first, and than one SIMD batch. */
static void small_databases_equal_reference(void **state)
{
    static const uint32_t sizes[] = {1, 2, 3, 7, 8, 9, 15, 16, 17, 33, 65};
    size_t s;
    (void)state;
    for (s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        tdb t = tdb_make(sizes[s], 40u + (uint32_t)s, 0);
        h64_rng r;
        int k;
        r.s = 71u + (uint32_t)s;
        for (k = 0; k < 40; k++) {
            hp_bitmap64 sil;
            hp_features q;
            if (k % 2)
                h64_hand(&sil, &r);
            else
                sil = t.sil[(uint32_t)k % t.n];
            h64_features(&sil, &q);
            check_search_equal(&t.db, &q, k % 3 == 0 ? (int32_t)((uint32_t)k % t.n) : -1);
        }
        tdb_free(&t);
    }
}

static void every_entry_finds_itself(void **state)
{
    tdb t = tdb_make(800, 7, 0);
    uint32_t i;
    (void)state;
    for (i = 0; i < t.n; i++) {
        hp_features q;
        hp_match m;
        uint32_t j, first = i;
        q.silhouette = t.sil[i];
        q.ridge = t.ridge[i];
        memcpy(q.hlac, t.hlac + (size_t)i * HP_HLAC_SIZE, HP_HLAC_SIZE);
        for (j = 0; j < i; j++) /* an identical entry earlier wins the tie */
            if (!memcmp(&t.sil[j], &t.sil[i], sizeof t.sil[i]) && !memcmp(t.hlac + j * HP_HLAC_SIZE, q.hlac, HP_HLAC_SIZE)) {
                first = j;
                break;
            }
        assert_int_equal(hp_search(&t.db, &q, -1, &m), HP_OK);
        assert_int_equal(m.index, (int32_t)first);
        assert_int_equal(m.e_q8, 0);
        assert_int_equal(m.p1, 0);
        assert_int_equal(m.p2, 0);
        check_search_equal(&t.db, &q, (int32_t)((i * 7) % t.n));
    }
    tdb_free(&t);
}

/* A database whose entries are copies of a few shapes, so E ties. */
static void ties_go_to_the_lowest_index(void **state)
{
    enum { N = 40 };
    hp_bitmap64 sil[N], ridge[N];
    uint8_t *hlac = (uint8_t *)calloc(N, HP_HLAC_SIZE);
    int16_t joints[N * HP_JOINTS];
    hp_db_header h;
    hp_db_source src;
    size_t size = hp_db_size(N);
    void *buf = tu_alloc(size);
    hp_db db;
    h64_rng r;
    hp_bitmap64 shapes[3];
    int i, k;
    (void)state;
    r.s = 4;
    for (k = 0; k < 3; k++)
        h64_hand(&shapes[k], &r);
    memset(joints, 0, sizeof joints);
    for (i = 0; i < N; i++) {
        hp_features f;
        h64_features(&shapes[(i * 7 + 3) % 3], &f);
        sil[i] = f.silhouette;
        ridge[i] = f.ridge;
        memcpy(hlac + i * HP_HLAC_SIZE, f.hlac, HP_HLAC_SIZE);
    }
    hp_db_header_default(&h, N);
    src.count = N;
    src.silhouettes = sil;
    src.ridges = ridge;
    src.hlac = hlac;
    src.joints = joints;
    src.weights = NULL;
    assert_int_equal(hp_db_write(buf, size, &h, &src), HP_OK);
    assert_int_equal(hp_db_open(&db, buf, size, 0), HP_OK);
    for (k = 0; k < 3; k++) {
        hp_features q;
        hp_match m;
        int first = -1, second = -1;
        h64_features(&shapes[k], &q);
        for (i = 0; i < N; i++)
            if ((i * 7 + 3) % 3 == k) {
                if (first < 0) first = i;
                else if (second < 0) second = i;
            }
        for (i = -1; i < N; i += 5) { /* any seed, even a later copy */
            assert_int_equal(hp_search(&db, &q, i, &m), HP_OK);
            assert_int_equal(m.index, first);
            assert_int_equal(m.runner_up, second);
            assert_int_equal(m.e_q8, 0);
            assert_int_equal(m.runner_up_e_q8, 0);
            check_search_equal(&db, &q, i);
        }
    }
    free(hlac);
    free(buf);
}

static void all_dropped_is_no_match(void **state)
{
    tdb t = tdb_make(50, 8, 0);
    hp_features q;
    hp_match m;
    int y;
    (void)state;
    /* a ridge where no entry has silhouette: the top rows, right edge */
    memset(&q, 0, sizeof q);
    for (y = 0; y < 3; y++) {
        q.silhouette.row[y] = 0xffull << 56;
        q.ridge.row[y] = 0xffull << 56;
    }
    q.ridge_area = 24;
    assert_int_equal(hp_search(&t.db, &q, -1, &m), HP_NO_MATCH);
    assert_int_equal(m.index, -1);
    assert_int_equal(m.runner_up, -1);
    assert_int_equal(m.dropped_p1 + m.dropped_p2, 50);
    check_search_equal(&t.db, &q, 3);
    tdb_free(&t);
}

static void seeded_search_follows_a_sequence(void **state)
{
    /* video: each search seeded with the previous frame's answer gives the
       exhaustive answer */
    tdb t = tdb_make(600, 12, 0);
    int32_t last = -1;
    int k;
    (void)state;
    for (k = 0; k < 60; k++) {
        hp_features q;
        hp_match m, ref;
        hp_bitmap64 sil = t.sil[(k / 3) * 5 % t.n];
        sil.row[(k * 13) % 64] ^= 1ull << ((k * 29) % 64);
        h64_features(&sil, &q);
        assert_int_equal(hp_search(&t.db, &q, last, &m), hp_search_exhaustive(&t.db, &q, &ref));
        assert_int_equal(m.index, ref.index);
        assert_int_equal(m.runner_up, ref.runner_up);
        last = m.index;
    }
    tdb_free(&t);
}

/* Query q: odd, an entry of t with one pixel flipped; even, a new hand. */
static void near_or_new_query(const tdb *t, h64_rng *r, int q, hp_features *f)
{
    hp_bitmap64 sil;
    if (q % 2) {
        sil = t->sil[tu_rand() % t->n];
        sil.row[tu_rand() % 64] ^= 1ull << (tu_rand() % 64);
    } else {
        h64_hand(&sil, r);
    }
    h64_features(&sil, f);
}

static void k_best_equal_reference(void **state)
{
    tdb t = tdb_make(700, 31, 0);
    h64_rng r;
    int q;
    (void)state;
    r.s = 77;
    tu_seed(31);
    for (q = 0; q < 120; q++) {
        hp_features f;
        hp_match a, b;
        int32_t ia[HP_SEARCH_MAX_K], ib[HP_SEARCH_MAX_K];
        uint64_t ea[HP_SEARCH_MAX_K], eb[HP_SEARCH_MAX_K];
        int k = tu_range(1, HP_SEARCH_MAX_K), j;
        near_or_new_query(&t, &r, q, &f);
        assert_int_equal(hp_search_k(&t.db, &f, q % 3 ? (int32_t)(tu_rand() % t.n) : -1, k, &a, ia, ea),
                         hp_search_exhaustive_k(&t.db, &f, k, &b, ib, eb));
        for (j = 0; j < k; j++) {
            assert_int_equal(ia[j], ib[j]);
            assert_int_equal(ea[j], eb[j]);
            if (j && ia[j] >= 0) /* sorted by (E, index) */
                assert_true(ea[j] > ea[j - 1] || (ea[j] == ea[j - 1] && ia[j] > ia[j - 1]));
        }
        assert_int_equal(a.index, ia[0]);
        if (k >= 2)
            assert_int_equal(a.runner_up, ia[1]);
    }
    {
        hp_features f;
        hp_match m;
        int32_t idx[1];
        h64_features(&t.sil[0], &f);
        assert_int_equal(hp_search_k(&t.db, &f, -1, 0, &m, idx, NULL), HP_ERR_PARAM);
        assert_int_equal(hp_search_k(&t.db, &f, -1, HP_SEARCH_MAX_K + 1, &m, idx, NULL), HP_ERR_PARAM);
        assert_int_equal(hp_search_exhaustive_k(&t.db, &f, 0, &m, idx, NULL), HP_ERR_PARAM);
        assert_int_equal(hp_search_k(&t.db, &f, -1, 1, &m, idx, NULL), HP_OK);
        assert_int_equal(idx[0], 0);
    }
    tdb_free(&t);
}

/* Seeds change where the bounds start, never the k best: lists of the
 * previous query's best, of random entries, with repeats and -1, or of
 * every entry give the exhaustive answer. */
static void seeds_never_change_the_k_best(void **state)
{
    tdb t = tdb_make(600, 41, 0);
    h64_rng r;
    int32_t seeds[HP_SEARCH_MAX_K];
    int q, nseeds = 0;
    (void)state;
    r.s = 91;
    tu_seed(41);
    for (q = 0; q < 120; q++) {
        hp_features f;
        hp_match a, b;
        int32_t ia[HP_SEARCH_MAX_K], ib[HP_SEARCH_MAX_K];
        uint64_t ea[HP_SEARCH_MAX_K], eb[HP_SEARCH_MAX_K];
        int k = tu_range(1, HP_SEARCH_MAX_K), j;
        near_or_new_query(&t, &r, q, &f);
        if (q % 4 == 1) { /* random entries, repeats and gaps */
            nseeds = tu_range(1, HP_SEARCH_MAX_K);
            for (j = 0; j < nseeds; j++)
                seeds[j] = j % 7 == 3 ? -1 : j % 5 == 2 && j ? seeds[j - 1] : (int32_t)(tu_rand() % t.n);
        } else if (q % 4 == 2) {
            nseeds = 0;
        } /* otherwise the previous query's list */
        assert_int_equal(hp_search_seeded_k(&t.db, &f, seeds, nseeds, k, 0, &a, ia, ea),
                         hp_search_exhaustive_k(&t.db, &f, k, &b, ib, eb));
        for (j = 0; j < k; j++) {
            assert_int_equal(ia[j], ib[j]);
            assert_int_equal(ea[j], eb[j]);
        }
        assert_int_equal(a.index, b.index);
        assert_int_equal(a.runner_up, b.runner_up);
        assert_int_equal(a.p1, b.p1);
        assert_int_equal(a.p2, b.p2);
        memcpy(seeds, ia, (size_t)k * sizeof ia[0]);
        nseeds = k;
    }
    {
        hp_features f;
        hp_match m;
        int32_t idx[2];
        h64_features(&t.sil[0], &f);
        seeds[0] = 600;
        assert_int_equal(hp_search_seeded_k(&t.db, &f, seeds, 1, 2, 0, &m, idx, NULL), HP_ERR_PARAM);
        seeds[0] = -2;
        assert_int_equal(hp_search_seeded_k(&t.db, &f, seeds, 1, 2, 0, &m, idx, NULL), HP_ERR_PARAM);
        assert_int_equal(hp_search_seeded_k(&t.db, &f, NULL, 1, 2, 0, &m, idx, NULL), HP_ERR_NULL);
        assert_int_equal(hp_search_seeded_k(&t.db, &f, seeds, -1, 2, 0, &m, idx, NULL), HP_ERR_PARAM);
        assert_int_equal(hp_search_seeded_k(&t.db, &f, seeds, HP_SEARCH_MAX_K + 1, 2, 0, &m, idx, NULL), HP_ERR_PARAM);
        assert_int_equal(hp_search_seeded_k(&t.db, &f, NULL, 0, 2, 0, &m, idx, NULL), HP_OK);
        assert_int_equal(idx[0], 0);
    }
    tdb_free(&t);
}

/* The budget: a search within it is the exact one and spends what an
 * unbounded one does; below that it stops having spent exactly the budget,
 * says so, and its k best are the exhaustive reference's over the entries
 * it ruled on (seeded with entry 0: the first m.scanned entries). */
static void a_budget_cuts_the_search_and_says_where(void **state)
{
    tdb t = tdb_make(600, 43, 0);
    h64_rng r;
    int q, cuts = 0;
    (void)state;
    r.s = 93;
    tu_seed(43);
    for (q = 0; q < 160; q++) {
        static const int32_t first = 0;
        hp_features f;
        hp_match full, a, b;
        int32_t ia[HP_SEARCH_MAX_K], ib[HP_SEARCH_MAX_K];
        uint64_t ea[HP_SEARCH_MAX_K], eb[HP_SEARCH_MAX_K];
        int k = tu_range(1, 64), j, sa, sb;
        uint32_t budget;
        hp_db part = t.db;
        near_or_new_query(&t, &r, q, &f);
        sa = hp_search_seeded_k(&t.db, &f, &first, 1, k, 0, &full, ia, ea);
        assert_int_equal(full.cut, 0);
        assert_int_equal(full.scanned, t.n);
        assert_int_equal(full.dropped_p1 + full.dropped_p2 + full.pruned + full.evaluated, t.n);
        /* exactly the work it needs: not cut, the same answer */
        assert_int_equal(hp_search_seeded_k(&t.db, &f, &first, 1, k, full.work ? full.work : 1, &a, ib, eb), sa);
        assert_int_equal(a.cut, 0);
        assert_int_equal(a.work, full.work);
        for (j = 0; j < k; j++)
            assert_int_equal(ia[j], ib[j]);
        if (full.work < 2)
            continue;
        budget = 1 + tu_rand() % (full.work - 1);
        sa = hp_search_seeded_k(&t.db, &f, &first, 1, k, budget, &a, ia, ea);
        assert_int_equal(a.cut, 1);
        assert_int_equal(a.work, budget);
        assert_true(a.scanned < t.n);
        cuts++;
        if (a.scanned == 0) { /* cut on the seed itself: nothing ruled on */
            assert_int_equal(sa, HP_NO_MATCH);
            assert_int_equal(a.index, -1);
            continue;
        }
        part.count = a.scanned; /* one pass, in index order: a seed alone leaves the k-th best unset */
        sb = hp_search_exhaustive_k(&part, &f, k, &b, ib, eb);
        assert_int_equal(sa, sb);
        for (j = 0; j < k; j++) {
            assert_int_equal(ia[j], ib[j]);
            assert_int_equal(ea[j], eb[j]);
        }
        assert_int_equal(a.runner_up, b.runner_up);
    }
    assert_true(cuts > 100); /* the queries needed work enough to be cut */
    tdb_free(&t);
}

/* Seeded with a full list, the search takes the entries near the k-th
 * best first: cut, it has spent exactly the budget and ruled on fewer
 * than every entry; its list is in (E, index) order, each entry with its
 * exact E, never better than the exhaustive best. */
static void a_cut_after_seeds_answers_with_exact_scores(void **state)
{
    tdb t = tdb_make(600, 47, 0);
    h64_rng r;
    int32_t seeds[HP_SEARCH_MAX_K];
    int q, nseeds = 0, cuts = 0;
    (void)state;
    r.s = 97;
    tu_seed(47);
    for (q = 0; q < 120; q++) {
        hp_features f;
        hp_match full, a, b;
        int32_t ia[HP_SEARCH_MAX_K], ib[HP_SEARCH_MAX_K];
        uint64_t ea[HP_SEARCH_MAX_K], eb[HP_SEARCH_MAX_K];
        int k = 32, j, i;
        near_or_new_query(&t, &r, q, &f);
        hp_search_seeded_k(&t.db, &f, seeds, nseeds, k, 0, &full, ia, ea);
        hp_search_exhaustive_k(&t.db, &f, HP_SEARCH_MAX_K, &b, ib, eb);
        if (nseeds == k && full.work > 2) {
            uint32_t budget = 1 + tu_rand() % (full.work - 1);
            hp_search_seeded_k(&t.db, &f, seeds, nseeds, k, budget, &a, ia, ea);
            assert_int_equal(a.cut, 1);
            assert_int_equal(a.work, budget);
            assert_true(a.scanned < t.n);
            for (j = 0; j < k && ia[j] >= 0; j++) {
                if (j)
                    assert_true(ea[j] > ea[j - 1] || (ea[j] == ea[j - 1] && ia[j] > ia[j - 1]));
                for (i = 0; i < HP_SEARCH_MAX_K && ib[i] >= 0; i++)
                    if (ib[i] == ia[j])
                        assert_int_equal(ea[j], eb[i]);
            }
            if (ia[0] >= 0)
                assert_true(ea[0] >= eb[0]);
            cuts++;
        }
        hp_search_seeded_k(&t.db, &f, seeds, nseeds, k, 0, &full, ia, ea); /* the next query's seeds */
        memcpy(seeds, ia, (size_t)k * sizeof ia[0]);
        nseeds = k;
    }
    assert_true(cuts > 60);
    tdb_free(&t);
}

static void bad_arguments_are_refused(void **state)
{
    tdb t = tdb_make(5, 13, 0);
    hp_features q;
    hp_match m;
    (void)state;
    h64_features(&t.sil[0], &q);
    assert_int_equal(hp_search(NULL, &q, -1, &m), HP_ERR_NULL);
    assert_int_equal(hp_search(&t.db, NULL, -1, &m), HP_ERR_NULL);
    assert_int_equal(hp_search(&t.db, &q, -1, NULL), HP_ERR_NULL);
    assert_int_equal(hp_search(&t.db, &q, 5, &m), HP_ERR_PARAM);
    assert_int_equal(hp_search(&t.db, &q, -2, &m), HP_ERR_PARAM);
    assert_int_equal(hp_search_exhaustive(NULL, &q, &m), HP_ERR_NULL);
    q.hlac[7] = 200; /* not an HLAC count */
    assert_int_equal(hp_search(&t.db, &q, -1, &m), HP_ERR_PARAM);
    tdb_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(kernels_equal_the_scalar_table),
        cmocka_unit_test(searches_equal_through_every_table),
        cmocka_unit_test(random_queries_equal_reference),
        cmocka_unit_test(small_databases_equal_reference),
        cmocka_unit_test(every_entry_finds_itself),
        cmocka_unit_test(ties_go_to_the_lowest_index),
        cmocka_unit_test(all_dropped_is_no_match),
        cmocka_unit_test(seeded_search_follows_a_sequence),
        cmocka_unit_test(k_best_equal_reference),
        cmocka_unit_test(seeds_never_change_the_k_best),
        cmocka_unit_test(a_budget_cuts_the_search_and_says_where),
        cmocka_unit_test(a_cut_after_seeds_answers_with_exact_scores),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
