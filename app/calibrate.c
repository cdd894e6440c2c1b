/* calibrate.c - see calibrate.h. */
#define _POSIX_C_SOURCE 200809L /* gmtime_r, posix_memalign */
#include "calibrate.h"
#include "profile.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int cal_recording_add(cal_recording *r, int max_frames, const hp_camera *cam, const hp_params *p, const hp_frame *f,
                      char *err, size_t cap)
{
    int st;
    if (!r->ws) {
        if (max_frames > HP_CALIBRATE_MAX_FRAMES)
            max_frames = HP_CALIBRATE_MAX_FRAMES;
        r->size = hp_calibrate_workspace_size(cam->width, cam->height, f->format, max_frames);
        if (!r->size) {
            snprintf(err, cap, "no recording of %dx%d frames", cam->width, cam->height);
            return -1;
        }
        if (posix_memalign(&r->ws, 64, r->size)) {
            r->ws = NULL;
            snprintf(err, cap, "no memory for a recording of %d frames (%zu MB)", max_frames, r->size >> 20);
            return -1;
        }
        if ((st = hp_calibrate_begin(r->ws, r->size, cam, f->format, max_frames)) != HP_OK) {
            cal_recording_free(r);
            snprintf(err, cap, "the camera: %s", hp_strerror(st));
            return -1;
        }
        r->max_frames = max_frames;
    }
    if ((st = hp_calibrate_add(r->ws, r->size, p, f)) == HP_OK)
        return 0;
    if (st == HP_ERR_SIZE)
        snprintf(err, cap, "%dx%d frames, the camera gives %dx%d", f->width, f->height, cam->width, cam->height);
    else if (st == HP_ERR_FORMAT)
        snprintf(err, cap, "a frame of another pixel format than the recording's first");
    else if (st == HP_ERR_BUFFER)
        snprintf(err, cap, "more than %d frames: a calibration recording is a few seconds", r->max_frames);
    else
        snprintf(err, cap, "frame %d: %s", hp_calibrate_frames(r->ws, r->size), hp_strerror(st));
    return -1;
}

int cal_recording_frames(const cal_recording *r)
{
    return r->ws ? hp_calibrate_frames(r->ws, r->size) : 0;
}

int cal_recording_fit(const cal_recording *r, const hp_db *db, unsigned flags, hp_calibration *out, char *err,
                      size_t cap)
{
    int st;
    if (!r->ws) {
        snprintf(err, cap, "the recording has no frames");
        return -1;
    }
    if ((st = hp_calibrate_fit(r->ws, r->size, db, flags, out, err, cap)) == HP_OK)
        return 0;
    if (st != HP_ERR_RECORDING)
        snprintf(err, cap, "%s", hp_strerror(st));
    return -1;
}

void cal_say_own_database(FILE *stream, const char *prog, const char *path, const hp_calibration *res)
{
    if (res->hand_entry < 0)
        return;
    fprintf(stream, "%s: this hand's own database answers better than the default one (docs/calibration.md, "
                    "section 5); build it on the host, about 3 minutes on 2 cores: make db PROFILE=%s (in the "
                    "source tree), or python3 -m db_tools build --profile %s --out hand-me.hpdb\n", prog, path, path);
}

void cal_recording_free(cal_recording *r)
{
    free(r->ws);
    r->ws = NULL;
    r->size = 0;
    r->max_frames = 0;
}

int cal_write_profile(const char *path, const hp_camera *c, const hp_calibration *res, char *err, size_t cap)
{
    char tmp[4200], date[32];
    time_t now = time(NULL);
    struct tm tmv;
    FILE *fp;
    int k, ncoeffs = c->model == HP_CAMERA_FISHEYE ? HP_CAMERA_FISHEYE_COEFFS : HP_CAMERA_PINHOLE_COEFFS, bad;
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        snprintf(err, cap, "%.100s...: the profile's path is too long", path);
        return -1;
    }
    if (!(fp = fopen(tmp, "w"))) {
        snprintf(err, cap, "%s: %s", tmp, strerror(errno));
        return -1;
    }
    gmtime_r(&now, &tmv);
    strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &tmv);
    fprintf(fp, "# libhandpose operator profile (docs/calibration.md), by hp_calibrate\n[camera]\nmodel = %s\n"
                "width = %d\nheight = %d\nfx = %.17g\nfy = %.17g\ncx = %.17g\ncy = %.17g\nk = ",
            c->model == HP_CAMERA_FISHEYE ? "fisheye" : "pinhole", c->width, c->height, c->fx, c->fy, c->cx, c->cy);
    for (k = 0; k < ncoeffs; k++)
        fprintf(fp, "%s%.17g", k ? ", " : "", c->k[k]);
    fprintf(fp, "\n\n[mount]\nyaw = %.17g\npitch = %.17g\nroll = %.17g\n\n[fit]\nresidual = %.4f\n"
                "residual_uncorrected = %.4f\nfirst_frame = %d\nframes = %d\nreferences = %d\n"
                "# the database's flat hand (its atlas, docs/calibration.md) the still hand matched best\n"
                "hand_entry = %d\n"
                "# the build id of that database (db_tools build --profile renders this hand if it is its own)\n"
                "database = ",
            res->mount.yaw, res->mount.pitch, res->mount.roll, res->residual, res->residual_uncorrected, res->first_frame,
            res->frames, res->references, (int)res->hand_entry);
    for (k = 0; k < (int)sizeof res->database; k++)
        fprintf(fp, "%02x", res->database[k]);
    fprintf(fp, "\ndate = %s\n", date);
    if (res->has_skin)
        profile_write_skin(fp, &res->skin, &res->skin_fit);
    bad = ferror(fp);
    if (fclose(fp) || bad || rename(tmp, path)) {
        snprintf(err, cap, "%s: %s", path, strerror(errno ? errno : EIO));
        remove(tmp);
        return -1;
    }
    return 0;
}
