/* dxl_gadget.c - the emulated board's Dynamixel chain: X-series servos
 * behind a USB serial adapter, played on the gadget side of a configfs ACM
 * function on dummy_hcd (the board's own cdc_acm driver sees the adapter
 * as /dev/ttyACM0). It reads Protocol 2.0 instruction packets from the
 * gadget's tty, keeps each servo's torque, profile velocity and goal,
 * answers Sync Read and Read with status packets from that table, and
 * logs every instruction, so the test sees what hp_wrist sent through the
 * kernel's USB serial stack.
 *
 *   dxl_gadget TTY ID...      (TTY: the gadget's /dev/ttyGS0)
 *
 * Log lines on stdout: "SYNC_WRITE <addr> <id>=<value> ...",
 * "SYNC_READ <addr> <len> <answered>", "READ <id> <addr>", "BAD <bytes>"
 * for what is not a packet with a good CRC. Ends on SIGTERM. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "wrist/dxl_proto.h"

#define MAX_SERVOS 32

typedef struct {
    uint8_t id;
    uint32_t torque, velocity, goal, position;
} servo;

static servo chain[MAX_SERVOS];
static int nservo;
static volatile sig_atomic_t stop;

static void on_term(int sig)
{
    (void)sig;
    stop = 1;
}

static servo *find(uint8_t id)
{
    int k;
    for (k = 0; k < nservo; k++)
        if (chain[k].id == id)
            return &chain[k];
    return NULL;
}

static uint32_t le(const uint8_t *p, int n)
{
    uint32_t v = 0;
    int k;
    for (k = n - 1; k >= 0; k--)
        v = v << 8 | p[k];
    return v;
}

/* a status packet: error 0, data */
static void answer(int fd, uint8_t id, const uint8_t *data, size_t n)
{
    uint8_t param[64], pkt[WR_DXL_MAX_PACKET];
    size_t m;
    param[0] = 0;
    memcpy(param + 1, data, n);
    m = wr_dxl_packet(pkt, sizeof pkt, id, WR_DXL_STATUS, param, n + 1);
    if (m && write(fd, pkt, m) != (ssize_t)m)
        fprintf(stderr, "dxl_gadget: write: %s\n", strerror(errno));
}

static void sync_write(const uint8_t *p, size_t n)
{
    uint16_t addr = (uint16_t)le(p, 2), len = (uint16_t)le(p + 2, 2);
    size_t k;
    printf("SYNC_WRITE %u", addr);
    for (k = 4; len && k + 1 + len <= n; k += 1 + (size_t)len) {
        servo *s = find(p[k]);
        uint32_t v = le(p + k + 1, len > 4 ? 4 : len);
        printf(" %u=%u", p[k], v);
        if (!s)
            continue;
        if (addr == WR_DXL_TORQUE_ENABLE)
            s->torque = v;
        else if (addr == WR_DXL_PROFILE_VELOCITY)
            s->velocity = v;
        else if (addr == WR_DXL_GOAL_POSITION) {
            s->goal = v;
            if (s->torque)
                s->position = v; /* at the goal by the next read */
        }
    }
    putchar('\n');
}

static void sync_read(int fd, const uint8_t *p, size_t n)
{
    uint16_t addr = (uint16_t)le(p, 2), len = (uint16_t)le(p + 2, 2);
    size_t k;
    int answered = 0;
    for (k = 4; k < n; k++) {
        servo *s = find(p[k]);
        uint8_t data[WR_DXL_PRESENT_TEMPERATURE + 1 - WR_DXL_PRESENT_POSITION] = {0};
        if (!s || addr != WR_DXL_PRESENT_POSITION || len > sizeof data)
            continue;
        data[0] = (uint8_t)s->position;
        data[1] = (uint8_t)(s->position >> 8);
        data[sizeof data - 1] = 37; /* degrees C */
        answer(fd, s->id, data, len);
        answered++;
    }
    printf("SYNC_READ %u %u %d\n", addr, len, answered);
}

static void packet(int fd, const uint8_t *b, size_t n)
{
    const uint8_t *p = b + 8;
    size_t np = n - 10;
    if (b[7] == WR_DXL_SYNC_WRITE && b[4] == WR_DXL_BROADCAST)
        sync_write(p, np);
    else if (b[7] == WR_DXL_SYNC_READ && b[4] == WR_DXL_BROADCAST)
        sync_read(fd, p, np);
    else if (b[7] == WR_DXL_READ && np == 4 && find(b[4])) {
        uint8_t zero = 0;
        printf("READ %u %u\n", b[4], (unsigned)le(p, 2));
        answer(fd, b[4], &zero, 1);
    } else
        printf("OTHER %u %u\n", b[4], b[7]);
}

/* the gadget's tty, raw; -1 when it cannot be opened (yet) */
static int open_tty(const char *path)
{
    struct termios t;
    int fd = open(path, O_RDWR | O_NOCTTY);
    if (fd >= 0 && tcgetattr(fd, &t) == 0) {
        cfmakeraw(&t);
        tcsetattr(fd, TCSANOW, &t);
    }
    return fd;
}

int main(int argc, char **argv)
{
    uint8_t buf[4096];
    size_t have = 0;
    int fd, k;
    if (argc < 3) {
        fprintf(stderr, "usage: dxl_gadget TTY ID...\n");
        return 2;
    }
    for (k = 2; k < argc && nservo < MAX_SERVOS; k++) {
        chain[nservo].id = (uint8_t)atoi(argv[k]);
        chain[nservo++].position = 2048;
    }
    signal(SIGTERM, on_term);
    if ((fd = open_tty(argv[1])) < 0) {
        fprintf(stderr, "dxl_gadget: %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    setvbuf(stdout, NULL, _IOLBF, 0);
    while (!stop) {
        struct pollfd pf = {fd, POLLIN, 0};
        ssize_t r = 0;
        size_t off = 0;
        if (fd >= 0 && poll(&pf, 1, 100) > 0 && (pf.revents & POLLIN))
            r = read(fd, buf + have, sizeof buf - have);
        if (fd >= 0 && r == 0 && !(pf.revents & (POLLHUP | POLLERR)))
            continue; /* nothing yet */
        if (r <= 0) { /* unplugged: the tty is hung up until opened again, after the re-plug */
            if (fd >= 0)
                close(fd);
            usleep(50000);
            fd = open_tty(argv[1]);
            have = 0;
            continue;
        }
        have += (size_t)r;
        while (have - off >= 10) {
            const uint8_t *b = buf + off;
            size_t n;
            if (!(b[0] == 0xff && b[1] == 0xff && b[2] == 0xfd && b[3] == 0)) {
                printf("BAD 1\n");
                off++;
                continue;
            }
            n = 7 + le(b + 5, 2);
            if (n > sizeof buf) {
                off += 4;
                continue;
            }
            if (have - off < n)
                break;
            if (le(b + n - 2, 2) != wr_dxl_crc(0, b, n - 2))
                printf("BAD %zu\n", n);
            else
                packet(fd, b, n);
            off += n;
        }
        memmove(buf, buf + off, have - off);
        have -= off;
    }
    return 0;
}
