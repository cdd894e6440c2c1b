/* test_search.c - the pruned search equals the exhaustive reference: on
 * random databases, crafted ties, every entry queried with its own
 * features, seeded or not, and through the tracker. */
#include "db_util.h"

#include "search_check.h"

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

static void tracker_follows_a_sequence(void **state)
{
    tdb t = tdb_make(600, 12, 0);
    hp_tracker tr;
    int k;
    (void)state;
    hp_tracker_init(&tr);
    assert_int_equal(tr.last, -1);
    for (k = 0; k < 60; k++) {
        hp_features q;
        hp_match m, ref;
        hp_bitmap64 sil = t.sil[(k / 3) * 5 % t.n];
        sil.row[(k * 13) % 64] ^= 1ull << ((k * 29) % 64);
        h64_features(&sil, &q);
        assert_int_equal(hp_tracker_search(&tr, &t.db, &q, &m), hp_search_exhaustive(&t.db, &q, &ref));
        assert_int_equal(m.index, ref.index);
        assert_int_equal(m.runner_up, ref.runner_up);
        assert_int_equal(tr.last, m.index);
    }
    tr.last = 100000; /* a stale seed from a larger database is dropped, not used */
    {
        hp_features q;
        hp_match m;
        h64_features(&t.sil[0], &q);
        assert_int_equal(hp_tracker_search(&tr, &t.db, &q, &m), HP_OK);
        assert_int_equal(m.index, 0);
    }
    tdb_free(&t);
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
        hp_bitmap64 sil;
        hp_features f;
        hp_match a, b;
        int32_t ia[HP_SEARCH_MAX_K], ib[HP_SEARCH_MAX_K];
        uint64_t ea[HP_SEARCH_MAX_K], eb[HP_SEARCH_MAX_K];
        int k = tu_range(1, HP_SEARCH_MAX_K), j;
        if (q % 2) {
            sil = t.sil[tu_rand() % t.n];
            sil.row[tu_rand() % 64] ^= 1ull << (tu_rand() % 64);
        } else {
            h64_hand(&sil, &r);
        }
        h64_features(&sil, &f);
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
    assert_int_equal(hp_tracker_search(NULL, &t.db, &q, &m), HP_ERR_NULL);
    q.hlac[7] = 200; /* not an HLAC count */
    assert_int_equal(hp_search(&t.db, &q, -1, &m), HP_ERR_PARAM);
    tdb_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(random_queries_equal_reference),
        cmocka_unit_test(small_databases_equal_reference),
        cmocka_unit_test(every_entry_finds_itself),
        cmocka_unit_test(ties_go_to_the_lowest_index),
        cmocka_unit_test(all_dropped_is_no_match),
        cmocka_unit_test(tracker_follows_a_sequence),
        cmocka_unit_test(k_best_equal_reference),
        cmocka_unit_test(bad_arguments_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
