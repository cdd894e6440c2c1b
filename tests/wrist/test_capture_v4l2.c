/* test_capture_v4l2.c - the V4L2 source with open(), ioctl(), mmap(),
 * munmap(), poll() and close() replaced by a small fake driver:
 * negotiation (exact size and format or a clear refusal, the driver's
 * stride honoured), >= 3 mmap buffers, the newest frame with the older ones
 * given back, driver timestamps, timeouts, and a device that disappears and
 * comes back. */
#include "wrist_test.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>
#include <time.h>

#include "wrist/capture_v4l2.h"

#define FAKE_FD 42
#define MAXB 8

static struct {
    int present, open, streaming;
    uint32_t offer_w, offer_h, offer_fmt, stride, give_bufs;
    int nbuf;
    uint8_t *mem[MAXB];
    int queued[MAXB], filled[MAXB];   /* filled: order number of the frame it holds, 0 none */
    int next_seq;
    int poll_result;                  /* -1: as the buffers say */
    int dq_errno;
    double stamp_offset;              /* the driver's timestamp, seconds from now */
    int n_open, n_munmap;
} drv;

int __wrap_open(const char *path, int flags, ...);
int __wrap_close(int fd);
/* other files than the fake camera are the runtime's (make coverage's data) */
int __real_open(const char *path, int flags, ...);
int __real_close(int fd);
int __wrap_ioctl(int fd, unsigned long req, ...);
void *__wrap_mmap(void *addr, size_t len, int prot, int flags, int fd, off_t off);
int __wrap_munmap(void *addr, size_t len);
int __wrap_poll(struct pollfd *p, nfds_t n, int timeout);

int __wrap_open(const char *path, int flags, ...)
{
    if (strncmp(path, "/dev/video", 10)) {
        va_list ap;
        int mode = 0;
        va_start(ap, flags);
        if (flags & O_CREAT)
            mode = va_arg(ap, int);
        va_end(ap);
        return __real_open(path, flags, mode);
    }
    assert_string_equal(path, "/dev/video9");
    assert_true(flags & O_NONBLOCK);
    drv.n_open++;
    if (!drv.present) {
        errno = ENOENT;
        return -1;
    }
    drv.open = 1;
    return FAKE_FD;
}

int __wrap_close(int fd)
{
    if (fd != FAKE_FD)
        return __real_close(fd);
    drv.open = 0;
    drv.streaming = 0;
    return 0;
}

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

static int ready_count(void)
{
    int k, n = 0;
    for (k = 0; k < drv.nbuf; k++)
        n += drv.queued[k] && drv.filled[k];
    return n;
}

int __wrap_ioctl(int fd, unsigned long req, ...)
{
    va_list ap;
    void *arg;
    va_start(ap, req);
    arg = va_arg(ap, void *);
    va_end(ap);
    assert_int_equal(fd, FAKE_FD);
    if (!drv.present) {
        errno = ENODEV;
        return -1;
    }
    if (req == VIDIOC_QUERYCAP) {
        struct v4l2_capability *c = (struct v4l2_capability *)arg;
        memset(c, 0, sizeof *c);
        c->capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING | V4L2_CAP_DEVICE_CAPS;
        c->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
        return 0;
    }
    if (req == VIDIOC_S_FMT) {
        struct v4l2_format *f = (struct v4l2_format *)arg;
        assert_int_equal(f->type, V4L2_BUF_TYPE_VIDEO_CAPTURE);
        f->fmt.pix.width = drv.offer_w;
        f->fmt.pix.height = drv.offer_h;
        f->fmt.pix.pixelformat = drv.offer_fmt;
        f->fmt.pix.bytesperline = drv.stride;
        f->fmt.pix.sizeimage = drv.stride * drv.offer_h;
        return 0;
    }
    if (req == VIDIOC_S_PARM)
        return 0;
    if (req == VIDIOC_REQBUFS) {
        struct v4l2_requestbuffers *r = (struct v4l2_requestbuffers *)arg;
        assert_int_equal(r->memory, V4L2_MEMORY_MMAP);
        assert_true(r->count >= 3);
        r->count = drv.give_bufs;
        drv.nbuf = (int)drv.give_bufs;
        memset(drv.queued, 0, sizeof drv.queued); /* new buffers, none queued */
        memset(drv.filled, 0, sizeof drv.filled);
        return 0;
    }
    if (req == VIDIOC_QUERYBUF) {
        struct v4l2_buffer *b = (struct v4l2_buffer *)arg;
        b->length = drv.stride * drv.offer_h;
        b->m.offset = b->index * 4096;
        return 0;
    }
    if (req == VIDIOC_QBUF) {
        struct v4l2_buffer *b = (struct v4l2_buffer *)arg;
        assert_true(b->index < (uint32_t)drv.nbuf);
        assert_false(drv.queued[b->index]); /* never queued twice */
        drv.queued[b->index] = 1;
        drv.filled[b->index] = 0;
        return 0;
    }
    if (req == VIDIOC_DQBUF) {
        struct v4l2_buffer *b = (struct v4l2_buffer *)arg;
        int k, best = -1;
        if (drv.dq_errno) {
            errno = drv.dq_errno;
            return -1;
        }
        for (k = 0; k < drv.nbuf; k++) /* oldest first, as drivers do */
            if (drv.queued[k] && drv.filled[k] && (best < 0 || drv.filled[k] < drv.filled[best]))
                best = k;
        if (best < 0) {
            errno = EAGAIN;
            return -1;
        }
        drv.queued[best] = 0;
        b->index = (uint32_t)best;
        b->bytesused = drv.stride * drv.offer_h;
        b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
        {
            double t = mono() + drv.stamp_offset;
            b->timestamp.tv_sec = (time_t)t;
            b->timestamp.tv_usec = (suseconds_t)((t - (double)(time_t)t) * 1e6);
        }
        b->sequence = (uint32_t)drv.filled[best];
        return 0;
    }
    if (req == VIDIOC_STREAMON) {
        drv.streaming = 1;
        return 0;
    }
    if (req == VIDIOC_STREAMOFF) {
        drv.streaming = 0;
        return 0;
    }
    fail_msg("unexpected ioctl %lx", req);
    return -1;
}

void *__wrap_mmap(void *addr, size_t len, int prot, int flags, int fd, off_t off)
{
    int k = (int)(off / 4096);
    (void)addr;
    (void)prot;
    assert_int_equal(fd, FAKE_FD);
    assert_true(flags & MAP_SHARED);
    free(drv.mem[k]);
    drv.mem[k] = (uint8_t *)calloc(1, len);
    return drv.mem[k];
}

int __wrap_munmap(void *addr, size_t len)
{
    (void)addr;
    (void)len;
    drv.n_munmap++;
    return 0;
}

int __wrap_poll(struct pollfd *p, nfds_t n, int timeout)
{
    assert_int_equal(n, 1);
    assert_true(timeout >= 0);
    if (!drv.present) {
        p->revents = POLLERR;
        return 1;
    }
    if (drv.poll_result >= 0)
        return drv.poll_result;
    p->revents = ready_count() ? POLLIN : 0;
    return ready_count() ? 1 : 0;
}

/* the camera delivers one frame into the next queued buffer */
static int deliver(uint8_t pixel)
{
    int k;
    for (k = 0; k < drv.nbuf; k++)
        if (drv.queued[k] && !drv.filled[k]) {
            drv.filled[k] = ++drv.next_seq;
            memset(drv.mem[k], pixel, drv.stride * drv.offer_h);
            return k;
        }
    return -1;
}

static int reset(void **state)
{
    int k;
    (void)state;
    for (k = 0; k < MAXB; k++)
        free(drv.mem[k]);
    memset(&drv, 0, sizeof drv);
    drv.present = 1;
    drv.offer_w = 720;
    drv.offer_h = 480;
    drv.offer_fmt = V4L2_PIX_FMT_YUYV;
    drv.stride = 1536; /* padded rows */
    drv.give_bufs = 4;
    drv.poll_result = -1;
    drv.stamp_offset = -0.005;
    return 0;
}

/* next() into *t, bracketed by the clock before and after it (an emulated
 * board may stall between the driver's stamp and the check) */
static int next_between(wr_source *s, hp_frame *f, double *t, double *before, double *after)
{
    int r;
    *before = mono();
    r = s->next(s, f, t, 0.05);
    *after = mono();
    return r;
}

/* t within [lo, hi], to the microsecond rounding of a V4L2 timestamp */
#define assert_within(t, lo, hi) assert_true((t) >= (lo) - 2e-6 && (t) <= (hi) + 2e-6)

static void negotiates_and_streams_the_newest_frame(void **state)
{
    wr_v4l2 v;
    wr_source s;
    hp_frame f;
    double t = 0, t0, t1;
    (void)state;
    assert_int_equal(wr_v4l2_open(&v, &s, "/dev/video9", 720, 480, HP_FORMAT_YUYV, 30, 4), 0);
    assert_true(drv.streaming);
    assert_int_equal(ready_count(), 0);
    deliver(10);
    deliver(20);
    deliver(30); /* three frames waiting: only the newest matters */
    assert_int_equal(next_between(&s, &f, &t, &t0, &t1), WR_SRC_FRAME);
    assert_int_equal(f.data[0], 30);
    assert_int_equal(f.stride, 1536);
    assert_int_equal(f.width, 720);
    assert_within(t, t0 - 0.005, t1 - 0.005); /* the driver's timestamp */
    assert_int_equal(v.dropped, 2);
    assert_int_equal(ready_count(), 0);
    assert_int_equal(s.next(&s, &f, &t, 0.05), WR_SRC_TIMEOUT); /* nothing new */
    deliver(40);
    drv.stamp_offset = 0.5; /* a stamp from the future: not believed, the time of reading instead */
    assert_int_equal(next_between(&s, &f, &t, &t0, &t1), WR_SRC_FRAME);
    assert_int_equal(f.data[0], 40);
    assert_within(t, t0, t1);
    deliver(50);
    drv.stamp_offset = -3; /* nor one from long ago */
    assert_int_equal(next_between(&s, &f, &t, &t0, &t1), WR_SRC_FRAME);
    assert_within(t, t0, t1);
    s.close(&s);
    assert_int_equal(drv.n_munmap, 4);
    assert_false(drv.open);
}

static void refuses_what_it_did_not_ask_for(void **state)
{
    wr_v4l2 v;
    wr_source s;
    (void)state;
    drv.offer_w = 640;
    assert_int_equal(wr_v4l2_open(&v, &s, "/dev/video9", 720, 480, HP_FORMAT_YUYV, 30, 4), -1);
    assert_non_null(strstr(v.err, "640x480"));
    assert_false(drv.open);
    reset(state);
    drv.offer_fmt = V4L2_PIX_FMT_MJPEG;
    assert_int_equal(wr_v4l2_open(&v, &s, "/dev/video9", 720, 480, HP_FORMAT_YUYV, 30, 4), -1);
    assert_non_null(strstr(v.err, "MJPG"));
    reset(state);
    drv.give_bufs = 2;
    assert_int_equal(wr_v4l2_open(&v, &s, "/dev/video9", 720, 480, HP_FORMAT_YUYV, 30, 4), -1);
    assert_non_null(strstr(v.err, "2 buffers"));
    reset(state);
    drv.offer_fmt = V4L2_PIX_FMT_GREY;
    drv.stride = 720;
    assert_int_equal(wr_v4l2_open(&v, &s, "/dev/video9", 720, 480, HP_FORMAT_GREY, 30, 3), 0);
    s.close(&s);
}

static void lost_device_comes_back(void **state)
{
    wr_v4l2 v;
    wr_source s;
    hp_frame f;
    double t;
    (void)state;
    assert_int_equal(wr_v4l2_open(&v, &s, "/dev/video9", 720, 480, HP_FORMAT_YUYV, 30, 4), 0);
    deliver(1);
    assert_int_equal(s.next(&s, &f, &t, 0.05), WR_SRC_FRAME);
    drv.present = 0; /* unplugged */
    assert_int_equal(s.next(&s, &f, &t, 0.05), WR_SRC_LOST);
    assert_int_equal(s.reopen(&s), -1);
    drv.present = 1;
    assert_int_equal(s.reopen(&s), 0);
    assert_true(drv.streaming);
    deliver(2);
    assert_int_equal(s.next(&s, &f, &t, 0.05), WR_SRC_FRAME);
    assert_int_equal(f.data[0], 2);
    drv.dq_errno = EIO; /* EIO from the driver is the same */
    deliver(3);
    assert_int_equal(s.next(&s, &f, &t, 0.05), WR_SRC_LOST);
    s.close(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(negotiates_and_streams_the_newest_frame, reset),
        cmocka_unit_test_setup(refuses_what_it_did_not_ask_for, reset),
        cmocka_unit_test_setup(lost_device_comes_back, reset),
    };
    int r = cmocka_run_group_tests(tests, NULL, NULL);
    reset(NULL);
    return r;
}
