/* hp_calibrate - the operator's mount correction from a calibration
 * recording, written into a profile (docs/calibration.md).
 *
 *   hp_calibrate --db FILE [--camera PROFILE] --out PROFILE [--binarize SPEC] [--size WxH] [--no-skin] INPUT...
 *
 * INPUT as hp_sim reads it (PGM/PPM files, a directory of them, Y4M, raw
 * YUYV with --size). --camera: a profile whose [camera] is the camera the
 * recording comes from (db_tools camera-profile makes one from an OpenCV
 * or ROS file; default the spec's camera). The profile written holds that
 * camera, the fitted [mount], a [fit] section and, for colour frames, the
 * learned [skin] (docs/binarize.md); it is written next to
 * its name and renamed, and not at all when the recording is refused.
 * Exit status: 0; 1 a file that failed, or a recording refused (one line
 * says what to redo); 2 bad usage.
 */
#define _GNU_SOURCE /* getopt_long */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "binarize_spec.h"
#include "calibrate.h"
#include "db_map.h"
#include "frame_io.h"
#include "profile.h"

typedef struct {
    hp_params params;
    hp_camera cam;
    cal_recording rec;
    int max_frames;                  /* what the inputs can hold, at most */
} rec_t;

static void usage(FILE *to)
{
    fprintf(to, "usage: hp_calibrate [--db FILE] [--camera PROFILE] --out PROFILE [--binarize SPEC] [--size WxH]\n"
                "                    [--no-skin] [--no-majority] INPUT...\n"
                "  the mount correction from a calibration recording (the flat hand held still for 1 s,\n"
                "  a fist, a spread; docs/calibration.md) and the operator's skin under this light\n"
                "  (docs/binarize.md; not with --no-skin), written into an operator profile\n");
}

static int read_input(rec_t *r, const char *path, int yw, int yh)
{
    fio_reader fr;
    hp_frame f;
    int st, rc = 0;
    if (fio_open(&fr, path, yw, yh) != FIO_OK) {
        fprintf(stderr, "hp_calibrate: %s: %s\n", path, fr.err);
        fio_close(&fr);
        return -1;
    }
    while (!rc && (st = fio_next(&fr, &f)) == FIO_OK) {
        char err[300];
        if ((rc = cal_recording_add(&r->rec, r->max_frames, &r->cam, &r->params, &f, err, sizeof err)) != 0)
            fprintf(stderr, "hp_calibrate: %s: %s\n", path, err);
    }
    if (!rc && st == FIO_ERR) {
        fprintf(stderr, "hp_calibrate: %s: %s\n", path, fr.err);
        rc = -1;
    }
    fio_close(&fr);
    return rc;
}

/* At most how many frames the inputs hold, for the recording's workspace:
 * a directory's frame files, a file's bytes over a grey frame's (every
 * format is at least that), HP_CALIBRATE_MAX_FRAMES for stdin. */
static int frames_at_most(int first, int argc, char **argv, const hp_camera *cam)
{
    long total = 0;
    int a;
    for (a = first; a < argc && total <= HP_CALIBRATE_MAX_FRAMES; a++) {
        struct stat sb;
        if (!strcmp(argv[a], "-") || stat(argv[a], &sb) != 0) {
            total += HP_CALIBRATE_MAX_FRAMES; /* stdin, or a file read_input will name */
        } else if (S_ISDIR(sb.st_mode)) {
            char **names;
            size_t n;
            if (fio_list_frames(argv[a], &names, &n) == 0) {
                total += (long)n;
                fio_free_list(names, n);
            }
        } else {
            long n = (long)(sb.st_size / ((off_t)cam->width * cam->height));
            total += n > 1 ? n : 1;
        }
    }
    return total > HP_CALIBRATE_MAX_FRAMES ? HP_CALIBRATE_MAX_FRAMES : total < 1 ? 1 : (int)total;
}

static int read_inputs(rec_t *r, int first, int argc, char **argv, int yw, int yh)
{
    int a;
    for (a = first; a < argc; a++) {
        struct stat sb;
        if (strcmp(argv[a], "-") && stat(argv[a], &sb) == 0 && S_ISDIR(sb.st_mode)) {
            char **names;
            size_t n, i;
            int rc = 0;
            if (fio_list_frames(argv[a], &names, &n) < 0) {
                fprintf(stderr, "hp_calibrate: %s: %s\n", argv[a], strerror(errno));
                return -1;
            }
            if (n == 0) {
                fprintf(stderr, "hp_calibrate: %s: no .pgm or .ppm files\n", argv[a]);
                rc = -1;
            }
            for (i = 0; i < n && !rc; i++)
                rc = read_input(r, names[i], yw, yh);
            fio_free_list(names, n);
            if (rc)
                return -1;
        } else if (read_input(r, argv[a], yw, yh)) {
            return -1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    static const struct option opts[] = {
        {"db", required_argument, NULL, 'd'},     {"camera", required_argument, NULL, 'c'},
        {"out", required_argument, NULL, 'o'},    {"binarize", required_argument, NULL, 'b'},
        {"size", required_argument, NULL, 's'},   {"help", no_argument, NULL, 'h'},
        {"no-skin", no_argument, NULL, 'k'},      {"no-majority", no_argument, NULL, 'm'},
        {NULL, 0, NULL, 0}};
    static rec_t r;
    static profile cam_prof;
    const char *db_path = NULL, *cam_path = NULL, *out = NULL;
    char err[600];
    db_map dbm;
    hp_calibration res;
    int c, yw = 0, yh = 0, rc = 1, no_skin = 0;
    clock_t t0 = clock();

    hp_params_default(&r.params);
    r.params.majority = 1; /* the recording's masks cleaned of sensor noise (docs/binarize.md) */
    hp_camera_default(&r.cam);
    opterr = 0;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        char tail;
        switch (c) {
        case 'd': db_path = optarg; break;
        case 'c': cam_path = optarg; break;
        case 'o': out = optarg; break;
        case 'b':
            if (binarize_spec_parse(optarg, &r.params.binarize)) {
                fprintf(stderr, "hp_calibrate: --binarize wants " BINARIZE_SPEC_HELP ", not '%s'\n", optarg);
                return 2;
            }
            break;
        case 's':
            if (sscanf(optarg, "%dx%d%c", &yw, &yh, &tail) != 2 || yw <= 0 || yh <= 0) {
                fprintf(stderr, "hp_calibrate: --size wants WxH, e.g. 720x480\n");
                return 2;
            }
            break;
        case 'k': no_skin = 1; break;
        case 'm': r.params.majority = 0; break;
        case 'h': usage(stdout); return 0;
        default:
            fprintf(stderr, "hp_calibrate: unknown or incomplete option '%s'\n", argv[optind - 1]);
            usage(stderr);
            return 2;
        }
    }
    if (!out || optind >= argc) {
        fprintf(stderr, "hp_calibrate: %s\n", !out ? "--out PROFILE is needed" : "no INPUT given");
        usage(stderr);
        return 2;
    }
    if (!db_path) { /* the installed database, or the build tree's, as hp_sim's */
        static char default_db[4200];
        if (db_map_default_or_say("hp_calibrate", default_db, sizeof default_db))
            return 1;
        db_path = default_db;
    }
    if (cam_path) {
        if (profile_load(&cam_prof, cam_path)) {
            fprintf(stderr, "hp_calibrate: %s\n", cam_prof.err);
            return 1;
        }
        if (cam_prof.left) {
            fprintf(stderr, "hp_calibrate: %s: a left hand's calibration is not supported yet (docs/two-hands.md)\n",
                    cam_path);
            return 1;
        }
        r.cam = cam_prof.camera;
    }
    if (db_map_open(&dbm, db_path, 0, err, sizeof err)) {
        fprintf(stderr, "hp_calibrate: %s\n", err);
        return 1;
    }
    hp_params_for_db(&r.params, &dbm.db.header); /* the masks labelled as the database's were */
    r.max_frames = frames_at_most(optind, argc, argv, &r.cam);
    if (read_inputs(&r, optind, argc, argv, yw, yh))
        goto done;
    if (cal_recording_fit(&r.rec, &dbm.db, no_skin ? HP_CALIBRATE_NO_SKIN : 0, &res, err, sizeof err)) {
        fprintf(stderr, "hp_calibrate: refused, nothing written: %s\n", err);
        goto done;
    }
    if (res.skin_note)
        fprintf(stderr, "hp_calibrate: %s\n", res.skin_note);
    if (cal_write_profile(out, &r.cam, &res, err, sizeof err)) {
        fprintf(stderr, "hp_calibrate: %s\n", err);
        goto done;
    }
    fprintf(stderr, "hp_calibrate: %s: yaw %+.2f pitch %+.2f roll %+.2f deg from %d still frames (from frame %d), "
                    "%d reference entries; residual %.1f %% (uncorrected %.1f %%); %.2f s\n", out, res.mount.yaw,
            res.mount.pitch, res.mount.roll, res.frames, res.first_frame, res.references, 100 * res.residual,
            100 * res.residual_uncorrected, (double)(clock() - t0) / CLOCKS_PER_SEC);
    if (res.edge)
        fprintf(stderr, "hp_calibrate: the flat hand reaches out of the view at the frame's %s edge: fitted on what "
                        "is in view\n", res.edge);
    if (res.has_skin)
        fprintf(stderr, "hp_calibrate: skin learned from the flat hand (%s segmentation): %.1f %% of the hand's and "
                        "%.1f %% of the background's pixels told apart\n",
                res.segmentation == 0 ? "the given" : res.segmentation == 1 ? "a bright-hand"
                : res.segmentation == 2 ? "a dark-hand" : "a bootstrapped colour",
                res.skin_fit.hand_kept_permille / 10.0, res.skin_fit.background_rejected_permille / 10.0);
    cal_say_own_database(stderr, "hp_calibrate", out, &res);
    rc = 0;
done:
    cal_recording_free(&r.rec);
    db_map_close(&dbm);
    return rc;
}
