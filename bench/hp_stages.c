/* hp_stages.c - where the product's answer spends a frame, stage by stage,
 * on held-out frames (the board benchmark runs it under -icount shift=0,
 * where its microseconds are thousands of instructions).
 *
 *   hp_stages --db FILE [--robot NAME] [--budget N] [--profile FILE] [--yuyv] [--each-frame] [--write-queries FILE] DIR...
 *
 * For each .ppm/.pgm of each DIR (in name order; each DIR a sequence of
 * its own, the tracking started again): the features
 * (hp_features_extract, the automatic binarization), then, with the
 * product's defaults (hp_pose_params_default), the tracked search of the
 * candidates (seeded with the previous frame's), hp_parts_rank of them, and hp_pose_estimate itself, which
 * does both and the blend (its own tracker follows the same frames, so it
 * searches the same way). Prints the medians over the frames, their 99th
 * percentiles and largest:
 *     stage <name> median_us <v> p99_us <v> max_us <v>
 * for features, search, rank, blend (the estimate less search and rank,
 * frame by frame), estimate and frame (features and estimate), and the mean share of the entries reaching
 * each of the search's bounds:
 *     reached <s0> .. <s4> evaluated <e> frames <n>
 * and the estimate's search work in the budget's units (docs/search.md):
 *     work median <m> p99 <p> max <x> cut <frames cut by the budget>
 * --budget N sets hp_pose_params.budget (default: the product's).
 * --profile FILE reads the frames as hp_sim --profile does: through the
 * operator profile's camera and mount correction, binarized with its
 * learned skin and the majority filter when it has one.
 * --each-frame prints every frame's search work and microseconds too:
 *     frame <n> work <units> cut <0|1> features_us <v> estimate_us <v>
 * --yuyv gives the library each colour frame as YUYV (BT.601, what the
 * camera sends; tests/synth.h's conversion) instead of RGB24.
 * --robot answers in that robot section's joints too (its blend is in the
 * blend stage: what a robot adds to the frame).
 * --write-queries writes each searched frame's 1600 HLAC counts (bytes, in
 * frame order), for other libraries to be timed on the same queries.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "db_map.h"
#include "frame_io.h"
#include "handpose_stages.h"
#include "profile.h"
#include "synth.h"

static void die(const char *what, const char *why)
{
    fprintf(stderr, "hp_stages: %s: %s\n", what, why);
    exit(1);
}

typedef struct {
    db_map dm;
    hp_params fp;
    hp_pose_params pp;
    void *fws, *pws;
    size_t wsz;
    FILE *qf;
    const char *qpath;
    double *t[6], reached[5], evaluated;
    double *work;                    /* the estimate's search: budget units a frame */
    profile prof;                    /* --profile */
    hp_sampler sampler;
    hp_skin_lut lut;
    int yuyv;                        /* --yuyv */
    int each;                        /* --each-frame */
    uint8_t *yuv;
    size_t yuv_size;
    int frames, cut;
} run_t;

/* The frames of dir, as one sequence. */
static void run_sequence(run_t *c, const char *dir)
{
    static int32_t cand[HP_SEARCH_MAX_K], best[HP_SEARCH_MAX_K * HP_PARTS];
    static uint64_t score[HP_SEARCH_MAX_K * HP_PARTS];
    char **names;
    size_t n, i;
    int nseeds = 0, s;
    if (fio_list_frames(dir, &names, &n))
        die(dir, "cannot list");
    hp_pose_workspace_init(c->pws, hp_pose_workspace_size()); /* no tracking across sequences */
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
        if (c->yuyv && f.format == HP_FORMAT_RGB24) {
            size_t need = (size_t)f.width * (size_t)f.height * 2;
            if (need > c->yuv_size) {
                free(c->yuv);
                if (!(c->yuv = malloc(need)))
                    die("memory", "out of memory");
                c->yuv_size = need;
            }
            synth_rgb_to_yuyv(f.data, f.width & ~1, f.height, f.stride, c->yuv, (f.width & ~1) * 2);
            if (hp_frame_init(&f, HP_FORMAT_YUYV, c->yuv, need, f.width & ~1, f.height, (f.width & ~1) * 2))
                die(names[i], "not a frame YUYV can hold");
        }
        if (hp_features_workspace_size(f.width, f.height) > c->wsz) {
            free(c->fws);
            c->wsz = hp_features_workspace_size(f.width, f.height);
            if (posix_memalign(&c->fws, 64, c->wsz))
                die("memory", "out of memory");
        }
        t0 = now_us();
        st = hp_features_extract(&f, &c->fp, c->fws, c->wsz, &ft);
        t1 = now_us();
        fio_close(&r);
        if (st != HP_OK)
            continue; /* no hand: nothing searched */
        /* seeded with the previous frame's list, as hp_pose_estimate is */
        st = hp_search_seeded_k(&c->dm.db, &ft, cand, nseeds, c->pp.candidates, c->pp.budget, &m, cand, NULL);
        nseeds = c->pp.candidates;
        t2 = now_us();
        if (st != HP_OK)
            continue;
        if ((st = hp_parts_rank(&c->dm.db, &ft, cand, c->pp.candidates, c->pp.k, c->pp.parts_mix_q8, best, score)))
            die("hp_parts_rank", hp_strerror(st));
        t3 = now_us();
        if ((st = hp_pose_estimate(&c->dm.db, &c->pp, &ft, c->pws, hp_pose_workspace_size(), &pose)) != HP_OK)
            die("hp_pose_estimate", hp_strerror(st));
        t4 = now_us();
        if (c->qf && fwrite(ft.hlac, 1, HP_HLAC_SIZE, c->qf) != HP_HLAC_SIZE)
            die(c->qpath, "cannot write");
        c->t[0][c->frames] = t1 - t0;
        c->t[1][c->frames] = t2 - t1;
        c->t[2][c->frames] = t3 - t2;
        c->t[4][c->frames] = t4 - t3;
        c->t[3][c->frames] = c->t[4][c->frames] - c->t[1][c->frames] - c->t[2][c->frames];
        c->t[5][c->frames] = c->t[0][c->frames] + c->t[4][c->frames]; /* what the frame costs the product */
        for (s = 0; s < 5; s++)
            c->reached[s] += (double)m.reached[s] / c->dm.db.count;
        c->evaluated += (double)m.evaluated / c->dm.db.count;
        c->work[c->frames] = pose.match.work;
        if (c->each) /* under -icount: the frame's cost against its search's work */
            printf("frame %d work %u cut %d features_us %.1f estimate_us %.1f\n", c->frames, pose.match.work,
                   pose.match.cut, t1 - t0, t4 - t3);
        c->cut += pose.match.cut;
        c->frames++;
    }
    fio_free_list(names, n);
}

int main(int argc, char **argv)
{
    static const char *stage[6] = {"features", "search", "rank", "blend", "estimate", "frame"};
    static run_t c;
    const char *dbpath = NULL, *robot = NULL, *usage = "hp_stages --db FILE [--robot NAME] [--budget N] [--profile FILE] [--yuyv] [--each-frame] [--write-queries FILE] DIR...";
    const char *prof = NULL;
    long budget = -1;
    char err[512], **names;
    size_t n, total = 0;
    int a, first = 0, s, d;

    for (a = 1; a < argc && !first; a++) {
        if (!strcmp(argv[a], "--db") && a + 1 < argc)
            dbpath = argv[++a];
        else if (!strcmp(argv[a], "--robot") && a + 1 < argc)
            robot = argv[++a];
        else if (!strcmp(argv[a], "--budget") && a + 1 < argc) {
            char *end;
            budget = strtol(argv[++a], &end, 10);
            if (*end || budget < 0 || budget > 0xffffffffL)
                die("--budget", "not a count of units (0: no bound)");
        } else if (!strcmp(argv[a], "--profile") && a + 1 < argc)
            prof = argv[++a];
        else if (!strcmp(argv[a], "--yuyv"))
            c.yuyv = 1;
        else if (!strcmp(argv[a], "--each-frame"))
            c.each = 1;
        else if (!strcmp(argv[a], "--write-queries") && a + 1 < argc)
            c.qpath = argv[++a];
        else if (argv[a][0] != '-')
            first = a;
        else
            die("usage", usage);
    }
    if (!dbpath || !first)
        die("usage", usage);
    for (d = first; d < argc; d++) { /* every frame has its place in the timings */
        if (fio_list_frames(argv[d], &names, &n) || n == 0)
            die(argv[d], "no .ppm/.pgm frames");
        total += n;
        fio_free_list(names, n);
    }
    if (c.qpath && !(c.qf = fopen(c.qpath, "wb")))
        die(c.qpath, "cannot write");
    if (db_map_open(&c.dm, dbpath, 0, err, sizeof err))
        die("database", err);
    for (s = 0; s < 6; s++)
        if (!(c.t[s] = malloc(total * sizeof(double))))
            die("memory", "out of memory");
    if (!(c.work = malloc(total * sizeof(double))))
        die("memory", "out of memory");
    if (posix_memalign(&c.pws, 64, hp_pose_workspace_size()))
        die("memory", "out of memory");
    hp_params_default(&c.fp);
    if (prof) {
        if (profile_load(&c.prof, prof))
            die(prof, c.prof.err);
        if (profile_sampler(&c.prof, 0, &c.dm.db, &c.sampler, err, sizeof err))
            die(prof, err);
        c.fp.sampler = &c.sampler;
        profile_binarize(&c.prof, &c.lut, &c.fp);
    }
    hp_pose_params_default(&c.pp);
    if (budget >= 0)
        c.pp.budget = (uint32_t)budget;
    if (robot && (c.pp.robot = hp_db_find_robot(&c.dm.db, robot)) < 0)
        die(robot, "no such robot in the database");
    for (d = first; d < argc; d++)
        run_sequence(&c, argv[d]);
    if (!c.frames)
        die(argv[first], "no frame with a hand");
    for (s = 0; s < 6; s++)
        printf("stage %s median_us %.1f p99_us %.1f max_us %.1f\n", stage[s], median(c.t[s], c.frames),
               quantile(c.t[s], c.frames, 0.99), quantile(c.t[s], c.frames, 1.0));
    printf("reached %.4f %.4f %.4f %.4f %.4f evaluated %.4f frames %d\n", c.reached[0] / c.frames,
           c.reached[1] / c.frames, c.reached[2] / c.frames, c.reached[3] / c.frames, c.reached[4] / c.frames,
           c.evaluated / c.frames, c.frames);
    printf("work median %.0f p99 %.0f max %.0f cut %d\n", median(c.work, c.frames), quantile(c.work, c.frames, 0.99),
           quantile(c.work, c.frames, 1.0), c.cut);
    if (c.qf && fclose(c.qf))
        die(c.qpath, "cannot write");
    for (s = 0; s < 6; s++)
        free(c.t[s]);
    free(c.work);
    free(c.yuv);
    free(c.fws);
    free(c.pws);
    db_map_close(&c.dm);
    return 0;
}
