/* test_pose.c - hp_pose_estimate, the product's answer in one call,
 * against a reference built from the public calls it is made of: the
 * exhaustive search's k best (or its candidates ranked per part by
 * hp_parts_rank), then each joint's weighted median by its definition
 * (the smallest entry value whose weight at or below it reaches half the
 * total, weights poses x round(65535 exp(-x / 32)) computed with exp()),
 * the spread (weighted mean distance), the mean mode; tracking on and off
 * give the same answers; the paper's rule is the best entry's angles;
 * every bad argument is refused. */
#include "db_util.h"

#include <math.h>

static const uint64_t PARTS[HP_PARTS] = {
    0x0303030303030303ull, 0x0c0c0c0c0c0c0c0cull, 0x1818181818181818ull, 0x3030303030303030ull,
    0xc0c0c0c0c0c0c0c0ull
};

/* A database with a part table and random weights (poses behind each entry). */
typedef struct {
    tdb t;
    uint16_t *weights;
    void *buf;
    hp_db db;
} wdb;

static wdb wdb_make(uint32_t n, uint32_t seed, const uint64_t *parts)
{
    wdb w;
    hp_db_source src;
    hp_db_header h;
    uint32_t i;
    size_t size = hp_db_size(n);
    w.t = tdb_make_parts(n, seed, 0, parts);
    w.weights = (uint16_t *)malloc(n * sizeof *w.weights);
    for (i = 0; i < n; i++)
        w.weights[i] = (uint16_t)(i % 4 ? 1 + tu_rand() % 300 : 1);
    for (i = 0; i < n * HP_JOINTS; i += 7) /* some equal values */
        w.t.joints[i] = (int16_t)(tu_rand() % 3 * 100);
    src = tdb_source(&w.t);
    src.weights = w.weights;
    h = w.t.db.header;
    w.buf = tu_alloc(size);
    assert_int_equal(hp_db_write(w.buf, size, &h, &src), HP_OK);
    assert_int_equal(hp_db_open(&w.db, w.buf, size, 0), HP_OK);
    return w;
}

static void wdb_free(wdb *w)
{
    tdb_free(&w->t);
    free(w->weights);
    free(w->buf);
}

static uint64_t ref_weight(const hp_db *db, int32_t e, uint64_t s, uint64_t s0, int mean)
{
    uint64_t x = (s - s0) * 32 / (s0 ? s0 : 1);
    if (mean)
        return db->weights[e];
    return x >= 256 ? 0 : db->weights[e] * (uint64_t)floor(65535.0 * exp(-(double)x / 32.0) + 0.5);
}

/* Joint j of the list best[0..n) with scores ascending: the median by its
 * definition (or the weighted mean, rounded), and the spread in 0.01 degree. */
static void ref_joint(const hp_db *db, const int32_t *best, const uint64_t *score, int n, int j, int mean,
                      int32_t *value, int32_t *spread)
{
    uint64_t w[HP_SEARCH_MAX_K], total = 0;
    double s = 0, v = 0;
    int i, c, found = 0;
    for (i = 0; i < n; i++)
        total += w[i] = ref_weight(db, best[i], score[i], score[0], mean);
    if (mean) {
        for (i = 0; i < n; i++)
            v += (double)w[i] * db->joints[best[i] * HP_JOINTS + j];
        v = v / (double)total;
        v = v < 0 ? -floor(-v + 0.5) : floor(v + 0.5);
    } else {
        for (c = 0; c < n; c++) {
            int16_t x = db->joints[best[c] * HP_JOINTS + j];
            uint64_t below = 0;
            if (!w[c])
                continue;
            for (i = 0; i < n; i++)
                if (db->joints[best[i] * HP_JOINTS + j] <= x)
                    below += w[i];
            if (2 * below >= total && (!found || x < v)) {
                v = x;
                found = 1;
            }
        }
    }
    for (i = 0; i < n; i++)
        s += (double)w[i] * fabs(db->joints[best[i] * HP_JOINTS + j] - v);
    *value = (int32_t)v;
    *spread = (int32_t)floor(s / (double)total + 0.5);
}

/* The product's answer composed from the public calls and the reference blend. */
static int ref_pose(const hp_db *db, const hp_features *q, const hp_pose_params *p, hp_pose *out)
{
    int32_t cand[HP_SEARCH_MAX_K], best[HP_SEARCH_MAX_K * HP_PARTS];
    uint64_t score[HP_SEARCH_MAX_K * HP_PARTS];
    int k = p->paper ? 1 : p->k, parts = !p->paper && p->parts != 0 && (db->header.flags & HP_DB_FLAG_PARTS);
    int st, j, n;
    memset(out, 0, sizeof *out);
    st = hp_search_exhaustive_k(db, q, parts ? p->candidates : k, &out->match, parts ? cand : best, score);
    if (st != HP_OK)
        return st;
    if (parts)
        assert_int_equal(hp_parts_rank(db, q, cand, p->candidates, k, p->parts_mix_q8, best, score), HP_OK);
    out->entries = k;
    for (j = 0; j < HP_JOINTS; j++) {
        int off = parts ? (j / 4) * k : 0;
        for (n = 0; n < k && best[off + n] >= 0; n++)
            ;
        if (n < out->entries)
            out->entries = n;
        ref_joint(db, best + off, score + off, n, j, !p->paper && p->blend == HP_POSE_MEAN, &out->joint_cdeg[j],
                  &out->spread_cdeg[j]);
    }
    return HP_OK;
}

static void *new_ws(size_t *size)
{
    void *ws;
    *size = hp_pose_workspace_size();
    ws = tu_alloc(*size);
    assert_int_equal(hp_pose_workspace_init(ws, *size), HP_OK);
    return ws;
}

static void random_query(const wdb *w, h64_rng *r, int it, hp_features *q)
{
    hp_bitmap64 sil;
    if (it % 2)
        h64_hand(&sil, r);
    else
        sil = w->t.sil[tu_rand() % w->t.n];
    h64_features(&sil, q);
}

static void assert_pose_equal(const hp_pose *got, const hp_pose *want, int it)
{
    int j;
    for (j = 0; j < HP_JOINTS; j++)
        if (got->joint_cdeg[j] != want->joint_cdeg[j] || got->spread_cdeg[j] != want->spread_cdeg[j])
            fail_msg("query %d, joint %d: %d (spread %d), reference %d (%d)", it, j, (int)got->joint_cdeg[j],
                     (int)got->spread_cdeg[j], (int)want->joint_cdeg[j], (int)want->spread_cdeg[j]);
    assert_int_equal(got->entries, want->entries);
    assert_int_equal(got->match.index, want->match.index);
    assert_true(got->match.e_q8 == want->match.e_q8);
    assert_int_equal(got->match.runner_up, want->match.runner_up);
}

/* Every mode against the reference, tracked, on a video-like sequence. */
static void answers_equal_the_reference(void **state)
{
    wdb w = wdb_make(500, 21, PARTS);
    size_t size;
    void *ws = new_ws(&size);
    h64_rng r;
    int it;
    (void)state;
    r.s = 5;
    for (it = 0; it < 160; it++) {
        hp_pose_params p;
        hp_features q;
        hp_pose got, want;
        int st;
        hp_pose_params_default(&p);
        switch (it % 5) {
        case 0: break; /* the product's */
        case 1: p.k = tu_range(1, 40); p.parts = 0; break;
        case 2: p.k = tu_range(1, 40); p.blend = HP_POSE_MEAN; p.parts = it % 2; break;
        case 3: p.k = tu_range(1, 20); p.candidates = tu_range(1, 60); p.parts_mix_q8 = (uint32_t)tu_range(0, 256); break;
        default: p.paper = 1; break;
        }
        random_query(&w, &r, it, &q);
        st = hp_pose_estimate(&w.db, &p, &q, ws, size, &got);
        assert_int_equal(st, ref_pose(&w.db, &q, &p, &want));
        if (st == HP_OK)
            assert_pose_equal(&got, &want, it);
    }
    free(ws);
    wdb_free(&w);
}

/* NULL params are the product's defaults; tracking changes nothing. */
static void defaults_and_tracking(void **state)
{
    wdb w = wdb_make(400, 8, PARTS);
    size_t size;
    void *a = new_ws(&size), *b = new_ws(&size);
    hp_pose_params def, untracked;
    h64_rng r;
    int it, parts;
    (void)state;
    hp_pose_params_default(&def);
    assert_int_equal(def.k, HP_CONFIG_POSE_K);
    assert_int_equal(def.parts, -1);
    assert_int_equal(def.candidates, HP_CONFIG_PARTS_CANDIDATES);
    assert_int_equal(def.parts_mix_q8, HP_CONFIG_PARTS_OTHERS_Q8);
    assert_int_equal(def.blend, HP_POSE_MEDIAN);
    assert_int_equal(def.track, 1);
    assert_int_equal(def.paper, 0);
    assert_int_equal(hp_pose_params_check(&def, &w.db, &parts), HP_OK);
    assert_int_equal(parts, 1);
    untracked = def;
    untracked.track = 0;
    r.s = 9;
    for (it = 0; it < 40; it++) {
        hp_features q;
        hp_pose x, y;
        int sa, sb;
        random_query(&w, &r, it, &q);
        sa = hp_pose_estimate(&w.db, NULL, &q, a, size, &x);
        sb = hp_pose_estimate(&w.db, &untracked, &q, b, size, &y);
        assert_int_equal(sa, sb);
        if (sa == HP_OK)
            assert_memory_equal(x.joint_cdeg, y.joint_cdeg, sizeof x.joint_cdeg);
    }
    free(a);
    free(b);
    wdb_free(&w);
}

/* The paper's rule: the best entry's angles, nothing spread; per part
 * differs from the whole hand somewhere (else the per-part test shows
 * nothing). */
static void paper_is_the_best_entry(void **state)
{
    wdb w = wdb_make(300, 4, PARTS);
    size_t size;
    void *ws = new_ws(&size);
    hp_pose_params paper, whole;
    h64_rng r;
    int it, j, differ = 0;
    (void)state;
    hp_pose_params_default(&paper);
    paper.paper = 1;
    paper.k = 0; /* not used in the paper's mode */
    hp_pose_params_default(&whole);
    whole.parts = 0;
    r.s = 3;
    for (it = 0; it < 30; it++) {
        hp_features q;
        hp_pose x, y;
        random_query(&w, &r, it, &q);
        if (hp_pose_estimate(&w.db, &paper, &q, ws, size, &x) != HP_OK)
            continue;
        for (j = 0; j < HP_JOINTS; j++) {
            assert_int_equal(x.joint_cdeg[j], w.db.joints[(size_t)x.match.index * HP_JOINTS + (size_t)j]);
            assert_int_equal(x.spread_cdeg[j], 0);
        }
        assert_int_equal(x.entries, 1);
        assert_int_equal(hp_pose_estimate(&w.db, NULL, &q, ws, size, &x), HP_OK);
        assert_int_equal(hp_pose_estimate(&w.db, &whole, &q, ws, size, &y), HP_OK);
        differ |= memcmp(x.joint_cdeg, y.joint_cdeg, sizeof x.joint_cdeg) != 0;
    }
    assert_true(differ);
    free(ws);
    wdb_free(&w);
}

/* Without a part table: auto answers for the whole hand, parts = 1 is refused. */
static void database_without_parts(void **state)
{
    tdb t = tdb_make(200, 6, 0);
    size_t size;
    void *ws = new_ws(&size);
    hp_pose_params p, whole;
    hp_features q;
    hp_pose x, y;
    int parts = -5;
    (void)state;
    hp_pose_params_default(&p);
    assert_int_equal(hp_pose_params_check(&p, &t.db, &parts), HP_OK);
    assert_int_equal(parts, 0);
    whole = p;
    whole.parts = 0;
    h64_features(&t.sil[17], &q);
    assert_int_equal(hp_pose_estimate(&t.db, &p, &q, ws, size, &x), HP_OK);
    assert_int_equal(hp_pose_estimate(&t.db, &whole, &q, ws, size, &y), HP_OK);
    assert_memory_equal(x.joint_cdeg, y.joint_cdeg, sizeof x.joint_cdeg);
    p.parts = 1;
    assert_int_equal(hp_pose_params_check(&p, &t.db, NULL), HP_ERR_PARAM);
    assert_non_null(strstr(hp_pose_params_reason(&p, &t.db), "no part table"));
    assert_int_equal(hp_pose_estimate(&t.db, &p, &q, ws, size, &x), HP_ERR_PARAM);
    free(ws);
    tdb_free(&t);
}

/* Every entry dropped: HP_NO_MATCH, a zero pose, index -1. */
static void no_match_is_a_zero_pose(void **state)
{
    tdb t = tdb_make(50, 2, 1);
    size_t size;
    void *ws = new_ws(&size);
    hp_features q;
    hp_pose x;
    int j;
    (void)state;
    memset(&q, 0, sizeof q);
    for (j = 0; j < 64; j++)
        q.ridge.row[j] = ~0ull; /* a ridge everywhere: outside every entry's silhouette */
    memset(&x, 0x5a, sizeof x);
    assert_int_equal(hp_pose_estimate(&t.db, NULL, &q, ws, size, &x), HP_NO_MATCH);
    assert_int_equal(x.match.index, -1);
    for (j = 0; j < HP_JOINTS; j++)
        assert_int_equal(x.joint_cdeg[j], 0);
    free(ws);
    tdb_free(&t);
}

static void bad_arguments_are_refused(void **state)
{
    wdb w = wdb_make(60, 3, PARTS);
    size_t size = hp_pose_workspace_size();
    uint64_t *raw = (uint64_t *)tu_alloc(size + 16);
    void *ws = raw;
    hp_pose_params p;
    hp_features q;
    hp_pose x;
    (void)state;
    h64_features(&w.t.sil[1], &q);
    assert_true(size > 0);
    /* a workspace not set up, too small, misaligned, missing */
    memset(raw, 0, size + 16);
    assert_int_equal(hp_pose_estimate(&w.db, NULL, &q, ws, size, &x), HP_ERR_PARAM);
    assert_int_equal(hp_pose_workspace_init(ws, size - 1), HP_ERR_BUFFER);
    assert_int_equal(hp_pose_workspace_init((char *)ws + 4, size), HP_ERR_ALIGN);
    assert_int_equal(hp_pose_workspace_init(NULL, size), HP_ERR_NULL);
    assert_int_equal(hp_pose_workspace_init(ws, size), HP_OK);
    assert_int_equal(hp_pose_estimate(&w.db, NULL, &q, ws, size - 1, &x), HP_ERR_BUFFER);
    assert_int_equal(hp_pose_estimate(&w.db, NULL, &q, (char *)ws + 4, size, &x), HP_ERR_ALIGN);
    assert_int_equal(hp_pose_estimate(&w.db, NULL, &q, NULL, size, &x), HP_ERR_NULL);
    assert_int_equal(hp_pose_estimate(NULL, NULL, &q, ws, size, &x), HP_ERR_NULL);
    assert_int_equal(hp_pose_estimate(&w.db, NULL, NULL, ws, size, &x), HP_ERR_NULL);
    assert_int_equal(hp_pose_estimate(&w.db, NULL, &q, ws, size, NULL), HP_ERR_NULL);
    assert_int_equal(hp_pose_params_check(NULL, &w.db, NULL), HP_ERR_NULL);
    /* every setting out of its range, refused with a sentence naming it */
    hp_pose_params_default(&p);
    assert_null(hp_pose_params_reason(&p, &w.db));
    assert_non_null(hp_pose_params_reason(NULL, &w.db));
#define REFUSED(field, value)                                                                       \
    do {                                                                                            \
        hp_pose_params_default(&p);                                                                 \
        p.field = value;                                                                            \
        assert_int_equal(hp_pose_params_check(&p, &w.db, NULL), HP_ERR_PARAM);                     \
        assert_int_equal(hp_pose_estimate(&w.db, &p, &q, ws, size, &x), HP_ERR_PARAM);              \
        assert_non_null(strstr(hp_pose_params_reason(&p, &w.db), #field));                         \
    } while (0)
    REFUSED(k, 0);
    REFUSED(k, HP_SEARCH_MAX_K + 1);
    REFUSED(parts, 2);
    REFUSED(parts, -2);
    REFUSED(candidates, 0);
    REFUSED(candidates, HP_SEARCH_MAX_K + 1);
    REFUSED(parts_mix_q8, 257);
    REFUSED(blend, (hp_pose_blend)2);
    REFUSED(track, 2);
    REFUSED(paper, -1);
    REFUSED(robot, 0); /* this database has no robots */
#undef REFUSED
    /* bad features are the search's error */
    q.hlac[0] = 65;
    assert_int_equal(hp_pose_estimate(&w.db, NULL, &q, ws, size, &x), HP_ERR_PARAM);
    free(raw);
    wdb_free(&w);
}

/* The workspace's seeds (the previous frame's list) follow a database
 * change safely: entries past the new database's end are dropped. */
static void workspace_survives_another_database(void **state)
{
    wdb big = wdb_make(300, 12, PARTS), small = wdb_make(20, 13, PARTS);
    size_t size;
    void *ws = new_ws(&size);
    hp_features q;
    hp_pose x, want;
    hp_pose_params p;
    (void)state;
    hp_pose_params_default(&p);
    p.k = 8;
    p.candidates = 16;
    h64_features(&big.t.sil[290], &q);
    assert_int_equal(hp_pose_estimate(&big.db, &p, &q, ws, size, &x), HP_OK);
    assert_true(x.match.index >= 20);
    if (hp_pose_estimate(&small.db, &p, &q, ws, size, &x) == HP_OK) {
        assert_int_equal(ref_pose(&small.db, &q, &p, &want), HP_OK);
        assert_pose_equal(&x, &want, 0);
    }
    free(ws);
    wdb_free(&big);
    wdb_free(&small);
}

/* A robot's joints blend from the same entries and weights as the human
 * joints of their part: a robot whose joint m (m < 20) is human joint m,
 * of m's part, answers the human answer; a joint of the whole hand
 * answers what the whole hand's blend gives that column; a joint given
 * another part's list answers that list's blend of its column (the
 * reference: the same database with the column moved). Every mode. */
static void robot_joints_blend_as_their_parts(void **state)
{
    wdb w = wdb_make(400, 51, PARTS);
    tdb r;
    int16_t *vals, *moved;
    uint8_t part[22];
    uint32_t i;
    int j, it, mode;
    size_t ws_size;
    void *ws = new_ws(&ws_size);
    h64_rng rng;
    (void)state;
    rng.s = 77;
    vals = (int16_t *)malloc((size_t)w.t.n * 22 * sizeof *vals);
    moved = (int16_t *)malloc((size_t)w.t.n * HP_JOINTS * sizeof *moved);
    for (i = 0; i < w.t.n; i++) {
        for (j = 0; j < HP_JOINTS; j++)
            vals[i * 22 + (uint32_t)j] = w.db.joints[i * HP_JOINTS + (uint32_t)j];
        vals[i * 22 + 20] = w.db.joints[i * HP_JOINTS + 0]; /* a wrist: the whole hand's blend of column 0 */
        vals[i * 22 + 21] = w.db.joints[i * HP_JOINTS + 5]; /* index abduction, blended by the thumb's list */
        memcpy(moved + i * HP_JOINTS, w.db.joints + i * HP_JOINTS, HP_JOINTS * sizeof *moved);
        moved[i * HP_JOINTS + 1] = w.db.joints[i * HP_JOINTS + 5];
    }
    for (j = 0; j < HP_JOINTS; j++)
        part[j] = (uint8_t)(j / 4);
    part[20] = HP_ROBOT_WHOLE_HAND;
    part[21] = 0;
    memset(&r, 0, sizeof r);
    r.n = w.t.n;
    r.buf = w.buf;
    r.size = hp_db_size(w.t.n);
    tdb_add_robot(&r, "copy", 22, part, vals);
    w.buf = r.buf;
    w.db = r.db;
    for (mode = 0; mode < 4; mode++) {
        hp_pose_params p;
        hp_db alt = w.db;
        hp_pose_params_default(&p);
        p.track = 0;
        p.robot = 0;
        p.k = 48;
        p.parts = mode == 1 ? 0 : 1;
        p.blend = mode == 2 ? HP_POSE_MEAN : HP_POSE_MEDIAN;
        p.paper = mode == 3;
        alt.joints = moved;
        for (it = 0; it < 12; it++) {
            hp_features q;
            hp_pose got, want, whole, other;
            hp_pose_params pw = p;
            random_query(&w, &rng, it, &q);
            assert_int_equal(hp_pose_estimate(&w.db, &p, &q, ws, ws_size, &got), HP_OK);
            assert_int_equal(ref_pose(&w.db, &q, &p, &want), HP_OK);
            pw.parts = 0;
            assert_int_equal(ref_pose(&w.db, &q, &pw, &whole), HP_OK);
            assert_int_equal(ref_pose(&alt, &q, &p, &other), HP_OK);
            assert_int_equal(got.robot_joints, 22);
            for (j = 0; j < HP_JOINTS; j++) {
                assert_int_equal(got.robot_cdeg[j], want.joint_cdeg[j]);
                assert_int_equal(got.robot_spread_cdeg[j], want.spread_cdeg[j]);
            }
            assert_int_equal(got.robot_cdeg[20], whole.joint_cdeg[0]);
            assert_int_equal(got.robot_spread_cdeg[20], whole.spread_cdeg[0]);
            assert_int_equal(got.robot_cdeg[21], other.joint_cdeg[1]);
            assert_int_equal(got.robot_spread_cdeg[21], other.spread_cdeg[1]);
            if (mode == 3) /* the paper's rule: the best entry's values */
                for (j = 0; j < 22; j++)
                    assert_int_equal(got.robot_cdeg[j], vals[got.match.index * 22 + j]);
        }
    }
    { /* no robot asked for: none answered; a robot the database has not: refused */
        hp_pose_params p;
        hp_features q;
        hp_pose got;
        hp_pose_params_default(&p);
        random_query(&w, &rng, 0, &q);
        assert_int_equal(hp_pose_estimate(&w.db, &p, &q, ws, ws_size, &got), HP_OK);
        assert_int_equal(got.robot_joints, 0);
        assert_int_equal(got.robot_cdeg[0], 0);
        p.robot = 1;
        assert_int_equal(hp_pose_params_check(&p, &w.db, NULL), HP_ERR_PARAM);
        assert_int_equal(hp_pose_estimate(&w.db, &p, &q, ws, ws_size, &got), HP_ERR_PARAM);
        p.robot = -2;
        assert_int_equal(hp_pose_params_check(&p, &w.db, NULL), HP_ERR_PARAM);
    }
    free(vals);
    free(moved);
    free(ws);
    wdb_free(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(answers_equal_the_reference),
        cmocka_unit_test(defaults_and_tracking),
        cmocka_unit_test(paper_is_the_best_entry),
        cmocka_unit_test(database_without_parts),
        cmocka_unit_test(no_match_is_a_zero_pose),
        cmocka_unit_test(bad_arguments_are_refused),
        cmocka_unit_test(workspace_survives_another_database),
        cmocka_unit_test(robot_joints_blend_as_their_parts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
