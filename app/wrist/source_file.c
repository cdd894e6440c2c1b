/* source_file.c - see source_file.h. */
#define _POSIX_C_SOURCE 200809L
#include "source_file.h"
#include "say.h"

#include "../clock.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>


static double file_now(wr_source *s)
{
    wr_file_source *fs = (wr_file_source *)s->impl;
    return fs->realtime ? clock_mono_s() : fs->t;
}

static int open_next_file(wr_file_source *fs)
{
    const char *p;
    if (fs->names) {
        if (fs->next_name == fs->nnames)
            return WR_SRC_END;
        p = fs->names[fs->next_name++];
    } else {
        if (fs->next_name++)
            return WR_SRC_END;
        p = fs->path;
    }
    if (fio_open(&fs->r, p, 0, 0) != FIO_OK) {
        wr_say("%s: %s\n", p, fs->r.err);
        fio_close(&fs->r);
        fs->bad_files++;
        return WR_SRC_ERROR;
    }
    fs->open = 1;
    return WR_SRC_FRAME;
}

static int file_next(wr_source *s, hp_frame *f, double *t_capture, double timeout_s)
{
    wr_file_source *fs = (wr_file_source *)s->impl;
    int r;
    (void)timeout_s;
    for (;;) {
        if (!fs->open && (r = open_next_file(fs)) != WR_SRC_FRAME)
            return r;
        r = fio_next(&fs->r, f);
        if (r == FIO_OK)
            break;
        if (r == FIO_ERR) {
            wr_say("%s: %s\n", fs->names ? fs->names[fs->next_name - 1] : fs->path, fs->r.err);
            fs->bad_files++;
            fio_close(&fs->r);
            fs->open = 0;
            return WR_SRC_ERROR;
        }
        fio_close(&fs->r);
        fs->open = 0;
    }
    if (fs->realtime) { /* a camera delivers frame i at t0 + i / fps */
        double due = fs->t0 + (double)fs->frames / fs->fps, now = clock_mono_s();
        if (due > now) {
            struct timespec ts;
            ts.tv_sec = (time_t)(due - now);
            ts.tv_nsec = (long)((due - now - (double)ts.tv_sec) * 1e9);
            while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
                ;
        }
        *t_capture = clock_mono_s();
    } else {
        fs->t = (double)fs->frames / fs->fps;
        *t_capture = fs->t;
    }
    fs->frames++;
    return WR_SRC_FRAME;
}

static int file_reopen(wr_source *s)
{
    (void)s;
    return -1; /* files do not come back */
}

static void file_close(wr_source *s)
{
    wr_file_source *fs = (wr_file_source *)s->impl;
    if (fs->open)
        fio_close(&fs->r);
    fs->open = 0;
    if (fs->names)
        fio_free_list(fs->names, fs->nnames);
    fs->names = NULL;
}

int wr_file_source_open(wr_file_source *fs, wr_source *s, const char *path, double fps, int realtime)
{
    struct stat sb;
    memset(fs, 0, sizeof *fs);
    snprintf(fs->path, sizeof fs->path, "%s", path);
    fs->fps = fps;
    fs->realtime = realtime;
    fs->t0 = clock_mono_s();
    if (stat(path, &sb) < 0) {
        wr_say("%s: %s\n", path, strerror(errno));
        return -1;
    }
    if (S_ISDIR(sb.st_mode)) {
        if (fio_list_frames(path, &fs->names, &fs->nnames) < 0) {
            wr_say("%s: %s\n", path, strerror(errno));
            return -1;
        }
        if (!fs->nnames) {
            wr_say("%s: no .pgm or .ppm files\n", path);
            fio_free_list(fs->names, fs->nnames);
            fs->names = NULL;
            return -1;
        }
    } else { /* one file: it must open now, not end the run at its first frame */
        if (fio_open(&fs->r, path, 0, 0) != FIO_OK) {
            wr_say("%s: %s\n", path, fs->r.err);
            fio_close(&fs->r);
            return -1;
        }
        fs->open = 1;
        fs->next_name = 1;
    }
    s->next = file_next;
    s->reopen = file_reopen;
    s->now = file_now;
    s->close = file_close;
    s->last_error = NULL;
    s->impl = fs;
    return 0;
}
