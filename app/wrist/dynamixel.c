/* dynamixel.c - see dynamixel.h. */
#define _DEFAULT_SOURCE
#include "dynamixel.h"
#include "say.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/serial.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "../clock.h"

#define MISSED_READS 3 /* reads in a row without an answer: the servo is missing */

enum { READ_SYNC = 1, READ_HW = 2 };

static speed_t baud_const(int baud)
{
    switch (baud) {
    case 57600: return B57600;
    case 115200: return B115200;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: return B4000000;
    }
}

static int port_open(wr_dxl *d)
{
    struct termios t;
    struct serial_struct ser;
    int fd = open(d->device, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0)
        return -1;
    if (tcgetattr(fd, &t) < 0) {
        int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~(tcflag_t)(CSTOPB | CRTSCTS);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, baud_const(d->baud));
    cfsetospeed(&t, baud_const(d->baud));
    if (tcsetattr(fd, TCSANOW, &t) < 0) {
        int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    /* the adapter's latency timer to its minimum, where the driver has one (not a pty) */
    if (ioctl(fd, TIOCGSERIAL, &ser) == 0) {
        ser.flags |= ASYNC_LOW_LATENCY;
        (void)ioctl(fd, TIOCSSERIAL, &ser);
    }
    tcflush(fd, TCIOFLUSH);
    d->fd = fd;
    d->rxn = 0;
    d->reading = 0;
    return 0;
}

static void port_fail(wr_dxl *d, double now, const char *what)
{
    if (!d->warned)
        wr_say("Dynamixel %s: %s: %s; trying again while running%s\n", d->device, what,
                strerror(errno), d->ever_enabled ? " (torque enabled again then)" : "");
    d->warned = 1;
    if (d->fd >= 0)
        close(d->fd);
    d->fd = -1;
    d->torque = 0;
    d->reading = 0;
    d->next_open = now + d->backoff;
    d->backoff = d->backoff < 1.0 ? 2 * d->backoff : 2.0;
}

/* One packet, without waiting: 0 sent, -1 dropped or the port went. */
static int put(wr_dxl *d, const uint8_t *p, size_t n, double now)
{
    ssize_t w;
    if (d->fd < 0 || n == 0)
        return -1;
    w = write(d->fd, p, n);
    if (w == (ssize_t)n)
        return 0;
    if (w >= 0 || errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
        d->dropped++; /* a full queue (or a part of the packet: the servos refuse it by its CRC) */
        return -1;
    }
    port_fail(d, now, "write");
    return -1;
}

int32_t wr_dxl_goal(const wr_channel_cfg *ch, double deg, double units_per_turn)
{
    double g = floor(ch->dxl_zero + ch->dxl_direction * deg * units_per_turn / 360.0 + 0.5);
    return (int32_t)(g < 0 ? 0 : g > units_per_turn - 1 ? units_per_turn - 1 : g);
}

uint32_t wr_dxl_profile_velocity(double deg_s, double unit_rpm)
{
    double v = floor(deg_s / 6.0 / unit_rpm + 0.5); /* deg/s to rpm: / 6 */
    return v < 1 ? 1 : v > 32767 ? 32767 : (uint32_t)v;
}

/* Sync Write of len-byte values (one per servo, or only servo `only` when >= 0). */
static int sync_write(wr_dxl *d, uint16_t addr, uint16_t len, const uint32_t *v, int only, double now)
{
    uint8_t ids[WR_DXL_MAX_SERVOS], data[WR_DXL_MAX_SERVOS * 4], pkt[WR_DXL_MAX_PACKET];
    int k, m = 0, b;
    for (k = 0; k < d->n; k++) {
        if (only >= 0 && k != only)
            continue;
        ids[m] = d->s[k].id;
        for (b = 0; b < len; b++)
            data[m * len + b] = (uint8_t)(v[k] >> (8 * b));
        m++;
    }
    return put(d, pkt, wr_dxl_sync_write(pkt, sizeof pkt, addr, len, ids, m, data), now);
}

static void goals(const wr_dxl *d, const wr_step *s, uint32_t *v)
{
    int k;
    for (k = 0; k < d->n; k++)
        v[k] = (uint32_t)wr_dxl_goal(&s->cfg->ch[d->s[k].channel], s->out[d->s[k].channel],
                                     d->cfg->units_per_turn);
}

/* Profile Velocity, the goal, then Torque Enable (all servos, or one) */
static void torque_on(wr_dxl *d, const wr_step *s, int only)
{
    uint32_t v[WR_DXL_MAX_SERVOS], on[WR_DXL_MAX_SERVOS];
    int k;
    for (k = 0; k < d->n; k++) {
        v[k] = wr_dxl_profile_velocity(s->cfg->ch[d->s[k].channel].max_speed, d->cfg->velocity_unit_rpm);
        on[k] = 1;
    }
    if (sync_write(d, WR_DXL_PROFILE_VELOCITY, 4, v, only, s->now) < 0)
        return;
    goals(d, s, v);
    if (sync_write(d, WR_DXL_GOAL_POSITION, 4, v, only, s->now) < 0 ||
        sync_write(d, WR_DXL_TORQUE_ENABLE, 1, on, only, s->now) < 0)
        return;
    if (only < 0)
        d->torque = 1;
}

static void torque_off(wr_dxl *d, double now)
{
    uint32_t off[WR_DXL_MAX_SERVOS] = {0};
    if (sync_write(d, WR_DXL_TORQUE_ENABLE, 1, off, -1, now) == 0)
        d->torque = 0;
}

int wr_dxl_open(wr_dxl *d, const wr_config *cfg, double now)
{
    int k;
    memset(d, 0, sizeof *d);
    d->fd = -1;
    d->config = cfg;
    d->cfg = &cfg->dynamixel;
    d->baud = cfg->dynamixel.baud;
    d->backoff = 0.25;
    snprintf(d->device, sizeof d->device, "%s", cfg->dynamixel.device);
    for (k = 0; k < cfg->nch; k++)
        if (cfg->ch[k].dxl_id >= 0 && d->n < WR_DXL_MAX_SERVOS) {
            d->s[d->n].id = (uint8_t)cfg->ch[k].dxl_id;
            d->s[d->n].channel = k;
            d->s[d->n].hw_error = -1;
            d->n++;
        }
    if (!d->n) {
        wr_say("[dynamixel] is enabled, but no channel has a dynamixel_id\n");
        return -1;
    }
    if (port_open(d) < 0)
        port_fail(d, now, "open");
    else
        wr_say("Dynamixel %s at %d baud, %d servos\n", d->device, d->baud, d->n);
    return 0;
}

static int servo_of(const wr_dxl *d, uint8_t id)
{
    int k;
    for (k = 0; k < d->n; k++)
        if (d->s[k].id == id)
            return k;
    return -1;
}

static const char *channel_name(const wr_dxl *d, int k, const wr_config *cfg)
{
    return cfg->ch[d->s[k].channel].name;
}

/* the Hardware Error Status bits, said */
static void say_hw_error(const wr_dxl *d, int k, const wr_config *cfg)
{
    static const char *const bit[8] = {"input voltage", "bit 1", "overheating", "motor encoder",
                                       "electrical shock", "overload", "bit 6", "bit 7"};
    char what[160] = "";
    int b;
    for (b = 0; b < 8; b++)
        if (d->s[k].hw_error & (1 << b))
            snprintf(what + strlen(what), sizeof what - strlen(what), "%s%s", what[0] ? ", " : "", bit[b]);
    wr_say("Dynamixel servo %u (channel %s): hardware error: %s (its torque is off until it is "
                    "rebooted or powered again)\n", d->s[k].id, channel_name(d, k, cfg), what);
}

static void take_status(wr_dxl *d, const wr_dxl_status *st, const wr_config *cfg)
{
    int k = servo_of(d, st->id), all = 1, j;
    wr_dxl_servo *v;
    if (k < 0)
        return;
    v = &d->s[k];
    d->status_ok++;
    v->status_error = st->error;
    if ((st->error & 0x80) && v->hw_error <= 0)
        v->hw_due = 1;
    if (d->reading == READ_SYNC && st->n >= WR_DXL_READ_LEN) {
        const wr_channel_cfg *ch = &cfg->ch[v->channel];
        v->position_deg = (wr_dxl_i32(st->data) - ch->dxl_zero) * 360.0 / d->cfg->units_per_turn /
                          ch->dxl_direction;
        v->temperature = st->data[WR_DXL_READ_LEN - 1];
        v->have = 1;
        v->answered = 1;
        v->missed = 0;
        if (v->missing) {
            v->missing = 0;
            wr_say("Dynamixel servo %u (channel %s) answers again\n", v->id,
                    channel_name(d, k, cfg));
            v->torque_due = 1; /* at the next step: the bus is busy with answers now */
        }
        for (j = 0; j < d->n; j++)
            all &= d->s[j].answered;
        if (all)
            d->reading = 0;
    } else if (d->reading == READ_HW && st->n >= 1) {
        v->hw_error = st->data[0];
        v->hw_due = 0;
        d->reading = 0;
        if (v->hw_error && !v->hw_named)
            say_hw_error(d, k, cfg);
        v->hw_named = v->hw_error != 0;
    }
}

void wr_dxl_poll(wr_dxl *d)
{
    ssize_t r;
    if (d->fd < 0)
        return;
    while ((r = read(d->fd, d->rx + d->rxn, sizeof d->rx - d->rxn)) > 0) {
        size_t used, off = 0;
        wr_dxl_status st;
        int got;
        d->rxn += (size_t)r;
        while ((got = wr_dxl_parse_status(d->rx + off, d->rxn - off, &st, &used)) != 0) {
            off += used;
            if (got < 0)
                d->crc_errors++;
            else
                take_status(d, &st, d->config);
        }
        off += used;
        memmove(d->rx, d->rx + off, d->rxn - off);
        d->rxn -= off;
        if (d->rxn == sizeof d->rx) /* nothing parsable in a full buffer: start again */
            d->rxn = 0;
    }
}

/* The read in flight has had its time: who did not answer. */
static void read_over(wr_dxl *d, const wr_config *cfg)
{
    int k;
    if (d->reading == READ_SYNC)
        for (k = 0; k < d->n; k++) {
            wr_dxl_servo *v = &d->s[k];
            if (v->answered || ++v->missed < MISSED_READS || v->missing)
                continue;
            v->missing = 1;
            wr_say("Dynamixel servo %u (channel %s) is not answering (%d reads in a row)\n",
                    v->id, channel_name(d, k, cfg), MISSED_READS);
        }
    d->reading = 0;
}

static void start_read(wr_dxl *d, double now)
{
    uint8_t pkt[WR_DXL_MAX_PACKET], ids[WR_DXL_MAX_SERVOS];
    int k;
    for (k = 0; k < d->n; k++)
        if (d->s[k].hw_due) { /* an alert: what it is, before the next round */
            if (put(d, pkt, wr_dxl_read(pkt, sizeof pkt, d->s[k].id, WR_DXL_HARDWARE_ERROR, 1), now) == 0) {
                d->reading = READ_HW;
                d->read_sent = now;
            }
            return;
        }
    if (d->cfg->read_hz <= 0 || now < d->next_read)
        return;
    for (k = 0; k < d->n; k++) {
        ids[k] = d->s[k].id;
        d->s[k].answered = 0;
    }
    d->next_read = now + 1.0 / d->cfg->read_hz;
    if (put(d, pkt, wr_dxl_sync_read(pkt, sizeof pkt, WR_DXL_READ_ADDR, WR_DXL_READ_LEN, ids, d->n), now) == 0) {
        d->reading = READ_SYNC;
        d->read_sent = now;
        d->reads++;
    }
}

void wr_dxl_send(wr_dxl *d, const wr_step *s)
{
    uint32_t v[WR_DXL_MAX_SERVOS];
    int enabled = (s->flags & WR_FLAG_ENABLED) != 0, k;
    if (d->fd < 0) {
        if (s->now < d->next_open)
            return;
        if (port_open(d) < 0) {
            port_fail(d, s->now, "open");
            return;
        }
        wr_say("Dynamixel %s: open again\n", d->device);
        d->warned = 0;
        d->backoff = 0.25;
        d->reopens++;
    }
    if (d->reading && s->now - d->read_sent >= d->cfg->timeout_ms / 1e3)
        read_over(d, s->cfg);
    if (!d->torque && enabled && (s->flags & WR_FLAG_TRACKING || d->ever_enabled)) {
        torque_on(d, s, -1); /* with this step's goal */
        d->ever_enabled |= d->torque;
        if (d->fd >= 0 && !d->reading)
            start_read(d, s->now);
        return;
    } else if (d->torque && !enabled && !d->cfg->hold) {
        torque_off(d, s->now);
    }
    if (d->torque && !d->reading)
        for (k = 0; k < d->n; k++)
            if (d->s[k].torque_due) { /* a servo back: its torque (it may have lost power) */
                d->s[k].torque_due = 0;
                torque_on(d, s, k);
            }
    if (d->torque) {
        double t0 = clock_mono_s();
        goals(d, s, v);
        if (sync_write(d, WR_DXL_GOAL_POSITION, 4, v, -1, s->now) == 0) {
            d->write_us[d->nwrite_us++ % 256] = (clock_mono_s() - t0) * 1e6;
            d->writes++;
        }
    }
    if (d->fd >= 0 && !d->reading)
        start_read(d, s->now);
}

void wr_dxl_close(wr_dxl *d)
{
    if (d->fd >= 0 && d->torque && !d->cfg->hold) {
        torque_off(d, 0);
        tcdrain(d->fd); /* at exit: the last packet on the wire before the port closes */
    }
    if (d->fd >= 0)
        close(d->fd);
    d->fd = -1;
}

/* --- the output bus --- */

static int dxl_wanted(const wr_config *cfg, const wr_output_args *args)
{
    (void)args;
    return cfg->dynamixel.enabled;
}

static int dxl_open(void *self, const wr_config *cfg, const wr_output_args *args, double now)
{
    (void)args;
    return wr_dxl_open((wr_dxl *)self, cfg, now);
}

static void dxl_poll(void *self)
{
    wr_dxl_poll((wr_dxl *)self);
}

static void dxl_send(void *self, const wr_step *s)
{
    wr_dxl_send((wr_dxl *)self, s);
}

static void dxl_close(void *self)
{
    wr_dxl_close((wr_dxl *)self);
}

static void dxl_status_json(void *self, json_line *jl)
{
    const wr_dxl *d = (const wr_dxl *)self;
    int k, answering = 0;
    for (k = 0; k < d->n; k++)
        answering += d->s[k].have && !d->s[k].missing;
    jl_printf(jl, ",\"dynamixel\":{\"open\":%s,\"torque\":%s,\"answering\":%d,\"servos\":[", d->fd >= 0 ? "true" : "false",
              d->torque ? "true" : "false", answering);
    for (k = 0; k < d->n; k++) {
        const wr_dxl_servo *v = &d->s[k];
        jl_printf(jl, "%s{\"id\":%u,\"missing\":%s", k ? "," : "", v->id, v->missing ? "true" : "false");
        if (v->have)
            jl_printf(jl, ",\"position\":%.2f,\"temperature\":%d", v->position_deg, v->temperature);
        if (v->hw_error >= 0)
            jl_printf(jl, ",\"hardware_error\":%d", v->hw_error);
        jl_printf(jl, "}");
    }
    jl_printf(jl, "],\"bad_packets\":%lu}", d->crc_errors);
}

static int cmp_d(const void *x, const void *y)
{
    double p = *(const double *)x, q = *(const double *)y;
    return (p > q) - (p < q);
}

static void dxl_summary(void *self, FILE *out)
{
    const wr_dxl *d = (const wr_dxl *)self;
    double w[256];
    unsigned long n = d->nwrite_us < 256 ? d->nwrite_us : 256;
    int k, answering = 0, missing = 0;
    for (k = 0; k < d->n; k++) {
        answering += d->s[k].have && !d->s[k].missing;
        missing += d->s[k].missing;
    }
    fprintf(out, "; Dynamixel %s %lu goal writes, %lu reads, %d of %d servos answering, %d missing, %lu bad "
                 "packets, %lu dropped, %lu reopens", d->device, d->writes, d->reads, answering, d->n, missing,
            d->crc_errors, d->dropped, d->reopens);
    if (n) {
        memcpy(w, d->write_us, n * sizeof *w);
        qsort(w, n, sizeof *w, cmp_d);
        fprintf(out, ", write median %.0f us, max %.0f us", w[n / 2], w[n - 1]);
    }
}

const wr_bus wr_dynamixel_bus = {"dynamixel", sizeof(wr_dxl), dxl_wanted, dxl_open, dxl_poll, dxl_send, dxl_close,
                                 dxl_status_json, dxl_summary};
