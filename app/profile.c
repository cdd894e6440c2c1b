/* profile.c - see profile.h. inih reads the file; a line-counting reader
 * gives every error its line. */
#define _POSIX_C_SOURCE 200809L
#include "handpose_stages.h"
#include "profile.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const BANDS[HP_SKIN_BANDS] = {"dark", "lit", "clipped"};

enum { K_MODEL = 1, K_WIDTH = 2, K_HEIGHT = 4, K_FX = 8, K_FY = 16, K_CX = 32, K_CY = 64, K_REQUIRED = 127 };

typedef struct {
    profile *p;
    FILE *fp;
    const char *path;
    int line;
    unsigned seen;                   /* K_* bits of the keys read */
    int ncoeffs;
    uint8_t skin_rows[HP_SKIN_BANDS][HP_SKIN_CHROMA]; /* [skin] rows read */
} parse_t;

static int fail(parse_t *q, const char *what, const char *name)
{
    if (!q->p->err[0]) /* inih goes on after an error: keep the first */
        snprintf(q->p->err, sizeof q->p->err, "%s:%d: %s%s", q->path, q->line, what, name);
    return 0;
}

static int get_double(parse_t *q, const char *name, const char *v, double *out)
{
    char *end;
    double x;
    errno = 0;
    x = strtod(v, &end);
    if (!*v || *end || errno || !isfinite(x))
        return fail(q, "not a number: ", name);
    *out = x;
    return 1;
}

static int get_size(parse_t *q, const char *name, const char *v, int *out)
{
    char *end;
    long x;
    errno = 0;
    x = strtol(v, &end, 10);
    if (!*v || *end || errno || x < 1 || x > 100000)
        return fail(q, "not a frame size in pixels: ", name);
    *out = (int)x;
    return 1;
}

/* "k1, k2, ..." into the camera's coefficients */
static int get_coeffs(parse_t *q, const char *v)
{
    hp_camera *c = &q->p->camera;
    const char *s = v;
    int n = 0;
    memset(c->k, 0, sizeof c->k);
    while (*s) {
        char *end;
        double x;
        errno = 0;
        x = strtod(s, &end);
        if (end == s || errno || !isfinite(x))
            return fail(q, "k wants numbers separated by commas", "");
        if (n == HP_CAMERA_COEFFS)
            return fail(q, "k has more than 5 coefficients", "");
        c->k[n++] = x;
        while (*end == ' ' || *end == '\t')
            end++;
        if (*end == ',')
            end++;
        else if (*end)
            return fail(q, "k wants numbers separated by commas", "");
        s = end;
    }
    q->ncoeffs = n;
    return 1;
}

static int handler(void *user, const char *section, const char *n, const char *v)
{
    parse_t *q = (parse_t *)user;
    hp_camera *c = &q->p->camera;
    if (!strcmp(section, "mount")) {
        hp_mount_correction *m = &q->p->mount;
        double r[9];
        int ok;
        if (!strcmp(n, "yaw")) ok = get_double(q, n, v, &m->yaw);
        else if (!strcmp(n, "pitch")) ok = get_double(q, n, v, &m->pitch);
        else if (!strcmp(n, "roll")) ok = get_double(q, n, v, &m->roll);
        else if (!strcmp(n, "handedness")) {
            if (strcmp(v, "left") && strcmp(v, "right"))
                return fail(q, "handedness wants left or right, not ", v);
            q->p->left = !strcmp(v, "left");
            return 1;
        } else return fail(q, "unknown key in [mount]: ", n);
        if (ok && hp_mount_rotation(m, r) != HP_OK)
            return fail(q, "out of range (yaw, pitch within 90 deg, roll within 180): ", n);
        return ok;
    }
    if (!strcmp(section, "skin")) {
        int b, row, i;
        char tail;
        if (!strcmp(n, "hand_kept") || !strcmp(n, "background_rejected") || !strcmp(n, "samples"))
            return 1; /* the fit's figures: for people */
        for (b = 0; b < HP_SKIN_BANDS; b++) {
            size_t len = strlen(BANDS[b]);
            if (strncmp(n, BANDS[b], len) || n[len] != '_')
                continue;
            if (sscanf(n + len + 1, "%2d%c", &row, &tail) != 1 || row < 0 || row >= HP_SKIN_CHROMA ||
                strlen(n + len + 1) != 2)
                break;
            if (strlen(v) != HP_SKIN_CHROMA)
                return fail(q, "a [skin] row is 32 characters of '#' (hand) and '.': ", n);
            for (i = 0; i < HP_SKIN_CHROMA; i++) {
                int cell = row * HP_SKIN_CHROMA + i;
                if (v[i] != '#' && v[i] != '.')
                    return fail(q, "a [skin] row is 32 characters of '#' (hand) and '.': ", n);
                if (v[i] == '#')
                    q->p->skin.hand[b][cell / 64] |= 1ull << (cell % 64);
            }
            q->skin_rows[b][row] = 1;
            q->p->has_skin = 1;
            return 1;
        }
        return fail(q, "unknown key in [skin]: ", n);
    }
    if (!strcmp(section, "fit")) { /* hp_calibrate's record of the fit: for people, not used */
        static const char *const keys[] = {"residual", "residual_uncorrected", "first_frame", "frames",
                                           "references", "hand_entry", "database", "date"};
        size_t k;
        for (k = 0; k < sizeof keys / sizeof keys[0]; k++)
            if (!strcmp(n, keys[k]))
                return 1;
        return fail(q, "unknown key in [fit]: ", n);
    }
    if (strcmp(section, "camera"))
        return fail(q, "unknown section: ", section);
    if (!strcmp(n, "model")) {
        q->seen |= K_MODEL;
        if (!strcmp(v, "pinhole"))
            c->model = HP_CAMERA_PINHOLE;
        else if (!strcmp(v, "fisheye"))
            c->model = HP_CAMERA_FISHEYE;
        else
            return fail(q, "model wants pinhole or fisheye, not ", v);
        return 1;
    }
    if (!strcmp(n, "width")) return q->seen |= K_WIDTH, get_size(q, n, v, &c->width);
    if (!strcmp(n, "height")) return q->seen |= K_HEIGHT, get_size(q, n, v, &c->height);
    if (!strcmp(n, "fx")) return q->seen |= K_FX, get_double(q, n, v, &c->fx);
    if (!strcmp(n, "fy")) return q->seen |= K_FY, get_double(q, n, v, &c->fy);
    if (!strcmp(n, "cx")) return q->seen |= K_CX, get_double(q, n, v, &c->cx);
    if (!strcmp(n, "cy")) return q->seen |= K_CY, get_double(q, n, v, &c->cy);
    if (!strcmp(n, "k")) return get_coeffs(q, v);
    return fail(q, "unknown key in [camera]: ", n);
}

static char *reader(char *str, int num, void *stream)
{
    parse_t *q = (parse_t *)stream;
    char *r = fgets(str, num, q->fp);
    if (r)
        q->line++;
    return r;
}

int profile_sampler(const profile *p, int left, const hp_db *db, hp_sampler *s, char *err, size_t cap)
{
    int st;
    left |= p && p->left;
    if (db->header.norm_mode != HP_NORM_FIXED) {
        snprintf(err, cap, "%s needs a database of the fixed normalization (this one's is %s)",
                 p ? "a profile" : "a left hand", db->header.norm_mode == HP_NORM_STRETCH ? "stretch" : "square");
        return -1;
    }
    st = left ? hp_sampler_for_left_hand(s, &db->header, p ? &p->camera : NULL, p ? &p->mount : NULL)
              : hp_sampler_for_db(s, &db->header, &p->camera, &p->mount);
    if (st != HP_OK) {
        snprintf(err, cap, "no sampler for this camera: %s", hp_strerror(st));
        return -1;
    }
    return 0;
}

int profile_load(profile *p, const char *path)
{
    parse_t q;
    int r;
    memset(p, 0, sizeof *p);
    hp_camera_default(&p->camera);
    memset(&q, 0, sizeof q);
    q.p = p;
    q.path = path;
    if (!(q.fp = fopen(path, "r"))) {
        snprintf(p->err, sizeof p->err, "%s: %s", path, strerror(errno));
        return -1;
    }
    r = ini_parse_stream(reader, &q, handler, &q);
    fclose(q.fp);
    if (r != 0) {
        if (!p->err[0])
            snprintf(p->err, sizeof p->err, "%s:%d: not a 'key = value' line or a [section]", path, r);
        return -1;
    }
    if ((q.seen & K_REQUIRED) != K_REQUIRED) {
        snprintf(p->err, sizeof p->err, "%s: [camera] needs model, width, height, fx, fy, cx and cy", path);
        return -1;
    }
    if (p->camera.model == HP_CAMERA_FISHEYE && q.ncoeffs != HP_CAMERA_FISHEYE_COEFFS) {
        snprintf(p->err, sizeof p->err, "%s: a fisheye camera has %d coefficients (k), not %d", path,
                 HP_CAMERA_FISHEYE_COEFFS, q.ncoeffs);
        return -1;
    }
    if ((r = hp_camera_check(&p->camera)) != HP_OK) {
        snprintf(p->err, sizeof p->err, "%s: not a usable camera: %s", path, hp_strerror(r));
        return -1;
    }
    if (p->has_skin) {
        int b, row;
        for (b = 0; b < HP_SKIN_BANDS; b++)
            for (row = 0; row < HP_SKIN_CHROMA; row++)
                if (!q.skin_rows[b][row]) {
                    snprintf(p->err, sizeof p->err, "%s: [skin] lacks the row %s_%02d (it needs all 96)", path,
                             BANDS[b], row);
                    return -1;
                }
    }
    return 0;
}

void profile_write_skin(FILE *fp, const hp_skin_model *m, const hp_skin_fit *fit)
{
    int b, row, i;
    fprintf(fp, "\n[skin]\n# the learned skin (docs/binarize.md): per brightness band, rows g = 32 G / (R + G + B)"
                " = 0..31,\n# columns r = 32 R / (R + G + B) = 0..31; '#' hand, '.' background\n");
    if (fit)
        fprintf(fp, "hand_kept = %.3f\nbackground_rejected = %.3f\nsamples = %llu\n", fit->hand_kept_permille / 1000.0,
                fit->background_rejected_permille / 1000.0,
                (unsigned long long)(fit->hand_samples + fit->background_samples));
    for (b = 0; b < HP_SKIN_BANDS; b++)
        for (row = 0; row < HP_SKIN_CHROMA; row++) {
            fprintf(fp, "%s_%02d = ", BANDS[b], row);
            for (i = 0; i < HP_SKIN_CHROMA; i++) {
                int cell = row * HP_SKIN_CHROMA + i;
                fputc((m->hand[b][cell / 64] >> (cell % 64)) & 1u ? '#' : '.', fp);
            }
            fputc('\n', fp);
        }
}

void profile_use_skin(const hp_skin_model *m, hp_skin_lut *lut, hp_params *params)
{
    hp_skin_lut_compile(lut, m);
    params->binarize.method = HP_BINARIZE_LEARNED;
    params->binarize.lut = lut;
    params->majority = 1;
}

void profile_binarize(const profile *p, hp_skin_lut *lut, hp_params *params)
{
    if (p->has_skin)
        profile_use_skin(&p->skin, lut, params);
}
