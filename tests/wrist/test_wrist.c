/* test_wrist.c - the loop (wrist.c) on a scripted source and a database
 * made from the source's own frames: poses followed, no-hand frames and
 * low confidence hold, the watchdog, the deadman (the GPIO line layer replaced)
 * holding and ramping back, a lost camera reopened with backoff while the
 * heartbeat goes on, and the exit to the safe pose. */
#include "wrist_test.h"

#include <math.h>

#include <time.h>

#include "handpose_stages.h"
#include "wrist/wrist.h"

enum { W = 160, H = 120, NSHAPES = 3, NENTRIES = 4 };
enum { EV_FRAME, EV_EMPTY, EV_LOST, EV_TIMEOUT };

static uint8_t img[NSHAPES + 1][W * H]; /* the last one is empty */
static int script[512], nscript, pos, n_reopen, reopen_ok, reopen_hold_ms, n_reopen_done;
static double vt;

/* a palm and 1..3 fingers: white on black */
static void draw(uint8_t *p, int fingers)
{
    int x, y, k;
    memset(p, 0, W * H);
    for (y = 60; y < 110; y++)
        for (x = 40; x < 120; x++)
            p[y * W + x] = 255;
    for (k = 0; k < fingers; k++)
        for (y = 15 + 10 * k; y < 60; y++)
            for (x = 45 + 25 * k; x < 60 + 25 * k; x++)
                p[y * W + x] = 255;
}

static int src_next(wr_source *s, hp_frame *f, double *t, double timeout)
{
    int ev;
    (void)s;
    (void)timeout;
    if (pos == nscript)
        return WR_SRC_END;
    ev = script[pos++];
    vt += 1 / 30.0;
    *t = vt;
    if (ev == EV_LOST)
        return WR_SRC_LOST;
    if (ev == EV_TIMEOUT)
        return WR_SRC_TIMEOUT;
    hp_frame_init(f, HP_FORMAT_GREY, ev == EV_EMPTY ? img[NSHAPES] : img[ev - 10], W * H, W, H, W);
    return WR_SRC_FRAME;
}

static int src_reopen(wr_source *s)
{
    (void)s;
    n_reopen++;
    if (reopen_hold_ms) { /* a device that takes this long to open again */
        struct timespec ts = {reopen_hold_ms / 1000, (long)(reopen_hold_ms % 1000) * 1000000L};
        nanosleep(&ts, NULL);
    }
    n_reopen_done++;
    return reopen_ok ? 0 : -1;
}

static double src_now(wr_source *s)
{
    (void)s;
    return vt;
}

static void src_close(wr_source *s)
{
    (void)s;
}

/* GPIO: one deadman line whose level the test sets */
static int chip_dummy, line_dummy, deadman;
wr_gpio_chip *__wrap_wr_gpio_chip_open(const char *chip);
void __wrap_wr_gpio_chip_close(wr_gpio_chip *chip);
wr_gpio_line *__wrap_wr_gpio_line_request(wr_gpio_chip *chip, const char *line, const wr_gpio_line_cfg *cfg);
int __wrap_wr_gpio_line_get(wr_gpio_line *line);
void __wrap_wr_gpio_line_release(wr_gpio_line *line);
wr_gpio_chip *__wrap_wr_gpio_chip_open(const char *chip)
{
    (void)chip;
    return (wr_gpio_chip *)(void *)&chip_dummy;
}
void __wrap_wr_gpio_chip_close(wr_gpio_chip *chip)
{
    (void)chip;
}
wr_gpio_line *__wrap_wr_gpio_line_request(wr_gpio_chip *chip, const char *line, const wr_gpio_line_cfg *cfg)
{
    (void)chip;
    (void)line;
    (void)cfg;
    return (wr_gpio_line *)(void *)&line_dummy;
}
int __wrap_wr_gpio_line_get(wr_gpio_line *line)
{
    (void)line;
    return deadman;
}
void __wrap_wr_gpio_line_release(wr_gpio_line *line)
{
    (void)line;
}

typedef struct {
    wr_config cfg;
    hp_db db;
    void *dbmem, *ws;
    size_t ws_size;
    wr_source src;
    wr_app app;
    wr_gpio gpio;
    wr_can can;
    char log[128];
} fixture;

/* The database: the features of the three shapes; entry k has every joint
 * at 20 (k + 1) degrees; entry 3 is shape 0 again (80 degrees), so shape 0
 * is ambiguous. */
static void make_db(fixture *x)
{
    hp_bitmap64 sil[NENTRIES], ridge[NENTRIES];
    uint8_t hlac[NENTRIES * HP_HLAC_SIZE];
    int16_t joints[NENTRIES * HP_JOINTS];
    hp_db_header h;
    hp_db_source s;
    hp_params p;
    size_t size = hp_db_size(NENTRIES);
    int k, j;
    hp_params_default(&p);
    p.binarize.method = HP_BINARIZE_FIXED;
    p.binarize.threshold = 128;
    for (k = 0; k < NENTRIES; k++) {
        hp_frame f;
        hp_features ft;
        hp_frame_init(&f, HP_FORMAT_GREY, img[k % NSHAPES], W * H, W, H, W);
        assert_int_equal(hp_features_extract(&f, &p, x->ws, x->ws_size, &ft), HP_OK);
        sil[k] = ft.silhouette;
        ridge[k] = ft.ridge;
        memcpy(hlac + k * HP_HLAC_SIZE, ft.hlac, HP_HLAC_SIZE);
        for (j = 0; j < HP_JOINTS; j++)
            joints[k * HP_JOINTS + j] = (int16_t)(2000 * (k + 1));
    }
    hp_db_header_default(&h, NENTRIES);
    s.count = NENTRIES;
    s.silhouettes = sil;
    s.ridges = ridge;
    s.hlac = hlac;
    s.joints = joints;
    s.weights = NULL;
    assert_int_equal(posix_memalign(&x->dbmem, 64, size), 0);
    assert_int_equal(hp_db_write(x->dbmem, size, &h, &s), HP_OK);
    assert_int_equal(hp_db_open(&x->db, x->dbmem, size, 0), HP_OK);
}

static fixture *setup_fixture(int with_gpio)
{
    fixture *x = (fixture *)calloc(1, sizeof *x);
    wr_channel_cfg *c;
    int k;
    for (k = 0; k < NSHAPES; k++)
        draw(img[k], k + 1);
    memset(img[NSHAPES], 0, W * H);
    x->ws_size = hp_features_workspace_size(W, H);
    x->ws = malloc(x->ws_size);
    make_db(x);
    wr_config_default(&x->cfg);
    snprintf(x->cfg.pose.binarize, sizeof x->cfg.pose.binarize, "128");
    x->cfg.pose.params.k = 1;
    x->cfg.camera.width = W;
    x->cfg.camera.height = H;
    x->cfg.safety.watchdog_ms = 200;
    x->cfg.safety.ramp_speed = 30;
    x->cfg.safety.hold_ramp_s = 0.5;
    x->cfg.safety.exit_ramp_ms = 2000;
    x->cfg.nch = 1;
    c = &x->cfg.ch[0];
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "index");
    c->nterms = 1;
    c->joint[0] = 6;
    c->weight[0] = 1;
    c->gain = 1;
    c->min = 0;
    c->max = 90;
    c->neutral = 0;
    c->safe = 10;
    c->max_speed = 300;
    c->can_slot = 0;
    c->maestro_channel = -1;
    x->src.next = src_next;
    x->src.reopen = src_reopen;
    x->src.now = src_now;
    x->src.close = src_close;
    x->src.last_error = NULL;
    vt = 0;
    pos = nscript = n_reopen = reopen_ok = reopen_hold_ms = n_reopen_done = 0;
    deadman = 1;
    assert_int_equal(wr_app_init(&x->app, &x->cfg, &x->src, 0, &x->db, x->ws, x->ws_size), 0);
    snprintf(x->log, sizeof x->log, "/tmp/hp_wrist_test_%ld_can.log", (long)getpid());
    assert_int_equal(wr_can_open(&x->can, NULL, x->log, 0), 0);
    assert_int_equal(wr_outputs_add(x->app.out, &x->app.nout, &wr_can_bus, &x->can), 0);
    if (with_gpio) {
        assert_int_equal(wr_gpio_open(&x->gpio, "gpiochip0", "DEADMAN", 0, 0.02, "", 0, 0), 0);
        x->app.gpio = &x->gpio;
    }
    return x;
}

static void free_fixture(fixture *x)
{
    if (x->app.gpio)
        wr_gpio_close(&x->gpio);
    wr_can_close(&x->can);
    unlink(x->log);
    wr_app_free(&x->app);
    free(x->dbmem);
    free(x->ws);
    free(x);
}

static void run(fixture *x, int ev, int n)
{
    int k;
    for (k = 0; k < n; k++) {
        script[nscript++] = ev;
        assert_int_equal(wr_app_step(&x->app), 0);
    }
}

static double out(fixture *x)
{
    return wr_retarget_out(&x->app.rt, 0);
}

static void follows_ramps_in_and_holds_without_a_hand(void **state)
{
    fixture *x = setup_fixture(0);
    double held;
    (void)state;
    run(x, 10 + 1, 1); /* shape 1: entry 1, 40 deg */
    assert_int_equal(x->app.match.index, 1);
    assert_true(x->app.flags & WR_FLAG_TRACKING);
    assert_near(out(x), 0, 1e-9);        /* the first step has no elapsed time */
    run(x, 11, 1);
    assert_near(out(x), 1, 1e-6);        /* ramp-in: 30 deg/s, not 300 */
    run(x, 11, 60);
    assert_near(out(x), 40, 1e-6);       /* arrived */
    run(x, 12, 1);                       /* entry 2: 60 deg at full speed */
    assert_near(out(x), 50, 1e-6);
    held = out(x);
    run(x, EV_EMPTY, 3);                 /* no hand: hold */
    assert_true(x->app.flags & WR_FLAG_NO_HAND);
    assert_false(x->app.flags & WR_FLAG_TRACKING);
    assert_false(x->app.flags & WR_FLAG_WATCHDOG); /* 100 ms */
    assert_near(out(x), held, 0);
    run(x, EV_EMPTY, 4);                 /* past 200 ms: the watchdog says so */
    assert_true(x->app.flags & WR_FLAG_WATCHDOG);
    run(x, 12, 1);                       /* back, after a short hold: full speed */
    assert_false(x->app.flags & WR_FLAG_WATCHDOG);
    assert_near(out(x), 60, 1e-6);
    free_fixture(x);
}

static void deadman_holds_and_reenable_ramps(void **state)
{
    fixture *x = setup_fixture(1);
    (void)state;
    run(x, 10, 80); /* entry 0: 20 deg */
    assert_true(x->app.flags & WR_FLAG_ENABLED);
    assert_near(out(x), 20, 1e-6);
    deadman = 0; /* released */
    run(x, 12, 3);
    assert_false(x->app.flags & WR_FLAG_ENABLED);
    assert_true(x->app.flags & WR_FLAG_TRACKING); /* still estimating */
    assert_near(out(x), 20, 0);                    /* but holding */
    deadman = 1;
    run(x, 12, 1); /* the press is debounced: 20 ms */
    assert_false(x->app.flags & WR_FLAG_ENABLED);
    run(x, 12, 1);
    assert_true(x->app.flags & WR_FLAG_ENABLED);
    assert_near(out(x), 21, 1e-6); /* towards 60 at the ramp speed */
    free_fixture(x);
}

static void lost_camera_reopens_with_backoff_and_heartbeat_goes_on(void **state)
{
    fixture *x = setup_fixture(0);
    uint8_t seq0;
    int k, tries;
    (void)state;
    run(x, 10, 40);
    seq0 = x->can.seq;
    run(x, EV_LOST, 1);
    assert_true(x->app.flags & WR_FLAG_CAMERA_LOST);
    assert_int_equal(n_reopen, 1);
    run(x, EV_LOST, 30); /* 1 s: backoff 0.25, 0.5 s: a few tries, not 30 */
    assert_true(n_reopen >= 3 && n_reopen <= 4);
    assert_int_equal((uint8_t)(x->can.seq - seq0), 31); /* a status frame every step */
    assert_near(out(x), 20, 1e-6);                        /* holding */
    reopen_ok = 1; /* the device is back: the next try (after the backoff) opens it */
    for (k = 0, tries = n_reopen; k < 100 && n_reopen == tries; k++)
        run(x, EV_TIMEOUT, 1);
    assert_true(k > 1 && k < 100);
    assert_true(x->app.flags & WR_FLAG_CAMERA_LOST); /* lost until a frame comes */
    run(x, 11, 1);
    assert_false(x->app.flags & WR_FLAG_CAMERA_LOST);
    assert_true(x->app.flags & WR_FLAG_TRACKING);
    assert_int_equal(x->app.camera_losses, 1);
    /* a camera that just stops sending counts as lost after camera.timeout_ms */
    x->cfg.camera.timeout_ms = 300;
    run(x, EV_TIMEOUT, 8);
    assert_false(x->app.flags & WR_FLAG_CAMERA_LOST);
    run(x, EV_TIMEOUT, 2);
    assert_true(x->app.flags & WR_FLAG_CAMERA_LOST);
    free_fixture(x);
}

/* A camera source that fails at once (a closed device) must not spin the
 * loop: each step still takes its 50 ms of real time. */
static void failing_camera_does_not_spin(void **state)
{
    fixture *x = setup_fixture(0);
    struct timespec t0, t1;
    double dt;
    (void)state;
    x->app.src_mono = 1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    run(x, EV_LOST, 6);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    dt = (double)(t1.tv_sec - t0.tv_sec) + (double)(t1.tv_nsec - t0.tv_nsec) / 1e9;
    assert_true(dt >= 6 * 0.05 - 0.01);
    assert_true(x->app.flags & WR_FLAG_CAMERA_LOST);
    free_fixture(x);
}

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

/* A camera whose reopen takes 2 s: the loop steps on at its 50 ms, a
 * status frame each step, while the reopen runs on its own thread; the
 * camera is used again once it is open and a frame comes. */
static void a_slow_camera_reopen_never_holds_the_loop(void **state)
{
    fixture *x = setup_fixture(0);
    double t0, t, longest = 0;
    uint8_t seq0;
    int k;
    (void)state;
    x->app.src_mono = 1;
    run(x, 10, 5);
    reopen_hold_ms = 2000;
    reopen_ok = 1;
    seq0 = x->can.seq;
    t0 = mono_s();
    run(x, EV_LOST, 1); /* lost: the reopen starts */
    for (k = 1; k < 200 && n_reopen_done == 0; k++) {
        t = mono_s();
        /* no script: a step that read the source meanwhile would end it (1) */
        assert_int_equal(wr_app_step(&x->app), 0);
        if (mono_s() - t > longest)
            longest = mono_s() - t;
    }
    assert_true(mono_s() - t0 >= 2.0);      /* the reopen took its 2 s ... */
    assert_int_equal(n_reopen, 1);          /* ... as one try, running all along */
    assert_true(longest < 0.1);             /* no step waited for it */
    assert_true(k >= 30);                   /* 20 steps a second through it */
    assert_int_equal((uint8_t)(x->can.seq - seq0), (uint8_t)k); /* a status frame each */
    assert_true(x->app.flags & WR_FLAG_CAMERA_LOST);
    reopen_hold_ms = 0;
    run(x, EV_TIMEOUT, 1);                  /* the result taken; lost until a frame comes */
    run(x, 11, 1);
    assert_false(x->app.flags & WR_FLAG_CAMERA_LOST);
    assert_true(x->app.flags & WR_FLAG_TRACKING);
    free_fixture(x);
}

static void exit_ramps_to_the_safe_pose(void **state)
{
    fixture *x = setup_fixture(0);
    FILE *f;
    char line[128], last_status[128] = "", last_target[128] = "";
    (void)state;
    run(x, 12, 80); /* 60 deg, after the ramp-in */
    assert_near(out(x), 60, 1e-6);
    wr_app_shutdown(&x->app, 0);
    assert_near(out(x), 10, 1e-9);
    wr_can_close(&x->can);
    f = fopen(x->log, "r");
    assert_non_null(f);
    while (fgets(line, sizeof line, f)) {
        if (strstr(line, " 300#"))
            strcpy(last_status, line);
        if (strstr(line, " 301#"))
            strcpy(last_target, line);
    }
    fclose(f);
    x->can.log = NULL;
    /* flags byte: SAFE (0x40) | ENABLED (1); the target 10.00 deg = 0x03E8 */
    assert_non_null(strstr(last_status, "#"));
    assert_int_equal(strncmp(strchr(last_status, '#') + 3, "41", 2), 0);
    assert_int_equal(strncmp(strchr(last_target, '#') + 1, "E803", 4), 0);
    free_fixture(x);
}

static void low_confidence_holds(void **state)
{
    fixture *x = setup_fixture(0);
    (void)state;
    x->cfg.pose.min_margin = 0.01;
    run(x, 10, 10); /* shape 0: entries 0 and 3 tie */
    assert_int_equal(x->app.match.index, 0);
    assert_int_equal(x->app.match.runner_up, 3);
    assert_true(x->app.flags & WR_FLAG_LOW_CONFIDENCE);
    assert_false(x->app.flags & WR_FLAG_TRACKING);
    assert_near(out(x), 0, 0);
    assert_int_equal(x->app.low_conf, 10);
    run(x, 12, 2); /* shape 2 is clear */
    assert_false(x->app.flags & WR_FLAG_LOW_CONFIDENCE);
    assert_true(x->app.flags & WR_FLAG_TRACKING);
    free_fixture(x);
}

/* A frame the search's budget cut is flagged and followed when the search
 * had ruled on an entry (its answer is the best of those), low confidence
 * and held when it had ruled on none; the summary counts both. */
static void a_frame_the_budget_cut_is_flagged(void **state)
{
    fixture *x = setup_fixture(0);
    (void)state;
    x->cfg.pose.params.budget = 1; /* less than one entry's full evaluation (10 units): no answer */
    run(x, 12, 4);                 /* shape 2: clear, when searched in full */
    assert_int_equal(x->app.match.cut, 1);
    assert_int_equal(x->app.match.index, -1);
    assert_true(x->app.flags & WR_FLAG_LOW_CONFIDENCE);
    assert_true(x->app.flags & WR_FLAG_BUDGET_CUT);
    assert_false(x->app.flags & WR_FLAG_TRACKING);
    assert_near(out(x), 0, 0);
    assert_int_equal(x->app.low_conf, 4);
    x->cfg.pose.params.budget = 15; /* one entry in full, then cut: an answer */
    run(x, 12, 30);
    assert_int_equal(x->app.match.cut, 1);
    assert_true(x->app.match.index >= 0);
    assert_true(x->app.flags & WR_FLAG_BUDGET_CUT);
    assert_true(x->app.flags & WR_FLAG_TRACKING);
    assert_false(x->app.flags & WR_FLAG_LOW_CONFIDENCE);
    assert_true(out(x) > 0); /* following it */
    assert_int_equal(x->app.low_conf, 4);
    assert_int_equal(x->app.cut, 34);
    x->cfg.pose.params.budget = 0;
    run(x, 12, 2);
    assert_int_equal(x->app.match.cut, 0);
    assert_false(x->app.flags & WR_FLAG_BUDGET_CUT);
    assert_true(x->app.flags & WR_FLAG_TRACKING);
    assert_int_equal(x->app.cut, 34);
    free_fixture(x);
}

/* The summary's p99 is the nearest-rank 99th percentile: with two frames
 * the slower one (it once came out as the faster, below the median). */
static void latency_percentiles_by_nearest_rank(void **state)
{
    static wr_app a;
    wr_latency p, e;
    unsigned long k;
    (void)state;
    memset(&a, 0, sizeof a);
    a.proc_ms[0] = 1.0;
    a.proc_ms[1] = 1.7;
    a.e2e_ms[0] = a.e2e_ms[1] = NAN;
    a.nlat = 2;
    assert_int_equal(wr_app_latency(&a, &p, &e), 2);
    assert_near(p.median, 1.35, 1e-12);
    assert_near(p.p99, 1.7, 1e-12);
    assert_near(p.max, 1.7, 1e-12);
    assert_true(isnan(e.median));
    for (k = 0; k < 200; k++) /* 1..200 ms: the 198th value is the 99th percentile */
        a.proc_ms[k] = a.e2e_ms[k] = (double)(k + 1);
    a.nlat = 200;
    wr_app_latency(&a, &p, &e);
    assert_near(p.median, 100.5, 1e-12);
    assert_near(p.p99, 198.0, 1e-12);
    assert_near(e.max, 200.0, 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(follows_ramps_in_and_holds_without_a_hand),
        cmocka_unit_test(deadman_holds_and_reenable_ramps),
        cmocka_unit_test(lost_camera_reopens_with_backoff_and_heartbeat_goes_on),
        cmocka_unit_test(a_slow_camera_reopen_never_holds_the_loop),
        cmocka_unit_test(failing_camera_does_not_spin),
        cmocka_unit_test(exit_ramps_to_the_safe_pose),
        cmocka_unit_test(low_confidence_holds),
        cmocka_unit_test(a_frame_the_budget_cut_is_flagged),
        cmocka_unit_test(latency_percentiles_by_nearest_rank),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
