/* profile.c - see profile.h. inih reads the file (ini_file.h: every
 * error with its line). */
#define _POSIX_C_SOURCE 200809L
#include "handpose_stages.h"
#include "ini_file.h"
#include "profile.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const BANDS[HP_SKIN_BANDS] = {"dark", "lit", "clipped"};

enum { K_MODEL = 1, K_WIDTH = 2, K_HEIGHT = 4, K_FX = 8, K_FY = 16, K_CX = 32, K_CY = 64, K_REQUIRED = 127 };

typedef struct {
    profile *p;
    ini_file ini;                    /* the file, its line, the first error */
    unsigned seen;                   /* K_* bits of the keys read */
    int ncoeffs;
    uint8_t skin_rows[HP_SKIN_BANDS][HP_SKIN_CHROMA]; /* [skin] rows read */
} parse_t;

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
            return ini_bad(&q->ini, "k wants numbers separated by commas");
        if (n == HP_CAMERA_COEFFS)
            return ini_bad(&q->ini, "k has more than %d coefficients", HP_CAMERA_COEFFS);
        c->k[n++] = x;
        while (*end == ' ' || *end == '\t')
            end++;
        if (*end == ',')
            end++;
        else if (*end)
            return ini_bad(&q->ini, "k wants numbers separated by commas");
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
        if (!strcmp(n, "yaw")) ok = ini_num(&q->ini, n, v, -360, 360, &m->yaw);
        else if (!strcmp(n, "pitch")) ok = ini_num(&q->ini, n, v, -360, 360, &m->pitch);
        else if (!strcmp(n, "roll")) ok = ini_num(&q->ini, n, v, -360, 360, &m->roll);
        else if (!strcmp(n, "handedness")) {
            if (strcmp(v, "left") && strcmp(v, "right"))
                return ini_bad(&q->ini, "handedness wants left or right, not %s", v);
            q->p->left = !strcmp(v, "left");
            return 1;
        } else return ini_bad(&q->ini, "unknown key in [mount]: %s", n);
        if (ok && hp_mount_rotation(m, r) != HP_OK)
            return ini_bad(&q->ini, "out of range (yaw, pitch within 90 deg, roll within 180): %s", n);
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
                return ini_bad(&q->ini, "a [skin] row is 32 characters of '#' (hand) and '.': %s", n);
            for (i = 0; i < HP_SKIN_CHROMA; i++) {
                int cell = row * HP_SKIN_CHROMA + i;
                if (v[i] != '#' && v[i] != '.')
                    return ini_bad(&q->ini, "a [skin] row is 32 characters of '#' (hand) and '.': %s", n);
                if (v[i] == '#')
                    q->p->skin.hand[b][cell / 64] |= 1ull << (cell % 64);
            }
            q->skin_rows[b][row] = 1;
            q->p->has_skin = 1;
            return 1;
        }
        return ini_bad(&q->ini, "unknown key in [skin]: %s", n);
    }
    if (!strcmp(section, "fit")) { /* hp_calibrate's record of the fit: for people, not used */
        static const char *const keys[] = {"residual", "residual_uncorrected", "first_frame", "frames",
                                           "references", "hand_entry", "database", "date"};
        size_t k;
        for (k = 0; k < sizeof keys / sizeof keys[0]; k++)
            if (!strcmp(n, keys[k]))
                return 1;
        return ini_bad(&q->ini, "unknown key in [fit]: %s", n);
    }
    if (strcmp(section, "camera"))
        return ini_bad(&q->ini, "unknown section: %s", section);
    if (!strcmp(n, "model")) {
        q->seen |= K_MODEL;
        if (!strcmp(v, "pinhole"))
            c->model = HP_CAMERA_PINHOLE;
        else if (!strcmp(v, "fisheye"))
            c->model = HP_CAMERA_FISHEYE;
        else
            return ini_bad(&q->ini, "model wants pinhole or fisheye, not %s", v);
        return 1;
    }
    if (!strcmp(n, "width")) return q->seen |= K_WIDTH, ini_int(&q->ini, n, v, 1, 100000, &c->width);
    if (!strcmp(n, "height")) return q->seen |= K_HEIGHT, ini_int(&q->ini, n, v, 1, 100000, &c->height);
    if (!strcmp(n, "fx")) return q->seen |= K_FX, ini_num(&q->ini, n, v, -1e6, 1e6, &c->fx);
    if (!strcmp(n, "fy")) return q->seen |= K_FY, ini_num(&q->ini, n, v, -1e6, 1e6, &c->fy);
    if (!strcmp(n, "cx")) return q->seen |= K_CX, ini_num(&q->ini, n, v, -1e6, 1e6, &c->cx);
    if (!strcmp(n, "cy")) return q->seen |= K_CY, ini_num(&q->ini, n, v, -1e6, 1e6, &c->cy);
    if (!strcmp(n, "k")) return get_coeffs(q, v);
    return ini_bad(&q->ini, "unknown key in [camera]: %s", n);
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
    if (ini_file_read(&q.ini, path, p->err, sizeof p->err, handler, &q) < 0)
        return -1;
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
