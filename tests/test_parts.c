/* test_parts.c - hp_parts_rank against a per-pixel reference: each part's
 * score computed pixel by pixel over the part's blocks, mixed with the
 * whole hand's E, candidates sorted with ties to the earlier one; the
 * scores it returns are those. */
#include "db_util.h"

/* Columns of blocks, as a hand-fixed camera sees thumb and fingers. */
static const uint64_t PARTS[HP_PARTS] = {
    0x0303030303030303ull, 0x0c0c0c0c0c0c0c0cull, 0x1818181818181818ull, 0x3030303030303030ull,
    0xc0c0c0c0c0c0c0c0ull
};

static int pixel(const hp_bitmap64 *b, int x, int y)
{
    return (int)(b->row[y] >> x & 1u);
}

/* The rule over the pixels of the blocks in mask (all 64 blocks for the whole hand), Q8. */
static uint64_t ref_score(const tdb *t, const hp_features *q, uint32_t e, uint64_t mask)
{
    uint64_t d = 0, p1 = 0, p2 = 0;
    int x, y, k;
    for (y = 0; y < 64; y++)
        for (x = 0; x < 64; x++) {
            if (!(mask >> ((y / 8) * 8 + x / 8) & 1u))
                continue;
            p1 += pixel(&q->ridge, x, y) && !pixel(&t->sil[e], x, y);
            p2 += pixel(&t->ridge[e], x, y) && !pixel(&q->silhouette, x, y);
        }
    for (k = 0; k < HP_HLAC_SIZE; k++)
        if (mask >> (k / HP_HLAC_PATTERNS) & 1u) {
            int v = (int)q->hlac[k] - (int)t->hlac[(size_t)e * HP_HLAC_SIZE + (size_t)k];
            d += (uint64_t)(v * v);
        }
    return 256 * d + (uint64_t)t->db.header.c3_q8 * p1 + (uint64_t)t->db.header.c4_q8 * p2;
}

static void ref_rank(const tdb *t, const hp_features *q, const int32_t *cand, int n, int k, uint32_t w,
                     int32_t *out, uint64_t *out_score)
{
    int p, i, j, m = 0;
    while (m < n && cand[m] >= 0)
        m++;
    for (p = 0; p < HP_PARTS; p++) {
        uint64_t s[HP_SEARCH_MAX_K];
        int used[HP_SEARCH_MAX_K] = {0};
        for (i = 0; i < m; i++)
            s[i] = (256 - w) * ref_score(t, q, (uint32_t)cand[i], PARTS[p]) +
                   w * ref_score(t, q, (uint32_t)cand[i], ~0ull);
        for (j = 0; j < k; j++) { /* selection: the smallest unused, the first of equals */
            int b = -1;
            for (i = 0; i < m; i++)
                if (!used[i] && (b < 0 || s[i] < s[b]))
                    b = i;
            out[p * k + j] = b < 0 ? -1 : cand[b];
            out_score[p * k + j] = b < 0 ? 0 : s[b];
            if (b >= 0)
                used[b] = 1;
        }
    }
}

static void random_candidates_equal_reference(void **state)
{
    static const uint32_t mix[] = {0, 1, 77, 200, 256};
    tdb t = tdb_make_parts(400, 31, 0, PARTS);
    h64_rng r;
    int it;
    (void)state;
    r.s = 17;
    for (it = 0; it < 120; it++) {
        hp_bitmap64 sil;
        hp_features q;
        int32_t cand[HP_SEARCH_MAX_K], got[HP_PARTS * HP_SEARCH_MAX_K], want[HP_PARTS * HP_SEARCH_MAX_K];
        uint64_t got_s[HP_PARTS * HP_SEARCH_MAX_K], want_s[HP_PARTS * HP_SEARCH_MAX_K];
        int most = it % 20 ? 40 : HP_SEARCH_MAX_K; /* a few runs at the full length: the reference is slow */
        int n = tu_range(0, most), k = tu_range(1, most), i;
        uint32_t w = mix[it % 5];
        if (it % 2)
            h64_hand(&sil, &r);
        else
            sil = t.sil[tu_rand() % t.n];
        h64_features(&sil, &q);
        for (i = 0; i < n; i++) /* repeats and near-ties included: entries drawn from a few */
            cand[i] = (int32_t)(it % 3 ? tu_rand() % t.n : tu_rand() % 6);
        if (it % 7 == 0 && n > 2)
            cand[n / 2] = -1; /* the list ends at the first -1 */
        ref_rank(&t, &q, cand, n, k, w, want, want_s);
        assert_int_equal(hp_parts_rank(&t.db, &q, cand, n, k, w, got, got_s), HP_OK);
        assert_memory_equal(got, want, sizeof(int32_t) * (size_t)(HP_PARTS * k));
        assert_memory_equal(got_s, want_s, sizeof(uint64_t) * (size_t)(HP_PARTS * k));
    }
    tdb_free(&t);
}

/* With the whole hand's E alone every part ranks as the search does. */
static void whole_weight_gives_the_search_order(void **state)
{
    tdb t = tdb_make_parts(600, 5, 0, PARTS);
    h64_rng r;
    int it;
    (void)state;
    r.s = 3;
    for (it = 0; it < 30; it++) {
        hp_bitmap64 sil;
        hp_features q;
        hp_match m;
        int32_t cand[HP_SEARCH_MAX_K], got[HP_PARTS * 10];
        uint64_t e[HP_SEARCH_MAX_K], got_s[HP_PARTS * 10];
        int p, j;
        h64_hand(&sil, &r);
        h64_features(&sil, &q);
        if (hp_search_k(&t.db, &q, -1, HP_SEARCH_MAX_K, &m, cand, e) != HP_OK)
            continue;
        assert_int_equal(hp_parts_rank(&t.db, &q, cand, HP_SEARCH_MAX_K, 10, 256, got, got_s), HP_OK);
        for (p = 0; p < HP_PARTS; p++) {
            assert_memory_equal(got + p * 10, cand, 10 * sizeof(int32_t));
            for (j = 0; j < 10; j++) /* the score is then 256 E */
                assert_true(got_s[p * 10 + j] == 256 * e[j]);
        }
    }
    tdb_free(&t);
}

/* An input that is entry a in part 1's region and entry b everywhere else:
 * part 1 answers a, the other parts b. */
static void each_part_takes_its_own_region(void **state)
{
    tdb t = tdb_make_parts(200, 9, 1, PARTS);
    uint32_t a = 11, b = 12;
    hp_features q;
    int32_t cand[2], got[HP_PARTS];
    uint64_t sc[HP_PARTS];
    int y, blk, p;
    (void)state;
    memset(&q, 0, sizeof q);
    for (y = 0; y < 64; y++) {
        uint64_t m = 0;
        int bx;
        for (bx = 0; bx < 8; bx++)
            if (PARTS[1] >> ((y / 8) * 8 + bx) & 1u)
                m |= 0xffull << (8 * bx);
        q.silhouette.row[y] = (t.sil[a].row[y] & m) | (t.sil[b].row[y] & ~m);
        q.ridge.row[y] = (t.ridge[a].row[y] & m) | (t.ridge[b].row[y] & ~m);
    }
    for (blk = 0; blk < 64; blk++)
        memcpy(q.hlac + blk * HP_HLAC_PATTERNS,
               t.hlac + (size_t)(PARTS[1] >> blk & 1u ? a : b) * HP_HLAC_SIZE + (size_t)blk * HP_HLAC_PATTERNS,
               HP_HLAC_PATTERNS);
    cand[0] = (int32_t)b;
    cand[1] = (int32_t)a;
    assert_int_equal(hp_parts_rank(&t.db, &q, cand, 2, 1, 0, got, sc), HP_OK);
    for (p = 0; p < HP_PARTS; p++)
        assert_int_equal(got[p], p == 1 ? (int32_t)a : (int32_t)b);
    tdb_free(&t);
}

static void bad_arguments_are_refused(void **state)
{
    tdb t = tdb_make_parts(50, 2, 0, PARTS), plain = tdb_make(50, 2, 0);
    hp_features q;
    int32_t cand[3] = {0, 1, 2}, out[HP_PARTS * (HP_SEARCH_MAX_K + 1)], bad[2] = {0, 50}, neg[2] = {-2, 0};
    uint64_t sc[HP_PARTS * (HP_SEARCH_MAX_K + 1)];
    int i;
    (void)state;
    memset(&q, 0, sizeof q);
    assert_int_equal(hp_parts_rank(NULL, &q, cand, 3, 2, 0, out, sc), HP_ERR_NULL);
    assert_int_equal(hp_parts_rank(&t.db, NULL, cand, 3, 2, 0, out, sc), HP_ERR_NULL);
    assert_int_equal(hp_parts_rank(&t.db, &q, NULL, 3, 2, 0, out, sc), HP_ERR_NULL);
    assert_int_equal(hp_parts_rank(&t.db, &q, cand, 3, 2, 0, NULL, sc), HP_ERR_NULL);
    assert_int_equal(hp_parts_rank(&t.db, &q, cand, 3, 2, 0, out, NULL), HP_ERR_NULL);
    assert_int_equal(hp_parts_rank(&t.db, &q, cand, 3, 0, 0, out, sc), HP_ERR_PARAM);
    assert_int_equal(hp_parts_rank(&t.db, &q, cand, 3, HP_SEARCH_MAX_K + 1, 0, out, sc), HP_ERR_PARAM);
    assert_int_equal(hp_parts_rank(&t.db, &q, cand, -1, 2, 0, out, sc), HP_ERR_PARAM);
    assert_int_equal(hp_parts_rank(&t.db, &q, cand, 3, 2, 257, out, sc), HP_ERR_PARAM);
    assert_int_equal(hp_parts_rank(&t.db, &q, bad, 2, 2, 0, out, sc), HP_ERR_PARAM);
    assert_int_equal(hp_parts_rank(&t.db, &q, neg, 2, 2, 0, out, sc), HP_ERR_PARAM);
    assert_int_equal(hp_parts_rank(&plain.db, &q, cand, 3, 2, 0, out, sc), HP_ERR_PARAM); /* no part table */
    /* no candidates: every answer is -1 */
    assert_int_equal(hp_parts_rank(&t.db, &q, NULL, 0, 4, 0, out, sc), HP_OK);
    for (i = 0; i < HP_PARTS * 4; i++)
        assert_int_equal(out[i], -1);
    tdb_free(&t);
    tdb_free(&plain);
}

/* The writer and the opener keep the part table and its flag together. */
static void part_table_round_trips(void **state)
{
    tdb t = tdb_make_parts(10, 4, 0, PARTS);
    hp_db_header h = t.db.header;
    hp_db_source src;
    void *buf = tu_alloc(hp_db_size(10));
    (void)state;
    assert_int_equal(t.db.header.flags, HP_DB_FLAG_PARTS);
    assert_memory_equal(t.db.header.part_blocks, PARTS, sizeof PARTS);
    src = tdb_source(&t);
    h.part_blocks[3] = 0; /* a part without a region */
    assert_int_equal(hp_db_write(buf, hp_db_size(10), &h, &src), HP_ERR_PARAM);
    h = t.db.header;
    h.flags = 0; /* a table without its flag */
    assert_int_equal(hp_db_write(buf, hp_db_size(10), &h, &src), HP_ERR_PARAM);
    h.flags = 2; /* an unknown flag */
    assert_int_equal(hp_db_write(buf, hp_db_size(10), &h, &src), HP_ERR_PARAM);
    free(buf);
    tdb_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_candidates_equal_reference),
        cmocka_unit_test(whole_weight_gives_the_search_order),
        cmocka_unit_test(each_part_takes_its_own_region),
        cmocka_unit_test(bad_arguments_are_refused),
        cmocka_unit_test(part_table_round_trips),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
