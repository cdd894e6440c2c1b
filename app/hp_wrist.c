/* hp_wrist - the wrist unit's program: camera -> pose -> robot hand.
 *
 *   hp_wrist --config FILE [--source v4l2[:DEVICE]|file:PATH] [--realtime]
 *            [--db FILE] [--record FILE] [--can-log FILE] [--json TARGET]
 *            [--no-gpio] [--frames N] [--calibrate SECONDS]
 *   hp_wrist [--config FILE]... --dbc     the DBC of this configuration (or the generic one;
 *                                         several: of every hand on one bus)
 *   hp_wrist [--config FILE] --replay LOG  a session log as CSV on stdout
 *   hp_wrist --config FILE --print-config  the effective configuration as JSON
 *
 * Frames come from the V4L2 camera of the config (default) or from files;
 * each goes through the library (hp_features_extract, then
 * hp_pose_estimate: the product's answer unless [pose] says otherwise),
 * the retargeting table, and every output the config enables (SocketCAN,
 * Pololu Maestro over USB, JSON lines), with the deadman switch and status
 * LED on GPIO. SIGINT or SIGTERM ramps the outputs to the safe pose and
 * exits. docs/hp_wrist.md explains every option and key.
 * Exit status (docs/hp_sim.md has the table for both programs): 0; 1 a
 * configuration, database, device or file that failed; 2 bad usage.
 */
#define _GNU_SOURCE /* getopt_long */
#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "clock.h"
#include "handpose_stages.h"
#include "db_map.h"
#include "profile.h"
#include "wrist/capture_v4l2.h"
#include "wrist/config_json.h"
#include "wrist/json_out.h"
#include "wrist/source_file.h"
#include "wrist/wrist.h"

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: hp_wrist --config FILE [options]\n"
            "       hp_wrist [--config FILE]... --dbc\n"
            "       hp_wrist [--config FILE] --replay LOG\n"
            "       hp_wrist --config FILE [--db FILE] --print-config\n"
            "\n"
            "  --config FILE      the INI configuration (docs/hp_wrist.md; examples in board/)\n"
            "  --source SRC       v4l2 (the config's [camera] device), v4l2:DEVICE, or\n"
            "                     file:PATH (a PGM/PPM/Y4M file or a directory of .pgm/.ppm)\n"
            "  --realtime         with file:, deliver frames at the camera's fps on the real clock\n"
            "                     (default: as fast as they are processed, on a virtual clock)\n"
            "  --db FILE          the database (default: [pose] db, else the installed or build tree's)\n"
            "  --record FILE      append every frame to a session log (docs/session-log.md)\n"
            "  --can-log FILE     also write every CAN frame to FILE in candump -l format\n"
            "  --json TARGET      JSON lines to - (stdout), host:port or :port (UDP), whatever [json] says\n"
            "  --no-gpio          ignore [gpio]: deadman always held, no LED\n"
            "  --frames N         stop after N frames (or when a camera gives none for that long)\n"
            "  --calibrate SECONDS  first record SECONDS of the strap-on calibration (outputs held\n"
            "                     safe), fit the mount and write it into [camera] profile\n"
            "  --dbc              print the DBC for this configuration's CAN frames and exit\n"
            "                     (without --config: base id 0x300, slots ch0..ch31; with several\n"
            "                     --config: every hand on one bus, docs/two-hands.md)\n"
            "  --replay LOG       print a session log as CSV and exit\n"
            "  --print-config     print the effective configuration (every default filled in) as\n"
            "                     JSON and exit; with [robot] and --db, the channels' joints resolved\n"
            "  --help             this text\n");
}

/* a relative [pose] db is relative to the config file's directory */
static void resolve(char *out, size_t cap, const char *config_path, const char *p)
{
    const char *slash = strrchr(config_path, '/');
    if (p[0] == '/' || !slash)
        snprintf(out, cap, "%s", p);
    else
        snprintf(out, cap, "%.*s/%s", (int)(slash - config_path), config_path, p);
}

enum { EXIT_USAGE = 2, EXIT_SKIPPED = 3 };

typedef struct {
    const char *config_path, *source, *db, *record, *can_log, *json, *replay;
    const char *more_configs[3];     /* --dbc: the other hands' configs on the same bus */
    int nmore;
    int realtime, no_gpio, dbc, print_config;
    long max_frames;
    double calibrate;                /* --calibrate SECONDS, 0 without */
} args_t;

/* 0, 1 for --help, or -1 (bad usage, reported). */
static int parse_args(args_t *o, int argc, char **argv)
{
    static const struct option opts[] = {
        {"config", required_argument, NULL, 'c'}, {"source", required_argument, NULL, 's'},
        {"db", required_argument, NULL, 'd'},     {"record", required_argument, NULL, 'r'},
        {"can-log", required_argument, NULL, 'l'}, {"json", required_argument, NULL, 'j'},
        {"replay", required_argument, NULL, 'R'}, {"frames", required_argument, NULL, 'n'},
        {"realtime", no_argument, NULL, 't'},     {"no-gpio", no_argument, NULL, 'g'},
        {"dbc", no_argument, NULL, 'b'},          {"help", no_argument, NULL, 'h'},
        {"calibrate", required_argument, NULL, 'C'}, {"print-config", no_argument, NULL, 'P'},
        {NULL, 0, NULL, 0}};
    int c;
    char *end;
    memset(o, 0, sizeof *o);
    o->source = "v4l2";
    o->max_frames = -1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'c':
            if (!o->config_path)
                o->config_path = optarg;
            else if (o->nmore < 3)
                o->more_configs[o->nmore++] = optarg;
            else {
                fprintf(stderr, "hp_wrist: at most 4 --config (with --dbc: hands on one bus)\n");
                return -1;
            }
            break;
        case 's': o->source = optarg; break;
        case 'd': o->db = optarg; break;
        case 'P': o->print_config = 1; break;
        case 'r': o->record = optarg; break;
        case 'l': o->can_log = optarg; break;
        case 'j': {
            char host[128];
            const char *port;
            if (strcmp(optarg, "-") && wr_json_split_target(optarg, host, sizeof host, &port) < 0) {
                fprintf(stderr, "hp_wrist: --json wants -, host:port or :port (port 1..65535), not '%s'\n", optarg);
                return -1;
            }
            o->json = optarg;
            break;
        }
        case 'R': o->replay = optarg; break;
        case 'n':
            errno = 0;
            o->max_frames = strtol(optarg, &end, 10);
            if (!*optarg || *end || errno || o->max_frames < 1) {
                fprintf(stderr, "hp_wrist: --frames wants a positive number\n");
                return -1;
            }
            break;
        case 'C':
            errno = 0;
            o->calibrate = strtod(optarg, &end);
            if (!*optarg || *end || errno || !(o->calibrate >= 2 && o->calibrate <= 60)) {
                fprintf(stderr, "hp_wrist: --calibrate wants seconds, 2 to 60 (the recording: 1 s of still flat "
                                "hand, a fist, a spread)\n");
                return -1;
            }
            break;
        case 't': o->realtime = 1; break;
        case 'g': o->no_gpio = 1; break;
        case 'b': o->dbc = 1; break;
        case 'h': return 1;
        default:
            fprintf(stderr, "hp_wrist: unknown or incomplete option '%s'\n", argv[optind - 1]);
            return -1;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "hp_wrist: unexpected argument '%s'\n", argv[optind]);
        return -1;
    }
    return 0;
}

/* --replay: the session log as CSV. */
static int replay_log(const args_t *o, const wr_config *cfg)
{
    const char *names[WR_MAX_CHANNELS];
    long n;
    int k;
    for (k = 0; k < WR_MAX_CHANNELS; k++)
        names[k] = o->config_path && k < cfg->nch ? cfg->ch[k].name : NULL;
    if ((n = wr_record_replay(o->replay, stdout, names)) < 0) {
        fprintf(stderr, "hp_wrist: %s: %s\n", o->replay, errno == EINVAL ? "not a session log" : strerror(errno));
        return 1;
    }
    fprintf(stderr, "hp_wrist: %s: %ld records\n", o->replay, n);
    return 0;
}

/* One hand's slots and names from its config. */
static void dbc_hand(const wr_config *cfg, const char **names, wr_can_hand *h)
{
    int k;
    h->base_id = cfg->can.base_id;
    h->nslots = cfg->nch ? 0 : WR_CAN_MAX_SLOTS;
    h->names = names;
    for (k = 0; k < WR_CAN_MAX_SLOTS; k++)
        names[k] = NULL;
    for (k = 0; k < cfg->nch; k++)
        if (cfg->ch[k].can_slot >= 0) {
            names[cfg->ch[k].can_slot] = cfg->ch[k].name;
            if (cfg->ch[k].can_slot + 1 > h->nslots)
                h->nslots = cfg->ch[k].can_slot + 1;
        }
}

/* --dbc: the DBC of the configuration's CAN frames; with more --config,
 * of every hand on the bus (docs/two-hands.md). */
static int print_dbc(const args_t *o, const wr_config *cfg)
{
    static char text[262144];
    static wr_config more[3];
    static const char *names[4][WR_CAN_MAX_SLOTS];
    wr_can_hand h[4];
    int k;
    dbc_hand(cfg, names[0], &h[0]);
    for (k = 0; k < o->nmore; k++) {
        if (wr_config_load(&more[k], o->more_configs[k]) < 0) {
            fprintf(stderr, "hp_wrist: %s\n", more[k].err);
            return 1;
        }
        dbc_hand(&more[k], names[k + 1], &h[k + 1]);
    }
    if (wr_can_dbc_hands(h, 1 + o->nmore, text, sizeof text) < 0) {
        fprintf(stderr, "hp_wrist: no DBC for these CAN ids%s\n",
                o->nmore ? " (two hands on one bus need base ids at least their target frames apart)" : "");
        return 1;
    }
    fputs(text, stdout);
    return 0;
}

/* The database a run reads, mapped and opened: --db, the config's db
 * (relative to the config file), the installed share/handpose/hand.hpdb
 * beside the program, the build tree's. Its path into path (cap bytes). 0,
 * or 1 after saying why. */
static int open_db(const args_t *o, const wr_config *cfg, db_map *dbm, char *path, size_t cap)
{
    char err[600];
    if (o->db)
        snprintf(path, cap, "%s", o->db);
    else if (cfg->pose.db[0])
        resolve(path, cap, o->config_path, cfg->pose.db);
    else if (db_map_default_path(path, cap)) {
        fprintf(stderr, "hp_wrist: no --db given, no db in %s, and no default database at %s (make db; make "
                        "install)\n", o->config_path, path);
        return 1;
    }
    if (db_map_open(dbm, path, 0, err, sizeof err)) {
        fprintf(stderr, "hp_wrist: %s\n", err);
        return 1;
    }
    return 0;
}

/* --print-config: the effective configuration as JSON. With [robot] and
 * --db, its channels' joints resolved against that robot's names; with
 * [robot] alone, as written (joints_text), their terms empty. */
static int print_config(const args_t *o, wr_config *cfg)
{
    db_map dbm;
    hp_robot robot;
    char path[512];
    int rc = 1;
    if (!cfg->robot.name[0])
        return wr_config_print_json(cfg, hp_joint_names, HP_JOINTS, stdout) ? 1 : 0;
    if (!o->db)
        return wr_config_print_json(cfg, NULL, 0, stdout) ? 1 : 0;
    if (open_db(o, cfg, &dbm, path, sizeof path))
        return 1;
    if (wr_config_use_robot(cfg, &dbm.db) < 0)
        fprintf(stderr, "hp_wrist: %s\n", cfg->err);
    else if (hp_db_robot(&dbm.db, cfg->pose.params.robot, &robot) == HP_OK)
        rc = wr_config_print_json(cfg, robot.joint_names, robot.joints, stdout) ? 1 : 0;
    db_map_close(&dbm);
    return rc;
}

/* Everything a run holds; run() opens it in order and closes what it opened. */
typedef struct {
    db_map dbm;
    wr_source src;
    wr_v4l2 v4l2;
    wr_file_source fsrc;
    wr_app app;
    wr_gpio gpio;
    void *ws;
    int mono_src;
    int camera;                      /* the source is the V4L2 camera */
    profile prof;
    hp_sampler sampler;              /* with [camera] profile */
    hp_sampler cal_sampler;          /* --calibrate: the fitted one */
    hp_skin_lut lut, cal_lut;        /* the profile's learned skin; the calibration's */
    char profile_path[512];          /* [camera] profile, resolved */
    int have_profile;                /* it is there to use (without --calibrate: it must be) */
} run_t;

static int open_source(run_t *r, const args_t *o, const wr_config *cfg)
{
    if (!strncmp(o->source, "file:", 5)) {
        if (wr_file_source_open(&r->fsrc, &r->src, o->source + 5, cfg->camera.fps, o->realtime) < 0)
            return -1;
        r->mono_src = o->realtime;
    } else {
        const char *dev = o->source[4] == ':' ? o->source + 5 : cfg->camera.device;
        if (wr_v4l2_open(&r->v4l2, &r->src, dev, cfg->camera.width, cfg->camera.height, cfg->camera.format,
                         cfg->camera.fps, cfg->camera.buffers) < 0)
            fprintf(stderr, "hp_wrist: camera: %s; trying again while running\n", r->v4l2.err);
        r->mono_src = r->camera = 1;
    }
    return 0;
}

static void print_summary(const wr_app *app, int mono_src, const wr_v4l2 *cam)
{
    wr_latency pl, el;
    unsigned long n = wr_app_latency(app, &pl, &el);
    fprintf(stderr, "hp_wrist: %lu frames (pose %lu, no hand %lu, low confidence %lu, cut by the search's budget "
                    "%lu, watchdog holds %lu, camera lost %lu times)",
            app->frames, app->posed, app->no_hand, app->low_conf, app->cut, app->watchdog_holds,
            app->camera_losses);
    if (n)
        fprintf(stderr, "; processing median %.3f ms, p99 %.3f ms, max %.3f ms", pl.median, pl.p99, pl.max);
    if (n && mono_src && el.median == el.median)
        fprintf(stderr, "; capture to command median %.3f ms, p99 %.3f ms, max %.3f ms", el.median, el.p99, el.max);
    if (cam) /* frames the driver had to overwrite because the last was not taken in time */
        fprintf(stderr, "; camera %lu frames taken, %lu dropped, %.1f a second", cam->frames, cam->dropped,
                wr_v4l2_rate(cam));
    wr_outputs_summary(app->out, app->nout, stderr);
    fputc('\n', stderr);
}

/* [camera] profile: the sampler from the database's camera (format 2:
 * the spec's) and fixed rectangle to the profile's camera and mount. */
static int use_profile(run_t *r, const wr_config *cfg)
{
    char err[320];
    const char *path = r->profile_path;
    if (profile_load(&r->prof, path)) {
        fprintf(stderr, "hp_wrist: %s\n", r->prof.err);
        return -1;
    }
    if (r->prof.camera.width != cfg->camera.width || r->prof.camera.height != cfg->camera.height) {
        fprintf(stderr, "hp_wrist: %s: the profile's camera gives %dx%d frames, [camera] asks for %dx%d\n", path,
                r->prof.camera.width, r->prof.camera.height, cfg->camera.width, cfg->camera.height);
        return -1;
    }
    if (profile_sampler(&r->prof, cfg->camera.left, &r->dbm.db, &r->sampler, err, sizeof err)) {
        fprintf(stderr, "hp_wrist: %s: %s\n", path, err);
        return -1;
    }
    fprintf(stderr, "hp_wrist: %s: %s camera %dx%d, mount correction yaw %+.2f pitch %+.2f roll %+.2f deg%s\n", path,
            r->prof.camera.model == HP_CAMERA_FISHEYE ? "fisheye" : "pinhole", r->prof.camera.width,
            r->prof.camera.height, r->prof.mount.yaw, r->prof.mount.pitch, r->prof.mount.roll,
            r->prof.left || cfg->camera.left ? ", a left hand (its mirror image read)" : "");
    return 0;
}

/* --calibrate: the camera the recording comes from is the profile's (the
 * one calibration writes into); before there is one, the spec's camera
 * at the configured size, said so. 0, or -1 (reported). */
static int calibration_camera(run_t *r, const wr_config *cfg)
{
    if (!r->profile_path[0]) {
        fprintf(stderr, "hp_wrist: --calibrate writes [camera] profile, and the configuration has none\n");
        return -1;
    }
    if (access(r->profile_path, F_OK) == 0) {
        if (profile_load(&r->prof, r->profile_path)) {
            fprintf(stderr, "hp_wrist: %s\n", r->prof.err);
            return -1;
        }
        return 0;
    }
    r->have_profile = 0;
    memset(&r->prof, 0, sizeof r->prof);
    hp_db_spec_camera(&r->prof.camera, (uint32_t)cfg->camera.width, (uint32_t)cfg->camera.height);
    fprintf(stderr, "hp_wrist: %s does not exist yet: calibrating the spec's camera model at %dx%d (db_tools "
                    "camera-profile makes a profile of your camera's)\n", r->profile_path, cfg->camera.width,
            cfg->camera.height);
    return 0;
}

/* The outputs the configuration and the options ask for, into r->app. 0,
 * or -1 (reported; what did open is closed again). */
static int open_outputs(run_t *r, const args_t *o, const wr_config *cfg)
{
    wr_output_args args;
    args.can_log = o->can_log;
    args.json = o->json;
    args.record = o->record;
    if (wr_outputs_open(r->app.out, &r->app.nout, cfg, &args, r->src.now(&r->src)) < 0)
        return -1;
    if (cfg->gpio.enabled && !o->no_gpio) {
        if (wr_gpio_open(&r->gpio, cfg->gpio.chip, cfg->gpio.deadman, cfg->gpio.deadman_active_low,
                         cfg->gpio.debounce_ms / 1e3, cfg->gpio.led, cfg->gpio.led_active_low, r->src.now(&r->src)) < 0) {
            wr_outputs_close(r->app.out, &r->app.nout);
            return -1;
        }
        r->app.gpio = &r->gpio;
    }
    return 0;
}

static void close_outputs(run_t *r)
{
    if (r->app.gpio)
        wr_gpio_close(&r->gpio);
    r->app.gpio = NULL;
    wr_outputs_close(r->app.out, &r->app.nout);
}

/* The loop, until the source ends, a signal or --frames; then the safe
 * pose. With --frames N, a camera that gives no frame for as long as N
 * frames would take plus its timeout ends the run too (else a missing
 * camera would be waited for forever). 0, or -1 when it so ended. */
static int run_loop(run_t *r, long max_frames, const wr_config *cfg)
{
    double wait_s = max_frames > 0 ? max_frames / cfg->camera.fps + cfg->camera.timeout_ms / 1e3 : 0;
    double last_t = clock_mono_s();
    unsigned long last_n = 0;
    int rc = 0;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    while (!stop_requested && (max_frames < 0 || (long)r->app.frames < max_frames)) {
        if (wr_app_step(&r->app))
            break;
        if (r->app.frames != last_n) {
            last_n = r->app.frames;
            last_t = clock_mono_s();
        } else if (r->camera && max_frames > 0 && clock_mono_s() - last_t > wait_s) {
            fprintf(stderr, "hp_wrist: --frames %ld: no frame from the camera for %.1f s, stopping\n", max_frames,
                    clock_mono_s() - last_t);
            rc = -1;
            break;
        }
    }
    wr_app_shutdown(&r->app, r->mono_src);
    print_summary(&r->app, r->mono_src, r->camera ? &r->v4l2 : NULL);
    return rc;
}

/* Open everything in order, run, close in reverse what was opened. The
 * exit status. */
static int run(const args_t *o, wr_config *cfg)
{
    static run_t r;
    char db_path[512], err[600];
    const hp_pose_params *pp = &cfg->pose.params;
    size_t ws_size;
    int rc = 1;

    if (open_db(o, cfg, &r.dbm, db_path, sizeof db_path))
        return 1;
    if (wr_config_use_robot(cfg, &r.dbm.db) < 0) { /* [robot]: the channels read its joints */
        fprintf(stderr, "hp_wrist: %s\n", cfg->err);
        goto close_db;
    }
    if (hp_pose_params_check(pp, &r.dbm.db, NULL) != HP_OK) {
        fprintf(stderr, "hp_wrist: %s: [pose]: %s\n", db_path, hp_pose_params_reason(pp, &r.dbm.db));
        goto close_db;
    }
    if (cfg->camera.profile[0]) {
        resolve(r.profile_path, sizeof r.profile_path, o->config_path, cfg->camera.profile);
        r.have_profile = 1;
    }
    if (o->calibrate > 0 && calibration_camera(&r, cfg))
        goto close_db;
    if (o->calibrate > 0 && (cfg->camera.left || (r.have_profile && r.prof.left))) {
        fprintf(stderr, "hp_wrist: --calibrate: a left hand's calibration is not supported yet; calibrate with "
                        "the camera on the right hand, or run the left hand uncalibrated (docs/two-hands.md)\n");
        goto close_db;
    }
    if (r.have_profile && use_profile(&r, cfg))
        goto close_db;
    if (!r.have_profile && cfg->camera.left) { /* the box's points, mirrored */
        if (profile_sampler(NULL, 1, &r.dbm.db, &r.sampler, err, sizeof err)) {
            fprintf(stderr, "hp_wrist: [camera] handedness = left: %s\n", err);
            goto close_db;
        }
        fprintf(stderr, "hp_wrist: a left hand: its frames read as their mirror image\n");
    }
    if (open_source(&r, o, cfg) < 0)
        goto close_db;
    ws_size = hp_features_workspace_size(cfg->camera.width, cfg->camera.height);
    if (!ws_size || !(r.ws = malloc(ws_size))) {
        fprintf(stderr, "hp_wrist: no memory for a %dx%d workspace\n", cfg->camera.width, cfg->camera.height);
        goto close_source;
    }
    if (wr_app_init(&r.app, cfg, &r.src, r.mono_src, &r.dbm.db, r.ws, ws_size) < 0)
        goto free_ws;
    if (cfg->camera.left && !r.have_profile)
        r.app.params.sampler = &r.sampler;
    if (r.have_profile) {
        r.app.params.sampler = &r.sampler;
        if (!strcmp(cfg->pose.binarize, "auto") || !strcmp(cfg->pose.binarize, "skin"))
            profile_binarize(&r.prof, &r.lut, &r.app.params); /* the learned skin, unless [pose] chose */
    }
    if (o->calibrate > 0 && wr_app_calibrate(&r.app, o->calibrate, &r.prof.camera, r.profile_path, &r.cal_sampler,
                                          &r.cal_lut))
        goto free_app;
    if (pp->paper)
        fprintf(stderr, "hp_wrist: %s: %u entries, the best entry's angles (paper)\n", db_path, r.dbm.db.count);
    else
        fprintf(stderr, "hp_wrist: %s: %u entries, %s answers (%s of %d)\n", db_path, r.dbm.db.count,
                r.app.parts ? "per-part" : "whole-hand", pp->blend == HP_POSE_MEAN ? "mean" : "median", pp->k);
    if (open_outputs(&r, o, cfg) == 0) {
        if (run_loop(&r, o->max_frames, cfg) < 0)
            rc = 1;
        else /* file: frames of a directory that did not read */
            rc = r.fsrc.bad_files ? EXIT_SKIPPED : 0;
    }
    close_outputs(&r);
free_app:
    wr_app_free(&r.app);
free_ws:
    free(r.ws);
close_source:
    r.src.close(&r.src);
close_db:
    db_map_close(&r.dbm);
    return rc;
}

int main(int argc, char **argv)
{
    static wr_config cfg;
    args_t o;
    int st = parse_args(&o, argc, argv);
    if (st) {
        usage(st > 0 ? stdout : stderr);
        return st > 0 ? 0 : EXIT_USAGE;
    }
    if (strcmp(o.source, "v4l2") && strncmp(o.source, "v4l2:", 5) && strncmp(o.source, "file:", 5)) {
        fprintf(stderr, "hp_wrist: --source wants v4l2, v4l2:DEVICE or file:PATH, not '%s'\n", o.source);
        return EXIT_USAGE;
    }
    if (o.config_path && wr_config_load(&cfg, o.config_path) < 0) {
        fprintf(stderr, "hp_wrist: %s\n", cfg.err);
        return 1;
    }
    if (o.replay)
        return replay_log(&o, &cfg);
    if (!o.config_path && o.dbc)
        wr_config_default(&cfg); /* the generic DBC: base 0x300, slots ch0..ch31 */
    else if (!o.config_path) {
        fprintf(stderr, "hp_wrist: --config FILE is needed\n");
        usage(stderr);
        return EXIT_USAGE;
    }
    if (o.nmore && !o.dbc) {
        fprintf(stderr, "hp_wrist: one --config (several only with --dbc: the DBC of hands on one bus)\n");
        return EXIT_USAGE;
    }
    if (o.dbc)
        return print_dbc(&o, &cfg);
    if (o.print_config)
        return print_config(&o, &cfg);
    return run(&o, &cfg);
}
