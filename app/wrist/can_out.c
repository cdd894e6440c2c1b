/* can_out.c - see can_out.h. */
#define _DEFAULT_SOURCE
#include "can_out.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

static int sock_open(wr_can *c)
{
    struct ifreq ifr;
    struct sockaddr_can addr;
    can_err_mask_t errs = CAN_ERR_BUSOFF | CAN_ERR_RESTARTED | CAN_ERR_CRTL;
    int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0)
        return -1;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", c->iface);
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0 ||
        (addr.can_ifindex = ifr.ifr_ifindex,
         bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) ||
        /* receive nothing but the controller's error frames */
        setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, NULL, 0) < 0 ||
        setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errs, sizeof errs) < 0 ||
        fcntl(fd, F_SETFL, O_NONBLOCK) < 0) {
        int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    c->fd = fd;
    c->bus_off = 0;
    return 0;
}

static void fail(wr_can *c, double now, const char *what)
{
    if (!c->warned)
        fprintf(stderr, "hp_wrist: CAN %s: %s: %s; retrying\n", c->iface, what, strerror(errno));
    c->warned = 1;
    if (c->fd >= 0)
        close(c->fd);
    c->fd = -1;
    c->next_try = now + c->backoff;
    c->backoff = c->backoff < 2.0 ? 2 * c->backoff : 4.0;
}

int wr_can_open(wr_can *c, const char *iface, const char *log_path, double now)
{
    memset(c, 0, sizeof *c);
    c->fd = -1;
    c->backoff = 0.25;
    snprintf(c->iface, sizeof c->iface, "%s", iface ? iface : "");
    if (log_path && !(c->log = fopen(log_path, "w")))
        return -1;
    if (iface && sock_open(c) < 0)
        fail(c, now, "open");
    return 0;
}

static void log_frame(FILE *log, const char *iface, const wr_can_frame *f, double wall)
{
    int k;
    long sec = (long)wall;
    fprintf(log, "(%ld.%06ld) %s %03X#", sec, (long)((wall - (double)sec) * 1e6), iface[0] ? iface : "can0",
            (unsigned)f->id);
    for (k = 0; k < f->len; k++)
        fprintf(log, "%02X", f->data[k]);
    fputc('\n', log);
}

int wr_can_send(wr_can *c, const wr_can_frame *f, int n, double now, double wall)
{
    int k, ok = 0;
    if (c->log) {
        for (k = 0; k < n; k++)
            log_frame(c->log, c->iface, &f[k], wall);
        fflush(c->log);
    }
    if (!c->iface[0])
        return 0;
    if (c->fd < 0) {
        if (now < c->next_try)
            return 0;
        if (sock_open(c) < 0) {
            fail(c, now, "open");
            return 0;
        }
        fprintf(stderr, "hp_wrist: CAN %s: open again\n", c->iface);
        c->warned = 0;
        c->backoff = 0.25;
    }
    for (k = 0; k < n; k++) {
        struct can_frame cf;
        memset(&cf, 0, sizeof cf);
        cf.can_id = f[k].id;
        cf.can_dlc = f[k].len;
        memcpy(cf.data, f[k].data, f[k].len);
        if (write(c->fd, &cf, sizeof cf) == (ssize_t)sizeof cf) {
            ok++;
            c->sent++;
            continue;
        }
        c->dropped++;
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)
            continue; /* queue full (bus busy or off): drop, never wait */
        if (errno == ENETDOWN || errno == ENODEV || errno == ENXIO || errno == EBADF) {
            fail(c, now, "send");
            break;
        }
    }
    return ok;
}

void wr_can_poll(wr_can *c)
{
    struct can_frame cf;
    if (c->fd < 0)
        return;
    while (read(c->fd, &cf, sizeof cf) == (ssize_t)sizeof cf) {
        if (!(cf.can_id & CAN_ERR_FLAG))
            continue;
        if (cf.can_id & CAN_ERR_BUSOFF) {
            if (!c->bus_off)
                fprintf(stderr, "hp_wrist: CAN %s: bus-off; frames dropped until the controller restarts\n",
                        c->iface);
            c->bus_off = 1;
        }
        if (cf.can_id & CAN_ERR_RESTARTED) {
            if (c->bus_off)
                fprintf(stderr, "hp_wrist: CAN %s: controller restarted\n", c->iface);
            c->bus_off = 0;
        }
    }
}

void wr_can_close(wr_can *c)
{
    if (c->fd >= 0)
        close(c->fd);
    c->fd = -1;
    if (c->log)
        fclose(c->log);
    c->log = NULL;
}
