/* hp_stages.c - where the product's answer spends a frame, stage by stage,
 * on held-out frames (the board benchmark runs it under -icount shift=0,
 * where its microseconds are thousands of instructions).
 *
 *   hp_stages --db FILE DIR
 *
 * For each .ppm/.pgm of DIR (in name order, as a sequence): the features
 * (hp_features_extract, the automatic binarization), then, with the
 * product's defaults (hp_pose_params_default), the tracked search of the
 * candidates (seeded with the previous frame's), hp_parts_rank of them, and hp_pose_estimate itself, which
 * does both and the blend (its own tracker follows the same frames, so it
 * searches the same way). Prints the medians over the frames:
 *     stage <name> median_us <v>
 * for features, search, rank, blend (the estimate less search and rank,
 * frame by frame) and estimate, and the mean share of the entries reaching
 * each of the search's bounds:
 *     reached <s0> .. <s4> evaluated <e> frames <n>
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "db_map.h"
#include "frame_io.h"
#include "handpose.h"

static void die(const char *what, const char *why)
{
    fprintf(stderr, "hp_stages: %s: %s\n", what, why);
    exit(1);
}

int main(int argc, char **argv)
{
    static int32_t cand[HP_SEARCH_MAX_K], best[HP_SEARCH_MAX_K * HP_PARTS];
    static uint64_t score[HP_SEARCH_MAX_K * HP_PARTS];
    const char *dbpath = NULL, *dir = NULL;
    char err[512], **names = NULL;
    size_t n = 0, i, wsz = 0;
    double *t[5], reached[5] = {0}, evaluated = 0;
    static const char *stage[5] = {"features", "search", "rank", "blend", "estimate"};
    void *fws = NULL, *pws;
    hp_pose_params pp;
    hp_params fp;
    db_map dm;
    int a, s, frames = 0, nseeds = 0;

    for (a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--db") && a + 1 < argc)
            dbpath = argv[++a];
        else if (argv[a][0] != '-' && !dir)
            dir = argv[a];
        else
            die("usage", "hp_stages --db FILE DIR");
    }
    if (!dbpath || !dir)
        die("usage", "hp_stages --db FILE DIR");
    if (db_map_open(&dm, dbpath, 0, err, sizeof err))
        die("database", err);
    if (fio_list_frames(dir, &names, &n) || n == 0)
        die(dir, "no .ppm/.pgm frames");
    for (s = 0; s < 5; s++)
        if (!(t[s] = malloc(n * sizeof(double))))
            die("memory", "out of memory");
    if (posix_memalign(&pws, 64, hp_pose_workspace_size()) || hp_pose_workspace_init(pws, hp_pose_workspace_size()))
        die("memory", "out of memory");
    hp_params_default(&fp);
    hp_pose_params_default(&pp);

    for (i = 0; i < n; i++) {
        fio_reader r;
        hp_frame f;
        hp_features ft;
        hp_match m;
        hp_pose pose;
        double t0, t1, t2, t3, t4;
        int st;
        if (fio_open(&r, names[i], 0, 0) || fio_next(&r, &f) != FIO_OK)
            die(names[i], r.err);
        if (hp_features_workspace_size(f.width, f.height) > wsz) {
            free(fws);
            wsz = hp_features_workspace_size(f.width, f.height);
            if (posix_memalign(&fws, 64, wsz))
                die("memory", "out of memory");
        }
        t0 = now_us();
        st = hp_features_extract(&f, &fp, fws, wsz, &ft);
        t1 = now_us();
        fio_close(&r);
        if (st != HP_OK)
            continue; /* no hand: nothing searched */
        /* seeded with the previous frame's list, as hp_pose_estimate is */
        st = hp_search_seeded_k(&dm.db, &ft, cand, nseeds, pp.candidates, &m, cand, NULL);
        nseeds = pp.candidates;
        t2 = now_us();
        if (st != HP_OK)
            continue;
        if ((st = hp_parts_rank(&dm.db, &ft, cand, pp.candidates, pp.k, pp.parts_mix_q8, best, score)) != HP_OK)
            die("hp_parts_rank", hp_strerror(st));
        t3 = now_us();
        if ((st = hp_pose_estimate(&dm.db, &pp, &ft, pws, hp_pose_workspace_size(), &pose)) != HP_OK)
            die("hp_pose_estimate", hp_strerror(st));
        t4 = now_us();
        t[0][frames] = t1 - t0;
        t[1][frames] = t2 - t1;
        t[2][frames] = t3 - t2;
        t[4][frames] = t4 - t3;
        t[3][frames] = t[4][frames] - t[1][frames] - t[2][frames];
        for (s = 0; s < 5; s++)
            reached[s] += (double)m.reached[s] / dm.db.count;
        evaluated += (double)m.evaluated / dm.db.count;
        frames++;
    }
    if (!frames)
        die(dir, "no frame with a hand");
    for (s = 0; s < 5; s++)
        printf("stage %s median_us %.1f\n", stage[s], median(t[s], frames));
    printf("reached %.4f %.4f %.4f %.4f %.4f evaluated %.4f frames %d\n", reached[0] / frames, reached[1] / frames,
           reached[2] / frames, reached[3] / frames, reached[4] / frames, evaluated / frames, frames);
    fio_free_list(names, n);
    for (s = 0; s < 5; s++)
        free(t[s]);
    free(fws);
    free(pws);
    db_map_close(&dm);
    return 0;
}
