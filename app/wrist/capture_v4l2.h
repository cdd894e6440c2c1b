/* capture_v4l2.h - a V4L2 camera (the wireless camera's USB receiver) as a
 * wr_source: format negotiation (YUYV or GREY at the size asked, exactly),
 * mmap streaming with >= 3 buffers, poll with a timeout, always the newest
 * frame (older queued ones are given straight back, so latency stays one
 * frame), the driver's timestamps. ENODEV or EIO make next() return
 * WR_SRC_LOST; reopen() then tries the device again. */
#ifndef WR_CAPTURE_V4L2_H
#define WR_CAPTURE_V4L2_H

#include <stddef.h>

#include "source.h"

#define WR_V4L2_MAX_BUFFERS 32

typedef struct {
    char device[128];
    int width, height, fps, nbuf_wanted;
    hp_format format;
    int fd;
    int nbuf;
    void *mem[WR_V4L2_MAX_BUFFERS];
    size_t len[WR_V4L2_MAX_BUFFERS];
    int held;                        /* buffer index lent out by next(), -1 none */
    int stride;
    unsigned long frames, dropped;
    unsigned long given;             /* buffers the driver filled since the last open: taken or dropped */
    double first_ts, last_ts;        /* the driver's timestamps of the first and the latest of them (s) */
    char err[320];
} wr_v4l2;

/* Open and start streaming. 0, or -1 with v->err set (the source is still
 * usable: reopen() tries again). */
int wr_v4l2_open(wr_v4l2 *v, wr_source *s, const char *device, int width, int height, hp_format format, int fps,
                 int buffers);

/* The frames a second the camera gave since it was last opened, by its
 * own timestamps from the first buffer to the latest (0 before two). */
double wr_v4l2_rate(const wr_v4l2 *v);

#endif
