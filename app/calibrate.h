/* calibrate.h - the mount correction from a calibration recording
 * (shared/spec/hand-model.md, "The calibration recording"), by
 * analysis-by-synthesis against the database's own views of the flat
 * hand (docs/calibration.md). hp_calibrate wires files around it. */
#ifndef APP_CALIBRATE_H
#define APP_CALIBRATE_H

#include <stddef.h>

#include "handpose.h"

#define CAL_MIN_STILL 20             /* frames of a still flat hand needed (2/3 s at 30 fps) */
#define CAL_MAX_RESIDUAL 0.12        /* a fit whose silhouettes still differ by more is refused */
#define CAL_MAX_REFERENCES 64        /* database entries of the flat hand compared with */
#define CAL_FLAT_TOLERANCE_CDEG 1000 /* an entry within 10 deg of the flat hand on every joint is one */
#define CAL_EXACT_CDEG 50            /* within 0.5 deg: the flat hand itself */

typedef struct {
    hp_mount_correction mount;       /* the fitted correction */
    double residual;                 /* silhouette pixels still differing at the fit, over the hand's */
    double residual_uncorrected;     /* the same without a correction */
    int first, frames;               /* the still flat-hand frames: the first's index and how many */
    int references;                  /* the database's flat-hand entries compared with */
} cal_result;

/* The fit. masks[0..n): the recording's hand masks (hp_label_hand's
 * output, the camera's frames: cam's size); db: the database (fixed
 * normalization; its camera the spec's). 0 with *out filled, or -1 with
 * one sentence in err saying what to redo: no still flat hand, the hand
 * cut off at the frame's edge, no flat hand in the database, a poor fit.
 * Allocates nothing but what it frees; about 1 s for 90 frames. */
int cal_fit(const hp_db *db, const hp_camera *cam, const hp_mask *masks, const hp_region *hands, int n,
            cal_result *out, char *err, size_t cap);

#define CAL_MAX_FRAMES 1800          /* a minute at 30 fps: a calibration takes a few seconds */

/* A calibration recording as cal_fit reads it: each frame's hand mask.
 * Zero it to start; the masks are allocated as frames come (a
 * calibration, not the per-frame path) and freed by cal_recording_free. */
typedef struct {
    hp_mask masks[CAL_MAX_FRAMES];
    hp_region hands[CAL_MAX_FRAMES];
    void *bufs[CAL_MAX_FRAMES];
    int n;
    void *lws;                       /* the labeling's workspace */
    size_t lws_size;
} cal_recording;

/* Binarize frame f with p's binarization, keep the hand's regions
 * (hp_label_hand with p's edge_min_area) and append the mask. f must be
 * of cam's size. 0, or -1 with one sentence in err (another frame size,
 * too many frames, no memory, a frame the library refuses). */
int cal_recording_add(cal_recording *r, const hp_camera *cam, const hp_params *p, const hp_frame *f, char *err,
                      size_t cap);

/* Free every mask; r is empty again (and may be reused). */
void cal_recording_free(cal_recording *r);

/* Write the profile (camera, the fit's [mount], its [fit] record) next to
 * path and rename it into place, so an existing profile is never left
 * half written. 0, or -1 with err (nothing is left behind). */
int cal_write_profile(const char *path, const hp_camera *cam, const cal_result *res, char *err, size_t cap);

#endif
