/* dynamixel.h - a chain of Dynamixel servos (Protocol 2.0, the X series'
 * control table: XC330 in the LEAP hand, XL330, XM430) on one USB serial
 * adapter, as an output bus ([dynamixel], docs/hp_wrist.md).
 *
 * Each step sends one Sync Write of every channel's Goal Position; at
 * read_hz a Sync Read of Present Position through Present Temperature
 * (15 bytes from address 132) follows it, and its status packets are
 * taken by the next steps' polls, never waited for. A status packet with
 * the alert bit brings a Read of that servo's Hardware Error Status.
 *
 * Torque: off until the first step with the deadman held and a confident
 * pose; then Profile Velocity (each channel's max_speed), the goal and
 * Torque Enable, so the servos move to where the ramped outputs are at no
 * more than the channels' speed limits. With release = off (the default)
 * the deadman's release and the exit turn torque off; with hold, the
 * servos keep their last goal.
 *
 * Faults: a servo that has not answered a read within timeout_ms is
 * missing, named once on stderr and in the status until it answers again
 * (then its torque is enabled again, as a servo that lost power has it
 * off); a hardware error is named with its bits; a status packet with a
 * bad CRC is counted and skipped; an adapter that goes (a write fails with
 * EIO, ENODEV, ...) is closed and reopened with backoff (0.25 s to 2 s),
 * its servos' torque enabled again then. None of this waits: writes are
 * non-blocking and a full queue drops the packet and counts it.
 *
 * The port: raw termios at the configured baud, VMIN 0, non-blocking,
 * and the adapter's low-latency mode (ASYNC_LOW_LATENCY: the FTDI driver's
 * 1 ms latency timer, instead of 16 ms) where the driver has it. */
#ifndef WR_DYNAMIXEL_H
#define WR_DYNAMIXEL_H

#include <stdint.h>

#include "dxl_proto.h"
#include "output.h"

#define WR_DXL_MAX_SERVOS WR_MAX_CHANNELS
#define WR_DXL_READ_ADDR WR_DXL_PRESENT_POSITION
#define WR_DXL_READ_LEN (WR_DXL_PRESENT_TEMPERATURE + 1 - WR_DXL_PRESENT_POSITION)

typedef struct {
    uint8_t id;
    int channel;                     /* the config's channel index */
    int answered;                    /* answered the read in flight */
    int missed;                      /* reads in a row without an answer */
    int missing;                     /* named as not answering */
    int have;                        /* position and temperature read at least once */
    double position_deg;             /* Present Position, as the channel's degrees */
    int temperature;                 /* degrees C */
    uint8_t status_error;            /* the last status packet's error byte */
    int hw_error;                    /* Hardware Error Status; -1 not read */
    int hw_due;                      /* a Read of it is due (the alert bit came) */
    int torque_due;                  /* answers again: its torque to be enabled again */
    int hw_named;                    /* the error was said */
} wr_dxl_servo;

typedef struct {
    int fd;                          /* -1: closed */
    char device[128];
    int baud;
    const wr_config *config;         /* the caller's, kept */
    const wr_dynamixel_cfg *cfg;
    int n;
    wr_dxl_servo s[WR_DXL_MAX_SERVOS];
    int torque;                      /* torque is on (as far as we told them) */
    int ever_enabled;                /* the first confident frame with the deadman held came */
    double next_read, read_sent;     /* the source's clock */
    int reading;                     /* a Sync Read in flight */
    double next_open, backoff;
    int warned;
    uint8_t rx[2048];
    size_t rxn;
    unsigned long writes, reads, status_ok, crc_errors, dropped, reopens;
    double write_us[256];            /* the last goal writes' time in write(), microseconds */
    unsigned long nwrite_us;
} wr_dxl;

/* Open the adapter (its absence is not an error: the bus retries) for the
 * channels of cfg with a dynamixel_id. 0, or -1 (no channel has an id:
 * said on stderr). */
int wr_dxl_open(wr_dxl *d, const wr_config *cfg, double now);

/* Take what the servos sent (never waits). */
void wr_dxl_poll(wr_dxl *d);

/* This step's goals, torque and reads (see above). */
void wr_dxl_send(wr_dxl *d, const wr_step *s);

/* Torque off (unless hold), then close. */
void wr_dxl_close(wr_dxl *d);

/* Degrees of a channel to its goal position (clamped to the turn). */
int32_t wr_dxl_goal(const wr_channel_cfg *ch, double deg, double units_per_turn);

/* max_speed (deg/s) to Profile Velocity (at least 1: 0 would be unlimited). */
uint32_t wr_dxl_profile_velocity(double deg_s, double unit_rpm);

#endif
