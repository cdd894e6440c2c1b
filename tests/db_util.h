/* db_util.h - random databases for the database and search tests. */
#ifndef DB_UTIL_H
#define DB_UTIL_H

#include "test_util.h"
#include "hands64.h"

typedef struct {
    uint32_t n;
    hp_bitmap64 *sil, *ridge;
    uint8_t *hlac;
    int16_t *joints;
    void *buf;
    size_t size;
    hp_db db;
} tdb;

/* n entries: hand-like silhouettes (kind 0) or random blobs (kind 1);
 * parts: a part table for the header, or NULL for none. */
static inline tdb tdb_make_parts(uint32_t n, uint32_t seed, int kind, const uint64_t *parts)
{
    tdb t;
    hp_db_header h;
    hp_db_source src;
    h64_rng r;
    uint32_t i;
    int j;
    memset(&t, 0, sizeof t);
    t.n = n;
    t.sil = (hp_bitmap64 *)calloc(n + 1, sizeof(hp_bitmap64));
    t.ridge = (hp_bitmap64 *)calloc(n + 1, sizeof(hp_bitmap64));
    t.hlac = (uint8_t *)calloc((size_t)n + 1, HP_HLAC_SIZE);
    t.joints = (int16_t *)calloc((size_t)n + 1, HP_JOINTS * sizeof(int16_t));
    r.s = seed ? seed : 1;
    tu_seed(seed);
    for (i = 0; i < n; i++) {
        hp_features f;
        if (kind == 0)
            h64_hand(&t.sil[i], &r);
        else
            tu_bitmap_blobs(&t.sil[i], tu_range(1, 5), 0);
        h64_features(&t.sil[i], &f);
        t.ridge[i] = f.ridge;
        memcpy(t.hlac + (size_t)i * HP_HLAC_SIZE, f.hlac, HP_HLAC_SIZE);
        for (j = 0; j < HP_JOINTS; j++)
            t.joints[i * HP_JOINTS + j] = (int16_t)tu_range(-2000, 11000);
    }
    hp_db_header_default(&h, n);
    strcpy(h.description, "test: random hand-like silhouettes");
    h.build_id[0] = (uint8_t)seed;
    if (parts) {
        h.flags = HP_DB_FLAG_PARTS;
        memcpy(h.part_blocks, parts, sizeof h.part_blocks);
    }
    src.count = n;
    src.silhouettes = t.sil;
    src.ridges = t.ridge;
    src.hlac = t.hlac;
    src.joints = t.joints;
    src.weights = NULL;
    t.size = hp_db_size(n);
    t.buf = tu_alloc(t.size);
    assert_int_equal(hp_db_write(t.buf, t.size, &h, &src), HP_OK);
    assert_int_equal(hp_db_open(&t.db, t.buf, t.size, 0), HP_OK);
    return t;
}

/* The primary data of t, as hp_db_write takes it (weights: all 1). */
static inline hp_db_source tdb_source(const tdb *t)
{
    hp_db_source src;
    src.count = t->n;
    src.silhouettes = t->sil;
    src.ridges = t->ridge;
    src.hlac = t->hlac;
    src.joints = t->joints;
    src.weights = NULL;
    return src;
}

static inline tdb tdb_make(uint32_t n, uint32_t seed, int kind)
{
    return tdb_make_parts(n, seed, kind, NULL);
}

static inline void tdb_free(tdb *t)
{
    free(t->sil);
    free(t->ridge);
    free(t->hlac);
    free(t->joints);
    free(t->buf);
}

#endif /* DB_UTIL_H */
