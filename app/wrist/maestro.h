/* maestro.h - Pololu Maestro servo controllers over USB (libusb-1.0):
 * VID 0x1FFB, PIDs 0x0089 (Micro, 6 channels), 0x008A / 0x008B / 0x008C
 * (Mini 12 / 18 / 24).
 *
 * Targets go as SET_TARGET vendor control transfers (bmRequestType 0x40,
 * bRequest 0x85, wValue = target in quarter-microseconds, wIndex =
 * channel), submitted asynchronously: wr_maestro_set() never waits, and a
 * channel whose previous transfer is still in flight skips this frame (the
 * next frame carries a newer target anyway). An unplugged device is
 * noticed from the transfer status and looked for again with backoff.
 *
 * The serial timeout (parameter 6 on the Micro, 34 on the Minis, units of
 * 10 ms; SET_TARGET restarts it) is set on open when asked: if hp_wrist
 * stops sending, the Maestro itself raises its serial-timeout error and
 * sends its servos to their configured error (home) positions. */
#ifndef WR_MAESTRO_H
#define WR_MAESTRO_H

#include <libusb.h>
#include <stdint.h>

#define WR_MAESTRO_VID 0x1ffb
#define WR_MAESTRO_CHANNELS 24

typedef struct {
    libusb_context *ctx;
    libusb_device_handle *h;         /* NULL: no device */
    uint16_t pid;
    int serial_timeout_ms;
    int lost;                        /* a transfer saw the device go */
    double next_try, backoff;
    int warned;
    struct libusb_transfer *xfer[WR_MAESTRO_CHANNELS];
    uint8_t setup[WR_MAESTRO_CHANNELS][LIBUSB_CONTROL_SETUP_SIZE];
    int busy[WR_MAESTRO_CHANNELS];
    unsigned long sent, skipped, failed;
} wr_maestro;

/* libusb context, transfers, and a first look for the device (its absence
 * is not an error: wr_maestro_set() looks again). 0, or -1 (libusb could
 * not start). */
int wr_maestro_open(wr_maestro *m, int serial_timeout_ms, double now);

/* Queue SET_TARGET(channel, quarter_us) without blocking. 1 submitted,
 * 0 skipped (busy channel, no device), -1 bad channel. */
int wr_maestro_set(wr_maestro *m, int channel, uint16_t quarter_us, double now);

/* Complete finished transfers (zero timeout) and drop a lost device. */
void wr_maestro_poll(wr_maestro *m);

/* Whether a device is open. */
int wr_maestro_present(const wr_maestro *m);

void wr_maestro_close(wr_maestro *m);

/* Degrees in [min, max] to quarter-microseconds in [us_min, us_max]
 * (linear; either may be the larger). */
uint16_t wr_maestro_quarter_us(double deg, double min, double max, double us_min, double us_max);

#endif
