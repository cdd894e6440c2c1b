/* v4l2_feed.c - the emulated board's camera: feeds PPM frames into vivid's
 * video output, looped back by vivid to its capture device, which hp_wrist
 * then captures through real VIDIOC_* calls and mmap streaming.
 *
 *   v4l2_feed CAPTURE_DEV OUTPUT_DEV REPEAT FRAME.ppm...   each frame REPEAT times, at the output's rate
 *
 * Sets up the loop first: capture input 0 (vivid loaded with num_inputs=1
 * input_types=0x2: one S-Video input), NTSC on both sides, the
 * "Loop Video" control on (found by name: its id changes between kernels).
 * Every distinct frame (up to FRAMES_KEPT) is read and converted to YUYV
 * before streaming starts, so that streaming costs a copy a frame: on the
 * one-core emulated board the feed's own work would otherwise fall inside
 * hp_wrist's frames, at a phase that changes from run to run, and be
 * counted as theirs (board-bench measured 6.99 and 9.34 million a frame
 * for the same binary). */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#define W 720
#define H 480
#define FRAMES_KEPT 64 /* distinct frames converted once (about 0.7 MB each); more are converted as they go */

static void die(const char *what)
{
    fprintf(stderr, "v4l2_feed: %s: %s\n", what, strerror(errno));
    exit(1);
}

/* the first control whose name is name, or 0 */
static uint32_t find_ctrl(int fd, const char *name)
{
    struct v4l2_queryctrl q;
    memset(&q, 0, sizeof q);
    q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
    while (ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
        if (!strcmp((const char *)q.name, name))
            return q.id;
        q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
    }
    return 0;
}

static void set_ctrl(int fd, const char *name, int value)
{
    struct v4l2_control c;
    c.id = find_ctrl(fd, name);
    c.value = value;
    if (!c.id) {
        fprintf(stderr, "v4l2_feed: no control '%s'\n", name);
        exit(1);
    }
    if (ioctl(fd, VIDIOC_S_CTRL, &c) < 0)
        die(name);
}

static int read_ppm(const char *path, uint8_t *rgb)
{
    FILE *f = fopen(path, "rb");
    int w, h, m, ok;
    if (!f)
        return -1;
    ok = fscanf(f, "P6 %d %d %d", &w, &h, &m) == 3 && w == W && h == H && m == 255 && fgetc(f) != EOF &&
         fread(rgb, 3, W * H, f) == W * H;
    fclose(f);
    return ok ? 0 : -1;
}

/* BT.601 limited range, as a camera receiver gives it */
static uint8_t clip(int v)
{
    return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
}

static void to_yuyv(const uint8_t *rgb, uint8_t *out, int stride)
{
    int x, y;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x += 2) {
            const uint8_t *p = rgb + 3 * (y * W + x);
            int r = (p[0] + p[3]) / 2, g = (p[1] + p[4]) / 2, b = (p[2] + p[5]) / 2;
            uint8_t *o = out + y * stride + 2 * x;
            o[0] = clip((66 * p[0] + 129 * p[1] + 25 * p[2] + 128) / 256 + 16);
            o[1] = clip((-38 * r - 74 * g + 112 * b + 128) / 256 + 128);
            o[2] = clip((66 * p[3] + 129 * p[4] + 25 * p[5] + 128) / 256 + 16);
            o[3] = clip((112 * r - 94 * g - 18 * b + 128) / 256 + 128);
        }
}

/* The distinct frames' YUYV rows (stride bytes), converted before streaming. */
static struct {
    const char *path;
    uint8_t *yuyv;
} kept[FRAMES_KEPT];
static int nkept;

static const uint8_t *kept_frame(const char *path)
{
    int i;
    for (i = 0; i < nkept; i++)
        if (!strcmp(kept[i].path, path))
            return kept[i].yuyv;
    return NULL;
}

/* 0, or -1 for a file that is no WxH PPM (named on stderr) */
static int keep_frames(int argc, char **argv, uint8_t *rgb, int stride)
{
    int k;
    for (k = 4; k < argc && nkept < FRAMES_KEPT; k++) {
        if (kept_frame(argv[k]))
            continue;
        if (read_ppm(argv[k], rgb) < 0) {
            fprintf(stderr, "v4l2_feed: %s: not a %dx%d PPM\n", argv[k], W, H);
            return -1;
        }
        if (!(kept[nkept].yuyv = (uint8_t *)malloc((size_t)stride * H)))
            break; /* the rest is converted as it goes */
        to_yuyv(rgb, kept[nkept].yuyv, stride);
        kept[nkept++].path = argv[k];
    }
    return 0;
}

int main(int argc, char **argv)
{
    int cap, out, k, n, input = 0, output = 0, repeat, nq;
    v4l2_std_id have = 0;
    v4l2_std_id std = V4L2_STD_NTSC_M;
    struct v4l2_format fmt;
    struct v4l2_requestbuffers req;
    enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    void *mem[8];
    uint8_t *rgb;
    if (argc < 3) {
        fprintf(stderr, "usage: v4l2_feed CAPTURE_DEV OUTPUT_DEV REPEAT FRAME.ppm...\n");
        return 2;
    }
    if ((cap = open(argv[1], O_RDWR)) < 0)
        die(argv[1]);
    /* input 0 (vivid loaded with one S-Video input), NTSC; a capture already
     * streaming (hp_wrist got there first) keeps what it has */
    if (ioctl(cap, VIDIOC_S_INPUT, &input) < 0 && errno != EBUSY)
        die("capture input");
    if (ioctl(cap, VIDIOC_G_STD, &have) < 0 || (have != std && ioctl(cap, VIDIOC_S_STD, &std) < 0 && errno != EBUSY))
        die("capture standard NTSC");
    set_ctrl(cap, "Loop Video", 1);
    close(cap);
    if ((out = open(argv[2], O_RDWR)) < 0)
        die(argv[2]);
    if (ioctl(out, VIDIOC_S_OUTPUT, &output) < 0 || ioctl(out, VIDIOC_S_STD, &std) < 0)
        die("output S-Video, NTSC");
    memset(&fmt, 0, sizeof fmt);
    fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    fmt.fmt.pix.width = W;
    fmt.fmt.pix.height = H;
    fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
    fmt.fmt.pix.field = V4L2_FIELD_INTERLACED;
    if (ioctl(out, VIDIOC_S_FMT, &fmt) < 0)
        die("VIDIOC_S_FMT output");
    if (fmt.fmt.pix.width != W || fmt.fmt.pix.height != H || fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV) {
        fprintf(stderr, "v4l2_feed: output is %ux%u\n", fmt.fmt.pix.width, fmt.fmt.pix.height);
        return 1;
    }
    memset(&req, 0, sizeof req);
    req.count = 4;
    req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    req.memory = V4L2_MEMORY_MMAP;
    if (ioctl(out, VIDIOC_REQBUFS, &req) < 0 || req.count < 2 || req.count > 8)
        die("VIDIOC_REQBUFS output");
    n = (int)req.count;
    rgb = (uint8_t *)malloc(3 * W * H);
    for (k = 0; k < n; k++) {
        struct v4l2_buffer b;
        memset(&b, 0, sizeof b);
        b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = (uint32_t)k;
        if (ioctl(out, VIDIOC_QUERYBUF, &b) < 0)
            die("VIDIOC_QUERYBUF");
        mem[k] = mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, out, b.m.offset);
        if (mem[k] == MAP_FAILED)
            die("mmap");
    }
    /* each frame REPEAT times (so that a capture at about the same rate sees
     * every one): the first n fill the queue, then one per buffer given back */
    if (argc < 5 || (repeat = atoi(argv[3])) < 1)
        return 2;
    if (keep_frames(argc, argv, rgb, (int)fmt.fmt.pix.bytesperline) < 0)
        return 1;
    for (nq = 0, k = 4; k < argc; nq++) {
        struct v4l2_buffer b;
        memset(&b, 0, sizeof b);
        b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b.memory = V4L2_MEMORY_MMAP;
        if (nq < n)
            b.index = (uint32_t)nq;
        else if (ioctl(out, VIDIOC_DQBUF, &b) < 0)
            die("VIDIOC_DQBUF");
        {
            const uint8_t *y = kept_frame(argv[k]);
            if (y) {
                memcpy(mem[b.index], y, (size_t)fmt.fmt.pix.bytesperline * H);
            } else if (read_ppm(argv[k], rgb) < 0) {
                fprintf(stderr, "v4l2_feed: %s: not a %dx%d PPM\n", argv[k], W, H);
                return 1;
            } else {
                to_yuyv(rgb, (uint8_t *)mem[b.index], (int)fmt.fmt.pix.bytesperline);
            }
        }
        if ((nq + 1) % repeat == 0)
            k++;
        b.bytesused = fmt.fmt.pix.sizeimage;
        b.field = V4L2_FIELD_INTERLACED;
        if (ioctl(out, VIDIOC_QBUF, &b) < 0)
            die("VIDIOC_QBUF");
        if (nq == n - 1) {
            if (ioctl(out, VIDIOC_STREAMON, &type) < 0)
                die("VIDIOC_STREAMON");
            fprintf(stderr, "v4l2_feed: streaming\n"); /* the frames are converted: a capture may start */
        }
    }
    fprintf(stderr, "v4l2_feed: %d frames queued, each %d times\n", argc - 4, repeat);
    pause(); /* keep streaming the last frame until killed */
    return 0;
}
