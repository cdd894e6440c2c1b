/* frame_io.h - reading camera frames from files for hp_sim: PGM (P5), PPM
 * (P6), YUV4MPEG2 (mono or 4:2:0, as YUYV), raw YUYV of a given size.
 *
 * A reader owns one buffer, grown as frames need it (the program, not the
 * library, allocates); each fio_next() overwrites the previous frame. */
#ifndef FRAME_IO_H
#define FRAME_IO_H

#include <stdio.h>

#include "handpose.h"

typedef enum { FIO_PNM, FIO_Y4M, FIO_YUYV } fio_kind;

typedef struct {
    FILE *fp;
    int own_fp;              /* close fp at the end (not stdin) */
    fio_kind kind;
    int width, height;       /* Y4M / YUYV: fixed for the stream */
    int y4m_mono;            /* Y4M: Y plane only */
    uint8_t *buf, *tmp;      /* frame pixels; Y4M: planes before conversion */
    size_t cap, tmp_cap;
    int frames_read;
    char err[256];           /* the reason of the last FIO_ERR */
} fio_reader;

enum { FIO_OK = 0, FIO_END = 1, FIO_ERR = -1 };

/* Open path ("-" = stdin). kind_hint: FIO_YUYV needs width and height;
 * otherwise the kind is found from the file's first bytes. */
int fio_open(fio_reader *r, const char *path, int yuyv_width, int yuyv_height);

/* The next frame as a library view. FIO_OK, FIO_END (no more frames) or
 * FIO_ERR with r->err set. PNM files hold one frame each. */
int fio_next(fio_reader *r, hp_frame *f);

void fio_close(fio_reader *r);

/* The .pgm/.ppm files of directory dir, as "dir/name" paths in name order:
 * *names (n of them) allocated here, freed by fio_free_list(). 0, or -1
 * with errno set. */
int fio_list_frames(const char *dir, char ***names, size_t *n);
void fio_free_list(char **names, size_t n);

#endif /* FRAME_IO_H */
