/* hp_sim - the whole libhandpose pipeline on the desktop: frames from files,
 * the same library calls the board makes (hp_features_extract, then
 * hp_pose_estimate), the 20 joint angles per frame.
 *
 *   hp_sim [--db FILE] [options] INPUT...
 *
 * With no options the answer is the product's (hp_pose_params_default:
 * tracked search, the 256 best, per part, kernel-weighted median);
 * --paper gives the paper's (the best entry alone). INPUT: a PGM (P5) or
 * PPM (P6) file (several concatenated are several frames), a YUV4MPEG2
 * file (mono or 4:2:0), raw YUYV with --size, a directory (its .pgm/.ppm
 * files in name order), or - for stdin. Exit status (docs/hp_sim.md): 0;
 * 1 a database, input or output that failed; 2 bad usage; 3 when frames of
 * a directory had to be skipped (each is reported).
 */
#define _GNU_SOURCE /* getopt_long */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "binarize_spec.h"
#include "clock.h"
#include "db_map.h"
#include "frame_io.h"
#include "handpose_stages.h"
#include "json_line.h"
#include "png.h"
#include "profile.h"

enum { EXIT_USAGE = 2, EXIT_SKIPPED = 3 };

typedef struct {
    db_map dbm;
    const hp_db *db;
    hp_params params;
    hp_pose_params pose;
    const char *profile_path;
    const char *robot_name;          /* --robot: also answer in this robot section's joints */
    hp_robot robot;
    profile prof;
    hp_sampler sampler;              /* with --profile: the database's view read through the profile's camera */
    hp_skin_lut lut;                 /* with --profile and its [skin]: the learned skin's table */
    int binarize_given;              /* --binarize: it wins over a profile's skin */
    int left;                        /* --left: a left hand's frames */
    double open_ms;                  /* opening the database */
    int json;
    FILE *out;
    const char *dump_dir;
    char input_name[256];            /* the current input's file name without its extension, for --dump */
    int input_frame;                 /* the frame's index within that input */
    int yuyv_w, yuyv_h;
    void *ws, *pose_ws;
    size_t ws_size, pose_ws_size;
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

static void usage(FILE *to)
{
    fprintf(to, "usage: hp_sim [--db FILE] [options] INPUT...\n"
                "INPUT: PGM/PPM file, Y4M file, raw YUYV (with --size), a directory of PGM/PPM, or -\n"
                "  --db FILE        the database (checked in full; default: ../share/handpose/hand.hpdb from\n"
                "                   the program's directory, as installed, else hand.hpdb beside it)\n"
                "  --csv FILE|-     where the CSV goes (default stdout)\n"
                "  --json           JSON lines instead of CSV, with each joint's spread\n"
                "  --binarize SPEC  " BINARIZE_SPEC_HELP " (default auto: skin for colour, Otsu for grey)\n"
                "  --paper          the paper's rule: the best entry's angles alone\n"
                "  --blend K        the pose from the K best entries, 1..%d (default %d)\n"
                "  --blend-mean     their weighted mean, not the kernel-weighted median\n"
                "  --parts          per-part answers, refused without a part table (default: when the database has one)\n"
                "  --no-parts       the whole hand's K best for every joint\n"
                "  --parts-mix W    the whole hand's share of a part's score, 0..256 (default %d)\n"
                "  --candidates N   per part, the search's N best ranked again, 1..%d (default %d)\n"
                "  --no-track       search every frame from scratch (same answers, slower)\n"
                "  --budget N       the search's work a frame at most, in its units (docs/search.md); 0: no\n"
                "                   bound (default %u); a frame cut by it says \"cut\" in the JSON\n"
                "  --dump DIR       a PNG per frame: input, mask, silhouette and ridge, matched entry\n"
                "  --size WxH       the frame size of raw YUYV input\n"
                "  --profile FILE   an operator profile (docs/calibration.md): frames from its camera, worn\n"
                "                   with its mount correction, read as the database's camera would see them,\n"
                "                   binarized with its learned skin and the majority filter when it has\n"
                "                   one (unless --binarize)\n"
                "  --left           the frames are of a left hand (as a profile's handedness = left): read\n"
                "                   as their mirror image, a right hand with the same angles\n"
                "  --majority       a 3x3 majority filter on the binarized frame before labeling\n"
                "  --robot NAME     also the joints of the database's robot NAME (db_tools retarget), blended\n"
                "                   like the human joints: CSV columns after them, JSON \"robot\" and\n"
                "                   \"robot_spread\"\n"
                "  --help           this text\n",
            HP_SEARCH_MAX_K, HP_CONFIG_POSE_K, HP_CONFIG_PARTS_OTHERS_Q8, HP_SEARCH_MAX_K,
            HP_CONFIG_PARTS_CANDIDATES, (unsigned)HP_CONFIG_POSE_BUDGET);
}

static void header_row(sim_t *s)
{
    int j;
    if (s->json)
        return;
    fprintf(s->out, "frame,status,db_index,score");
    for (j = 0; j < HP_JOINTS; j++)
        fprintf(s->out, ",%s", hp_joint_names[j]);
    for (j = 0; s->robot_name && j < s->robot.joints; j++)
        fprintf(s->out, ",%s", s->robot.joint_names[j]);
    fputc('\n', s->out);
}

static void output(sim_t *s, int ok, const hp_pose *pose)
{
    int j;
    if (s->json) {
        char line[16384];
        json_line jl;
        jl_begin(&jl, line, sizeof line);
        jl_printf(&jl, "{\"frame\":%d,\"status\":\"%s\"", s->frame, ok ? "ok" : pose->match.cut ? "cut" : "no_hand");
        if (!ok && pose->match.cut) /* the budget ended the search before an entry within the rules */
            jl_printf(&jl, ",\"work\":%u,\"scanned\":%u", (unsigned)pose->match.work,
                      (unsigned)pose->match.scanned);
        if (ok) {
            jl_printf(&jl, ",\"db_index\":%d,\"score\":%.2f,\"runner_up_score\":%.2f", pose->match.index,
                      (double)pose->match.e_q8 / 256.0, (double)pose->match.runner_up_e_q8 / 256.0);
            jl_printf(&jl, ",\"work\":%u", (unsigned)pose->match.work);
            if (pose->match.cut) /* the budget ended the search: the answer of the entries it reached */
                jl_printf(&jl, ",\"cut\":true,\"scanned\":%u", (unsigned)pose->match.scanned);
            jl_joints_object(&jl, "joints", pose->joint_cdeg);
            jl_joints_object(&jl, "spread", pose->spread_cdeg);
            if (s->robot_name) {
                jl_named_object(&jl, "robot", s->robot.joint_names, pose->robot_joints, pose->robot_cdeg);
                jl_named_object(&jl, "robot_spread", s->robot.joint_names, pose->robot_joints,
                                pose->robot_spread_cdeg);
            }
        }
        if (jl_end(&jl) > 0)
            fputs(line, s->out);
        return;
    }
    if (!ok) {
        fprintf(s->out, "%d,%s,,", s->frame, pose->match.cut ? "cut" : "no_hand");
        for (j = 0; j < HP_JOINTS + (s->robot_name ? s->robot.joints : 0); j++)
            fputc(',', s->out);
        fputc('\n', s->out);
        return;
    }
    fprintf(s->out, "%d,ok,%d,%.2f", s->frame, pose->match.index, (double)pose->match.e_q8 / 256.0);
    for (j = 0; j < HP_JOINTS; j++)
        fprintf(s->out, ",%.2f", pose->joint_cdeg[j] / 100.0);
    for (j = 0; j < pose->robot_joints; j++)
        fprintf(s->out, ",%.2f", pose->robot_cdeg[j] / 100.0);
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
                esil = (int)((s->db->silhouettes[(size_t)m->index * 64 + (size_t)sy] >> sx) & 1);
                erid = (int)((s->db->ridges[(size_t)m->index * 64 + (size_t)sy] >> sx) & 1);
            }
            put(img, W, 2 * f->width + x, y, rid ? 255 : (uint8_t)(sil * 200), rid ? 40 : (uint8_t)(sil * 200),
                rid ? 40 : (uint8_t)(sil * 200));
            put(img, W, 2 * f->width + side + x, y, erid ? 40 : (uint8_t)(esil * 200), erid ? 220 : (uint8_t)(esil * 200),
                erid ? 40 : (uint8_t)(esil * 200));
        }
    if (s->input_frame) /* a file of several frames: its name and the frame's index in it */
        snprintf(path, sizeof path, "%s/%s-%05d.png", s->dump_dir, s->input_name, s->input_frame);
    else
        snprintf(path, sizeof path, "%s/%s.png", s->dump_dir, s->input_name);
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
    hp_pose pose;
    double t0, t1, t2;
    int st, ok = 0;
    if (!s->ws || s->ws_w != f->width || s->ws_h != f->height) {
        free(s->ws);
        s->ws = NULL;
        s->ws_size = hp_features_workspace_size(f->width, f->height);
        if (!s->ws_size || posix_memalign(&s->ws, 64, s->ws_size)) {
            s->ws = NULL;
            fprintf(stderr, "hp_sim: frame %d: no workspace for %dx%d\n", s->frame, f->width, f->height);
            return -1;
        }
        s->ws_w = f->width;
        s->ws_h = f->height;
    }
    if (s->params.sampler && (f->width != s->sampler.width || f->height != s->sampler.height)) {
        fprintf(stderr, "hp_sim: frame %d: %dx%d, but the profile's camera gives %dx%d\n", s->frame, f->width,
                f->height, s->sampler.width, s->sampler.height);
        return -1;
    }
    if (!s->params.sampler && !s->warned_size && ((uint32_t)f->width != s->db->header.frame_width ||
                            (uint32_t)f->height != s->db->header.frame_height)) {
        fprintf(stderr, "hp_sim: warning: frames are %dx%d, the database was rendered at %ux%u\n", f->width,
                f->height, s->db->header.frame_width, s->db->header.frame_height);
        s->warned_size = 1;
    }
    memset(&pose, 0, sizeof pose);
    t0 = now_ms();
    st = hp_features_extract(f, &s->params, s->ws, s->ws_size, &ft);
    t1 = now_ms();
    if (st == HP_OK) {
        st = hp_pose_estimate(s->db, &s->pose, &ft, s->pose_ws, s->pose_ws_size, &pose);
        ok = st == HP_OK;
    }
    t2 = now_ms();
    if (st < 0) {
        fprintf(stderr, "hp_sim: frame %d: %s\n", s->frame, hp_strerror(st));
        return -1;
    }
    output(s, ok, &pose);
    if (s->dump_dir)
        dump(s, f, &ft, ok, &pose.match);
    if (push_time(s, t1 - t0, t2 - t1))
        return -1;
    s->frame++;
    return 0;
}

/* --dump names its pictures by the input: its file name without the
 * directory and extension ("stdin" for -). */
static void input_name(sim_t *s, const char *path)
{
    const char *base = strrchr(path, '/'), *dot;
    size_t n;
    base = strcmp(path, "-") ? (base ? base + 1 : path) : "stdin";
    dot = strrchr(base, '.');
    n = dot && dot != base ? (size_t)(dot - base) : strlen(base);
    if (n >= sizeof s->input_name)
        n = sizeof s->input_name - 1;
    memcpy(s->input_name, base, n);
    s->input_name[n] = '\0';
    s->input_frame = 0;
}

/* All frames of one file; in_dir: errors are reported and skipped. */
static int run_file(sim_t *s, const char *path, int in_dir)
{
    fio_reader r;
    hp_frame f;
    int st;
    input_name(s, path);
    if (fio_open(&r, path, s->yuyv_w, s->yuyv_h) != FIO_OK) {
        fprintf(stderr, "hp_sim: %s: %s%s%s\n", path, r.err,
                strncmp(r.err, "unknown file type", 17) ? "" : "; raw YUYV needs --size WxH", in_dir ? ", skipped" : "");
        fio_close(&r);
        s->skipped += in_dir;
        return in_dir ? 0 : -1;
    }
    while ((st = fio_next(&r, &f)) == FIO_OK) {
        if (process(s, &f)) {
            fio_close(&r);
            return -1;
        }
        s->input_frame++;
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
    if (!rc && n == 0) {
        fprintf(stderr, "hp_sim: %s: no .pgm or .ppm files\n", path);
        rc = -1;
    }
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

/* A whole number in lo..hi, or -1 with a line naming the option. */
static int int_arg(const char *opt, const char *v, long lo, long hi, int *out)
{
    char *end;
    long x;
    errno = 0;
    x = strtol(v, &end, 10);
    if (!*v || *end || errno || x < lo || x > hi) {
        fprintf(stderr, "hp_sim: --%s wants a whole number %ld..%ld, not '%s'\n", opt, lo, hi, v);
        return -1;
    }
    *out = (int)x;
    return 0;
}

enum { OPT_PAPER = 256, OPT_LEFT, OPT_BLEND_MEAN, OPT_NO_PARTS, OPT_PARTS_MIX, OPT_CANDIDATES, OPT_NO_TRACK, OPT_PROFILE,
       OPT_MAJORITY, OPT_ROBOT, OPT_BUDGET };

/* The command line into s and the paths; 0, 1 for --help, or -1 (bad usage, reported). */
static int parse_args(sim_t *s, int argc, char **argv, const char **db_path, const char **csv)
{
    static const struct option opts[] = {
        {"db", required_argument, NULL, 'd'},      {"csv", required_argument, NULL, 'c'},
        {"json", no_argument, NULL, 'j'},          {"binarize", required_argument, NULL, 'b'},
        {"track", no_argument, NULL, 't'},         {"no-track", no_argument, NULL, OPT_NO_TRACK},
        {"paper", no_argument, NULL, OPT_PAPER},   {"blend", required_argument, NULL, 'k'},
        {"blend-mean", no_argument, NULL, OPT_BLEND_MEAN}, {"parts", no_argument, NULL, 'p'},
        {"no-parts", no_argument, NULL, OPT_NO_PARTS}, {"parts-mix", required_argument, NULL, OPT_PARTS_MIX},
        {"candidates", required_argument, NULL, OPT_CANDIDATES}, {"dump", required_argument, NULL, 'D'},
        {"size", required_argument, NULL, 's'},    {"help", no_argument, NULL, 'h'},
        {"profile", required_argument, NULL, OPT_PROFILE}, {"left", no_argument, NULL, OPT_LEFT}, {"majority", no_argument, NULL, OPT_MAJORITY},
        {"robot", required_argument, NULL, OPT_ROBOT}, {"budget", required_argument, NULL, OPT_BUDGET},
        {NULL, 0, NULL, 0}};
    int c, mix;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'd': *db_path = optarg; break;
        case 'c': *csv = optarg; break;
        case 'j': s->json = 1; break;
        case 'b':
            if (binarize_spec_parse(optarg, &s->params.binarize)) {
                fprintf(stderr, "hp_sim: --binarize wants " BINARIZE_SPEC_HELP ", not '%s'\n", optarg);
                return -1;
            }
            s->binarize_given = 1;
            break;
        case 't': s->pose.track = 1; break; /* the default; kept for scripts that ask */
        case OPT_NO_TRACK: s->pose.track = 0; break;
        case OPT_PAPER: s->pose.paper = 1; break;
        case 'k':
            if (int_arg("blend", optarg, 1, HP_SEARCH_MAX_K, &s->pose.k))
                return -1;
            break;
        case OPT_BLEND_MEAN: s->pose.blend = HP_POSE_MEAN; break;
        case 'p': s->pose.parts = 1; break;
        case OPT_NO_PARTS: s->pose.parts = 0; break;
        case OPT_PARTS_MIX:
            if (int_arg("parts-mix", optarg, 0, 256, &mix))
                return -1;
            s->pose.parts_mix_q8 = (uint32_t)mix;
            break;
        case OPT_CANDIDATES:
            if (int_arg("candidates", optarg, 1, HP_SEARCH_MAX_K, &s->pose.candidates))
                return -1;
            break;
        case 'D': s->dump_dir = optarg; break;
        case OPT_PROFILE: s->profile_path = optarg; break;
        case OPT_LEFT: s->left = 1; break;
        case OPT_MAJORITY: s->params.majority = 1; break;
        case OPT_ROBOT: s->robot_name = optarg; break;
        case OPT_BUDGET: {
            int b;
            if (int_arg("budget", optarg, 0, 10000000, &b))
                return -1;
            s->pose.budget = (uint32_t)b;
            break;
        }
        case 's': {
            char tail;
            if (sscanf(optarg, "%dx%d%c", &s->yuyv_w, &s->yuyv_h, &tail) != 2 || s->yuyv_w <= 0 || s->yuyv_h <= 0) {
                fprintf(stderr, "hp_sim: --size wants WxH, e.g. 720x480\n");
                return -1;
            }
            break;
        }
        case 'h': return 1;
        default:
            fprintf(stderr, "hp_sim: unknown or incomplete option '%s'\n", argv[optind - 1]);
            return -1;
        }
    }
    if (optind >= argc) {
        fprintf(stderr, "hp_sim: no INPUT given\n");
        return -1;
    }
    return 0;
}

/* --profile: the sampler from the database's camera (format 2: the
 * spec's) and fixed rectangle to the profile's camera and correction;
 * --left (or the profile's handedness): its mirror image. */
static int use_profile(sim_t *s)
{
    char err[320];
    const profile *p = s->profile_path ? &s->prof : NULL;
    if (p && profile_load(&s->prof, s->profile_path)) {
        fprintf(stderr, "hp_sim: %s\n", s->prof.err);
        return -1;
    }
    if (profile_sampler(p, s->left, s->db, &s->sampler, err, sizeof err)) {
        fprintf(stderr, "hp_sim: %s: %s\n", p ? s->profile_path : "--left", err);
        return -1;
    }
    s->params.sampler = &s->sampler;
    if (p && !s->binarize_given)
        profile_binarize(&s->prof, &s->lut, &s->params);
    return 0;
}

static int run_inputs(sim_t *s, int first, int argc, char **argv)
{
    int a, rc = 0;
    for (a = first; a < argc && !rc; a++) {
        struct stat is;
        if (strcmp(argv[a], "-") && stat(argv[a], &is) == 0 && S_ISDIR(is.st_mode))
            rc = run_dir(s, argv[a]);
        else
            rc = run_file(s, argv[a], 0);
    }
    return rc;
}

static void print_timing(const sim_t *s)
{
    double *tot = (double *)malloc((s->nt ? s->nt : 1) * sizeof *tot);
    size_t i;
    for (i = 0; tot && i < s->nt; i++)
        tot[i] = s->t_feat[i] + s->t_search[i];
    fprintf(stderr, "hp_sim: %d frames, %.3f ms/frame (features %.3f ms, search %.3f ms); database opened in %.3f ms%s\n",
            s->frame, tot ? median(tot, s->nt) : 0.0, median(s->t_feat, s->nt), median(s->t_search, s->nt),
            s->open_ms, s->dbm.by_record ? " (derived sections: by the image's record of a full check)" : "");
    free(tot);
}

int main(int argc, char **argv)
{
    static sim_t s;
    const char *db_path = NULL, *csv = "-";
    char err[600], default_db[4200];
    int rc = 1, st;

    hp_params_default(&s.params);
    hp_pose_params_default(&s.pose);
    if ((st = parse_args(&s, argc, argv, &db_path, &csv)) != 0) {
        usage(st > 0 ? stdout : stderr);
        return st > 0 ? 0 : EXIT_USAGE;
    }
    if (!db_path) { /* the installed database, or the build tree's */
        if (db_map_default_or_say("hp_sim", default_db, sizeof default_db))
            return 1;
        db_path = default_db;
    }
    s.open_ms = now_ms();
    if (db_map_open(&s.dbm, db_path, 0, err, sizeof err)) {
        fprintf(stderr, "hp_sim: %s\n", err);
        return 1;
    }
    s.open_ms = now_ms() - s.open_ms; /* mapping, CRC and the derived-section checks */
    s.db = &s.dbm.db;
    if (s.robot_name) {
        if ((s.pose.robot = hp_db_find_robot(s.db, s.robot_name)) < 0) {
            fprintf(stderr, "hp_sim: %s has no robot '%s' (db_tools info lists them; db_tools retarget adds one)\n",
                    db_path, s.robot_name);
            goto out;
        }
        hp_db_robot(s.db, s.pose.robot, &s.robot);
    }
    if (hp_pose_params_check(&s.pose, s.db, NULL) != HP_OK) {
        fprintf(stderr, "hp_sim: %s: %s\n", db_path, hp_pose_params_reason(&s.pose, s.db));
        goto out;
    }
    hp_params_for_db(&s.params, &s.db->header); /* the header was validated when the database opened */
    if ((s.profile_path || s.left) && use_profile(&s))
        goto out;
    s.pose_ws_size = hp_pose_workspace_size();
    if (posix_memalign(&s.pose_ws, 64, s.pose_ws_size)) {
        s.pose_ws = NULL;
        fprintf(stderr, "hp_sim: no memory for the pose workspace\n");
        goto out;
    }
    hp_pose_workspace_init(s.pose_ws, s.pose_ws_size);
    s.out = strcmp(csv, "-") ? fopen(csv, "w") : stdout;
    if (!s.out) {
        fprintf(stderr, "hp_sim: %s: %s\n", csv, strerror(errno));
        goto out;
    }
    header_row(&s);
    rc = run_inputs(&s, optind, argc, argv) ? 1 : 0;
    if (s.out != stdout && fclose(s.out)) {
        fprintf(stderr, "hp_sim: %s: %s\n", csv, strerror(errno));
        rc = 1;
    } else if (s.out == stdout && fflush(stdout)) {
        fprintf(stderr, "hp_sim: stdout: %s\n", strerror(errno));
        rc = 1;
    }
    if (!rc) /* after a fatal error, its line is the last */
        print_timing(&s);
    if (!rc && s.skipped)
        rc = EXIT_SKIPPED;
out:
    free(s.t_feat);
    free(s.t_search);
    free(s.ws);
    free(s.pose_ws);
    db_map_close(&s.dbm);
    return rc;
}
