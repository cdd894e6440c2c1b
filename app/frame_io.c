/* frame_io.c - PGM/PPM (one or several concatenated), YUV4MPEG2 and raw YUYV
 * frames for hp_sim. Every header field is checked; a short file is an
 * error with a sentence, never a partial frame. */
#define _POSIX_C_SOURCE 200809L
#include "frame_io.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

static int fail(fio_reader *r, const char *msg)
{
    snprintf(r->err, sizeof r->err, "%s", msg);
    return FIO_ERR;
}

static int grow(uint8_t **p, size_t *cap, size_t need)
{
    if (need <= *cap)
        return 0;
    {
        uint8_t *q = (uint8_t *)realloc(*p, need);
        if (!q)
            return -1;
        *p = q;
        *cap = need;
    }
    return 0;
}

int fio_open(fio_reader *r, const char *path, int yuyv_width, int yuyv_height)
{
    int c;
    memset(r, 0, sizeof *r);
    if (!strcmp(path, "-")) {
        r->fp = stdin;
    } else if (!(r->fp = fopen(path, "rb"))) {
        return fail(r, "cannot open");
    } else {
        r->own_fp = 1;
    }
    if (yuyv_width > 0) {
        if (yuyv_width > HP_CONFIG_MAX_WIDTH || yuyv_height <= 0 || yuyv_height > HP_CONFIG_MAX_HEIGHT ||
            (yuyv_width & 1))
            return fail(r, "--size: width must be even, both within the configured maximum");
        r->kind = FIO_YUYV;
        r->width = yuyv_width;
        r->height = yuyv_height;
        return FIO_OK;
    }
    c = fgetc(r->fp);
    if (c == EOF)
        return fail(r, "empty file");
    ungetc(c, r->fp);
    if (c == 'P') {
        r->kind = FIO_PNM;
        return FIO_OK;
    }
    if (c == 'Y') {
        char line[512];
        const char *tok;
        r->kind = FIO_Y4M;
        if (!fgets(line, sizeof line, r->fp) || strncmp(line, "YUV4MPEG2 ", 10) || !strchr(line, '\n'))
            return fail(r, "not a YUV4MPEG2 stream (bad header)");
        for (tok = strtok(line + 10, " \n"); tok; tok = strtok(NULL, " \n")) {
            if (tok[0] == 'W' || tok[0] == 'H') {
                /* digits only: atoi would take "W7x" as 7 and overflow silently */
                char *end;
                long v;
                errno = 0;
                v = strtol(tok + 1, &end, 10);
                if (end == tok + 1 || *end || errno || v <= 0 || v > 100000)
                    return fail(r, "Y4M: bad frame size in the header");
                *(tok[0] == 'W' ? &r->width : &r->height) = (int)v;
            } else if (tok[0] == 'C') {
                if (!strcmp(tok, "Cmono"))
                    r->y4m_mono = 1;
                else if (strncmp(tok, "C420", 4))
                    return fail(r, "Y4M colour space not supported (4:2:0 and mono are)");
            }
        }
        if (r->width <= 0 || r->height <= 0 || r->width > HP_CONFIG_MAX_WIDTH || r->height > HP_CONFIG_MAX_HEIGHT)
            return fail(r, "Y4M frame size missing or above the configured maximum");
        if (!r->y4m_mono && (r->width & 1))
            return fail(r, "Y4M 4:2:0 with an odd width is not supported");
        return FIO_OK;
    }
    return fail(r, "unknown file type (not a PGM, PPM or YUV4MPEG2 file)");
}

/* A PNM header token (number), skipping white space and # comments. */
static int pnm_int(FILE *fp, int *v)
{
    int c, n = 0, digits = 0;
    for (;;) {
        c = fgetc(fp);
        if (c == '#') {
            while (c != '\n' && c != EOF)
                c = fgetc(fp);
        } else if (!isspace(c)) {
            break;
        }
    }
    while (c != EOF && isdigit(c)) {
        if (n > 100000)
            return -1;
        n = n * 10 + (c - '0');
        digits++;
        c = fgetc(fp);
    }
    if (!digits || (c != EOF && !isspace(c)))
        return -1;
    *v = n;
    return 0;
}

static int next_pnm(fio_reader *r, hp_frame *f)
{
    int c = fgetc(r->fp), type, w, h, maxv, bpp;
    size_t n;
    while (c != EOF && isspace(c) && r->frames_read) /* between concatenated frames */
        c = fgetc(r->fp);
    if (c == EOF)
        return r->frames_read ? FIO_END : fail(r, "empty file");
    type = fgetc(r->fp);
    if (c != 'P' || (type != '5' && type != '6'))
        return fail(r, "not a binary PGM (P5) or PPM (P6)");
    if (pnm_int(r->fp, &w) || pnm_int(r->fp, &h) || pnm_int(r->fp, &maxv))
        return fail(r, "bad PNM header");
    if (maxv != 255)
        return fail(r, "only 8-bit PNM (maxval 255) is supported");
    if (w <= 0 || h <= 0 || w > HP_CONFIG_MAX_WIDTH || h > HP_CONFIG_MAX_HEIGHT)
        return fail(r, "PNM size zero or above the configured maximum");
    bpp = type == '5' ? 1 : 3;
    n = (size_t)w * (size_t)h * (size_t)bpp;
    if (grow(&r->buf, &r->cap, n))
        return fail(r, "out of memory");
    if (fread(r->buf, 1, n, r->fp) != n)
        return fail(r, "truncated PNM: fewer pixels than the header says");
    r->frames_read++;
    return hp_frame_init(f, bpp == 1 ? HP_FORMAT_GREY : HP_FORMAT_RGB24, r->buf, n, w, h, w * bpp) == HP_OK
               ? FIO_OK
               : fail(r, "frame rejected by the library");
}

static int next_y4m(fio_reader *r, hp_frame *f)
{
    char tag[6];
    int c, x, y, w = r->width, h = r->height;
    size_t ysz = (size_t)w * (size_t)h, csz = (size_t)((w + 1) / 2) * (size_t)((h + 1) / 2);
    size_t in = r->y4m_mono ? ysz : ysz + 2 * csz;
    size_t got = fread(tag, 1, 5, r->fp);
    if (got == 0)
        return FIO_END;
    if (got != 5) /* a stream cut inside the tag is damaged, not ended */
        return fail(r, "Y4M: truncated frame header");
    if (memcmp(tag, "FRAME", 5))
        return fail(r, "Y4M: expected FRAME");
    while ((c = fgetc(r->fp)) != '\n') /* frame parameters, ignored */
        if (c == EOF)
            return fail(r, "Y4M: truncated frame header");
    if (grow(&r->tmp, &r->tmp_cap, in) || grow(&r->buf, &r->cap, ysz * 2))
        return fail(r, "out of memory");
    if (fread(r->tmp, 1, in, r->fp) != in)
        return fail(r, "Y4M: truncated frame");
    r->frames_read++;
    if (r->y4m_mono)
        return hp_frame_init(f, HP_FORMAT_GREY, r->tmp, ysz, w, h, w) == HP_OK ? FIO_OK
                                                                             : fail(r, "frame rejected");
    for (y = 0; y < h; y++) { /* 4:2:0 -> YUYV: each chroma row serves two rows */
        const uint8_t *yr = r->tmp + (size_t)y * (size_t)w;
        const uint8_t *u = r->tmp + ysz + (size_t)(y / 2) * (size_t)((w + 1) / 2), *v = u + csz;
        uint8_t *o = r->buf + (size_t)y * (size_t)w * 2;
        for (x = 0; x < w; x += 2) {
            o[2 * x] = yr[x];
            o[2 * x + 1] = u[x / 2];
            o[2 * x + 2] = yr[x + 1];
            o[2 * x + 3] = v[x / 2];
        }
    }
    return hp_frame_init(f, HP_FORMAT_YUYV, r->buf, ysz * 2, w, h, w * 2) == HP_OK ? FIO_OK
                                                                                 : fail(r, "frame rejected");
}

static int next_yuyv(fio_reader *r, hp_frame *f)
{
    size_t n = (size_t)r->width * (size_t)r->height * 2, got;
    if (grow(&r->buf, &r->cap, n))
        return fail(r, "out of memory");
    got = fread(r->buf, 1, n, r->fp);
    if (got == 0)
        return r->frames_read ? FIO_END : fail(r, "empty file");
    if (got != n)
        return fail(r, "truncated YUYV frame (file size not a multiple of the frame size)");
    r->frames_read++;
    return hp_frame_init(f, HP_FORMAT_YUYV, r->buf, n, r->width, r->height, r->width * 2) == HP_OK
               ? FIO_OK
               : fail(r, "frame rejected");
}

int fio_next(fio_reader *r, hp_frame *f)
{
    switch (r->kind) {
    case FIO_PNM: return next_pnm(r, f);
    case FIO_Y4M: return next_y4m(r, f);
    default: return next_yuyv(r, f);
    }
}

void fio_close(fio_reader *r)
{
    if (r->own_fp && r->fp)
        fclose(r->fp);
    free(r->buf);
    free(r->tmp);
    memset(r, 0, sizeof *r);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int is_frame_name(const char *s)
{
    size_t n = strlen(s);
    return n > 4 && (!strcmp(s + n - 4, ".pgm") || !strcmp(s + n - 4, ".ppm") || !strcmp(s + n - 4, ".PGM") ||
                     !strcmp(s + n - 4, ".PPM"));
}

int fio_list_frames(const char *dir, char ***names, size_t *n)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char **v = NULL;
    size_t cnt = 0, cap = 0;
    *names = NULL;
    *n = 0;
    if (!d)
        return -1;
    while ((e = readdir(d))) {
        char *name;
        if (!is_frame_name(e->d_name))
            continue;
        if (cnt == cap) {
            char **q = (char **)realloc(v, (cap = cap ? 2 * cap : 256) * sizeof *q);
            if (!q)
                goto fail;
            v = q;
        }
        if (!(name = (char *)malloc(strlen(dir) + strlen(e->d_name) + 2)))
            goto fail;
        sprintf(name, "%s/%s", dir, e->d_name);
        v[cnt++] = name;
    }
    closedir(d);
    if (v)
        qsort(v, cnt, sizeof *v, cmp_str);
    *names = v;
    *n = cnt;
    return 0;
fail:
    closedir(d);
    fio_free_list(v, cnt);
    errno = ENOMEM;
    return -1;
}

void fio_free_list(char **names, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        free(names[i]);
    free(names);
}
