/* db_util.h - random databases for the database and search tests. */
#ifndef DB_UTIL_H
#define DB_UTIL_H

#include "test_util.h"
#include "hands64.h"

#include <stdio.h> /* after test_util.h: its feature macros first */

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

/* Rewrite the data and header CRCs of a database of size bytes after an
 * edit, so the checks behind them run. */
static inline void tdb_fix_header_crc(uint8_t *p)
{
    uint32_t c;
    memset(p + 16, 0, 4);
    c = hp_crc32(0, p, HP_DB_HEADER_SIZE);
    p[16] = (uint8_t)c; p[17] = (uint8_t)(c >> 8); p[18] = (uint8_t)(c >> 16); p[19] = (uint8_t)(c >> 24);
}

static inline void tdb_fix_crcs(uint8_t *p, size_t size)
{
    uint32_t c = hp_crc32(0, p + HP_DB_HEADER_SIZE, size - HP_DB_HEADER_SIZE);
    p[20] = (uint8_t)c; p[21] = (uint8_t)(c >> 8); p[22] = (uint8_t)(c >> 16); p[23] = (uint8_t)(c >> 24);
    tdb_fix_header_crc(p);
}

static inline void tdb_put16(uint8_t *p, int v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)((unsigned)v >> 8);
}

static inline void tdb_put64(uint8_t *p, uint64_t v)
{
    int i;
    for (i = 0; i < 8; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

/* Append a robot section (docs/db-format.md) named name with `joints`
 * joints to t, joint j moving part part[j]; values[i * joints + j] if
 * given, else random within the limits [-20000 + 100 j, 20000]. t->buf,
 * t->size and t->db are the new file's. */
static inline void tdb_add_robot(tdb *t, const char *name, int joints, const uint8_t *part, const int16_t *values)
{
    uint8_t *p = (uint8_t *)t->buf, *r;
    uint64_t off = p[360] | (uint64_t)p[361] << 8 | (uint64_t)p[362] << 16 | (uint64_t)p[363] << 24;
    uint64_t rsize = p[368] | (uint64_t)p[369] << 8 | (uint64_t)p[370] << 16 | (uint64_t)p[371] << 24;
    size_t add = 2880 + (((size_t)t->n * (size_t)joints * 2 + 63) & ~(size_t)63), i;
    int j;
    if (!off)
        off = t->size;
    p = (uint8_t *)tu_alloc(t->size + add); /* aligned as hp_db_open needs */
    assert_non_null(p);
    memcpy(p, t->buf, t->size);
    free(t->buf);
    r = p + t->size;
    memset(r, 0, add);
    strncpy((char *)r, name, 31);
    r[32] = (uint8_t)joints;
    snprintf((char *)r + 64, 255, "test robot %s", name);
    for (j = 0; j < joints; j++) {
        uint8_t *sl = r + 320 + 40 * j;
        snprintf((char *)sl, 32, "%s_j%d", name, j);
        tdb_put16(sl + 32, -20000 + 100 * j);
        tdb_put16(sl + 34, 20000);
        sl[36] = part[j];
    }
    for (i = 0; i < (size_t)t->n * (size_t)joints; i++)
        tdb_put16(r + 2880 + 2 * i, values ? values[i] : tu_range(-20000 + 100 * (int)(i % (size_t)joints), 20000));
    t->size += add;
    t->buf = p;
    tdb_put64(p + 24, t->size);
    tdb_put64(p + 360, off);
    tdb_put64(p + 368, rsize + add);
    p[376]++;
    tdb_fix_crcs(p, t->size);
    assert_int_equal(hp_db_open(&t->db, t->buf, t->size, 0), HP_OK);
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
