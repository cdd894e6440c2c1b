/* hp_dbgen.c - a synthetic database for search benchmarks: the features of
 * random hand-like 64x64 silhouettes (tests/hands64.h), computed with the
 * library, written with hp_db_write(). Until db_tools builds rendered
 * databases, this is what "realistic sparsity" means here.
 *
 *   hp_dbgen --entries N [--seed S] --out FILE
 */
#define _POSIX_C_SOURCE 200112L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hands64.h"

int main(int argc, char **argv)
{
    uint32_t n = HP_SPEC_DB_ENTRIES, seed = 1, i;
    const char *out = NULL;
    hp_bitmap64 *sil, *ridge;
    uint8_t *hlac;
    int16_t *joints;
    hp_db_header h;
    hp_db_source src;
    size_t size;
    void *buf = NULL;
    char tmp[4096];
    FILE *fp;
    h64_rng r;
    int a, st;

    for (a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--entries") && a + 1 < argc)
            n = (uint32_t)strtoul(argv[++a], NULL, 10);
        else if (!strcmp(argv[a], "--seed") && a + 1 < argc)
            seed = (uint32_t)strtoul(argv[++a], NULL, 10);
        else if (!strcmp(argv[a], "--out") && a + 1 < argc)
            out = argv[++a];
        else
            break;
    }
    if (!out || a < argc || n == 0 || n > HP_DB_MAX_ENTRIES) {
        fprintf(stderr, "usage: hp_dbgen --entries N [--seed S] --out FILE\n");
        return 2;
    }
    sil = (hp_bitmap64 *)malloc(sizeof *sil * n);
    ridge = (hp_bitmap64 *)malloc(sizeof *ridge * n);
    hlac = (uint8_t *)malloc((size_t)n * HP_HLAC_SIZE);
    joints = (int16_t *)malloc((size_t)n * HP_JOINTS * sizeof *joints);
    size = hp_db_size(n);
    if (!sil || !ridge || !hlac || !joints || posix_memalign(&buf, 64, size)) {
        fprintf(stderr, "hp_dbgen: out of memory for %u entries\n", n);
        return 1;
    }
    r.s = seed * 2654435761u + 1u;
    for (i = 0; i < n; i++) {
        h64_pose p;
        hp_features f;
        int j;
        h64_random_pose(&p, &r);
        h64_draw(&sil[i], &p);
        h64_features(&sil[i], &f);
        ridge[i] = f.ridge;
        memcpy(hlac + (size_t)i * HP_HLAC_SIZE, f.hlac, HP_HLAC_SIZE);
        for (j = 0; j < HP_JOINTS; j++) /* stand-ins: the flexion of the finger, in 0.01 degree */
            joints[(size_t)i * HP_JOINTS + (size_t)j] = (int16_t)(9000.0 * p.flex[j / 4]);
        if (i % 100000 == 99999)
            fprintf(stderr, "hp_dbgen: %u of %u entries\n", i + 1, n);
    }
    hp_db_header_default(&h, n);
    snprintf(h.description, sizeof h.description,
             "synthetic: random hand-like 64x64 silhouettes (bench/hp_dbgen, seed %u)", seed);
    memcpy(h.build_id, &seed, sizeof seed);
    { /* a part table of five block columns (the synthetic hands' fingers stand in columns), so that
       * hp_search_bench can time hp_parts_rank; the search never reads it */
        static const uint64_t cols[HP_PARTS] = {0x0303030303030303ull, 0x0c0c0c0c0c0c0c0cull,
                                               0x1818181818181818ull, 0x3030303030303030ull,
                                               0xc0c0c0c0c0c0c0c0ull};
        h.flags = HP_DB_FLAG_PARTS;
        memcpy(h.part_blocks, cols, sizeof cols);
    }
    src.count = n;
    src.silhouettes = sil;
    src.ridges = ridge;
    src.hlac = hlac;
    src.joints = joints;
    src.weights = NULL;
    if ((st = hp_db_write(buf, size, &h, &src)) != HP_OK) {
        fprintf(stderr, "hp_dbgen: %s\n", hp_strerror(st));
        return 1;
    }
    snprintf(tmp, sizeof tmp, "%s.tmp", out);
    if (!(fp = fopen(tmp, "wb")) || fwrite(buf, 1, size, fp) != size || fclose(fp) || rename(tmp, out)) {
        fprintf(stderr, "hp_dbgen: cannot write %s\n", out);
        return 1;
    }
    printf("%s: %u entries, %zu bytes\n", out, n, size);
    return 0;
}
