/* status.h - a frame's status, in one place: the session log's status
 * byte, JSON's "status", the summary's counts (docs/session-log.md,
 * docs/hp_wrist.md). The CAN status frame carries flags instead
 * (WR_FLAG_*, can_proto.h). */
#ifndef WR_STATUS_H
#define WR_STATUS_H

typedef enum {
    WR_STATUS_OK,                    /* a pose the outputs follow */
    WR_STATUS_NO_HAND,               /* no hand, or no entry matched */
    WR_STATUS_LOW_CONFIDENCE,        /* the runner-up too close, or the budget cut before any entry */
    WR_STATUS_CAMERA_LOST,           /* no frame: the camera is being reopened */
    WR_STATUS_CALIBRATING,           /* a calibration frame: the outputs held safe */
    WR_STATUS_COUNT
} wr_status;

/* "ok", "no_hand", "low_confidence", "camera_lost", "calibrating"; "?"
 * for anything else (a damaged log's byte). A static string. */
const char *wr_status_name(int status);

#endif
