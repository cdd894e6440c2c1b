/* maestro.c - see maestro.h. */
#define _POSIX_C_SOURCE 200809L
#include "maestro.h"
#include "say.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

enum { REQ_GET_PARAMETER = 0x81, REQ_SET_PARAMETER = 0x82, REQ_SET_TARGET = 0x85 };

#define DROP_ROUNDS 64 /* event rounds a lost device's cancelled transfers get to finish */

static int is_maestro(uint16_t vid, uint16_t pid)
{
    return vid == WR_MAESTRO_VID && (pid == 0x0089 || pid == 0x008a || pid == 0x008b || pid == 0x008c);
}

static void LIBUSB_CALL done(struct libusb_transfer *t)
{
    wr_maestro *m = (wr_maestro *)t->user_data;
    int ch;
    for (ch = 0; ch < WR_MAESTRO_CHANNELS && m->xfer[ch] != t; ch++)
        ;
    if (ch < WR_MAESTRO_CHANNELS)
        m->busy[ch] = 0;
    if (t->status == LIBUSB_TRANSFER_COMPLETED)
        m->sent++;
    else {
        m->failed++;
        if (t->status == LIBUSB_TRANSFER_NO_DEVICE || t->status == LIBUSB_TRANSFER_ERROR)
            m->lost = 1;
    }
}

/* The serial timeout, written only when it differs (it lives in flash). */
static void set_serial_timeout(libusb_device_handle *h, uint16_t pid, int timeout_ms)
{
    uint16_t param = pid == 0x0089 ? 6 : 34, want = (uint16_t)(timeout_ms / 10), have = 0;
    uint8_t b[2] = {0, 0};
    int r = libusb_control_transfer(h, 0xc0, REQ_GET_PARAMETER, 0, param, b, 2, 100);
    if (r == 2)
        have = (uint16_t)(b[0] | b[1] << 8);
    if (r == 2 && have == want)
        return;
    r = libusb_control_transfer(h, 0x40, REQ_SET_PARAMETER, want, (uint16_t)(2u << 8 | param), NULL, 0, 100);
    if (r < 0)
        wr_say("Maestro: setting the serial timeout failed: %s\n", libusb_error_name(r));
}

/* One look, in a context of its own (so the bus is scanned afresh): the
 * first Maestro opened and its serial timeout set. 1 with *ctx, *h and
 * *pid filled, 0 (nothing; *why: what stood in the way), -1 (libusb could
 * not start). Blocks as long as the bus takes. */
static int look(int serial_timeout_ms, libusb_context **ctx, libusb_device_handle **h, uint16_t *pid, int *why)
{
    libusb_device **list;
    ssize_t n, k;
    *h = NULL;
    *why = LIBUSB_ERROR_NOT_FOUND;
    if (libusb_init(ctx) != 0)
        return -1;
    if ((n = libusb_get_device_list(*ctx, &list)) >= 0) {
        for (k = 0; k < n && !*h; k++) {
            struct libusb_device_descriptor d;
            if (libusb_get_device_descriptor(list[k], &d) != 0 || !is_maestro(d.idVendor, d.idProduct))
                continue;
            if ((*why = libusb_open(list[k], h)) == 0)
                *pid = d.idProduct;
            else
                *h = NULL;
        }
        libusb_free_device_list(list, 1);
    }
    if (!*h) {
        libusb_exit(*ctx);
        *ctx = NULL;
        return 0;
    }
    if (serial_timeout_ms > 0)
        set_serial_timeout(*h, *pid, serial_timeout_ms);
    return 1;
}

static void say_open(uint16_t pid)
{
    wr_say("Maestro %04x:%04x open\n", WR_MAESTRO_VID, pid);
}

static void say_missing(int why)
{
    wr_say("Maestro: %s; looking again\n",
            why == LIBUSB_ERROR_NOT_FOUND ? "no device" : libusb_error_name(why));
}

static void wait_for(wr_maestro *m, double seconds)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    ts.tv_nsec += (long)(seconds * 1e9);
    ts.tv_sec += ts.tv_nsec / 1000000000L;
    ts.tv_nsec %= 1000000000L;
    pthread_cond_timedwait(&m->cv, &m->mu, &ts);
}

/* The looker: ends the contexts the frame loop hands back, and while the
 * frame loop wants a device, looks (0.25 s, then up to 1 s apart). */
static void *looker(void *arg)
{
    wr_maestro *m = (wr_maestro *)arg;
    double backoff = 0.25;
    int warned;
    pthread_mutex_lock(&m->mu);
    warned = m->want; /* wr_maestro_open's look found nothing and said so */
    while (!m->stop) {
        libusb_context *c;
        libusb_device_handle *h;
        uint16_t pid = 0;
        int got, why;
        if ((c = m->spent) != NULL) {
            m->spent = NULL;
            pthread_mutex_unlock(&m->mu);
            libusb_exit(c);
            pthread_mutex_lock(&m->mu);
            continue;
        }
        if (!m->want || m->found_h) {
            pthread_cond_wait(&m->cv, &m->mu);
            continue;
        }
        pthread_mutex_unlock(&m->mu);
        got = look(m->serial_timeout_ms, &c, &h, &pid, &why);
        pthread_mutex_lock(&m->mu);
        if (got == 1) {
            m->found_ctx = c;
            m->found_h = h;
            m->found_pid = pid;
            m->want = 0;
            backoff = 0.25;
            warned = 0;
            continue;
        }
        if (!warned && got == 0)
            say_missing(why);
        warned = 1;
        if (!m->stop)
            wait_for(m, backoff);
        backoff = backoff < 0.5 ? 2 * backoff : 1.0;
    }
    pthread_mutex_unlock(&m->mu);
    return NULL;
}

/* The looker's device, if it has one ready (never waits for the lock). */
static void adopt(wr_maestro *m)
{
    if (!m->have_looker || pthread_mutex_trylock(&m->mu) != 0)
        return;
    if (m->found_h) {
        m->ctx = m->found_ctx;
        m->h = m->found_h;
        m->pid = m->found_pid;
        m->found_ctx = NULL;
        m->found_h = NULL;
        m->lost = 0;
        say_open(m->pid);
    }
    pthread_mutex_unlock(&m->mu);
}

int wr_maestro_open(wr_maestro *m, int serial_timeout_ms)
{
    int ch, got, why;
    memset(m, 0, sizeof *m);
    m->serial_timeout_ms = serial_timeout_ms;
    pthread_mutex_init(&m->mu, NULL);
    pthread_cond_init(&m->cv, NULL);
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++)
        if (!(m->xfer[ch] = libusb_alloc_transfer(0))) {
            wr_maestro_close(m);
            return -1;
        }
    if ((got = look(serial_timeout_ms, &m->ctx, &m->h, &m->pid, &why)) < 0) {
        wr_maestro_close(m);
        return -1;
    }
    if (got) /* the first look is here, before the frame loop starts */
        say_open(m->pid);
    else
        say_missing(why);
    m->want = !got;
    if (pthread_create(&m->looker, NULL, looker, m) != 0) {
        wr_maestro_close(m);
        return -1;
    }
    m->have_looker = 1;
    return 0;
}

/* The lost device's transfers cancelled and finished (a bounded number of
 * zero-timeout event rounds: a gone device completes them at once), its
 * handle closed and its context handed to the looker, which looks again. */
static void drop_device(wr_maestro *m)
{
    int ch, any, round;
    struct timeval zero = {0, 0};
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++)
        if (m->busy[ch])
            libusb_cancel_transfer(m->xfer[ch]);
    for (round = 0; round < DROP_ROUNDS; round++) {
        for (ch = any = 0; ch < WR_MAESTRO_CHANNELS; ch++)
            any |= m->busy[ch];
        if (!any || libusb_handle_events_timeout_completed(m->ctx, &zero, NULL) < 0)
            break;
    }
    memset(m->busy, 0, sizeof m->busy);
    /* a transfer keeps a reference to the device it was submitted to: free
     * them before the handle and its context go, take new ones */
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++) {
        libusb_free_transfer(m->xfer[ch]);
        m->xfer[ch] = libusb_alloc_transfer(0);
    }
    libusb_close(m->h);
    m->h = NULL;
    m->lost = 0;
}

void wr_maestro_poll(wr_maestro *m)
{
    struct timeval zero = {0, 0};
    if (!m->ctx)
        return;
    libusb_handle_events_timeout_completed(m->ctx, &zero, NULL);
    if (m->h && m->lost) {
        wr_say("Maestro: device gone; looking again\n");
        drop_device(m);
        pthread_mutex_lock(&m->mu); /* held only for moments by the looker */
        m->spent = m->ctx;
        m->want = 1;
        pthread_cond_signal(&m->cv);
        pthread_mutex_unlock(&m->mu);
        m->ctx = NULL;
    }
}

int wr_maestro_set(wr_maestro *m, int channel, uint16_t quarter_us)
{
    struct libusb_transfer *t;
    int r;
    if (channel < 0 || channel >= WR_MAESTRO_CHANNELS)
        return -1;
    if (!m->xfer[channel])
        return 0; /* not opened */
    if (!m->h)
        adopt(m);
    if (!m->h)
        return 0;
    if (m->busy[channel]) {
        m->skipped++;
        return 0;
    }
    t = m->xfer[channel];
    libusb_fill_control_setup(m->setup[channel], 0x40, REQ_SET_TARGET, quarter_us, (uint16_t)channel, 0);
    libusb_fill_control_transfer(t, m->h, m->setup[channel], done, m, 100);
    if ((r = libusb_submit_transfer(t)) != 0) {
        m->failed++;
        if (r == LIBUSB_ERROR_NO_DEVICE)
            m->lost = 1;
        return 0;
    }
    m->busy[channel] = 1;
    return 1;
}

int wr_maestro_present(const wr_maestro *m)
{
    return m->h != NULL;
}

void wr_maestro_close(wr_maestro *m)
{
    int ch;
    if (m->have_looker) {
        pthread_mutex_lock(&m->mu);
        m->stop = 1;
        pthread_cond_signal(&m->cv);
        pthread_mutex_unlock(&m->mu);
        pthread_join(m->looker, NULL);
        m->have_looker = 0;
    }
    if (m->h)
        drop_device(m);
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++)
        if (m->xfer[ch]) {
            libusb_free_transfer(m->xfer[ch]);
            m->xfer[ch] = NULL;
        }
    if (m->found_h)
        libusb_close(m->found_h);
    if (m->found_ctx)
        libusb_exit(m->found_ctx);
    if (m->spent)
        libusb_exit(m->spent);
    if (m->ctx)
        libusb_exit(m->ctx);
    m->ctx = m->found_ctx = m->spent = NULL;
    m->found_h = NULL;
    pthread_cond_destroy(&m->cv);
    pthread_mutex_destroy(&m->mu);
}

uint16_t wr_maestro_quarter_us(double deg, double min, double max, double us_min, double us_max)
{
    double f = max > min ? (deg - min) / (max - min) : 0, us;
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    us = us_min + f * (us_max - us_min);
    return (uint16_t)(us * 4 + 0.5);
}

/* --- the output bus --- */

static int maestro_wanted(const wr_config *cfg, const wr_output_args *args)
{
    (void)args;
    return cfg->maestro.enabled;
}

static int maestro_open(void *self, const wr_config *cfg, const wr_output_args *args, double now)
{
    (void)args;
    (void)now;
    if (wr_maestro_open((wr_maestro *)self, cfg->maestro.serial_timeout_ms) < 0) {
        wr_say("libusb could not start\n");
        return -1;
    }
    return 0;
}

static void maestro_poll(void *self)
{
    wr_maestro_poll((wr_maestro *)self);
}

static void maestro_send(void *self, const wr_step *s)
{
    const wr_channel_cfg *ch = s->cfg->ch;
    int k;
    for (k = 0; k < s->nch; k++)
        if (ch[k].maestro_channel >= 0)
            wr_maestro_set((wr_maestro *)self, ch[k].maestro_channel,
                           wr_maestro_quarter_us(s->out[k], ch[k].min, ch[k].max, ch[k].us_min, ch[k].us_max));
}

static void maestro_close(void *self)
{
    wr_maestro_close((wr_maestro *)self);
}

static void maestro_summary(void *self, FILE *out)
{
    const wr_maestro *m = (const wr_maestro *)self;
    fprintf(out, "; Maestro %lu targets sent, %lu skipped, %lu failed", m->sent, m->skipped, m->failed);
}

const wr_bus wr_maestro_bus = {"maestro", sizeof(wr_maestro), maestro_wanted, maestro_open, maestro_poll,
                               maestro_send, maestro_close, NULL, maestro_summary};
