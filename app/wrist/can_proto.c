/* can_proto.c - see can_proto.h. */
#include "can_proto.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

int16_t wr_can_cdeg(double deg)
{
    double c = deg * 100;
    if (!(c == c))
        return WR_CAN_NO_CHANNEL;
    c = c < 0 ? ceil(c - 0.5) : floor(c + 0.5);
    return (int16_t)(c > 32767 ? 32767 : c < -32767 ? -32767 : c); /* -32768 means "no channel" */
}

int wr_can_encode(uint32_t base_id, const wr_can_status *st, const int16_t *slot_cdeg, int nslots,
                  wr_can_frame *out)
{
    int nf = (nslots + 3) / 4, k, s;
    uint32_t lat = st->latency_us / 100;
    if (nslots < 0 || nslots > WR_CAN_MAX_SLOTS || base_id + (uint32_t)nf > 0x7ff)
        return -1;
    memset(out, 0, (size_t)(1 + nf) * sizeof *out);
    out[0].id = base_id;
    out[0].len = 8;
    out[0].data[0] = st->seq;
    out[0].data[1] = st->flags;
    put16(out[0].data + 2, (uint16_t)(lat > 0xffff ? 0xffff : lat));
    out[0].data[4] = st->channels;
    out[0].data[5] = st->calibration;
    put16(out[0].data + 6, st->frame);
    for (k = 0; k < nf; k++) {
        out[1 + k].id = base_id + 1 + (uint32_t)k;
        out[1 + k].len = 8;
        for (s = 0; s < 4; s++) {
            int slot = 4 * k + s;
            put16(out[1 + k].data + 2 * s, (uint16_t)(slot < nslots ? slot_cdeg[slot] : WR_CAN_NO_CHANNEL));
        }
    }
    return 1 + nf;
}

typedef struct {
    char *buf;
    size_t cap, len;
    int fail;
} out_t;

static void emit(out_t *o, const char *fmt, ...)
{
    va_list ap;
    int n;
    va_start(ap, fmt);
    n = vsnprintf(o->buf + (o->len < o->cap ? o->len : o->cap), o->len < o->cap ? o->cap - o->len : 0, fmt, ap);
    va_end(ap);
    if (n < 0)
        o->fail = 1;
    else
        o->len += (size_t)n;
}

/* slot s's signal name: its channel's, or chN */
static void emit_slot(out_t *o, const wr_can_hand *h, int s)
{
    if (s < h->nslots && h->names && h->names[s] && h->names[s][0])
        emit(o, "%s", h->names[s]);
    else
        emit(o, "ch%d", s);
}

/* One hand's messages; suffix ("" or "_R") ends their names. */
static void dbc_messages(out_t *o, const wr_can_hand *h, const char *suffix)
{
    static const char *const flag[8] = {"enabled", "tracking", "no_hand", "camera_lost",
                                        "watchdog_hold", "low_confidence", "safe_pose", "budget_cut"};
    int k, s;
    emit(o, "BO_ %u HP_STATUS%s: 8 HP_WRIST\n", (unsigned)h->base_id, suffix);
    emit(o, " SG_ sequence : 0|8@1+ (1,0) [0|255] \"\" Vector__XXX\n");
    for (k = 0; k < 8; k++)
        emit(o, " SG_ %s : %d|1@1+ (1,0) [0|1] \"\" Vector__XXX\n", flag[k], 8 + k);
    emit(o, " SG_ latency : 16|16@1+ (0.1,0) [0|6553.5] \"ms\" Vector__XXX\n");
    emit(o, " SG_ channels : 32|8@1+ (1,0) [0|32] \"\" Vector__XXX\n");
    emit(o, " SG_ calibration : 40|8@1+ (1,0) [0|4] \"\" Vector__XXX\n");
    emit(o, " SG_ frame : 48|16@1+ (1,0) [0|65535] \"\" Vector__XXX\n\n");
    for (k = 0; k < (h->nslots + 3) / 4; k++) {
        emit(o, "BO_ %u HP_TARGETS%s_%d: 8 HP_WRIST\n", (unsigned)(h->base_id + 1 + (uint32_t)k), suffix, k);
        for (s = 4 * k; s < 4 * k + 4; s++) {
            emit(o, " SG_ ");
            emit_slot(o, h, s);
            emit(o, " : %d|16@1- (0.01,0) [-327.67|327.67] \"deg\" Vector__XXX\n", 16 * (s - 4 * k));
        }
        emit(o, "\n");
    }
}

/* One hand's comments and value tables. */
static void dbc_notes(out_t *o, const wr_can_hand *h)
{
    int k, s;
    emit(o, "CM_ BO_ %u \"hp_wrist status, sent every loop (at least 20 Hz).\";\n", (unsigned)h->base_id);
    emit(o, "CM_ SG_ %u latency \"Camera capture to this frame being sent.\";\n", (unsigned)h->base_id);
    emit(o, "CM_ SG_ %u calibration \"Strap-on calibration: recording with outputs safe, fitted and in use, "
            "refused with the previous profile in use, or advised again (the light has changed).\";\n",
         (unsigned)h->base_id);
    for (k = 0; k < (h->nslots + 3) / 4; k++) {
        emit(o, "CM_ BO_ %u \"Channel targets, slots %d..%d.\";\n", (unsigned)(h->base_id + 1 + (uint32_t)k),
             4 * k, 4 * k + 3);
        for (s = 4 * k; s < 4 * k + 4; s++) {
            emit(o, "VAL_ %u ", (unsigned)(h->base_id + 1 + (uint32_t)k));
            emit_slot(o, h, s);
            emit(o, " -32768 \"no_channel\" ;\n");
        }
    }
    emit(o, "VAL_ %u calibration 0 \"none\" 1 \"recording\" 2 \"in_use\" 3 \"refused\" 4 \"advised\" ;\n",
         (unsigned)h->base_id);
}

static int hand_ok(const wr_can_hand *h)
{
    return h->nslots >= 0 && h->nslots <= WR_CAN_MAX_SLOTS && h->base_id + (uint32_t)(h->nslots + 3) / 4 <= 0x7ff;
}

int wr_can_dbc_hands(const wr_can_hand *h, int n, char *buf, size_t cap)
{
    out_t o;
    char suffix[16];
    int k, j;
    if (!buf || !cap || !h || n < 1)
        return -1;
    for (k = 0; k < n; k++) {
        if (!hand_ok(&h[k]))
            return -1;
        for (j = 0; j < k; j++) /* one bus: no id twice */
            if (h[k].base_id <= h[j].base_id + (uint32_t)(h[j].nslots + 3) / 4 &&
                h[j].base_id <= h[k].base_id + (uint32_t)(h[k].nslots + 3) / 4)
                return -1;
    }
    o.buf = buf;
    o.cap = cap;
    o.len = 0;
    o.fail = 0;
    emit(&o, "VERSION \"\"\n\nNS_ :\n\nBS_:\n\nBU_: HP_WRIST\n\n");
    for (k = 0; k < n; k++) {
        suffix[0] = 0;
        if (n > 1)
            snprintf(suffix, sizeof suffix, "_%03X", (unsigned)h[k].base_id);
        dbc_messages(&o, &h[k], suffix);
    }
    for (k = 0; k < n; k++)
        dbc_notes(&o, &h[k]);
    if (o.fail || o.len >= cap)
        return -1;
    return (int)o.len;
}

int wr_can_dbc(uint32_t base_id, int nslots, const char *const *names, char *buf, size_t cap)
{
    wr_can_hand h;
    h.base_id = base_id;
    h.nslots = nslots;
    h.names = names;
    return wr_can_dbc_hands(&h, 1, buf, cap);
}
