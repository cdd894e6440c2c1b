/* maestro.c - see maestro.h. */
#include "maestro.h"

#include <stdio.h>
#include <string.h>

enum { REQ_GET_PARAMETER = 0x81, REQ_SET_PARAMETER = 0x82, REQ_SET_TARGET = 0x85 };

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
static void set_serial_timeout(wr_maestro *m)
{
    uint16_t param = m->pid == 0x0089 ? 6 : 34, want = (uint16_t)(m->serial_timeout_ms / 10), have = 0;
    uint8_t b[2] = {0, 0};
    int r = libusb_control_transfer(m->h, 0xc0, REQ_GET_PARAMETER, 0, param, b, 2, 100);
    if (r == 2)
        have = (uint16_t)(b[0] | b[1] << 8);
    if (r == 2 && have == want)
        return;
    r = libusb_control_transfer(m->h, 0x40, REQ_SET_PARAMETER, want, (uint16_t)(2u << 8 | param), NULL, 0, 100);
    if (r < 0)
        fprintf(stderr, "hp_wrist: Maestro: setting the serial timeout failed: %s\n", libusb_error_name(r));
}

static void find(wr_maestro *m, double now)
{
    libusb_device **list;
    ssize_t n, k;
    int r = LIBUSB_ERROR_NOT_FOUND;
    m->next_try = now + m->backoff; /* a look is cheap (a device list): at most 1 s apart */
    m->backoff = m->backoff < 0.5 ? 2 * m->backoff : 1.0;
    if (m->warned) {
        /* not found last time: start libusb again, which rescans the bus
         * (without udev, libusb's own list can miss a re-plugged device) */
        libusb_exit(m->ctx);
        if (libusb_init(&m->ctx) != 0) {
            m->ctx = NULL; /* wr_maestro_set() tries again */
            return;
        }
    }
    if ((n = libusb_get_device_list(m->ctx, &list)) < 0)
        return;
    for (k = 0; k < n; k++) {
        struct libusb_device_descriptor d;
        if (libusb_get_device_descriptor(list[k], &d) != 0 || !is_maestro(d.idVendor, d.idProduct))
            continue;
        if ((r = libusb_open(list[k], &m->h)) == 0) {
            m->pid = d.idProduct;
            break;
        }
    }
    libusb_free_device_list(list, 1);
    if (!m->h) {
        if (!m->warned)
            fprintf(stderr, "hp_wrist: Maestro: %s; looking again\n",
                    r == LIBUSB_ERROR_NOT_FOUND ? "no device" : libusb_error_name(r));
        m->warned = 1;
        return;
    }
    fprintf(stderr, "hp_wrist: Maestro %04x:%04x open\n", WR_MAESTRO_VID, m->pid);
    m->warned = 0;
    m->lost = 0;
    m->backoff = 0.25;
    if (m->serial_timeout_ms > 0)
        set_serial_timeout(m);
}

int wr_maestro_open(wr_maestro *m, int serial_timeout_ms, double now)
{
    int ch;
    memset(m, 0, sizeof *m);
    m->serial_timeout_ms = serial_timeout_ms;
    m->backoff = 0.25;
    if (libusb_init(&m->ctx) != 0)
        return -1;
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++)
        if (!(m->xfer[ch] = libusb_alloc_transfer(0))) {
            wr_maestro_close(m);
            return -1;
        }
    find(m, now);
    return 0;
}

static void drop_device(wr_maestro *m)
{
    int ch, any;
    struct timeval zero = {0, 0};
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++)
        if (m->busy[ch])
            libusb_cancel_transfer(m->xfer[ch]);
    do { /* transfers must finish before the handle goes */
        any = 0;
        for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++)
            any |= m->busy[ch];
        if (any && libusb_handle_events_timeout_completed(m->ctx, &zero, NULL) < 0)
            break;
    } while (any);
    memset(m->busy, 0, sizeof m->busy);
    /* a transfer keeps a reference to the device it was submitted to: free
     * them before the handle (and maybe the context) goes, take new ones */
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++) {
        libusb_free_transfer(m->xfer[ch]);
        m->xfer[ch] = libusb_alloc_transfer(0);
    }
    libusb_close(m->h);
    m->h = NULL;
    m->lost = 0;
    m->next_try = 0; /* look again at once, then back off */
}

void wr_maestro_poll(wr_maestro *m)
{
    struct timeval zero = {0, 0};
    if (!m->ctx)
        return;
    libusb_handle_events_timeout_completed(m->ctx, &zero, NULL);
    if (m->h && m->lost) {
        fprintf(stderr, "hp_wrist: Maestro: device gone; looking again\n");
        m->warned = 1;
        drop_device(m);
    }
}

int wr_maestro_set(wr_maestro *m, int channel, uint16_t quarter_us, double now)
{
    struct libusb_transfer *t;
    int r;
    if (channel < 0 || channel >= WR_MAESTRO_CHANNELS)
        return -1;
    if (!m->xfer[channel])
        return 0; /* not opened */
    if (!m->h) {
        if (now < m->next_try)
            return 0;
        if (!m->ctx && libusb_init(&m->ctx) != 0) { /* a restart of libusb failed: again later */
            m->ctx = NULL;
            m->next_try = now + 1.0;
            return 0;
        }
        find(m, now);
        if (!m->h)
            return 0;
    }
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
    if (m->h)
        drop_device(m);
    for (ch = 0; ch < WR_MAESTRO_CHANNELS; ch++)
        if (m->xfer[ch]) {
            libusb_free_transfer(m->xfer[ch]);
            m->xfer[ch] = NULL;
        }
    if (m->ctx)
        libusb_exit(m->ctx);
    m->ctx = NULL;
}

uint16_t wr_maestro_quarter_us(double deg, double min, double max, double us_min, double us_max)
{
    double f = max > min ? (deg - min) / (max - min) : 0, us;
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    us = us_min + f * (us_max - us_min);
    return (uint16_t)(us * 4 + 0.5);
}
