/* can_proto.h - hp_wrist's CAN protocol (docs/can-protocol.md,
 * docs/handpose.dbc): classic CAN, standard ids, little-endian signals.
 *
 *   base_id       HP_STATUS, every loop: sequence, flags, latency, counts
 *   base_id+1+k   HP_TARGETS_k: channel slots 4k..4k+3 as int16 in 0.01 deg
 *                 (-32768 = no channel in that slot)
 *
 * Pure encoding; can_out.c sends. */
#ifndef WR_CAN_PROTO_H
#define WR_CAN_PROTO_H

#include <stddef.h>
#include <stdint.h>

#define WR_CAN_MAX_SLOTS 32
#define WR_CAN_NO_CHANNEL (-32768)

enum {
    WR_FLAG_ENABLED = 1 << 0,        /* the deadman is held: servos follow */
    WR_FLAG_TRACKING = 1 << 1,       /* this frame gave a pose the outputs follow */
    WR_FLAG_NO_HAND = 1 << 2,        /* no hand in the frame */
    WR_FLAG_CAMERA_LOST = 1 << 3,    /* no frame from the camera: reopening */
    WR_FLAG_WATCHDOG = 1 << 4,       /* no valid frame for watchdog_ms: holding */
    WR_FLAG_LOW_CONFIDENCE = 1 << 5, /* runner-up too close: holding */
    WR_FLAG_SAFE = 1 << 6,           /* shutting down: going to the safe pose */
    WR_FLAG_BUDGET_CUT = 1 << 7      /* the search's budget cut this frame's search: its answer is of the
                                        entries it reached (followed) */
};

typedef struct {
    uint32_t id;
    uint8_t len;
    uint8_t data[8];
} wr_can_frame;

/* Byte 5 of the status frame: the strap-on calibration (hp_wrist --calibrate). */
typedef enum {
    WR_CAL_NONE = 0,                 /* none this session */
    WR_CAL_RUNNING = 1,              /* recording: outputs held in the safe pose */
    WR_CAL_DONE = 2,                 /* fitted; its profile is in use */
    WR_CAL_FAILED = 3,               /* refused: the previous profile is still in use */
    WR_CAL_ADVISED = 4               /* with a learned skin, the hand lost in most of the last
                                        WR_DRIFT_WINDOW frames: the light has changed? calibrate again */
} wr_cal_state;

typedef struct {
    uint8_t seq, flags, channels;
    uint32_t latency_us;             /* capture to this frame; saturates at 6553.5 ms */
    uint16_t frame;                  /* camera frame counter, wraps */
    uint8_t calibration;             /* wr_cal_state */
} wr_can_status;

/* Frames for one loop: out[0] the status, then ceil(nslots / 4) target
 * frames; slot_cdeg[s] in 0.01 deg (WR_CAN_NO_CHANNEL for an empty slot).
 * Returns the frame count, or -1 if nslots is outside 0..32 or base_id
 * leaves no room for the target ids below 0x800. */
int wr_can_encode(uint32_t base_id, const wr_can_status *st, const int16_t *slot_cdeg, int nslots,
                  wr_can_frame *out);

/* Degrees to the int16 0.01 deg of the protocol, rounded and saturated. */
int16_t wr_can_cdeg(double deg);

/* The DBC describing these frames: slot names from names[] (NULL or an
 * empty name: chN). Returns the length written (cap permitting, always
 * NUL-terminated), or -1. */
int wr_can_dbc(uint32_t base_id, int nslots, const char *const *names, char *buf, size_t cap);

/* One hand on the bus: its base id, slot count and slot names (as above). */
typedef struct {
    uint32_t base_id;
    int nslots;
    const char *const *names;
} wr_can_hand;

/* The DBC of n hands on one bus (two hp_wrist processes, docs/two-hands.md):
 * with more than one, each hand's messages are named with its base id
 * (HP_STATUS_300, HP_TARGETS_300_0, ...); ids that overlap are refused
 * (-1). One hand: the same text as wr_can_dbc. */
int wr_can_dbc_hands(const wr_can_hand *h, int n, char *buf, size_t cap);

#endif
