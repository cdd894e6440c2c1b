/* wrist.h - hp_wrist's loop: frame -> features -> tracked exact search ->
 * retargeting -> outputs, with the watchdog, the deadman and the status
 * LED. hp_wrist.c sets it up from the config and the command line; tests
 * drive wr_app_step() directly.
 *
 * Every step waits at most 50 ms for a frame, so status frames keep coming
 * (a heartbeat) while the camera is gone; no output ever blocks it, and no
 * reconnect runs in it: a camera's reopen and the Maestro's look for its
 * device each run on a thread of their own. */
#ifndef WR_WRIST_H
#define WR_WRIST_H

#include <pthread.h>
#include <stdint.h>

#include "../calibrate.h"
#include "can_out.h"
#include "config.h"
#include "gpio.h"
#include "output.h"
#include "record.h"
#include "retarget.h"
#include "source.h"

#define WR_LAT_RING 4096
#define WR_DRIFT_WINDOW 60               /* frames (2 s at 30 fps) the light-change advice looks at */

typedef struct {
    const wr_config *cfg;
    wr_source *src;
    int src_mono;                    /* the source's clock is CLOCK_MONOTONIC (a camera) */
    const hp_db *db;
    hp_params params;
    void *ws;                        /* feature workspace, hp_features_workspace_size() */
    size_t ws_size;
    void *pose_ws;                   /* hp_pose_estimate's (its tracker), allocated by wr_app_init */
    size_t pose_ws_size;
    wr_retarget rt;

    wr_output out[WR_MAX_OUTPUTS];   /* the output buses, each step in order (output.h) */
    int nout;
    wr_gpio *gpio;                   /* the deadman and the LED: NULL = not used */

    /* state */
    double last_frame, last_valid, next_reopen, reopen_backoff;
    int camera_lost, lost_logged, ended;
    /* a camera's reopen runs on a thread of its own (open, format, buffers
     * and stream-on can take seconds after a re-plug): the loop does not
     * touch the source while it runs, and goes on stepping */
    struct {
        pthread_t th;
        pthread_mutex_t mu;
        int running, done, result;   /* done and result under mu */
    } reopen;
    uint8_t flags;
    uint32_t frame;
    double pose[HP_JOINTS];          /* the last pose, degrees (what the channels follow) */
    double robot_pose[HP_ROBOT_MAX_JOINTS]; /* with [robot]: the robot's joints, degrees (what they follow then) */
    hp_robot robot;                  /* with [robot]: the database's robot section */
    hp_bitmap64 silhouette;          /* the last frame's 64x64 silhouette ([json] silhouette) */
    hp_pose est;                     /* the library's answer for the last frame: with each joint's spread */
    int parts;                       /* per-part answers: [pose] parts resolved against the database */
    int have_pose;                   /* the last frame gave a pose */
    hp_match match;
    wr_status last_status;           /* the last frame's (status.h) */

    /* the strap-on calibration (wr_app_calibrate): the recording and where its profile goes */
    struct {
        wr_cal_state state;
        double until;                /* the source's clock: the recording ends */
        const char *path;            /* the profile written */
        hp_camera cam;
        cal_recording *rec;          /* while recording */
        int max_frames;              /* its workspace's: the seconds at 60 fps */
        hp_sampler *sampler;         /* the caller's: filled and used once fitted */
        hp_skin_lut *lut;            /* the caller's: the learned skin's table, once fitted */
        unsigned long dropped;       /* frames the recording could not take */
    } cal;

    /* with a learned skin: the hand in each of the last WR_DRIFT_WINDOW frames */
    struct {
        uint8_t hand[WR_DRIFT_WINDOW];
        unsigned long n;             /* frames since the start or the calibration */
        int lost;                    /* of the window, without a hand */
        wr_cal_state before;         /* the calibration state the advice replaced */
    } drift;

    /* figures */
    unsigned long frames, posed, no_hand, low_conf, watchdog_holds, camera_losses;
    unsigned long cut;               /* frames the search's budget cut (hp_pose_params.budget): followed, or
                                        low confidence when it had ruled on no entry */
    double proc_ms[WR_LAT_RING], e2e_ms[WR_LAT_RING];
    unsigned long nlat;
} wr_app;

/* Set up (everything given is kept by the caller; the pose workspace is
 * the app's, freed by wr_app_free). 0, or -1 with a message on stderr
 * (a [pose] the database cannot answer, no memory). */
int wr_app_init(wr_app *a, const wr_config *cfg, wr_source *src, int src_mono, const hp_db *db, void *ws,
                size_t ws_size);

/* Free what wr_app_init allocated (after wr_app_shutdown). */
void wr_app_free(wr_app *a);

/* Start the strap-on calibration: for the next `seconds` of the source's
 * clock the outputs ramp to and hold the safe pose, the LED shows
 * WR_LED_CALIBRATING and the frames are recorded; then cal_fit fits the
 * mount correction of camera cam, the profile is written to path (temp
 * file and rename) and *sampler, made from it, is used from the next
 * frame, with the learned skin's table (*lut) for colour frames. A
 * refused recording keeps the sampler and binarization in use (the previous
 * profile) and leaves path untouched; the status frame's calibration byte
 * says which (wr_cal_state). path and sampler are the caller's and must
 * outlive the calibration. 0, or -1 (no memory; reported). */
int wr_app_calibrate(wr_app *a, double seconds, const hp_camera *cam, const char *path, hp_sampler *sampler,
                     hp_skin_lut *lut);

/* One iteration. 0 to go on, 1 when the source has ended. */
int wr_app_step(wr_app *a);

/* Ramp to the safe pose (at most exit_ramp_ms, then the safe pose
 * exactly), sending it on every output. sleep_real: pace on the real clock
 * (a camera), else step through virtual time. */
void wr_app_shutdown(wr_app *a, int sleep_real);

typedef struct {
    double median, p99, max;         /* ms; NaN when there are none */
} wr_latency;

/* The last WR_LAT_RING frames' latencies: proc from the frame in hand to
 * its commands sent, e2e from the capture timestamp (camera and realtime
 * sources only). Returns how many frames they cover. */
unsigned long wr_app_latency(const wr_app *a, wr_latency *proc, wr_latency *e2e);

#endif
