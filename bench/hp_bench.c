/* hp_bench.c - per-stage timings of libhandpose on 720x480 RGB24 and YUYV
 * frames of a synthetic hand. Prints one line per stage and format:
 *     <format> <stage> <median microseconds> <runs>
 *
 *   hp_bench [--runs N] [--write-frames DIR] [--once rgb24|yuyv]
 *
 * --write-frames writes the frames (frame.ppm, frame.yuyv) so that other
 * implementations can be timed on the same pixels; --once extracts the
 * features of one frame and exits (for callgrind's instruction count).
 */
#define _POSIX_C_SOURCE 200112L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_util.h"
#include "handpose_stages.h"
#include "synth.h"

enum { W = 720, H = 480 };

static uint8_t rgb[W * H * 3], yuyv[W * H * 2];

static void die(const char *what, int st)
{
    fprintf(stderr, "hp_bench: %s: %s\n", what, hp_strerror(st));
    exit(1);
}

#define TIME_STAGE(name, call)                                                 \
    do {                                                                       \
        int r_;                                                                \
        for (r_ = 0; r_ < runs; r_++) {                                        \
            double t0_ = now_us();                                             \
            int st_ = (call);                                                  \
            t[r_] = now_us() - t0_;                                            \
            if (st_ < 0)                                                       \
                die(name, st_);                                                \
        }                                                                      \
        printf("%s %s %.3f %d\n", fmt_name, name, median(t, runs), runs);      \
    } while (0)

/* The learned skin's binarization: a model fitted on the frame with the
 * box's mask as its labels (the table costs the same whatever it holds). */
static void learned_params(const hp_frame *f, const hp_mask *labels, hp_params *pl)
{
    static hp_skin_counts counts;
    static hp_skin_lut lut;
    hp_skin_model m;
    int x, y, st;
    hp_skin_counts_clear(&counts);
    for (y = 0; y < H; y += 2)
        for (x = 0; x < W; x += 2)
            hp_skin_counts_add(&counts, f, x, y, hp_mask_get(labels, x, y));
    if ((st = hp_skin_model_fit(&m, &counts, NULL)) || (st = hp_skin_lut_compile(&lut, &m)))
        die("the learned skin", st);
    hp_params_default(pl);
    pl->binarize.method = HP_BINARIZE_LEARNED;
    pl->binarize.lut = &lut;
}

static void bench_format(const hp_frame *f, const char *fmt_name, int runs, void *ws, size_t ws_size)
{
    double *t = (double *)malloc(sizeof(double) * (size_t)runs);
    size_t mask_bytes = hp_mask_size(W, H);
    hp_mask mask, comp;
    hp_features out;
    hp_region region;
    hp_rect src;
    hp_bitmap64 sil, cont, ridge;
    uint8_t hlac[HP_HLAC_SIZE];
    hp_params p, ps, pl;
    static hp_sampler smp;
    void *mbuf = NULL, *cbuf = NULL;
    int st;

    hp_params_default(&p);
    if (posix_memalign(&mbuf, 64, mask_bytes) || posix_memalign(&cbuf, 64, mask_bytes) || !t)
        die("allocation", HP_ERR_BUFFER);
    if ((st = hp_mask_init(&mask, mbuf, mask_bytes, W, H)) || (st = hp_mask_init(&comp, cbuf, mask_bytes, W, H)))
        die("hp_mask_init", st);

    TIME_STAGE("binarize", hp_binarize(f, &p.binarize, &mask, NULL));
    learned_params(f, &mask, &pl);
    TIME_STAGE("binarize_learned", hp_binarize(f, &pl.binarize, &comp, NULL));
    memcpy(cbuf, mbuf, mask_bytes);
    TIME_STAGE("majority", hp_mask_majority(&comp));
    TIME_STAGE("label", hp_label_largest(&mask, &comp, ws, ws_size, &region, NULL));
    if ((st = hp_norm_rect(p.norm, &region, &p.fixed_rect, W, H, &src)))
        die("hp_norm_rect", st);
    TIME_STAGE("downscale", hp_downscale(&comp, &src, &sil));
    /* the same silhouette through the identity sampler (another camera's
     * table costs the same: one bit test per point) */
    if ((st = hp_sampler_identity(&smp, &src, W, H)))
        die("hp_sampler_identity", st);
    TIME_STAGE("sample", hp_sample(&comp, &smp, &sil));
    TIME_STAGE("contour", hp_contour(&sil, &cont));
    TIME_STAGE("hlac", hp_hlac(&cont, hlac));
    TIME_STAGE("thin", hp_thin(&sil, &ridge, NULL, NULL));
    TIME_STAGE("chain", hp_features_extract(f, &p, ws, ws_size, &out));
    ps = p;
    ps.sampler = &smp;
    TIME_STAGE("chain_sampled", hp_features_extract(f, &ps, ws, ws_size, &out));
    TIME_STAGE("chain_learned", hp_features_extract(f, &pl, ws, ws_size, &out));
    pl.majority = 1;
    TIME_STAGE("chain_learned_majority", hp_features_extract(f, &pl, ws, ws_size, &out));
    free(t);
    free(mbuf);
    free(cbuf);
}

static int write_file(const char *dir, const char *name, const char *header, const uint8_t *data, size_t n)
{
    char path[4096];
    FILE *fp;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (!(fp = fopen(path, "wb")))
        return -1;
    if (header)
        fputs(header, fp);
    if (fwrite(data, 1, n, fp) != n) {
        fclose(fp);
        return -1;
    }
    return fclose(fp);
}

int main(int argc, char **argv)
{
    int runs = 2001, i, st;
    const char *frames_dir = NULL, *once = NULL;
    size_t ws_size = hp_features_workspace_size(W, H);
    void *ws = NULL;
    hp_frame frgb, fyuyv;

    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--runs") && i + 1 < argc)
            runs = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--write-frames") && i + 1 < argc)
            frames_dir = argv[++i];
        else if (!strcmp(argv[i], "--once") && i + 1 < argc)
            once = argv[++i];
        else {
            fprintf(stderr, "usage: hp_bench [--runs N] [--write-frames DIR] [--once rgb24|yuyv]\n");
            return 2;
        }
    }
    if (runs < 1) {
        fprintf(stderr, "hp_bench: --runs must be at least 1\n");
        return 2;
    }
    synth_hand_rgb(rgb, W, H, W * 3, 42u, 1);
    synth_rgb_to_yuyv(rgb, W, H, W * 3, yuyv, W * 2);
    if ((st = hp_frame_init(&frgb, HP_FORMAT_RGB24, rgb, sizeof rgb, W, H, W * 3)) ||
        (st = hp_frame_init(&fyuyv, HP_FORMAT_YUYV, yuyv, sizeof yuyv, W, H, W * 2)))
        die("hp_frame_init", st);
    if (posix_memalign(&ws, 64, ws_size))
        die("allocation", HP_ERR_BUFFER);

    if (frames_dir) {
        char header[64];
        snprintf(header, sizeof header, "P6\n%d %d\n255\n", W, H);
        if (write_file(frames_dir, "frame.ppm", header, rgb, sizeof rgb) ||
            write_file(frames_dir, "frame.yuyv", NULL, yuyv, sizeof yuyv)) {
            fprintf(stderr, "hp_bench: cannot write frames to %s\n", frames_dir);
            return 1;
        }
    }
    if (once) {
        hp_features out;
        st = hp_features_extract(strcmp(once, "yuyv") ? &frgb : &fyuyv, NULL, ws, ws_size, &out);
        if (st < 0)
            die("hp_features_extract", st);
        printf("%s ridge_area %d\n", once, out.ridge_area);
        free(ws);
        return 0;
    }
    bench_format(&frgb, "rgb24", runs, ws, ws_size);
    bench_format(&fyuyv, "yuyv", runs, ws, ws_size);
    free(ws);
    return 0;
}
