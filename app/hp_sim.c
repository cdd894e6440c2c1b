/* hp_sim - the whole libhandpose pipeline on the desktop: frames from files,
 * the same library calls the board makes, the 20 joint angles per frame.
 *
 *   hp_sim --db FILE [--csv FILE|-] [--json] [--binarize skin|otsu|N]
 *          [--track] [--blend K] [--blend-mean] [--parts] [--parts-mix W] [--dump DIR]
 *          [--size WxH] INPUT...
 *
 * INPUT: a PGM (P5) or PPM (P6) file (several concatenated are several
 * frames), a YUV4MPEG2 file (mono or 4:2:0), raw YUYV with --size, a
 * directory (its .pgm/.ppm files in name order), or - for stdin.
 * Exit status: 0; 1 bad usage, database or input file; 3 when frames of a
 * directory had to be skipped (each is reported).
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "blend.h"
#include "clock.h"
#include "frame_io.h"
#include "handpose.h"
#include "png.h"

typedef struct {
    hp_db db;
    hp_params params;
    hp_tracker tracker;
    int track, json, blend, blend_mode, parts, parts_mix;
    FILE *out;
    const char *dump_dir;
    int yuyv_w, yuyv_h;
    void *ws;
    size_t ws_size;
    int ws_w, ws_h, warned_size;
    double *t_feat, *t_search;
    size_t nt, cap_t;
    int frame;
    int skipped;
} sim_t;

static double now_ms(void)
{
    return clock_mono_s() * 1e3;
}

static void usage(void)
{
    fprintf(stderr, "usage: hp_sim --db FILE [--csv FILE|-] [--json] [--binarize skin|otsu|N] [--track]\n"
                    "              [--blend K] [--blend-mean] [--parts] [--parts-mix W] [--dump DIR] [--size WxH] INPUT...\n"
                    "INPUT: PGM/PPM file, Y4M file, raw YUYV (with --size), a directory of PGM/PPM, or -\n");
}

static void header_row(sim_t *s)
{
    int j;
    if (s->json)
        return;
    fprintf(s->out, "frame,status,db_index,score");
    for (j = 0; j < HP_JOINTS; j++)
        fprintf(s->out, ",%s", hp_joint_names[j]);
    fputc('\n', s->out);
}

static void output(sim_t *s, int ok, const hp_match *m, const int32_t *best, const uint64_t *score)
{
    int j;
    double ang[HP_JOINTS], sd[HP_JOINTS];
    if (ok)
        blend_answer(&s->db, best, score, s->blend, s->parts, s->blend_mode, ang, sd);
    if (s->json) {
        fprintf(s->out, "{\"frame\":%d,\"status\":\"%s\"", s->frame, ok ? "ok" : "no_hand");
        if (ok) {
            fprintf(s->out, ",\"db_index\":%d,\"score\":%.2f,\"runner_up_score\":%.2f,\"joints\":{", m->index,
                    (double)m->e_q8 / 256.0, (double)m->runner_up_e_q8 / 256.0);
            for (j = 0; j < HP_JOINTS; j++)
                fprintf(s->out, "%s\"%s\":%.2f", j ? "," : "", hp_joint_names[j], ang[j] / 100.0);
            fputs("},\"spread\":{", s->out);
            for (j = 0; j < HP_JOINTS; j++)
                fprintf(s->out, "%s\"%s\":%.2f", j ? "," : "", hp_joint_names[j], sd[j] / 100.0);
            fputc('}', s->out);
        }
        fputs("}\n", s->out);
        return;
    }
    if (!ok) {
        fprintf(s->out, "%d,no_hand,,", s->frame);
        for (j = 0; j < HP_JOINTS; j++)
            fputc(',', s->out);
        fputc('\n', s->out);
        return;
    }
    fprintf(s->out, "%d,ok,%d,%.2f", s->frame, m->index, (double)m->e_q8 / 256.0);
    for (j = 0; j < HP_JOINTS; j++)
        fprintf(s->out, ",%.2f", ang[j] / 100.0);
    fputc('\n', s->out);
}

static int push_time(sim_t *s, double feat, double search)
{
    if (s->nt == s->cap_t) {
        size_t cap = s->cap_t ? 2 * s->cap_t : 1024;
        double *a = (double *)realloc(s->t_feat, cap * sizeof *a), *b;
        if (!a)
            return -1;
        s->t_feat = a;
        b = (double *)realloc(s->t_search, cap * sizeof *b);
        if (!b)
            return -1;
        s->t_search = b;
        s->cap_t = cap;
    }
    s->t_feat[s->nt] = feat;
    s->t_search[s->nt++] = search;
    return 0;
}

/* ---- --dump: input | mask | silhouette + ridge | matched entry ------------ */

static void put(uint8_t *img, int w, int x, int y, uint8_t r, uint8_t g, uint8_t b)
{
    uint8_t *p = img + ((size_t)y * (size_t)w + (size_t)x) * 3;
    p[0] = r;
    p[1] = g;
    p[2] = b;
}

static void input_rgb(const hp_frame *f, int x, int y, uint8_t *rgb)
{
    const uint8_t *p = f->data + (size_t)y * (size_t)f->stride;
    if (f->format == HP_FORMAT_GREY) {
        rgb[0] = rgb[1] = rgb[2] = p[x];
    } else if (f->format == HP_FORMAT_RGB24) {
        memcpy(rgb, p + 3 * x, 3);
    } else { /* YUYV, BT.601 full range */
        const uint8_t *q = p + 4 * (x / 2);
        int Y = p[2 * x], cb = q[1] - 128, cr = q[3] - 128, v[3], k;
        v[0] = Y + (91881 * cr) / 65536;
        v[1] = Y - (22554 * cb + 46802 * cr) / 65536;
        v[2] = Y + (116130 * cb) / 65536;
        for (k = 0; k < 3; k++)
            rgb[k] = (uint8_t)(v[k] < 0 ? 0 : v[k] > 255 ? 255 : v[k]);
    }
}

static void dump(sim_t *s, const hp_frame *f, const hp_features *ft, int ok, const hp_match *m)
{
    int scale = f->height / 64 > 0 ? f->height / 64 : 1, side = 64 * scale;
    int W = 2 * f->width + 2 * side, H = f->height > side ? f->height : side, x, y;
    size_t mbytes = hp_mask_size(f->width, f->height), lbytes = hp_label_workspace_size(f->width, f->height);
    uint8_t *img = (uint8_t *)calloc((size_t)W * (size_t)H * 3, 1);
    void *mb = NULL, *lw = NULL;
    hp_mask mask;
    hp_region r;
    char path[4096];
    if (!img || posix_memalign(&mb, 64, mbytes) || posix_memalign(&lw, 64, lbytes) ||
        hp_mask_init(&mask, mb, mbytes, f->width, f->height) != HP_OK ||
        hp_binarize(f, &s->params.binarize, &mask, NULL) != HP_OK ||
        hp_label_largest(&mask, &mask, lw, lbytes, &r, NULL) != HP_OK) {
        fprintf(stderr, "hp_sim: --dump: cannot compose frame %d\n", s->frame);
        goto out;
    }
    for (y = 0; y < f->height; y++)
        for (x = 0; x < f->width; x++) {
            uint8_t px[3];
            int on = hp_mask_get(&mask, x, y);
            input_rgb(f, x, y, px);
            put(img, W, x, y, px[0], px[1], px[2]);
            put(img, W, f->width + x, y, (uint8_t)(on * 255), (uint8_t)(on * 255), (uint8_t)(on * 255));
        }
    for (y = 0; y < side; y++)
        for (x = 0; x < side; x++) {
            int sx = x / scale, sy = y / scale;
            int sil = (int)((ft->silhouette.row[sy] >> sx) & 1), rid = (int)((ft->ridge.row[sy] >> sx) & 1);
            int esil = 0, erid = 0;
            if (ok) {
                esil = (int)((s->db.silhouettes[(size_t)m->index * 64 + (size_t)sy] >> sx) & 1);
                erid = (int)((s->db.ridges[(size_t)m->index * 64 + (size_t)sy] >> sx) & 1);
            }
            put(img, W, 2 * f->width + x, y, rid ? 255 : (uint8_t)(sil * 200), rid ? 40 : (uint8_t)(sil * 200),
                rid ? 40 : (uint8_t)(sil * 200));
            put(img, W, 2 * f->width + side + x, y, erid ? 40 : (uint8_t)(esil * 200), erid ? 220 : (uint8_t)(esil * 200),
                erid ? 40 : (uint8_t)(esil * 200));
        }
    snprintf(path, sizeof path, "%s/frame%05d.png", s->dump_dir, s->frame);
    if (png_write_rgb(path, img, W, H))
        fprintf(stderr, "hp_sim: --dump: cannot write %s\n", path);
out:
    free(img);
    free(mb);
    free(lw);
}

/* ---- frames ------------------------------------------------------------------ */

static int process(sim_t *s, const hp_frame *f)
{
    hp_features ft;
    hp_match m;
    int32_t best[HP_SEARCH_MAX_K * HP_PARTS], cand[HP_SEARCH_MAX_K];
    uint64_t score[HP_SEARCH_MAX_K * HP_PARTS];
    double t0, t1, t2;
    int st, ok = 0;
    if (!s->ws || s->ws_w != f->width || s->ws_h != f->height) {
        free(s->ws);
        s->ws = NULL;
        s->ws_size = hp_features_workspace_size(f->width, f->height);
        if (!s->ws_size || posix_memalign(&s->ws, 64, s->ws_size)) {
            fprintf(stderr, "hp_sim: frame %d: no workspace for %dx%d\n", s->frame, f->width, f->height);
            return -1;
        }
        s->ws_w = f->width;
        s->ws_h = f->height;
    }
    if (!s->warned_size && ((uint32_t)f->width != s->db.header.frame_width ||
                            (uint32_t)f->height != s->db.header.frame_height)) {
        fprintf(stderr, "hp_sim: warning: frames are %dx%d, the database was rendered at %ux%u\n", f->width,
                f->height, s->db.header.frame_width, s->db.header.frame_height);
        s->warned_size = 1;
    }
    memset(&m, 0, sizeof m);
    t0 = now_ms();
    st = hp_features_extract(f, &s->params, s->ws, s->ws_size, &ft);
    t1 = now_ms();
    if (st == HP_OK) {
        st = blend_lists(&s->db, s->track ? &s->tracker : NULL, &ft, s->blend, s->parts, (uint32_t)s->parts_mix,
                         &m, cand, best, score);
        ok = st == HP_OK;
    }
    t2 = now_ms();
    if (st < 0) {
        fprintf(stderr, "hp_sim: frame %d: %s\n", s->frame, hp_strerror(st));
        return -1;
    }
    output(s, ok, &m, best, score);
    if (s->dump_dir)
        dump(s, f, &ft, ok, &m);
    if (push_time(s, t1 - t0, t2 - t1))
        return -1;
    s->frame++;
    return 0;
}

/* All frames of one file; in_dir: errors are reported and skipped. */
static int run_file(sim_t *s, const char *path, int in_dir)
{
    fio_reader r;
    hp_frame f;
    int st;
    if (fio_open(&r, path, s->yuyv_w, s->yuyv_h) != FIO_OK) {
        fprintf(stderr, "hp_sim: %s: %s%s\n", path, r.err, in_dir ? ", skipped" : "");
        fio_close(&r);
        s->skipped += in_dir;
        return in_dir ? 0 : -1;
    }
    while ((st = fio_next(&r, &f)) == FIO_OK)
        if (process(s, &f)) {
            fio_close(&r);
            return -1;
        }
    if (st == FIO_ERR) {
        fprintf(stderr, "hp_sim: %s: %s%s\n", path, r.err, in_dir ? ", skipped" : "");
        s->skipped += in_dir;
        fio_close(&r);
        return in_dir ? 0 : -1;
    }
    fio_close(&r);
    return 0;
}

static int run_dir(sim_t *s, const char *path)
{
    char **names;
    size_t n, i;
    int rc = 0;
    if (fio_list_frames(path, &names, &n) < 0) {
        fprintf(stderr, "hp_sim: %s: %s\n", path, strerror(errno));
        return -1;
    }
    for (i = 0; i < n && !rc; i++)
        rc = run_file(s, names[i], 1);
    fio_free_list(names, n);
    if (!rc && n == 0)
        fprintf(stderr, "hp_sim: %s: no .pgm or .ppm files\n", path);
    return rc;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, size_t n)
{
    if (!n)
        return 0;
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv)
{
    sim_t s;
    const char *db_path = NULL, *csv = "-", *bin = NULL;
    int a, st, fd, rc = 0, first_input = 0;
    struct stat sb;
    void *map;

    memset(&s, 0, sizeof s);
    s.blend = 1;
    s.parts_mix = HP_CONFIG_PARTS_OTHERS_Q8;
    for (a = 1; a < argc; a++) {
        const char *o = argv[a];
        if (!strcmp(o, "--db") && a + 1 < argc) db_path = argv[++a];
        else if (!strcmp(o, "--csv") && a + 1 < argc) csv = argv[++a];
        else if (!strcmp(o, "--json")) s.json = 1;
        else if (!strcmp(o, "--binarize") && a + 1 < argc) bin = argv[++a];
        else if (!strcmp(o, "--track")) s.track = 1;
        else if (!strcmp(o, "--blend") && a + 1 < argc) {
            s.blend = atoi(argv[++a]);
            if (s.blend < 1 || s.blend > HP_SEARCH_MAX_K) {
                fprintf(stderr, "hp_sim: --blend wants 1..%d\n", HP_SEARCH_MAX_K);
                return 1;
            }
        }
        else if (!strcmp(o, "--blend-mean")) s.blend_mode = BLEND_MEAN;
        else if (!strcmp(o, "--parts")) s.parts = 1;
        else if (!strcmp(o, "--parts-mix") && a + 1 < argc) {
            char *end;
            s.parts_mix = (int)strtol(argv[++a], &end, 10);
            if (*end || s.parts_mix < 0 || s.parts_mix > 256) {
                fprintf(stderr, "hp_sim: --parts-mix wants 0..256 (the whole hand's share of a part's score, /256)\n");
                return 1;
            }
        }
        else if (!strcmp(o, "--dump") && a + 1 < argc) s.dump_dir = argv[++a];
        else if (!strcmp(o, "--size") && a + 1 < argc) {
            if (sscanf(argv[++a], "%dx%d", &s.yuyv_w, &s.yuyv_h) != 2 || s.yuyv_w <= 0 || s.yuyv_h <= 0) {
                fprintf(stderr, "hp_sim: --size wants WxH, e.g. 720x480\n");
                return 1;
            }
        } else if (!strcmp(o, "-h") || !strcmp(o, "--help")) {
            usage();
            return 0;
        } else if (o[0] == '-' && o[1]) {
            fprintf(stderr, "hp_sim: unknown option %s\n", o);
            usage();
            return 1;
        } else {
            if (!first_input)
                first_input = a;
            continue;
        }
        if (first_input) {
            fprintf(stderr, "hp_sim: options go before the inputs (%s)\n", o);
            return 1;
        }
    }
    if (!db_path || !first_input) {
        usage();
        return 1;
    }
    if ((fd = open(db_path, O_RDONLY)) < 0 || fstat(fd, &sb) < 0) {
        fprintf(stderr, "hp_sim: %s: %s\n", db_path, strerror(errno));
        return 1;
    }
    map = sb.st_size ? mmap(NULL, (size_t)sb.st_size, PROT_READ, MAP_PRIVATE, fd, 0) : MAP_FAILED;
    if (map == MAP_FAILED) {
        fprintf(stderr, "hp_sim: %s: cannot map (%s)\n", db_path, sb.st_size ? strerror(errno) : "empty file");
        return 1;
    }
    if ((st = hp_db_open(&s.db, map, (size_t)sb.st_size, 0)) != HP_OK) {
        fprintf(stderr, "hp_sim: %s: %s\n", db_path, hp_strerror(st));
        return 1;
    }
    if (s.parts && !(s.db.header.flags & HP_DB_FLAG_PARTS)) {
        fprintf(stderr, "hp_sim: %s: no part table for --parts (a database built with the fixed normalization "
                        "by this db_tools has one)\n", db_path);
        return 1;
    }
    hp_params_default(&s.params);
    s.params.norm = (hp_norm_mode)s.db.header.norm_mode;
    s.params.fixed_rect = s.db.header.fixed_rect;
    if (bin) {
        char *end;
        long t = strtol(bin, &end, 10);
        if (!strcmp(bin, "skin")) s.params.binarize.method = HP_BINARIZE_SKIN;
        else if (!strcmp(bin, "otsu")) s.params.binarize.method = HP_BINARIZE_OTSU;
        else if (*bin && !*end && t >= 0 && t <= 255) {
            s.params.binarize.method = HP_BINARIZE_FIXED;
            s.params.binarize.threshold = (int)t;
        } else {
            fprintf(stderr, "hp_sim: --binarize wants skin, otsu or a level 0..255\n");
            return 1;
        }
    }
    hp_tracker_init(&s.tracker);
    s.out = strcmp(csv, "-") ? fopen(csv, "w") : stdout;
    if (!s.out) {
        fprintf(stderr, "hp_sim: %s: %s\n", csv, strerror(errno));
        return 1;
    }
    header_row(&s);
    for (a = first_input; a < argc && !rc; a++) {
        struct stat is;
        if (strcmp(argv[a], "-") && stat(argv[a], &is) == 0 && S_ISDIR(is.st_mode))
            rc = run_dir(&s, argv[a]);
        else
            rc = run_file(&s, argv[a], 0);
    }
    if (s.out != stdout && fclose(s.out)) {
        fprintf(stderr, "hp_sim: %s: %s\n", csv, strerror(errno));
        rc = -1;
    }
    if (!rc) { /* after a fatal error, its line is the last */
        double *tot = (double *)malloc((s.nt ? s.nt : 1) * sizeof *tot);
        size_t i;
        for (i = 0; tot && i < s.nt; i++)
            tot[i] = s.t_feat[i] + s.t_search[i];
        fprintf(stderr, "hp_sim: %d frames, %.3f ms/frame (features %.3f ms, search %.3f ms)\n", s.frame,
                tot ? median(tot, s.nt) : 0.0, median(s.t_feat, s.nt), median(s.t_search, s.nt));
        free(tot);
    }
    free(s.t_feat);
    free(s.t_search);
    free(s.ws);
    munmap(map, (size_t)sb.st_size);
    close(fd);
    return rc ? 1 : s.skipped ? 3 : 0;
}
