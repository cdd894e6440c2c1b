/* output.h - hp_wrist's output buses behind one interface.
 *
 * Every loop the app fills a wr_step (what this step commands and why) and
 * hands it to each open output in turn: poll (take what the bus has to
 * say: error frames, finished transfers, status packets), then send. A
 * bus is a table (wr_bus) of those calls plus open, close and its status
 * for the JSON line and the summary; a new bus is one file with its table
 * and one line in wr_buses[] (output.c). No call may block the loop: a
 * bus that cannot send now drops or skips, counts it, and sends the next
 * step's newer commands.
 *
 * Ownership: wr_outputs_open allocates each bus's state and
 * wr_outputs_close frees it; a step and everything it points to are the
 * app's and live only for the call. */
#ifndef WR_OUTPUT_H
#define WR_OUTPUT_H

#include <stdint.h>
#include <stdio.h>

#include "../json_line.h"
#include "can_proto.h"
#include "config.h"
#include "record.h"
#include "retarget.h"

#define WR_MAX_OUTPUTS 8

struct wr_output;

/* One step's commands and what they came from. */
typedef struct {
    const wr_config *cfg;
    double now;                      /* the source's clock, seconds (paces reconnects) */
    double wall;                     /* CLOCK_REALTIME, seconds (logs' time stamps) */
    int have_frame;                  /* a frame came this step (else a heartbeat or the exit ramp) */
    uint32_t frames;                 /* frames so far; this step's frame is number frames - 1 */
    double t_capture;                /* its capture time (the source's clock) */
    double lat_s;                    /* from capture (or processing start) to this step's commands */
    uint8_t flags;                   /* WR_FLAG_* (can_proto.h) */
    wr_status status;                /* the frame's */
    wr_cal_state cal;
    int nch;
    double out[WR_MAX_CHANNELS];     /* each channel's output, degrees */
    int16_t cmd[WR_MAX_CHANNELS];    /* the same in 0.01 degree (wr_can_cdeg) */
    int have_pose;                   /* the frame gave a pose: est, match, pose are its */
    const hp_pose *est;
    const hp_match *match;
    const double *pose;              /* HP_JOINTS angles, degrees */
    const hp_robot *robot;           /* with [robot]: the database's robot, else NULL */
    const hp_bitmap64 *silhouette;   /* the frame's 64x64 silhouette */
    const struct wr_output *outputs; /* every open output (their status for the JSON line) */
    int nout;
} wr_step;

/* What the command line adds to the config. */
typedef struct {
    const char *can_log;             /* --can-log FILE, or NULL */
    const char *json;                /* --json TARGET, or NULL */
    const char *record;              /* --record FILE, or NULL */
} wr_output_args;

typedef struct {
    const char *name;                /* "can", "maestro", ... */
    size_t size;                     /* bytes of its state */
    /* whether this config and command line use the bus */
    int (*wanted)(const wr_config *cfg, const wr_output_args *args);
    /* self: size zeroed bytes. 0, or -1 with a message on stderr (self is then closed) */
    int (*open)(void *self, const wr_config *cfg, const wr_output_args *args, double now);
    void (*poll)(void *self);        /* never waits */
    void (*send)(void *self, const wr_step *s); /* never waits */
    void (*close)(void *self);
    /* NULL, or its status as ,"name":{...} into the JSON line */
    void (*status_json)(void *self, json_line *jl);
    /* NULL, or "; its figures" onto the summary line */
    void (*summary)(void *self, FILE *out);
} wr_bus;

typedef struct wr_output {
    const wr_bus *bus;
    void *self;
    int owned;                       /* self allocated by wr_outputs_open */
} wr_output;

/* Every bus, in the order a step reaches them. NULL-terminated. */
extern const wr_bus *const wr_buses[];

extern const wr_bus wr_can_bus, wr_maestro_bus, wr_dynamixel_bus, wr_json_bus, wr_record_bus;

/* Open every bus the config and args want, into out[] (WR_MAX_OUTPUTS);
 * *n of them open. 0, or -1 (reported; the ones that did open are closed). */
int wr_outputs_open(wr_output *out, int *n, const wr_config *cfg, const wr_output_args *args, double now);

/* One bus into out[*n] (tests: a bus with a state the caller set up). */
int wr_outputs_add(wr_output *out, int *n, const wr_bus *bus, void *self);

/* Poll then send, each output in order. */
void wr_outputs_send(const wr_output *out, int n, const wr_step *s);

/* Poll every output (at exit: let the last commands go out). */
void wr_outputs_poll(const wr_output *out, int n);

/* Close in reverse order and free what wr_outputs_open allocated. */
void wr_outputs_close(wr_output *out, int *n);

/* The summary's part of every output. */
void wr_outputs_summary(const wr_output *out, int n, FILE *f);

#endif
