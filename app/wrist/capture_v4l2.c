/* capture_v4l2.c - see capture_v4l2.h. */
#define _POSIX_C_SOURCE 200809L
#include "capture_v4l2.h"

#include "../clock.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

static int xioctl(int fd, unsigned long req, void *arg)
{
    int r;
    do
        r = ioctl(fd, req, arg);
    while (r < 0 && errno == EINTR);
    return r;
}

static int fail(wr_v4l2 *v, const char *what)
{
    snprintf(v->err, sizeof v->err, "%s: %s: %s", v->device, what, strerror(errno));
    return -1;
}

static void stop(wr_v4l2 *v)
{
    int k;
    if (v->fd < 0)
        return;
    {
        enum v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        xioctl(v->fd, VIDIOC_STREAMOFF, &t);
    }
    for (k = 0; k < v->nbuf; k++)
        if (v->mem[k] && v->mem[k] != MAP_FAILED)
            munmap(v->mem[k], v->len[k]);
    v->nbuf = 0;
    close(v->fd);
    v->fd = -1;
    v->held = -1;
}

static int start(wr_v4l2 *v)
{
    struct v4l2_capability cap;
    struct v4l2_format fmt;
    struct v4l2_streamparm parm;
    struct v4l2_requestbuffers req;
    enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    uint32_t caps, pix = v->format == HP_FORMAT_GREY ? V4L2_PIX_FMT_GREY : V4L2_PIX_FMT_YUYV;
    int bpp = v->format == HP_FORMAT_GREY ? 1 : 2, k;
    v->given = 0; /* the rate is the camera's since it was (re)opened */

    v->held = -1;
    v->nbuf = 0;
    if ((v->fd = open(v->device, O_RDWR | O_NONBLOCK)) < 0)
        return fail(v, "open");
    if (xioctl(v->fd, VIDIOC_QUERYCAP, &cap) < 0) {
        fail(v, "VIDIOC_QUERYCAP (not a V4L2 device?)");
        goto bad;
    }
    caps = cap.capabilities & V4L2_CAP_DEVICE_CAPS ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
        errno = ENOTSUP;
        fail(v, "no video capture with streaming");
        goto bad;
    }
    memset(&fmt, 0, sizeof fmt);
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = (uint32_t)v->width;
    fmt.fmt.pix.height = (uint32_t)v->height;
    fmt.fmt.pix.pixelformat = pix;
    fmt.fmt.pix.field = V4L2_FIELD_ANY;
    if (xioctl(v->fd, VIDIOC_S_FMT, &fmt) < 0) {
        fail(v, "VIDIOC_S_FMT");
        goto bad;
    }
    /* the driver may have picked something else: only exactly what we asked will do */
    if (fmt.fmt.pix.pixelformat != pix || fmt.fmt.pix.width != (uint32_t)v->width ||
        fmt.fmt.pix.height != (uint32_t)v->height || fmt.fmt.pix.bytesperline < (uint32_t)(v->width * bpp) ||
        fmt.fmt.pix.sizeimage < fmt.fmt.pix.bytesperline * (uint32_t)v->height) {
        snprintf(v->err, sizeof v->err, "%s: the driver offers %ux%u %.4s (bytesperline %u), not %dx%d %s", v->device,
                 fmt.fmt.pix.width, fmt.fmt.pix.height, (const char *)&fmt.fmt.pix.pixelformat,
                 fmt.fmt.pix.bytesperline, v->width, v->height, bpp == 1 ? "GREY" : "YUYV");
        goto bad;
    }
    v->stride = (int)fmt.fmt.pix.bytesperline;
    memset(&parm, 0, sizeof parm); /* a frame rate the driver cannot do is not fatal */
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = (uint32_t)v->fps;
    xioctl(v->fd, VIDIOC_S_PARM, &parm);
    memset(&req, 0, sizeof req);
    req.count = (uint32_t)v->nbuf_wanted;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(v->fd, VIDIOC_REQBUFS, &req) < 0) {
        fail(v, "VIDIOC_REQBUFS");
        goto bad;
    }
    if (req.count < 3 || req.count > WR_V4L2_MAX_BUFFERS) {
        snprintf(v->err, sizeof v->err, "%s: the driver gives %u buffers (3..%d needed)", v->device, req.count,
                 WR_V4L2_MAX_BUFFERS);
        goto bad;
    }
    for (k = 0; k < (int)req.count; k++) {
        struct v4l2_buffer b;
        memset(&b, 0, sizeof b);
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = (uint32_t)k;
        if (xioctl(v->fd, VIDIOC_QUERYBUF, &b) < 0) {
            fail(v, "VIDIOC_QUERYBUF");
            goto bad;
        }
        if (b.length < fmt.fmt.pix.bytesperline * (uint32_t)v->height) {
            snprintf(v->err, sizeof v->err, "%s: buffer %d holds %u bytes, less than a frame", v->device, k, b.length);
            goto bad;
        }
        v->len[k] = b.length;
        v->mem[k] = mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, v->fd, b.m.offset);
        v->nbuf = k + 1;
        if (v->mem[k] == MAP_FAILED) {
            fail(v, "mmap");
            goto bad;
        }
        if (xioctl(v->fd, VIDIOC_QBUF, &b) < 0) {
            fail(v, "VIDIOC_QBUF");
            goto bad;
        }
    }
    if (xioctl(v->fd, VIDIOC_STREAMON, &type) < 0) {
        fail(v, "VIDIOC_STREAMON");
        goto bad;
    }
    return 0;
bad:
    stop(v);
    return -1;
}

static int queue(wr_v4l2 *v, int index)
{
    struct v4l2_buffer b;
    memset(&b, 0, sizeof b);
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = (uint32_t)index;
    return xioctl(v->fd, VIDIOC_QBUF, &b);
}

static int gone(int e)
{
    return e == ENODEV || e == EIO || e == ENXIO || e == EPIPE || e == EBADF;
}

static double mono_now(wr_source *s)
{
    (void)s;
    return clock_mono_s();
}

/* The camera's own rate, from its buffers' timestamps (wr_v4l2_rate). */
static void count_given(wr_v4l2 *v, const struct v4l2_buffer *b)
{
    double t = (double)b->timestamp.tv_sec + (double)b->timestamp.tv_usec / 1e6;
    if (!v->given++)
        v->first_ts = t;
    v->last_ts = t;
}

static int v4l2_next(wr_source *s, hp_frame *f, double *t_capture, double timeout_s)
{
    wr_v4l2 *v = (wr_v4l2 *)s->impl;
    struct pollfd pfd;
    struct v4l2_buffer b, newest;
    int r, have = 0;
    if (v->fd < 0)
        return WR_SRC_LOST;
    if (v->held >= 0) { /* the previous frame goes back to the driver */
        if (queue(v, v->held) < 0 && gone(errno))
            return WR_SRC_LOST;
        v->held = -1;
    }
    pfd.fd = v->fd;
    pfd.events = POLLIN;
    pfd.revents = 0;
    do
        r = poll(&pfd, 1, (int)(timeout_s * 1000));
    while (r < 0 && errno == EINTR);
    if (r < 0)
        return gone(errno) ? WR_SRC_LOST : WR_SRC_ERROR;
    if (r == 0)
        return WR_SRC_TIMEOUT;
    if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL))
        return WR_SRC_LOST;
    /* dequeue everything ready; keep the newest, give the others back */
    for (;;) {
        memset(&b, 0, sizeof b);
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        if (xioctl(v->fd, VIDIOC_DQBUF, &b) < 0) {
            if (errno == EAGAIN)
                break;
            if (gone(errno))
                return WR_SRC_LOST;
            return WR_SRC_ERROR;
        }
        if (b.index >= (uint32_t)v->nbuf)
            return WR_SRC_ERROR;
        count_given(v, &b);
        if (have) {
            v->dropped++;
            if (queue(v, (int)newest.index) < 0 && gone(errno))
                return WR_SRC_LOST;
        }
        newest = b;
        have = 1;
    }
    if (!have)
        return WR_SRC_TIMEOUT;
    v->held = (int)newest.index;
    v->frames++;
    if (newest.bytesused && newest.bytesused < (uint32_t)(v->stride * v->height)) {
        snprintf(v->err, sizeof v->err, "%s: a short frame (%u bytes)", v->device, newest.bytesused);
        return WR_SRC_ERROR;
    }
    *t_capture = mono_now(s);
    if ((newest.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
        /* the driver's stamp, unless it is not plausible (ahead of now, or
         * older than a second: a driver that stamps its own schedule) */
        double ts = (double)newest.timestamp.tv_sec + (double)newest.timestamp.tv_usec / 1e6;
        if (ts <= *t_capture && ts > *t_capture - 1.0)
            *t_capture = ts;
    }
    if (hp_frame_init(f, v->format, (const uint8_t *)v->mem[newest.index], v->len[newest.index], v->width,
                      v->height, v->stride) != HP_OK)
        return WR_SRC_ERROR;
    return WR_SRC_FRAME;
}

double wr_v4l2_rate(const wr_v4l2 *v)
{
    return v->given > 1 && v->last_ts > v->first_ts ? (double)(v->given - 1) / (v->last_ts - v->first_ts) : 0;
}

static int v4l2_reopen(wr_source *s)
{
    wr_v4l2 *v = (wr_v4l2 *)s->impl;
    stop(v);
    return start(v);
}

static void v4l2_close(wr_source *s)
{
    stop((wr_v4l2 *)s->impl);
}

int wr_v4l2_open(wr_v4l2 *v, wr_source *s, const char *device, int width, int height, hp_format format, int fps,
                 int buffers)
{
    memset(v, 0, sizeof *v);
    snprintf(v->device, sizeof v->device, "%s", device);
    v->width = width;
    v->height = height;
    v->format = format;
    v->fps = fps;
    v->nbuf_wanted = buffers;
    v->fd = -1;
    v->held = -1;
    s->next = v4l2_next;
    s->reopen = v4l2_reopen;
    s->now = mono_now;
    s->close = v4l2_close;
    s->last_error = v->err;
    s->impl = v;
    return start(v);
}
