/* wrist.c - see wrist.h. */
#define _POSIX_C_SOURCE 200809L
#include "wrist.h"
#include "say.h"

#include "../binarize_spec.h"
#include "../clock.h"
#include "../json_line.h"
#include "../profile.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int wr_app_init(wr_app *a, const wr_config *cfg, wr_source *src, int src_mono, const hp_db *db, void *ws,
                size_t ws_size)
{
    memset(a, 0, sizeof *a);
    a->cfg = cfg;
    a->src = src;
    a->src_mono = src_mono;
    a->db = db;
    a->ws = ws;
    a->ws_size = ws_size;
    hp_params_default(&a->params);
    if (binarize_spec_parse(cfg->pose.binarize, &a->params.binarize)) {
        wr_say("[pose] binarize wants " BINARIZE_SPEC_HELP ", not '%s'\n", cfg->pose.binarize);
        return -1;
    }
    hp_params_for_db(&a->params, &db->header); /* the header was validated when the database opened */
    if (hp_pose_params_check(&cfg->pose.params, db, &a->parts) != HP_OK) {
        wr_say("[pose]: %s\n", hp_pose_params_reason(&cfg->pose.params, db));
        return -1;
    }
    a->pose_ws_size = hp_pose_workspace_size();
    if (posix_memalign(&a->pose_ws, 64, a->pose_ws_size)) {
        a->pose_ws = NULL;
        wr_say("no memory for the pose workspace\n");
        return -1;
    }
    hp_pose_workspace_init(a->pose_ws, a->pose_ws_size);
    if (cfg->pose.params.robot >= 0 && hp_db_robot(db, cfg->pose.params.robot, &a->robot) != HP_OK) {
        wr_say("the database has no robot %d\n", cfg->pose.params.robot);
        return -1;
    }
    wr_retarget_init(&a->rt, cfg->ch, cfg->nch, cfg->safety.ramp_speed, cfg->safety.hold_ramp_s);
    a->last_frame = a->last_valid = src->now(src);
    a->reopen_backoff = 0.25;
    a->match.index = -1;
    pthread_mutex_init(&a->reopen.mu, NULL);
    return 0;
}

void wr_app_free(wr_app *a)
{
    if (a->reopen.running) /* at exit: the reopen's own time, once */
        pthread_join(a->reopen.th, NULL);
    a->reopen.running = 0;
    pthread_mutex_destroy(&a->reopen.mu);
    free(a->pose_ws);
    a->pose_ws = NULL;
    if (a->cal.rec) {
        cal_recording_free(a->cal.rec);
        free(a->cal.rec);
        a->cal.rec = NULL;
    }
}

int wr_app_calibrate(wr_app *a, double seconds, const hp_camera *cam, const char *path, hp_sampler *sampler,
                     hp_skin_lut *lut)
{
    if (!(a->cal.rec = (cal_recording *)calloc(1, sizeof *a->cal.rec))) {
        wr_say("no memory for the calibration recording\n");
        return -1;
    }
    a->cal.state = WR_CAL_RUNNING;
    a->cal.until = a->src->now(a->src) + seconds;
    /* frames past a 60 fps camera's are dropped (and said); the workspace's
     * pages no frame reaches are never touched */
    a->cal.max_frames = seconds * 60 + 1 < HP_CALIBRATE_MAX_FRAMES ? (int)(seconds * 60) + 1 : HP_CALIBRATE_MAX_FRAMES;
    a->cal.path = path;
    a->cal.cam = *cam;
    a->cal.sampler = sampler;
    a->cal.lut = lut;
    a->cal.dropped = 0;
    wr_say("calibrating for %.1f s: hold the flat hand still for 1 s, then make a fist and "
                    "spread the fingers; outputs held in the safe pose\n", seconds);
    return 0;
}

/* A frame of the recording: its hand mask kept (nothing else is done with it). */
static void calibration_frame(wr_app *a, const hp_frame *f)
{
    char err[300];
    hp_params p = a->params;
    p.majority = 1; /* as hp_calibrate records */
    if (cal_recording_add(a->cal.rec, a->cal.max_frames, &a->cal.cam, &p, f, err, sizeof err) && !a->cal.dropped++)
        wr_say("calibration: %s\n", err);
}

/* With a learned skin (a profile's, or --calibrate's): a light that changes makes
 * the learned table lose the hand. When the hand is missing from more
 * than half of the last WR_DRIFT_WINDOW frames, advise calibrating again
 * (status byte, JSON, LED); the advice goes when the hand is back in
 * most of them. The skin itself is not re-learned from running frames:
 * with the pose unknown, a frame would teach the table whatever the
 * table already says. */
static void drift_frame(wr_app *a, int hand)
{
    int k = (int)(a->drift.n % WR_DRIFT_WINDOW);
    if (a->params.binarize.method != HP_BINARIZE_LEARNED)
        return; /* the box does not depend on the light it was learned under */
    if (a->drift.n >= WR_DRIFT_WINDOW)
        a->drift.lost -= !a->drift.hand[k];
    a->drift.hand[k] = (uint8_t)(hand != 0);
    a->drift.lost += !hand;
    a->drift.n++;
    if (a->drift.n < WR_DRIFT_WINDOW)
        return;
    if (a->cal.state != WR_CAL_ADVISED && 2 * a->drift.lost > WR_DRIFT_WINDOW) {
        a->drift.before = a->cal.state;
        a->cal.state = WR_CAL_ADVISED;
        wr_say("frame %u: the hand is lost in %d of the last %d frames since the calibration: "
                        "the light has changed? calibrate again (--calibrate)\n", a->frame, a->drift.lost,
                WR_DRIFT_WINDOW);
    } else if (a->cal.state == WR_CAL_ADVISED && 4 * a->drift.lost < WR_DRIFT_WINDOW) {
        a->cal.state = a->drift.before;
    }
}

/* The recording is over: fit, write, use; or keep what was in use. */
static void calibration_end(wr_app *a)
{
    char err[600];
    hp_calibration res;
    hp_sampler s;
    int st;
    if (cal_recording_fit(a->cal.rec, a->db, 0, &res, err, sizeof err)) {
        wr_say("calibration refused, the previous profile stays in use: %s\n", err);
        a->cal.state = WR_CAL_FAILED;
    } else if ((st = hp_sampler_for_db(&s, &a->db->header, &a->cal.cam, &res.mount)) != HP_OK) {
        wr_say("calibration: no sampler (%s), the previous profile stays in use\n", hp_strerror(st));
        a->cal.state = WR_CAL_FAILED;
    } else if (cal_write_profile(a->cal.path, &a->cal.cam, &res, err, sizeof err)) {
        wr_say("calibration not saved (%s), the previous profile stays in use\n", err);
        a->cal.state = WR_CAL_FAILED;
    } else {
        *a->cal.sampler = s;
        a->params.sampler = a->cal.sampler;
        if (res.has_skin)
            profile_use_skin(&res.skin, a->cal.lut, &a->params);
        else if (res.skin_note)
            wr_say("calibration: %s\n", res.skin_note);
        a->cal.state = WR_CAL_DONE;
        memset(&a->drift, 0, sizeof a->drift);
        wr_say("calibrated from %d of %d frames: yaw %+.2f pitch %+.2f roll %+.2f deg, residual "
                        "%.1f %%; %s written and in use\n", res.frames, cal_recording_frames(a->cal.rec), res.mount.yaw, res.mount.pitch,
                res.mount.roll, 100 * res.residual, a->cal.path);
        cal_say_own_database(stderr, "hp_wrist", a->cal.path, &res);
    }
    cal_recording_free(a->cal.rec);
    free(a->cal.rec);
    a->cal.rec = NULL;
    hp_pose_workspace_init(a->pose_ws, a->pose_ws_size); /* the tracker starts again on the new view */
}

/* the pose of a frame: the library's answer (hp_pose_estimate) */
static wr_status estimate(wr_app *a, const hp_frame *f)
{
    hp_features ft;
    int st, j;
    st = hp_features_extract(f, &a->params, a->ws, a->ws_size, &ft);
    a->silhouette = ft.silhouette;
    if (st == HP_NO_HAND)
        return WR_STATUS_NO_HAND;
    if (st != HP_OK) {
        wr_say("frame %u: %s\n", a->frame, hp_strerror(st));
        return WR_STATUS_NO_HAND;
    }
    st = hp_pose_estimate(a->db, &a->cfg->pose.params, &ft, a->pose_ws, a->pose_ws_size, &a->est);
    if (st == HP_NO_MATCH && a->est.match.cut) { /* the budget ran out before any entry was ruled on */
        a->match = a->est.match;
        a->cut++;
        return WR_STATUS_LOW_CONFIDENCE;
    }
    if (st != HP_OK) {
        if (st < 0)
            wr_say("frame %u: %s\n", a->frame, hp_strerror(st));
        return WR_STATUS_NO_HAND;
    }
    a->match = a->est.match; /* the runner-up is kept whatever k: the confidence test below has it */
    a->cut += a->match.cut;
    for (j = 0; j < HP_JOINTS; j++)
        a->pose[j] = a->est.joint_cdeg[j] / 100.0;
    for (j = 0; j < a->est.robot_joints; j++)
        a->robot_pose[j] = a->est.robot_cdeg[j] / 100.0;
    /* ambiguous: the runner-up is about as good as the best (E in Q8; a
     * perfect match, E = 0, is measured against E = 1) */
    if (a->cfg->pose.min_margin > 0 && a->match.runner_up >= 0 &&
        (double)(a->match.runner_up_e_q8 - a->match.e_q8) <
            a->cfg->pose.min_margin * (double)(a->match.e_q8 > 256 ? a->match.e_q8 : 256))
        return WR_STATUS_LOW_CONFIDENCE;
    return WR_STATUS_OK;
}

static void record_latency(wr_app *a, double proc_ms, double e2e_ms)
{
    a->proc_ms[a->nlat % WR_LAT_RING] = proc_ms;
    a->e2e_ms[a->nlat % WR_LAT_RING] = e2e_ms;
    a->nlat++;
}

/* the status a frame is recorded and sent with */
static wr_status frame_status(const wr_app *a)
{
    if (a->cal.state == WR_CAL_RUNNING)
        return WR_STATUS_CALIBRATING;
    return a->camera_lost ? WR_STATUS_CAMERA_LOST : a->last_status;
}

/* This step's commands, to every output. */
static void send_all(wr_app *a, double now, double t_capture, int have_frame, double t_proc0)
{
    wr_step s;
    int k;
    memset(&s, 0, sizeof s);
    s.cfg = a->cfg;
    s.now = now;
    s.wall = clock_wall_s();
    s.have_frame = have_frame;
    s.frames = a->frame;
    s.t_capture = t_capture;
    /* the commands carry the latency up to their own encoding */
    s.lat_s = have_frame ? (a->src_mono ? clock_mono_s() - t_capture : clock_mono_s() - t_proc0) : 0;
    s.flags = a->flags;
    s.status = frame_status(a);
    s.cal = a->cal.state;
    s.nch = a->cfg->nch;
    for (k = 0; k < s.nch; k++) {
        s.out[k] = wr_retarget_out(&a->rt, k);
        s.cmd[k] = wr_can_cdeg(s.out[k]);
    }
    s.have_pose = a->have_pose;
    s.est = &a->est;
    s.match = &a->match;
    s.pose = a->pose;
    s.robot = a->cfg->pose.params.robot >= 0 ? &a->robot : NULL;
    s.silhouette = &a->silhouette;
    s.outputs = a->out;
    s.nout = a->nout;
    wr_outputs_send(a->out, a->nout, &s);
    if (have_frame) { /* every output has its commands now */
        double t = clock_mono_s();
        record_latency(a, (t - t_proc0) * 1e3, a->src_mono ? (t - t_capture) * 1e3 : NAN);
    }
}

static wr_led_state led_state(uint8_t flags, wr_cal_state cal)
{
    if (flags & WR_FLAG_CAMERA_LOST)
        return WR_LED_CAMERA_LOST;
    if (cal == WR_CAL_RUNNING)
        return WR_LED_CALIBRATING;
    if (cal == WR_CAL_ADVISED)
        return WR_LED_RECALIBRATE;
    if (!(flags & WR_FLAG_ENABLED))
        return WR_LED_DISABLED;
    if (flags & (WR_FLAG_NO_HAND | WR_FLAG_WATCHDOG))
        return WR_LED_NO_HAND;
    return WR_LED_RUNNING;
}

static void *reopen_thread(void *arg)
{
    wr_app *a = (wr_app *)arg;
    int r = a->src->reopen(a->src);
    pthread_mutex_lock(&a->reopen.mu);
    a->reopen.result = r;
    a->reopen.done = 1;
    pthread_mutex_unlock(&a->reopen.mu);
    return NULL;
}

/* A camera's reopen is running on its thread (the source is its until it ends). */
static int reopening(wr_app *a)
{
    int done;
    if (!a->reopen.running)
        return 0;
    if (pthread_mutex_trylock(&a->reopen.mu) != 0)
        return 1;
    done = a->reopen.done;
    pthread_mutex_unlock(&a->reopen.mu);
    return !done;
}

/* The source's reopen: 0 open, -1 not, 1 still running. A camera's runs
 * on a thread (started here, its result taken on a later step); a file
 * source's, quick and on the virtual clock, here. */
static int reopen_source(wr_app *a)
{
    if (!a->src_mono)
        return a->src->reopen(a->src);
    if (a->reopen.running) {
        if (reopening(a))
            return 1;
        pthread_join(a->reopen.th, NULL); /* it has ended: no wait */
        a->reopen.running = 0;
        return a->reopen.result;
    }
    a->reopen.done = 0;
    if (pthread_create(&a->reopen.th, NULL, reopen_thread, a) != 0)
        return a->src->reopen(a->src); /* no thread: here, as a file's */
    a->reopen.running = 1;
    return 1;
}

/* The camera is lost and its next try is due: reopen it, with backoff. */
static void camera_reopen(wr_app *a, double now, int r)
{
    int st;
    if (!a->lost_logged)
        wr_say("camera lost (%s); reopening with backoff, outputs holding\n",
                r == WR_SRC_LOST ? "device error" : "no frames");
    a->lost_logged = 1;
    if ((st = reopen_source(a)) == 1)
        return;
    if (st == 0) { /* lost until a frame comes; give it its timeout */
        a->last_frame = now;
        a->next_reopen = now + a->cfg->camera.timeout_ms / 1e3;
    } else {
        if (a->reopen_backoff == 0.25 && a->src->last_error && a->src->last_error[0])
            wr_say("camera: %s\n", a->src->last_error); /* once per outage */
        a->next_reopen = now + a->reopen_backoff;
        a->reopen_backoff = a->reopen_backoff < 1.0 ? 2 * a->reopen_backoff : 2.0;
    }
}

/* The source's next frame (WR_SRC_*). A source that fails at once must
 * not spin the loop: the step still takes its 50 ms, and the heartbeat
 * stays at 20 Hz. */
static int next_frame(wr_app *a, hp_frame *f, double *t_capture)
{
    double t_step = clock_mono_s();
    int r = reopening(a) ? WR_SRC_LOST : a->src->next(a->src, f, t_capture, 0.05);
    if ((r == WR_SRC_LOST || r == WR_SRC_ERROR) && a->src_mono) {
        double left = 0.05 - (clock_mono_s() - t_step);
        if (left > 0) {
            struct timespec ts;
            ts.tv_sec = 0;
            ts.tv_nsec = (long)(left * 1e9);
            nanosleep(&ts, NULL);
        }
    }
    return r;
}

/* A frame arrived: counted, and the camera is there. */
static void frame_arrived(wr_app *a, double now)
{
    a->frame++;
    a->frames++;
    a->last_frame = now;
    a->camera_lost = 0;
}

/* A frame of the run (not of the calibration): its pose and statistics.
 * 1 when it gave a valid pose, the one the outputs follow. */
static int tracking_frame(wr_app *a, const hp_frame *f, double now)
{
    int valid;
    if (a->camera_lost)
        wr_say("camera back\n");
    frame_arrived(a, now);
    a->lost_logged = 0;
    a->reopen_backoff = 0.25;
    a->last_status = estimate(a, f);
    a->have_pose = a->last_status != WR_STATUS_NO_HAND;
    drift_frame(a, a->have_pose);
    valid = a->last_status == WR_STATUS_OK;
    a->posed += valid;
    a->no_hand += a->last_status == WR_STATUS_NO_HAND;
    a->low_conf += a->last_status == WR_STATUS_LOW_CONFIDENCE;
    if (valid)
        a->last_valid = now;
    return valid;
}

/* No frame: the camera is lost when the source says so or has given
 * nothing for timeout_ms; a lost one is reopened on its backoff. */
static void watch_camera(wr_app *a, int r, double now)
{
    if (r == WR_SRC_LOST || (r == WR_SRC_TIMEOUT && now - a->last_frame > a->cfg->camera.timeout_ms / 1e3)) {
        if (!a->camera_lost) {
            a->camera_losses++;
            a->next_reopen = now;
        }
        a->camera_lost = 1;
    }
    if (a->camera_lost && now >= a->next_reopen)
        camera_reopen(a, now, r);
}

/* This step's status flags (WR_FLAG_*, can_proto.h). */
static uint8_t step_flags(const wr_app *a, int have_frame, int valid, int enabled, double now)
{
    uint8_t fl = 0;
    if (enabled)
        fl |= WR_FLAG_ENABLED;
    if (valid)
        fl |= WR_FLAG_TRACKING;
    if (have_frame && a->last_status == WR_STATUS_NO_HAND)
        fl |= WR_FLAG_NO_HAND;
    if (have_frame && a->last_status == WR_STATUS_LOW_CONFIDENCE)
        fl |= WR_FLAG_LOW_CONFIDENCE;
    if (have_frame && a->last_status != WR_STATUS_NO_HAND && a->match.cut)
        fl |= WR_FLAG_BUDGET_CUT;
    if (a->camera_lost)
        fl |= WR_FLAG_CAMERA_LOST;
    if (now - a->last_valid > a->cfg->safety.watchdog_ms / 1e3)
        fl |= WR_FLAG_WATCHDOG;
    /* while calibrating the outputs go to the safe pose */
    if (a->cal.state == WR_CAL_RUNNING)
        fl = (uint8_t)((fl & ~(WR_FLAG_TRACKING | WR_FLAG_NO_HAND)) | WR_FLAG_SAFE);
    return fl;
}

int wr_app_step(wr_app *a)
{
    hp_frame f;
    double t_capture = 0, now, t_proc0 = 0;
    int r, enabled, have_frame = 0, valid = 0;

    r = next_frame(a, &f, &t_capture);
    now = a->src->now(a->src);
    if (a->cal.state == WR_CAL_RUNNING && (r == WR_SRC_END || now >= a->cal.until))
        calibration_end(a);
    if (r == WR_SRC_END) {
        a->ended = 1;
        return 1;
    }
    if (r == WR_SRC_FRAME) {
        t_proc0 = clock_mono_s();
        have_frame = 1;
        if (a->cal.state == WR_CAL_RUNNING) {
            frame_arrived(a, now);
            a->last_status = WR_STATUS_NO_HAND;
            a->have_pose = 0;
            calibration_frame(a, &f);
        } else {
            valid = tracking_frame(a, &f, now);
        }
    } else {
        watch_camera(a, r, now);
    }

    enabled = a->gpio ? wr_gpio_enabled(a->gpio, now) : 1;
    a->flags = step_flags(a, have_frame, valid, enabled, now);
    if (a->flags & WR_FLAG_WATCHDOG)
        a->watchdog_holds += have_frame && a->cal.state != WR_CAL_RUNNING; /* calibration holds by design */
    /* only a fresh valid pose moves the outputs; anything else holds;
     * while calibrating they go to the safe pose at their speed limit */
    if (a->cal.state == WR_CAL_RUNNING)
        wr_retarget_to_safe(&a->rt, now);
    else
        wr_retarget_step(&a->rt, now, !valid ? NULL : a->cfg->pose.params.robot >= 0 ? a->robot_pose : a->pose,
                         enabled);
    send_all(a, now, t_capture, have_frame, t_proc0);
    if (a->gpio)
        wr_gpio_led(a->gpio, led_state(a->flags, a->cal.state), now);
    return 0;
}

void wr_app_shutdown(wr_app *a, int sleep_real)
{
    double t = a->rt.last_t, end = t + a->cfg->safety.exit_ramp_ms / 1e3;
    int done = 0;
    a->flags = (uint8_t)((a->flags & ~(WR_FLAG_TRACKING)) | WR_FLAG_SAFE);
    while (!done && t < end) {
        t += 0.02;
        done = wr_retarget_to_safe(&a->rt, t);
        send_all(a, t, 0, 0, 0);
        if (sleep_real) {
            struct timespec ts = {0, 20000000};
            nanosleep(&ts, NULL);
        }
    }
    if (!done) { /* out of time: the rest of the way at once */
        int k;
        for (k = 0; k < a->rt.n; k++) {
            double s = a->cfg->ch[k].safe;
            a->rt.st[k].out = s < a->cfg->ch[k].min ? a->cfg->ch[k].min : s > a->cfg->ch[k].max ? a->cfg->ch[k].max : s;
        }
        send_all(a, t, 0, 0, 0);
    }
    if (a->nout) { /* let the last commands go out (the Maestro's transfers, the servos' answers) */
        int k;
        for (k = 0; k < 10; k++) {
            struct timespec ts = {0, 2000000};
            wr_outputs_poll(a->out, a->nout);
            nanosleep(&ts, NULL);
        }
    }
    if (a->gpio)
        wr_gpio_led(a->gpio, WR_LED_OFF, t);
}

static int cmp_d(const void *x, const void *y)
{
    double p = *(const double *)x, q = *(const double *)y;
    return (p > q) - (p < q);
}

static void med_max(const double *v, unsigned long n, double *med, double *p99, double *mx)
{
    double *s = (double *)malloc(sizeof(double) * (n ? n : 1));
    unsigned long i, m = 0;
    *med = *p99 = *mx = NAN;
    if (!s)
        return;
    for (i = 0; i < n; i++)
        if (!isnan(v[i]))
            s[m++] = v[i];
    if (m) {
        qsort(s, m, sizeof *s, cmp_d);
        *med = m % 2 ? s[m / 2] : 0.5 * (s[m / 2 - 1] + s[m / 2]);
        *p99 = s[(m * 99 + 99) / 100 - 1]; /* nearest rank: never below the median */
        *mx = s[m - 1];
    }
    free(s);
}

unsigned long wr_app_latency(const wr_app *a, wr_latency *proc, wr_latency *e2e)
{
    unsigned long n = a->nlat < WR_LAT_RING ? a->nlat : WR_LAT_RING;
    med_max(a->proc_ms, n, &proc->median, &proc->p99, &proc->max);
    med_max(a->e2e_ms, n, &e2e->median, &e2e->p99, &e2e->max);
    return n;
}
