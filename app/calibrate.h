/* calibrate.h - the mount correction from a calibration recording
 * (docs/hand-model.md, "The calibration recording"), by
 * analysis-by-synthesis against the database's own views of the flat
 * hand (docs/calibration.md). hp_calibrate wires files around it. */
#ifndef APP_CALIBRATE_H
#define APP_CALIBRATE_H

#include <stddef.h>

#include "handpose.h"

#define CAL_MIN_STILL 20             /* frames of a still flat hand needed (2/3 s at 30 fps) */
#define CAL_MAX_RESIDUAL 0.28        /* still frames that differ by more from every flat hand, at the best
                                        correction, are not a flat hand in view (a camera turned on its strap) */
#define CAL_BENT_DEG 10.0            /* a still hand nearest an entry bent more than this, on average ... */
#define CAL_BENT_RATIO 2.2           /* ... and this much nearer than any flat hand, is not the flat hand */
#define CAL_MAX_REFERENCES 64        /* database entries of the flat hand compared with */
#define CAL_MAX_TURN_DEG 20.0        /* the largest correction fitted on any axis */
#define CAL_ATLAS_NEAREST 8          /* of those, the ones nearest the still hand the fit compares with */
#define CAL_FLAT_TOLERANCE_CDEG 1000 /* an entry within 10 deg of the flat hand on every joint is one */
#define CAL_EXACT_CDEG 50            /* within 0.5 deg: the flat hand itself */

typedef struct {
    hp_mount_correction mount;       /* the fitted correction */
    int segmentation;                /* which of the recording's segmentations it was fitted on */
    int has_skin;                    /* skin and skin_fit learned (cal_learn_skin) */
    hp_skin_model skin;
    hp_skin_fit skin_fit;
    double residual;                 /* silhouette pixels still differing at the fit, over the hand's */
    double residual_uncorrected;     /* the same without a correction */
    int first, frames;               /* the still flat-hand frames: the first's index and how many */
    uint8_t database[16];            /* the build id of the database fitted against (hand_entry is its entry) */
    int references;                  /* the database's flat-hand entries compared with */
    const char *edge;                /* the frame's edge the flat hand reaches ("left", ...), or NULL */
    int32_t hand_entry;              /* the flat hand of the database (its atlas) nearest the still hand at
                                        the fit, or -1: the operator's shape as far as the atlas tells */
} cal_result;

/* The fit. masks[0..n): the recording's hand masks (hp_label_hand's
 * output, the camera's frames: cam's size); db: the database (fixed
 * normalization; its camera the spec's). 0 with *out filled, or -1 with
 * one sentence in err saying what to redo: no still flat hand, still
 * frames that are no flat hand in view (or a camera turned on its strap),
 * no flat hand in the database. A hand of another shape than the
 * database's, and one reaching out of the view at an edge, are fitted on
 * what is in view (out->edge says which edge).
 * Allocates nothing but what it frees; about 1 s for 90 frames. */
int cal_fit(const hp_db *db, const hp_camera *cam, const hp_mask *masks, const hp_region *hands, int n,
            cal_result *out, char *err, size_t cap);

#define CAL_MAX_FRAMES 1800          /* a minute at 30 fps: a calibration takes a few seconds */
#define CAL_SEGMENTATIONS 4          /* the given binarization, luma above Otsu's level, below it, and a
                                        colour model bootstrapped from the database's flat hand */
#define CAL_KEEP_FRAMES 48           /* the first frames' pixels are kept: the still flat hand's, for the skin */
#define CAL_ALIKE_PERMILLE 800       /* a recording no segmentation fits, whose first colour model tells
                                        less apart: refused for its colours, not its other faults (a
                                        strap far off also blurs that model, to about 90 %) */
#define CAL_MIN_SKIN_PERMILLE 900    /* the skin model must tell this share of each class's samples apart
                                        (pixel by pixel: sensor noise's strays are the majority filter's) */

/* A calibration recording as cal_fit reads it: each frame's hand mask
 * under the given binarization, and luma above and below Otsu's level (a
 * light the skin box does not know may leave the hand brighter or darker
 * than its background), and the first CAL_KEEP_FRAMES frames' pixels (for
 * the fourth segmentation, cal_fit_recording's, and the skin). Zero it to
 * start; the masks and pixels are allocated as frames come (a
 * calibration, not the per-frame path) and freed by cal_recording_free. */
typedef struct {
    hp_mask masks[CAL_SEGMENTATIONS][CAL_MAX_FRAMES];
    hp_region hands[CAL_SEGMENTATIONS][CAL_MAX_FRAMES];
    void *bufs[CAL_SEGMENTATIONS][CAL_MAX_FRAMES];
    hp_frame frames[CAL_KEEP_FRAMES];
    void *pixels[CAL_KEEP_FRAMES];
    int n;
    int edge_min_area;               /* the labeling's, from the params of cal_recording_add */
    int majority;                    /* and whether the masks get hp_mask_majority */
    void *lws;                       /* the labeling's workspace */
    size_t lws_size;
} cal_recording;

/* Binarize frame f with p's binarization (then Otsu, and Otsu inverted),
 * keep the hand's regions (hp_label_hand with p's edge_min_area) and
 * append the masks; keep its pixels while fewer than CAL_KEEP_FRAMES are.
 * f must be of cam's size. 0, or -1 with one sentence in err (another
 * frame size, too many frames, no memory, a frame the library refuses). */
int cal_recording_add(cal_recording *r, const hp_camera *cam, const hp_params *p, const hp_frame *f, char *err,
                      size_t cap);

/* cal_fit on each of the recording's segmentations; the one that fits
 * best (lowest residual, out->segmentation says which). For colour
 * frames, a fourth: a first skin model learned from the kept frames'
 * pixels well inside or well outside the database's flat hand at the
 * nominal mount (the recording starts with the flat hand held), each kept
 * frame binarized with it. When all are refused, the first's reason. */
int cal_fit_recording(const hp_db *db, const hp_camera *cam, cal_recording *r, cal_result *out, char *err,
                      size_t cap);

/* The operator's skin under this light (hp_skin_model) from the kept
 * frames of the still flat hand, after cal_fit_recording: a pixel near a
 * point of the silhouette is hand or background where the database's
 * nearest flat hand, read through the fitted correction, and the frame's
 * own mask agree and its 5 x 5 neighbourhood of the silhouette is all of
 * that class (the boundary is left out). Sets out->skin, out->skin_fit and
 * out->has_skin; 0, or -1 with one sentence saying what to change when
 * the model does not tell CAL_MIN_SKIN_PERMILLE of each class apart
 * (nothing is set then), or 1 with a sentence when the hand's outline
 * agrees too little with every flat hand of the database to take samples
 * from (the correction stands, no model). GREY recordings: 0 and no model. */
int cal_learn_skin(const hp_db *db, const hp_camera *cam, const cal_recording *r, cal_result *out, char *err,
                   size_t cap);

/* Free every mask; r is empty again (and may be reused). */
void cal_recording_free(cal_recording *r);

/* Write the profile (camera, the fit's [mount], its [fit] record, the
 * learned [skin] if there is one) next to
 * path and rename it into place, so an existing profile is never left
 * half written. 0, or -1 with err (nothing is left behind). */
int cal_write_profile(const char *path, const hp_camera *cam, const cal_result *res, char *err, size_t cap);

#endif
