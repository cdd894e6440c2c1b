/* calibrate.h - the programs' side of the operator's calibration: the
 * library fits it (hp_calibrate_*, lib/calibrate.c, docs/calibration.md);
 * hp_calibrate and hp_wrist --calibrate keep the recording's workspace
 * and write the profile. */
#ifndef APP_CALIBRATE_H
#define APP_CALIBRATE_H

#include <stddef.h>
#include <stdio.h>

#include "handpose.h"

/* A recording's workspace, allocated at its first frame for max_frames
 * frames of that frame's format (a calibration, not the per-frame path;
 * pages no frame reached are never touched). Zero it to start. */
typedef struct {
    void *ws;
    size_t size;
    int max_frames;
} cal_recording;

/* Add frame f (hp_calibrate_add with p), starting the recording first if
 * it has none: 0, or -1 with one sentence in err (another frame size or
 * format, more than max_frames frames, no memory, a frame the library
 * refuses; the frame is not added). */
int cal_recording_add(cal_recording *r, int max_frames, const hp_camera *cam, const hp_params *p, const hp_frame *f,
                      char *err, size_t cap);

/* Frames recorded so far. */
int cal_recording_frames(const cal_recording *r);

/* hp_calibrate_fit on the recording: 0 with *out, or -1 with one sentence
 * in err saying what to redo (or the library's status). */
int cal_recording_fit(const cal_recording *r, const hp_db *db, unsigned flags, hp_calibration *out, char *err,
                      size_t cap);

/* Free the workspace; r is empty again (and may be reused). */
void cal_recording_free(cal_recording *r);

/* Write the profile (camera, the fit's [mount], its [fit] record, the
 * learned [skin] if there is one) next to path and rename it into place,
 * so an existing profile is never left half written. 0, or -1 with err
 * (nothing is left behind). */
int cal_write_profile(const char *path, const hp_camera *cam, const hp_calibration *res, char *err, size_t cap);

/* One line on stream saying how to build the operator's own database
 * from the profile at path (on the host: db_tools build --profile), when
 * the fit matched a hand of the database (res->hand_entry >= 0); prog
 * names the program. docs/calibration.md, section 5, says what it buys. */
void cal_say_own_database(FILE *stream, const char *prog, const char *path, const hp_calibration *res);

#endif
