/* record.c - see record.h. */
#define _POSIX_C_SOURCE 200809L
#include "record.h"
#include "say.h"

#include <errno.h>
#include <math.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "handpose_stages.h"
#include "output.h"

#define MAGIC 0x52534848u
#define EVENT_MAGIC 0x45534848u
#define VERSION 2
static const uint8_t header[WR_REC_HEADER_SIZE] = {'H', 'P', 'S', 'E', 'S', 'S', '1', '\n', VERSION, 0, 0, 0,
                                                   HP_JOINTS, 0, 0, 0};

/* The header's version: 1 or 2, 0 when it is not a session log's. */
static int header_version(const uint8_t *b, size_t len)
{
    if (len < WR_REC_HEADER_SIZE || memcmp(b, header, 8) || b[9] || b[10] || b[11] || memcmp(b + 12, header + 12, 4))
        return 0;
    return b[8] == 1 || b[8] == 2 ? b[8] : 0;
}

static void p16(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static void p32(uint8_t *p, uint32_t v) { p16(p, v); p16(p + 2, v >> 16); }
static void p64(uint8_t *p, uint64_t v) { p32(p, (uint32_t)v); p32(p + 4, (uint32_t)(v >> 32)); }
static uint32_t g16(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8; }
static uint32_t g32(const uint8_t *p) { return g16(p) | g16(p + 2) << 16; }
static uint64_t g64(const uint8_t *p) { return (uint64_t)g32(p) | (uint64_t)g32(p + 4) << 32; }

enum {
    FIXED = 8 + 8 + 4 + 4 + 4 + 4 + 4 + 2 * HP_JOINTS, /* payload bytes before the commands */
    EXTRA = 2 + 2 * HP_JOINTS                          /* version 2's after them */
};

size_t wr_record_encode(const wr_record *rec, uint8_t *buf, size_t cap)
{
    int nch = rec->nch < 0 ? 0 : rec->nch > WR_REC_MAX_CHANNELS ? WR_REC_MAX_CHANNELS : rec->nch, k;
    size_t plen = FIXED + 2 * (size_t)nch + EXTRA, total = 8 + plen + 4;
    uint8_t *p = buf + 8;
    if (cap < total)
        return 0;
    p32(buf, MAGIC);
    p16(buf + 4, (uint32_t)plen);
    p16(buf + 6, 0);
    p64(p, (uint64_t)rec->t_capture_ns);
    p64(p + 8, (uint64_t)rec->t_command_ns);
    p32(p + 16, rec->frame);
    p[20] = rec->status;
    p[21] = rec->flags;
    p[22] = HP_JOINTS;
    p[23] = (uint8_t)nch;
    p32(p + 24, (uint32_t)rec->db_index);
    p32(p + 28, rec->e);
    p32(p + 32, rec->e_runner_up);
    for (k = 0; k < HP_JOINTS; k++)
        p16(p + 36 + 2 * k, (uint16_t)rec->pose[k]);
    for (k = 0; k < nch; k++)
        p16(p + FIXED + 2 * k, (uint16_t)rec->cmd[k]);
    p[FIXED + 2 * nch] = rec->calibration;
    p[FIXED + 2 * nch + 1] = 0;
    for (k = 0; k < HP_JOINTS; k++)
        p16(p + FIXED + 2 * nch + 2 + 2 * k, rec->spread[k]);
    p32(p + plen, hp_crc32(0, p, plen));
    return total;
}

long wr_record_decode(const uint8_t *buf, size_t len, wr_record *rec)
{
    size_t plen;
    const uint8_t *p = buf + 8;
    int k;
    if (len == 0)
        return 0;
    if (len < 8 || g32(buf) != MAGIC)
        return -1;
    plen = g16(buf + 4);
    if (plen < FIXED || len < 8 + plen + 4 || g32(p + plen) != hp_crc32(0, p, plen) || p[22] != HP_JOINTS ||
        (plen != FIXED + 2u * p[23] && plen != FIXED + 2u * p[23] + EXTRA) || p[23] > WR_REC_MAX_CHANNELS)
        return -1;
    rec->t_capture_ns = (int64_t)g64(p);
    rec->t_command_ns = (int64_t)g64(p + 8);
    rec->frame = g32(p + 16);
    rec->status = p[20];
    rec->flags = p[21];
    rec->nch = p[23];
    rec->db_index = (int32_t)g32(p + 24);
    rec->e = g32(p + 28);
    rec->e_runner_up = g32(p + 32);
    for (k = 0; k < HP_JOINTS; k++)
        rec->pose[k] = (int16_t)g16(p + 36 + 2 * k);
    for (k = 0; k < rec->nch; k++)
        rec->cmd[k] = (int16_t)g16(p + FIXED + 2 * k);
    rec->v2 = plen == FIXED + 2u * p[23] + EXTRA;
    if (rec->v2 && p[FIXED + 2 * p[23] + 1]) /* written 0: another value is not a record of this version */
        return -1;
    rec->calibration = rec->v2 ? p[FIXED + 2 * rec->nch] : 0;
    for (k = 0; k < HP_JOINTS; k++)
        rec->spread[k] = rec->v2 ? (uint16_t)g16(p + FIXED + 2 * rec->nch + 2 + 2 * k) : 0;
    return (long)(8 + plen + 4);
}

size_t wr_event_encode(const wr_event *ev, uint8_t *buf, size_t cap)
{
    size_t n = strnlen(ev->text, WR_EVENT_MAX), plen = 8 + n, total = 8 + plen + 4;
    if (cap < total)
        return 0;
    p32(buf, EVENT_MAGIC);
    p16(buf + 4, (uint32_t)plen);
    p16(buf + 6, 0);
    p64(buf + 8, (uint64_t)ev->t_ns);
    memcpy(buf + 16, ev->text, n);
    p32(buf + 8 + plen, hp_crc32(0, buf + 8, plen));
    return total;
}

long wr_event_decode(const uint8_t *buf, size_t len, wr_event *ev)
{
    size_t plen, n;
    if (len < 8 || g32(buf) != EVENT_MAGIC)
        return -1;
    plen = g16(buf + 4);
    if (plen < 8 || plen > 8 + WR_EVENT_MAX || len < 8 + plen + 4 || g32(buf + 8 + plen) != hp_crc32(0, buf + 8, plen))
        return -1;
    n = plen - 8;
    ev->t_ns = (int64_t)g64(buf + 8);
    memcpy(ev->text, buf + 16, n);
    ev->text[n] = 0;
    if (memchr(ev->text, 0, n)) /* a NUL inside: not our text */
        return -1;
    return (long)(8 + plen + 4);
}

/* The next record or event at b: its bytes, 0 at the end, -1 damaged; *is_event says which. */
static long next_item(const uint8_t *b, size_t len, wr_record *rec, wr_event *ev, int *is_event)
{
    long n = wr_record_decode(b, len, rec);
    *is_event = 0;
    if (n >= 0)
        return n;
    *is_event = 1;
    return wr_event_decode(b, len, ev);
}

/* The whole file in memory (a session log of hours is tens of MB). */
static uint8_t *slurp(int fd, size_t *len)
{
    struct stat sb;
    uint8_t *b;
    size_t got = 0;
    if (fstat(fd, &sb) < 0)
        return NULL;
    if (!(b = (uint8_t *)malloc((size_t)sb.st_size + 1)))
        return NULL;
    while (got < (size_t)sb.st_size) {
        ssize_t n = pread(fd, b + got, (size_t)sb.st_size - got, (off_t)got);
        if (n <= 0)
            break;
        got += (size_t)n;
    }
    *len = got;
    return b;
}

/* Bytes of valid header, records and events at the start of b; *count
 * the frame records among them. */
static size_t valid_prefix(const uint8_t *b, size_t len, long *count)
{
    size_t off = WR_REC_HEADER_SIZE;
    wr_record rec;
    wr_event ev;
    long n;
    int is_event;
    *count = 0;
    if (!header_version(b, len))
        return 0;
    while ((n = next_item(b + off, len - off, &rec, &ev, &is_event)) > 0) {
        off += (size_t)n;
        *count += !is_event;
    }
    return off;
}

static void *sync_loop(void *arg)
{
    wr_recorder *r = (wr_recorder *)arg;
    pthread_mutex_lock(&r->mu);
    while (!r->stop) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_sec += 1;
        pthread_cond_timedwait(&r->cv, &r->mu, &ts);
        {
            unsigned long w = r->written; /* what this sync covers: written before it starts */
            int ok;
            pthread_mutex_unlock(&r->mu);
            ok = fdatasync(r->fd) == 0;
            pthread_mutex_lock(&r->mu);
            if (ok)
                r->synced = w;
        }
    }
    pthread_mutex_unlock(&r->mu);
    return NULL;
}

int wr_recorder_open(wr_recorder *r, const char *path, char *err, size_t errlen)
{
    size_t len = 0, keep;
    uint8_t *b, b0[WR_REC_HEADER_SIZE] = {0};
    long count;
    memset(r, 0, sizeof *r);
    if ((r->fd = open(path, O_RDWR | O_CREAT, 0644)) < 0) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    if (!(b = slurp(r->fd, &len))) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        close(r->fd);
        return -1;
    }
    keep = valid_prefix(b, len, &count);
    memcpy(b0, b, len < sizeof b0 ? len : sizeof b0);
    free(b);
    r->existing = count > 0 ? (unsigned long)count : 0;
    if (len > 0 && keep == 0) { /* something else: never overwrite it */
        snprintf(err, errlen, "%s: exists and is not a session log", path);
        close(r->fd);
        return -1;
    }
    if (keep > 0 && header_version(b0, len) != VERSION) {
        snprintf(err, errlen, "%s: a version 1 session log (hp_wrist now writes version 2: record into a new file; "
                              "--replay still reads this one)", path);
        close(r->fd);
        return -1;
    }
    if (len == 0 && write(r->fd, header, sizeof header) != (ssize_t)sizeof header) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        close(r->fd);
        return -1;
    }
    if (len > keep) {
        wr_say("%s: cutting a damaged tail of %zu bytes after %ld records\n", path, len - keep,
                count);
        if (ftruncate(r->fd, (off_t)keep) < 0) {
            snprintf(err, errlen, "%s: %s", path, strerror(errno));
            close(r->fd);
            return -1;
        }
    }
    if (lseek(r->fd, 0, SEEK_END) < 0) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        close(r->fd);
        return -1;
    }
    pthread_mutex_init(&r->mu, NULL);
    pthread_mutex_init(&r->wmu, NULL);
    pthread_cond_init(&r->cv, NULL);
    r->have_thread = pthread_create(&r->syncer, NULL, sync_loop, r) == 0;
    return 0;
}

/* One item in one write(), under the write lock; a short write undone. 0 or -1. */
static int put_item(wr_recorder *r, const uint8_t *buf, size_t n)
{
    ssize_t w;
    pthread_mutex_lock(&r->wmu);
    w = n ? write(r->fd, buf, n) : -1;
    if (w > 0 && w != (ssize_t)n) /* a short write leaves a cut record: undo it, so later records stay readable */
        if (ftruncate(r->fd, lseek(r->fd, 0, SEEK_CUR) - w) == 0)
            lseek(r->fd, 0, SEEK_END);
    pthread_mutex_unlock(&r->wmu);
    return w == (ssize_t)n ? 0 : -1;
}

int wr_recorder_event(wr_recorder *r, const char *text)
{
    uint8_t buf[8 + 8 + WR_EVENT_MAX + 4];
    wr_event ev;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    ev.t_ns = (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
    snprintf(ev.text, sizeof ev.text, "%s", text);
    return put_item(r, buf, wr_event_encode(&ev, buf, sizeof buf));
}

int wr_recorder_write(wr_recorder *r, const wr_record *rec)
{
    uint8_t buf[8 + FIXED + 2 * WR_REC_MAX_CHANNELS + EXTRA + 4];
    size_t n = wr_record_encode(rec, buf, sizeof buf);
    if (put_item(r, buf, n) == 0) {
        if (r->have_thread) /* the syncer reads it */
            pthread_mutex_lock(&r->mu);
        r->written++;
        if (r->have_thread)
            pthread_mutex_unlock(&r->mu);
        return 0;
    }
    r->failed++;
    return -1;
}

void wr_recorder_counts(wr_recorder *r, unsigned long *records, unsigned long *on_disk)
{
    if (r->have_thread)
        pthread_mutex_lock(&r->mu);
    *records = r->existing + r->written;
    *on_disk = r->existing + r->synced;
    if (r->have_thread)
        pthread_mutex_unlock(&r->mu);
}

void wr_recorder_close(wr_recorder *r)
{
    if (r->fd < 0)
        return;
    if (r->have_thread) {
        pthread_mutex_lock(&r->mu);
        r->stop = 1;
        pthread_cond_signal(&r->cv);
        pthread_mutex_unlock(&r->mu);
        pthread_join(r->syncer, NULL);
    }
    fdatasync(r->fd);
    close(r->fd);
    r->fd = -1;
    pthread_mutex_destroy(&r->mu);
    pthread_mutex_destroy(&r->wmu);
    pthread_cond_destroy(&r->cv);
}

long wr_record_replay(const char *path, FILE *out, const char *const *channel_names)
{
    int fd = open(path, O_RDONLY), k;
    size_t len = 0, off = WR_REC_HEADER_SIZE;
    uint8_t *b;
    wr_record rec;
    wr_event ev;
    long n, count = 0, events = 0;
    int nch_header = -1, named, is_event;
    if (fd < 0)
        return -1;
    b = slurp(fd, &len);
    close(fd);
    if (!b)
        return -1;
    if (!header_version(b, len)) {
        free(b);
        errno = EINVAL;
        return -1;
    }
    while ((n = next_item(b + off, len - off, &rec, &ev, &is_event)) > 0) {
        if (is_event) {
            off += (size_t)n;
            events++;
            continue;
        }
        if (nch_header < 0) {
            nch_header = rec.nch;
            fprintf(out, "t_capture_s,t_command_s,latency_ms,frame,status,flags,db_index,score,runner_up_score");
            for (k = 0; k < HP_JOINTS; k++)
                fprintf(out, ",%s", hp_joint_names[k]);
            for (k = 0, named = channel_names != NULL; k < rec.nch; k++) {
                named = named && channel_names[k]; /* the names end at the first NULL */
                if (named)
                    fprintf(out, ",%s", channel_names[k]);
                else
                    fprintf(out, ",ch%d", k);
            }
            fputc('\n', out);
        }
        fprintf(out, "%.6f,%.6f,%.3f,%u,%s,%u,%d,%u,%u", (double)rec.t_capture_ns / 1e9,
                (double)rec.t_command_ns / 1e9, (double)(rec.t_command_ns - rec.t_capture_ns) / 1e6, rec.frame,
                wr_status_name(rec.status), rec.flags, rec.db_index, rec.e, rec.e_runner_up);
        for (k = 0; k < HP_JOINTS; k++)
            if (rec.status == WR_STATUS_OK || rec.status == WR_STATUS_LOW_CONFIDENCE)
                fprintf(out, ",%.2f", rec.pose[k] / 100.0);
            else
                fputc(',', out);
        for (k = 0; k < rec.nch; k++)
            fprintf(out, ",%.2f", rec.cmd[k] / 100.0);
        fputc('\n', out);
        off += (size_t)n;
        count++;
    }
    if (n < 0)
        wr_say("%s: damaged or cut record at byte %zu after %ld good ones; %zu bytes ignored\n",
                path, off, count, len - off);
    if (events)
        wr_say("%s: %ld event records (messages) not in the CSV\n", path, events);
    free(b);
    return count;
}

/* --- the output bus: one record per frame --- */

static int record_wanted(const wr_config *cfg, const wr_output_args *args)
{
    (void)cfg;
    return args->record != NULL;
}

/* hp_wrist's messages into the log as events */
static void say_into_log(void *self, const char *text)
{
    wr_recorder_event((wr_recorder *)self, text);
}

static int record_open(void *self, const wr_config *cfg, const wr_output_args *args, double now)
{
    char err[600];
    (void)cfg;
    (void)now;
    if (wr_recorder_open((wr_recorder *)self, args->record, err, sizeof err) < 0) {
        wr_say("%s\n", err);
        return -1;
    }
    wr_say_sink(say_into_log, self);
    return 0;
}

static void record_poll(void *self)
{
    (void)self;
}

static uint32_t sat32(uint64_t v)
{
    return v > 0xffffffffu ? 0xffffffffu : (uint32_t)v;
}

static void record_send(void *self, const wr_step *s)
{
    wr_record r;
    int k;
    if (!s->have_frame)
        return;
    memset(&r, 0, sizeof r);
    r.t_capture_ns = (int64_t)llround(s->t_capture * 1e9);
    r.t_command_ns = (int64_t)llround((s->t_capture + s->lat_s) * 1e9);
    r.frame = s->frames - 1;
    r.status = (uint8_t)s->status;
    r.flags = s->flags;
    r.db_index = s->have_pose ? s->match->index : -1;
    r.e = s->have_pose ? sat32(s->match->e_q8 >> 8) : 0;
    r.e_runner_up = s->have_pose ? sat32(s->match->runner_up_e_q8 >> 8) : 0;
    for (k = 0; k < HP_JOINTS; k++)
        r.pose[k] = s->have_pose ? wr_can_cdeg(s->pose[k]) : 0;
    r.nch = s->nch < WR_REC_MAX_CHANNELS ? s->nch : WR_REC_MAX_CHANNELS;
    memcpy(r.cmd, s->cmd, sizeof(int16_t) * (size_t)r.nch);
    r.calibration = (uint8_t)s->cal;
    for (k = 0; k < HP_JOINTS; k++)
        r.spread[k] = (uint16_t)(!s->have_pose || s->est->spread_cdeg[k] < 0 ? 0
                                 : s->est->spread_cdeg[k] > 65535 ? 65535 : s->est->spread_cdeg[k]);
    wr_recorder_write((wr_recorder *)self, &r);
}

static void record_close(void *self)
{
    wr_say_sink(NULL, NULL);
    wr_recorder_close((wr_recorder *)self);
}

/* the log's records, and how many a power cut cannot take */
static void record_status_json(void *self, json_line *jl)
{
    unsigned long records, on_disk;
    wr_recorder_counts((wr_recorder *)self, &records, &on_disk);
    jl_printf(jl, ",\"log\":{\"records\":%lu,\"on_disk\":%lu}", records, on_disk);
}

static void record_summary(void *self, FILE *out)
{
    const wr_recorder *r = (const wr_recorder *)self;
    fprintf(out, "; session log %lu records written, %lu failed", r->written, r->failed);
}

const wr_bus wr_record_bus = {"record", sizeof(wr_recorder), record_wanted, record_open, record_poll, record_send,
                              record_close, record_status_json, record_summary};
