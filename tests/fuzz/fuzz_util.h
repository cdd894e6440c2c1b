/* fuzz_util.h - what the fuzz targets share: a small database built in
 * memory (hand-like silhouettes with a part table), a query, and a file
 * for the loaders that read paths. Every target is one
 * LLVMFuzzerTestOneInput (libFuzzer's entry point); replay.c calls the
 * same function on files, for make check. */
#ifndef FUZZ_UTIL_H
#define FUZZ_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "handpose_stages.h"
#include "hands64.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A database of n hand-like entries with five block-column parts, made
 * once and kept (the fuzz targets' "small database"). */
static inline const hp_db *fuzz_small_db(void)
{
    static hp_db db;
    static void *buf;
    enum { N = 24 };
    if (!buf) {
        static hp_bitmap64 sil[N], ridge[N];
        static uint8_t hlac[N * HP_HLAC_SIZE];
        static int16_t joints[N * HP_JOINTS];
        hp_db_header h;
        hp_db_source src;
        h64_rng r;
        size_t size = hp_db_size(N);
        int i, j;
        r.s = 7;
        for (i = 0; i < N; i++) {
            hp_features f;
            h64_hand(&sil[i], &r);
            h64_features(&sil[i], &f);
            ridge[i] = f.ridge;
            memcpy(hlac + (size_t)i * HP_HLAC_SIZE, f.hlac, HP_HLAC_SIZE);
            for (j = 0; j < HP_JOINTS; j++)
                joints[i * HP_JOINTS + j] = (int16_t)(h64_next(&r) % 9000);
        }
        hp_db_header_default(&h, N);
        h.flags = HP_DB_FLAG_PARTS;
        for (i = 0; i < HP_PARTS; i++) /* columns of blocks */
            h.part_blocks[i] = 0x0101010101010101ull << (i + 1);
        src.count = N;
        src.silhouettes = sil;
        src.ridges = ridge;
        src.hlac = hlac;
        src.joints = joints;
        src.weights = NULL;
        if (!(buf = malloc(size)) || hp_db_write(buf, size, &h, &src) != HP_OK ||
            hp_db_open(&db, buf, size, 0) != HP_OK)
            abort(); /* the harness itself is broken */
    }
    return &db;
}

static char fuzz_file_name[64];

static void fuzz_file_remove(void)
{
    remove(fuzz_file_name);
}

/* data written to a file of this process's own (the loaders read paths),
 * removed at exit; returns its name. */
static inline const char *fuzz_file(const uint8_t *data, size_t size, const char *suffix)
{
    char *name = fuzz_file_name;
    FILE *f;
    if (!name[0])
        atexit(fuzz_file_remove);
    snprintf(name, sizeof fuzz_file_name, "/tmp/hp-fuzz-%ld%s", (long)getpid(), suffix);
    if (!(f = fopen(name, "wb")) || (size && fwrite(data, 1, size, f) != size) || fclose(f))
        abort();
    return name;
}

/* Searches db with q every way the product does; the answers must hold
 * whatever the database said. */
static inline void fuzz_search(const hp_db *db, const hp_features *q)
{
    static int32_t idx[HP_SEARCH_MAX_K], best[HP_SEARCH_MAX_K * HP_PARTS];
    static uint64_t e[HP_SEARCH_MAX_K], score[HP_SEARCH_MAX_K * HP_PARTS];
    static uint64_t ws[(sizeof(uint64_t) + 4096 * 64) / sizeof(uint64_t)];
    hp_pose_params pp;
    hp_match m;
    hp_pose pose;
    void *w = ws;
    size_t wsz = hp_pose_workspace_size();
    hp_search(db, q, -1, &m);
    hp_search_k(db, q, db->count ? 0 : -1, 7, &m, idx, e);
    if (db->header.flags & HP_DB_FLAG_PARTS)
        hp_parts_rank(db, q, idx, 7, 3, 20, best, score);
    if (wsz <= sizeof ws && hp_pose_workspace_init(w, wsz) == HP_OK) {
        hp_pose_params_default(&pp);
        hp_pose_estimate(db, &pp, q, w, wsz, &pose);
        hp_pose_estimate(db, &pp, q, w, wsz, &pose); /* tracked: seeded with the first */
        pp.paper = 1;
        hp_pose_estimate(db, &pp, q, w, wsz, &pose);
        for (pp.robot = 0; pp.robot < (int)db->header.robot_count; pp.robot++) { /* each robot's blend */
            hp_robot rb;
            hp_db_robot(db, pp.robot, &rb);
            hp_db_find_robot(db, rb.name);
            pp.paper = 0;
            hp_pose_estimate(db, &pp, q, w, wsz, &pose);
            pp.parts = 0;
            hp_pose_estimate(db, &pp, q, w, wsz, &pose);
            pp.parts = -1;
        }
    }
}

#endif
