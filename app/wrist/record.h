/* record.h - the session log (hp_wrist --record FILE, docs/session-log.md).
 *
 * File: an 16-byte header ("HPSESS1\n", u32 version 2, u32 joint count 20),
 * then one record per frame, and an event record per message, appended:
 *   u32 magic 0x52534848 ("HHSR", a frame) or 0x45534848 ("HHSE", an
 *   event), u16 payload bytes, u16 0, payload, u32 CRC-32 (IEEE, as zlib)
 *   of the payload.
 * An event's payload: i64 time (ns, CLOCK_MONOTONIC), then its text
 * (UTF-8, no NUL, at most WR_EVENT_MAX bytes): what hp_wrist said on stderr
 * (say.h) while recording. Version 1 files (frames only, without the
 * calibration byte and the spreads) are read too, never appended to.
 * Payload (little-endian): i64 capture time and i64 command time (ns,
 * CLOCK_MONOTONIC), u32 frame, u8 status (wr_status: 0 ok, 1 no hand, 2
 * low confidence, 3 camera lost, 4 calibrating), u8 flags (the CAN status flags), u8 joint
 * count (20), u8 channel count, i32 database index (-1 none), u32 E and u32
 * runner-up E (whole units, saturated), 20 x i16 pose (0.01 deg), then per
 * channel i16 command (0.01 deg); version 2 then u8 calibration state
 * (wr_cal_state), u8 0 (another value: refused), 20 x u16 spread (0.01 deg, saturated).
 *
 * Each record is one write() (to the page cache: it does not wait for the
 * disk); a thread calls fdatasync() once a second, so a power cut loses at
 * most the last second, and a crash nothing. A record cut short is found
 * by its length or CRC: on reopening the file for appending, such a tail is
 * cut off first, so the records before it stay readable. */
#ifndef WR_RECORD_H
#define WR_RECORD_H

#include <pthread.h>
#include <stdint.h>
#include <stdio.h>

#include "handpose.h"

#define WR_REC_MAX_CHANNELS 32

#include "status.h"

typedef struct {
    int64_t t_capture_ns, t_command_ns;
    uint32_t frame;
    uint8_t status, flags;
    int32_t db_index;
    uint32_t e, e_runner_up;
    int16_t pose[HP_JOINTS];
    int nch;
    int16_t cmd[WR_REC_MAX_CHANNELS];
    int v2;                          /* decoded: the record has the two fields below (version 2) */
    uint8_t calibration;             /* wr_cal_state */
    uint16_t spread[HP_JOINTS];      /* 0.01 deg */
} wr_record;

#define WR_EVENT_MAX 400

typedef struct {
    int64_t t_ns;                    /* CLOCK_MONOTONIC */
    char text[WR_EVENT_MAX + 1];
} wr_event;

typedef struct {
    int fd;
    pthread_t syncer;
    pthread_mutex_t mu;
    pthread_mutex_t wmu;             /* one write at a time: frames from the loop, events from any thread */
    pthread_cond_t cv;
    int stop, have_thread;
    unsigned long existing;          /* records the file held when opened (after a damaged tail was cut) */
    unsigned long written, failed;   /* records this recorder wrote, and could not */
    unsigned long synced;            /* of those written, how many a completed fdatasync covers */
} wr_recorder;

/* Open (create, or append to after cutting a damaged tail) and start the
 * once-a-second sync. 0, or -1 with a message in err. */
int wr_recorder_open(wr_recorder *r, const char *path, char *err, size_t errlen);

/* Append one record (one write; never waits for the disk). 0 or -1. */
int wr_recorder_write(wr_recorder *r, const wr_record *rec);

/* Append an event record: text (cut at WR_EVENT_MAX bytes) at the
 * monotonic clock's now. From any thread. 0 or -1. */
int wr_recorder_event(wr_recorder *r, const char *text);

/* The log's records (existing + written) and how many of them are on the
 * disk for certain (existing + synced: a power cut loses none of those). */
void wr_recorder_counts(wr_recorder *r, unsigned long *records, unsigned long *on_disk);

/* Stop the thread, sync and close. */
void wr_recorder_close(wr_recorder *r);

/* Encode / decode one record; encode returns the bytes written to buf
 * (cap >= 16 + 76 + 2 * 32), decode the bytes consumed, 0 at a clean end of
 * data, -1 for a damaged or cut record. */
size_t wr_record_encode(const wr_record *rec, uint8_t *buf, size_t cap);
long wr_record_decode(const uint8_t *buf, size_t len, wr_record *rec);

/* The same for an event record (cap >= 16 + 8 + WR_EVENT_MAX). */
size_t wr_event_encode(const wr_event *ev, uint8_t *buf, size_t cap);
long wr_event_decode(const uint8_t *buf, size_t len, wr_event *ev);

/* Replay a log to CSV on out. channel_names: NULL, or the channels' names
 * in order, ending at the first NULL (channels past it are ch<k>); read
 * only up to the log's channel count. Returns the records written, or -1
 * when the file cannot be read or is not a session log; a damaged tail is
 * reported on stderr and ends the replay. Event records are skipped (their
 * count said on stderr). */
long wr_record_replay(const char *path, FILE *out, const char *const *channel_names);

#define WR_REC_HEADER_SIZE 16

#endif
