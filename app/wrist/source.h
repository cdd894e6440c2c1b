/* source.h - where hp_wrist's frames come from: a V4L2 camera
 * (capture_v4l2.c) or frame files (source_file.c), behind one small
 * interface so that the loop, the tests and the emulated board use the same
 * code.
 *
 * Times are seconds on the source's clock: CLOCK_MONOTONIC for a camera
 * (the driver's capture timestamps), a virtual clock advancing 1/fps per
 * frame for files (deterministic runs), or CLOCK_MONOTONIC paced to fps
 * with --realtime. */
#ifndef WR_SOURCE_H
#define WR_SOURCE_H

#include "handpose.h"

enum {
    WR_SRC_FRAME = 0,                /* a frame: *f valid until the next call */
    WR_SRC_TIMEOUT = 1,              /* nothing within the timeout */
    WR_SRC_LOST = 2,                 /* the device went away: reopen later */
    WR_SRC_END = 3,                  /* no more frames (files) */
    WR_SRC_ERROR = -1                /* bad frame or setup (message on stderr) */
};

typedef struct wr_source wr_source;
struct wr_source {
    /* Wait up to timeout_s for the newest frame. */
    int (*next)(wr_source *s, hp_frame *f, double *t_capture, double timeout_s);
    /* Try to get the device back after WR_SRC_LOST; 0 when open again. */
    int (*reopen)(wr_source *s);
    double (*now)(wr_source *s);
    void (*close)(wr_source *s);
    const char *last_error;          /* why the last open failed, or NULL */
    void *impl;
};

#endif
