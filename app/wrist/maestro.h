/* maestro.h - Pololu Maestro servo controllers over USB (libusb-1.0):
 * VID 0x1FFB, PIDs 0x0089 (Micro, 6 channels), 0x008A / 0x008B / 0x008C
 * (Mini 12 / 18 / 24).
 *
 * Targets go as SET_TARGET vendor control transfers (bmRequestType 0x40,
 * bRequest 0x85, wValue = target in quarter-microseconds, wIndex =
 * channel), submitted asynchronously: wr_maestro_set() never waits, and a
 * channel whose previous transfer is still in flight skips this frame (the
 * next frame carries a newer target anyway). An unplugged device is
 * noticed from the transfer status.
 *
 * Finding the device again is the looker's, a thread of its own: a fresh
 * libusb context per look (without udev, an old context's list can miss a
 * re-plugged device), the device list, libusb_open and the serial timeout's
 * synchronous control transfers all take as long as the bus and the
 * kernel's enumeration take (seconds, right after a re-plug). The frame
 * loop only takes the opened device when it is ready (a mutex it tries,
 * never waits for) and hands back the context it is done with (under the
 * same mutex, which the looker holds only between its calls into libusb),
 * so no step of the loop waits for USB. A thread rather than libusb's hotplug callbacks: those
 * need udev or netlink events the board's minimal root may not deliver, and
 * the open and the control transfers after the event would still block.
 *
 * The serial timeout (parameter 6 on the Micro, 34 on the Minis, units of
 * 10 ms; SET_TARGET restarts it) is set on open when asked: if hp_wrist
 * stops sending, the Maestro itself raises its serial-timeout error and
 * sends its servos to their configured error (home) positions. */
#ifndef WR_MAESTRO_H
#define WR_MAESTRO_H

#include <libusb.h>
#include <pthread.h>
#include <stdint.h>

#include "output.h"

#define WR_MAESTRO_VID 0x1ffb
#define WR_MAESTRO_CHANNELS 24

typedef struct {
    /* the frame loop's */
    libusb_context *ctx;             /* the open device's context; NULL with no device */
    libusb_device_handle *h;         /* NULL: no device */
    uint16_t pid;
    int serial_timeout_ms;
    int lost;                        /* a transfer saw the device go */
    struct libusb_transfer *xfer[WR_MAESTRO_CHANNELS];
    uint8_t setup[WR_MAESTRO_CHANNELS][LIBUSB_CONTROL_SETUP_SIZE];
    int busy[WR_MAESTRO_CHANNELS];
    unsigned long sent, skipped, failed;

    /* the looker's, under mu */
    pthread_t looker;
    int have_looker;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int stop;                        /* wr_maestro_close: end */
    int want;                        /* the frame loop has no device: look */
    libusb_context *found_ctx;       /* an opened device, ready for the frame loop */
    libusb_device_handle *found_h;
    uint16_t found_pid;
    libusb_context *spent;           /* a context the frame loop is done with: the looker ends it */
} wr_maestro;

/* Transfers, a first look for the device (its absence is not an error:
 * the looker goes on looking, 0.25 s then up to 1 s apart) and the looker.
 * 0, or -1 (libusb or the thread could not start; *m is then closed). */
int wr_maestro_open(wr_maestro *m, int serial_timeout_ms);

/* Queue SET_TARGET(channel, quarter_us) without blocking; with no device,
 * take the looker's if it has one ready. 1 submitted, 0 skipped (busy
 * channel, no device), -1 bad channel. */
int wr_maestro_set(wr_maestro *m, int channel, uint16_t quarter_us);

/* Complete finished transfers (zero timeout); a lost device is dropped and
 * the looker asked to look again. Never waits. */
void wr_maestro_poll(wr_maestro *m);

/* Whether the frame loop has a device open. */
int wr_maestro_present(const wr_maestro *m);

/* Stop the looker (it ends its look first: at most the bus's timeouts),
 * drop the device and free everything. */
void wr_maestro_close(wr_maestro *m);

/* Degrees in [min, max] to quarter-microseconds in [us_min, us_max]
 * (linear; either may be the larger). */
uint16_t wr_maestro_quarter_us(double deg, double min, double max, double us_min, double us_max);

/* As an output (output.h): wr_maestro_bus, [maestro]. */

#endif
