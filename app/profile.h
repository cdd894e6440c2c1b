/* profile.h - an operator profile (docs/calibration.md): the INI file
 * `db_tools camera-profile` writes from an OpenCV or ROS camera file, and
 * the calibration extends. Both programs read it (hp_sim --profile,
 * hp_wrist [camera] profile). */
#ifndef APP_PROFILE_H
#define APP_PROFILE_H

#include <stddef.h>
#include <stdio.h>

#include "handpose.h"

typedef struct {
    hp_camera camera;                /* [camera]: the operator's camera model */
    hp_mount_correction mount;       /* [mount]: how it sits against the nominal mount (0 when absent) */
    int left;                        /* [mount] handedness = left: worn on a left hand */
    int has_skin;                    /* [skin] was there: the learned skin model */
    hp_skin_model skin;
    char err[320];                   /* "file:line: what" after a failed load */
} profile;

/* Read path into *p, every key checked (an unknown section or key, a
 * malformed number, a camera hp_camera_check refuses: an error naming the
 * file and line). Keys: [camera] model (pinhole | fisheye), width, height,
 * fx, fy, cx, cy, k (comma-separated, OpenCV's order: pinhole up to 5,
 * fisheye exactly 4); every one but k is required. [mount] (optional)
 * yaw, pitch, roll in degrees, the spec's order and signs (for a left hand
 * its mirror image's), handedness = right | left. [skin]
 * (optional, hp_calibrate's): all 96 rows (profile_write_skin), and the
 * fit's figures. 0, or -1 with p->err. */
int profile_load(profile *p, const char *path);

/* The [skin] section of model m (and its fit figures): per brightness
 * band (dark, lit, clipped) 32 rows, one per chromaticity g, of
 * 32 characters, one per r: '#' hand, '.' background - the table one can
 * look at. */
void profile_write_skin(FILE *fp, const hp_skin_model *m, const hp_skin_fit *fit);

/* The binarization p asks for into *params: with a [skin], the learned
 * table (compiled into *lut, which params then points at) and the 3 x 3
 * majority filter after it (docs/binarize.md: it pays with the learned
 * skin); without, params unchanged. */
void profile_binarize(const profile *p, hp_skin_lut *lut, hp_params *params);

/* The same for a learned skin m not (yet) in a profile (hp_wrist
 * --calibrate's, just fitted). */
void profile_use_skin(const hp_skin_model *m, hp_skin_lut *lut, hp_params *params);

/* The sampler that reads p's camera, worn with p's correction, as db's
 * camera at db's mount sees its view (hp_sampler_for_db); for a left hand
 * (p's handedness, or left), the mirror image (hp_sampler_for_left_hand).
 * p NULL: the database's own camera, which needs a sampler only for a left
 * hand. 0, or -1 with one sentence in err (a database not of the fixed
 * normalization, a camera the sampler refuses). */
int profile_sampler(const profile *p, int left, const hp_db *db, hp_sampler *s, char *err, size_t cap);

#endif
