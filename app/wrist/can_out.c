/* can_out.c - see can_out.h. */
#define _DEFAULT_SOURCE
#include "can_out.h"
#include "say.h"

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
        wr_say("CAN %s: %s: %s; retrying\n", c->iface, what, strerror(errno));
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
        wr_say("CAN %s: open again\n", c->iface);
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
                wr_say("CAN %s: bus-off; frames dropped until the controller restarts\n",
                        c->iface);
            c->bus_off = 1;
        }
        if (cf.can_id & CAN_ERR_RESTARTED) {
            if (c->bus_off)
                wr_say("CAN %s: controller restarted\n", c->iface);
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

/* --- the output bus --- */

static int can_wanted(const wr_config *cfg, const wr_output_args *args)
{
    return cfg->can.enabled || args->can_log;
}

static int can_open(void *self, const wr_config *cfg, const wr_output_args *args, double now)
{
    if (wr_can_open((wr_can *)self, cfg->can.enabled ? cfg->can.iface : NULL, args->can_log, now) < 0) {
        wr_say("%s: %s\n", args->can_log ? args->can_log : cfg->can.iface, strerror(errno));
        return -1;
    }
    return 0;
}

static void can_poll(void *self)
{
    wr_can_poll((wr_can *)self);
}

/* the status frame, then the channels' targets in their slots */
static void can_send(void *self, const wr_step *s)
{
    wr_can *c = (wr_can *)self;
    const wr_config *cfg = s->cfg;
    int16_t slot[WR_CAN_MAX_SLOTS];
    wr_can_frame fr[1 + WR_CAN_MAX_SLOTS / 4];
    wr_can_status st;
    int k, n, nslots = 0;
    for (k = 0; k < WR_CAN_MAX_SLOTS; k++)
        slot[k] = WR_CAN_NO_CHANNEL;
    for (k = 0; k < s->nch; k++)
        if (cfg->ch[k].can_slot >= 0) {
            slot[cfg->ch[k].can_slot] = s->cmd[k];
            if (cfg->ch[k].can_slot + 1 > nslots)
                nslots = cfg->ch[k].can_slot + 1;
        }
    st.seq = c->seq++;
    st.flags = s->flags;
    st.channels = (uint8_t)s->nch;
    st.calibration = (uint8_t)s->cal;
    st.latency_us = (uint32_t)(s->lat_s * 1e6);
    st.frame = (uint16_t)s->frames;
    if ((n = wr_can_encode(cfg->can.base_id, &st, slot, nslots, fr)) > 0)
        wr_can_send(c, fr, n, s->now, s->wall);
}

static void can_close(void *self)
{
    wr_can_close((wr_can *)self);
}

static void can_summary(void *self, FILE *out)
{
    const wr_can *c = (const wr_can *)self;
    if (c->iface[0])
        fprintf(out, "; CAN %s %lu frames sent, %lu dropped", c->iface, c->sent, c->dropped);
}

const wr_bus wr_can_bus = {"can", sizeof(wr_can), can_wanted, can_open, can_poll, can_send, can_close, NULL,
                           can_summary};
