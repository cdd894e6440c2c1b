/* can_out.h - sending hp_wrist's CAN frames: a SocketCAN raw socket
 * (non-blocking: a full queue drops the frame and counts it, never waits),
 * bus-off and restarts followed from the controller's error frames, and a
 * lost interface reopened with backoff; optionally a candump -l log file
 * of every frame (for tests and records). */
#ifndef WR_CAN_OUT_H
#define WR_CAN_OUT_H

#include <stdio.h>

#include "can_proto.h"
#include "output.h"

typedef struct {
    int fd;                          /* -1: closed */
    char iface[16];
    int bus_off;                     /* the controller reported bus-off */
    double next_try;                 /* when to reopen after a failure */
    double backoff;
    unsigned long sent, dropped;
    int warned;                      /* one log line per outage */
    FILE *log;                       /* candump -l log, or NULL */
    uint8_t seq;                     /* the next status frame's sequence number */
} wr_can;

/* Open iface (may fail: wr_can_send retries later); log_path (or NULL)
 * receives every frame. 0, or -1 with errno set (the log could not be
 * opened; the socket failing is not an error here). */
int wr_can_open(wr_can *c, const char *iface, const char *log_path, double now);

/* Send n frames without blocking; now (seconds) paces reopening. Returns
 * how many went out on the socket. */
int wr_can_send(wr_can *c, const wr_can_frame *f, int n, double now, double wall);

/* Read pending error frames (bus-off, restarted). */
void wr_can_poll(wr_can *c);

void wr_can_close(wr_can *c);

/* As an output (output.h): wr_can_bus, [can] and --can-log. */

#endif
