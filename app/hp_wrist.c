/* hp_wrist - the wrist unit's program: camera -> pose -> robot hand.
 *
 *   hp_wrist --config FILE [--source v4l2[:DEVICE]|file:PATH] [--realtime]
 *            [--db FILE] [--record FILE] [--can-log FILE] [--json TARGET]
 *            [--no-gpio] [--frames N]
 *   hp_wrist [--config FILE] --dbc        the DBC of this configuration (or the generic one)
 *   hp_wrist [--config FILE] --replay LOG  a session log as CSV on stdout
 *
 * Frames come from the V4L2 camera of the config (default) or from files;
 * each goes through the library (features, tracked exact search, mean of
 * the K best), the retargeting table, and every output the config enables
 * (SocketCAN, Pololu Maestro over USB, JSON lines), with the deadman switch
 * and status LED on GPIO. SIGINT or SIGTERM ramps the outputs to the safe
 * pose and exits. docs/hp_wrist.md explains every option and key.
 * Exit status: 0; 1 setup failed; 2 bad usage.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "blend.h"
#include "wrist/capture_v4l2.h"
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
            "       hp_wrist [--config FILE] --dbc\n"
            "       hp_wrist [--config FILE] --replay LOG\n"
            "\n"
            "  --config FILE      the INI configuration (docs/hp_wrist.md; examples in board/)\n"
            "  --source SRC       v4l2 (the config's [camera] device), v4l2:DEVICE, or\n"
            "                     file:PATH (a PGM/PPM/Y4M file or a directory of .pgm/.ppm)\n"
            "  --realtime         with file:, deliver frames at the camera's fps on the real clock\n"
            "                     (default: as fast as they are processed, on a virtual clock)\n"
            "  --db FILE          the database (default: [pose] db)\n"
            "  --record FILE      append every frame to a session log (docs/session-log.md)\n"
            "  --can-log FILE     also write every CAN frame to FILE in candump -l format\n"
            "  --json TARGET      JSON lines to - (stdout) or host:port (UDP), whatever [json] says\n"
            "  --no-gpio          ignore [gpio]: deadman always held, no LED\n"
            "  --frames N         stop after N frames\n"
            "  --dbc              print the DBC for this configuration's CAN frames and exit\n"
            "                     (without --config: base id 0x300, slots ch0..ch31)\n"
            "  --replay LOG       print a session log as CSV and exit\n"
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

int main(int argc, char **argv)
{
    const char *config_path = NULL, *source = "v4l2", *db_arg = NULL, *record = NULL, *can_log = NULL,
               *json_arg = NULL, *replay = NULL;
    int realtime = 0, no_gpio = 0, dbc = 0, a, st, rc = 0;
    long max_frames = -1;
    static wr_config cfg;
    char db_path[512];
    struct stat sb;
    void *map = MAP_FAILED, *ws = NULL;
    size_t ws_size;
    int fd;
    hp_db db;
    wr_source src;
    wr_v4l2 v4l2;
    wr_file_source fsrc;
    static wr_app app;
    wr_can can;
    wr_maestro maestro;
    wr_json json;
    wr_recorder rec;
    wr_gpio gpio;
    int have_can = 0, have_maestro = 0, have_json = 0, have_rec = 0, have_gpio = 0, mono_src;
    struct sigaction sa;

    for (a = 1; a < argc; a++) {
        const char *o = argv[a];
        int more = a + 1 < argc;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(o, "--config") && more) config_path = argv[++a];
        else if (!strcmp(o, "--source") && more) source = argv[++a];
        else if (!strcmp(o, "--db") && more) db_arg = argv[++a];
        else if (!strcmp(o, "--record") && more) record = argv[++a];
        else if (!strcmp(o, "--can-log") && more) can_log = argv[++a];
        else if (!strcmp(o, "--json") && more) json_arg = argv[++a];
        else if (!strcmp(o, "--replay") && more) replay = argv[++a];
        else if (!strcmp(o, "--frames") && more) {
            char *end;
            max_frames = strtol(argv[++a], &end, 10);
            if (*end || max_frames < 1) {
                fprintf(stderr, "hp_wrist: --frames wants a positive number\n");
                return 2;
            }
        } else if (!strcmp(o, "--realtime")) realtime = 1;
        else if (!strcmp(o, "--no-gpio")) no_gpio = 1;
        else if (!strcmp(o, "--dbc")) dbc = 1;
        else {
            fprintf(stderr, "hp_wrist: unknown or incomplete option '%s'\n", o);
            usage(stderr);
            return 2;
        }
    }
    if (config_path && wr_config_load(&cfg, config_path) < 0) {
        fprintf(stderr, "hp_wrist: %s\n", cfg.err);
        return 1;
    }
    if (replay) {
        const char *names[WR_MAX_CHANNELS];
        long n;
        int k;
        for (k = 0; k < WR_MAX_CHANNELS; k++)
            names[k] = config_path && k < cfg.nch ? cfg.ch[k].name : NULL;
        if ((n = wr_record_replay(replay, stdout, names)) < 0) {
            fprintf(stderr, "hp_wrist: %s: %s\n", replay, errno == EINVAL ? "not a session log" : strerror(errno));
            return 1;
        }
        fprintf(stderr, "hp_wrist: %s: %ld records\n", replay, n);
        return 0;
    }
    if (!config_path && dbc)
        wr_config_default(&cfg); /* the generic DBC: base 0x300, slots ch0..ch31 */
    else if (!config_path) {
        fprintf(stderr, "hp_wrist: --config FILE is needed\n");
        usage(stderr);
        return 2;
    }
    if (dbc) {
        static char text[65536];
        const char *names[WR_CAN_MAX_SLOTS] = {0};
        int k, nslots = 0;
        if (!cfg.nch)
            nslots = WR_CAN_MAX_SLOTS;
        for (k = 0; k < cfg.nch; k++)
            if (cfg.ch[k].can_slot >= 0) {
                names[cfg.ch[k].can_slot] = cfg.ch[k].name;
                if (cfg.ch[k].can_slot + 1 > nslots)
                    nslots = cfg.ch[k].can_slot + 1;
            }
        if (wr_can_dbc(cfg.can.base_id, nslots, names, text, sizeof text) < 0) {
            fprintf(stderr, "hp_wrist: no DBC for these CAN ids\n");
            return 1;
        }
        fputs(text, stdout);
        return 0;
    }

    if (db_arg)
        snprintf(db_path, sizeof db_path, "%s", db_arg);
    else
        resolve(db_path, sizeof db_path, config_path, cfg.pose.db);
    if ((fd = open(db_path, O_RDONLY)) < 0 || fstat(fd, &sb) < 0 || sb.st_size == 0 ||
        (map = mmap(NULL, (size_t)sb.st_size, PROT_READ, MAP_PRIVATE, fd, 0)) == MAP_FAILED) {
        fprintf(stderr, "hp_wrist: %s: %s\n", db_path, sb.st_size == 0 && fd >= 0 ? "empty" : strerror(errno));
        return 1;
    }
    close(fd);
    if ((st = hp_db_open(&db, map, (size_t)sb.st_size, 0)) != HP_OK) {
        fprintf(stderr, "hp_wrist: %s: %s\n", db_path, hp_strerror(st));
        return 1;
    }
    if (cfg.pose.parts == 1 && !(db.header.flags & HP_DB_FLAG_PARTS)) {
        fprintf(stderr, "hp_wrist: %s: [pose] parts = on, but the database has no part table\n", db_path);
        return 1;
    }
    if (!strncmp(source, "file:", 5)) {
        if (wr_file_source_open(&fsrc, &src, source + 5, cfg.camera.fps, realtime) < 0)
            return 1;
        mono_src = realtime;
    } else if (!strcmp(source, "v4l2") || !strncmp(source, "v4l2:", 5)) {
        const char *dev = source[4] == ':' ? source + 5 : cfg.camera.device;
        if (wr_v4l2_open(&v4l2, &src, dev, cfg.camera.width, cfg.camera.height, cfg.camera.format, cfg.camera.fps,
                         cfg.camera.buffers) < 0)
            fprintf(stderr, "hp_wrist: camera: %s; trying again while running\n", v4l2.err);
        mono_src = 1;
    } else {
        fprintf(stderr, "hp_wrist: --source wants v4l2, v4l2:DEVICE or file:PATH, not '%s'\n", source);
        return 2;
    }
    ws_size = hp_features_workspace_size(cfg.camera.width, cfg.camera.height);
    if (!ws_size || !(ws = malloc(ws_size))) {
        fprintf(stderr, "hp_wrist: no memory for a %dx%d workspace\n", cfg.camera.width, cfg.camera.height);
        return 1;
    }
    if (wr_app_init(&app, &cfg, &src, mono_src, &db, ws, ws_size) < 0)
        return 1;
    fprintf(stderr, "hp_wrist: %s: %u entries, %s answers (%s of %d)\n", db_path, db.count,
            app.parts ? "per-part" : "whole-hand", cfg.pose.estimate == BLEND_MEAN ? "mean" : "median",
            cfg.pose.blend);
    if (cfg.can.enabled || can_log) {
        if (wr_can_open(&can, cfg.can.enabled ? cfg.can.iface : NULL, can_log, src.now(&src)) < 0) {
            fprintf(stderr, "hp_wrist: %s: %s\n", can_log, strerror(errno));
            return 1;
        }
        app.can = &can;
        have_can = 1;
    }
    if (cfg.maestro.enabled) {
        if (wr_maestro_open(&maestro, cfg.maestro.serial_timeout_ms, src.now(&src)) < 0) {
            fprintf(stderr, "hp_wrist: libusb could not start\n");
            return 1;
        }
        app.maestro = &maestro;
        have_maestro = 1;
    }
    if (cfg.json.enabled || json_arg) {
        if (wr_json_open(&json, json_arg ? json_arg : cfg.json.target) < 0)
            return 1;
        app.json = &json;
        have_json = 1;
    }
    if (record) {
        char err[600];
        if (wr_recorder_open(&rec, record, err, sizeof err) < 0) {
            fprintf(stderr, "hp_wrist: %s\n", err);
            return 1;
        }
        app.rec = &rec;
        have_rec = 1;
    }
    if (cfg.gpio.enabled && !no_gpio) {
        if (wr_gpio_open(&gpio, cfg.gpio.chip, cfg.gpio.deadman, cfg.gpio.deadman_active_low,
                         cfg.gpio.debounce_ms / 1e3, cfg.gpio.led, cfg.gpio.led_active_low, src.now(&src)) < 0)
            return 1;
        app.gpio = &gpio;
        have_gpio = 1;
    }

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);

    while (!stop_requested && (max_frames < 0 || (long)app.frames < max_frames))
        if (wr_app_step(&app))
            break;
    wr_app_shutdown(&app, mono_src);
    {
        wr_latency pl, el;
        unsigned long n = wr_app_latency(&app, &pl, &el);
        fprintf(stderr, "hp_wrist: %lu frames (pose %lu, no hand %lu, low confidence %lu, watchdog holds %lu, "
                        "camera lost %lu times)",
                app.frames, app.posed, app.no_hand, app.low_conf, app.watchdog_holds, app.camera_losses);
        if (n)
            fprintf(stderr, "; processing median %.3f ms, p99 %.3f ms, max %.3f ms", pl.median, pl.p99, pl.max);
        if (n && mono_src && el.median == el.median)
            fprintf(stderr, "; capture to command median %.3f ms, p99 %.3f ms, max %.3f ms", el.median, el.p99,
                    el.max);
        fputc('\n', stderr);
    }
    if (have_gpio)
        wr_gpio_close(&gpio);
    if (have_rec)
        wr_recorder_close(&rec);
    if (have_json)
        wr_json_close(&json);
    if (have_maestro)
        wr_maestro_close(&maestro);
    if (have_can)
        wr_can_close(&can);
    src.close(&src);
    free(ws);
    munmap(map, (size_t)sb.st_size);
    return rc;
}
