/* source_file.h - frames from files as a wr_source (hp_wrist --source
 * file:PATH): a PGM/PPM file (several concatenated are several frames), a
 * Y4M stream, or a directory of .pgm/.ppm files in name order. Frame i is
 * stamped i / fps on a virtual clock, so runs are reproducible; with
 * realtime the frames are paced on CLOCK_MONOTONIC instead, as a camera
 * would deliver them. */
#ifndef WR_SOURCE_FILE_H
#define WR_SOURCE_FILE_H

#include <stddef.h>

#include "../frame_io.h"
#include "source.h"

typedef struct {
    char **names;                    /* directory: its frame files */
    size_t nnames, next_name;
    fio_reader r;
    int open;                        /* r is open */
    char path[256];
    double fps, t, t0;
    int realtime;
    long frames;
    long bad_files;                  /* files of a directory that did not read (each reported) */
} wr_file_source;

/* 0, or -1 with a message on stderr (a path that does not exist, an
 * empty directory, a file that does not open as frames). */
int wr_file_source_open(wr_file_source *fs, wr_source *s, const char *path, double fps, int realtime);

#endif
