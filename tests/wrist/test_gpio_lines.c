/* test_gpio_lines.c - the line layer over the installed libgpiod (1.x or
 * 2.x, whichever gpio_lines_vN.c the build chose), its calls replaced: a
 * chip by name, number, path or label; a line by offset or name; the
 * deadman an input pulled towards inactive with active-low passed down;
 * the LED an output with its initial level; values read and set; a missing
 * line refused with ENOENT; everything released. */
#include "wrist_test.h"

#include <errno.h>
#include <time.h> /* libgpiod 1.x's header uses struct timespec */

#include <gpiod.h>

#include "wrist/gpio_lines.h"

static int n_release, n_closed, value[2], last_set = -1;
static char opened[128];

static const wr_gpio_line_cfg deadman_low = {0, 1, 0, "t deadman"}, deadman_high = {0, 0, 0, "t deadman"},
                              led_on = {1, 0, 1, "t led"};

#ifdef GPIOD_LINE_BULK_MAX_LINES /* libgpiod 1.x */
static int chip_dummy, line_dummy[2];
static int flags_in, flags_out, initial_out;

struct gpiod_chip *__wrap_gpiod_chip_open_lookup(const char *d);
void __wrap_gpiod_chip_close(struct gpiod_chip *c);
struct gpiod_line *__wrap_gpiod_chip_get_line(struct gpiod_chip *c, unsigned int off);
struct gpiod_line *__wrap_gpiod_chip_find_line(struct gpiod_chip *c, const char *name);
int __wrap_gpiod_line_request_input_flags(struct gpiod_line *l, const char *consumer, int flags);
int __wrap_gpiod_line_request_output_flags(struct gpiod_line *l, const char *consumer, int flags, int v);
int __wrap_gpiod_line_get_value(struct gpiod_line *l);
int __wrap_gpiod_line_set_value(struct gpiod_line *l, int v);
void __wrap_gpiod_line_release(struct gpiod_line *l);

/* 1.6 looks chips up itself */
struct gpiod_chip *__wrap_gpiod_chip_open_lookup(const char *d)
{
    snprintf(opened, sizeof opened, "%s", d);
    return (struct gpiod_chip *)(void *)&chip_dummy;
}
void __wrap_gpiod_chip_close(struct gpiod_chip *c)
{
    assert_ptr_equal(c, &chip_dummy);
    n_closed++;
}
struct gpiod_line *__wrap_gpiod_chip_get_line(struct gpiod_chip *c, unsigned int off)
{
    assert_ptr_equal(c, &chip_dummy);
    return off == 17 || off == 27 ? (struct gpiod_line *)(void *)&line_dummy[off == 27] : NULL;
}
struct gpiod_line *__wrap_gpiod_chip_find_line(struct gpiod_chip *c, const char *name)
{
    assert_ptr_equal(c, &chip_dummy);
    if (!strcmp(name, "DEADMAN"))
        return (struct gpiod_line *)(void *)&line_dummy[0];
    if (!strcmp(name, "LED"))
        return (struct gpiod_line *)(void *)&line_dummy[1];
    errno = 0; /* 1.6 leaves errno alone when a name is not found */
    return NULL;
}
int __wrap_gpiod_line_request_input_flags(struct gpiod_line *l, const char *consumer, int flags)
{
    assert_ptr_equal(l, &line_dummy[0]);
    assert_string_equal(consumer, "t deadman");
    flags_in = flags;
    return 0;
}
int __wrap_gpiod_line_request_output_flags(struct gpiod_line *l, const char *consumer, int flags, int v)
{
    assert_ptr_equal(l, &line_dummy[1]);
    assert_string_equal(consumer, "t led");
    flags_out = flags;
    initial_out = v;
    return 0;
}
int __wrap_gpiod_line_get_value(struct gpiod_line *l)
{
    return value[l == (struct gpiod_line *)(void *)&line_dummy[1]];
}
int __wrap_gpiod_line_set_value(struct gpiod_line *l, int v)
{
    assert_ptr_equal(l, &line_dummy[1]);
    last_set = v;
    return 0;
}
void __wrap_gpiod_line_release(struct gpiod_line *l)
{
    (void)l;
    n_release++;
}

static void chip_names_as_given(void **state)
{
    const char *names[] = {"gpiochip0", "/dev/gpiochip1", "2", "pinctrl-bcm2835"};
    size_t k;
    (void)state;
    for (k = 0; k < sizeof names / sizeof *names; k++) {
        wr_gpio_chip *c = wr_gpio_chip_open(names[k]);
        assert_non_null(c);
        assert_string_equal(opened, names[k]);
        wr_gpio_chip_close(c);
    }
    assert_int_equal(n_closed, 4);
}

static void requests_as_configured(void **state)
{
    wr_gpio_chip *c = wr_gpio_chip_open("gpiochip0");
    wr_gpio_line *d, *l;
    (void)state;
    assert_non_null(d = wr_gpio_line_request(c, "DEADMAN", &deadman_low));
    assert_int_equal(flags_in, GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW | GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP);
    wr_gpio_line_release(d);
    assert_non_null(d = wr_gpio_line_request(c, "17", &deadman_high));
    assert_int_equal(flags_in, GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN);
    assert_non_null(l = wr_gpio_line_request(c, "27", &led_on));
    assert_int_equal(flags_out, 0);
    assert_int_equal(initial_out, 1);
    value[0] = 1;
    assert_int_equal(wr_gpio_line_get(d), 1);
    value[0] = -1;
    assert_int_equal(wr_gpio_line_get(d), -1);
    assert_int_equal(wr_gpio_line_set(l, 0), 0);
    assert_int_equal(last_set, 0);
    wr_gpio_line_release(l);
    wr_gpio_line_release(d);
    assert_int_equal(n_release, 3);
    errno = 0;
    assert_null(wr_gpio_line_request(c, "NOPE", &deadman_low));
    assert_int_equal(errno, ENOENT);
    assert_null(wr_gpio_line_request(c, "5", &deadman_low));
    assert_int_equal(errno, ENOENT);
    wr_gpio_chip_close(c);
}

#else /* libgpiod 2.x */
static int n_requests;
static enum gpiod_line_direction dir[2];
static enum gpiod_line_bias bias[2];
static int active_low[2], out_value[2];
static unsigned req_offset[2];
static char consumer[2][32];
static int request_dummy[2];

struct gpiod_chip *__wrap_gpiod_chip_open(const char *path);
void __wrap_gpiod_chip_close(struct gpiod_chip *c);
struct gpiod_chip_info *__wrap_gpiod_chip_get_info(struct gpiod_chip *c);
const char *__wrap_gpiod_chip_info_get_label(struct gpiod_chip_info *i);
void __wrap_gpiod_chip_info_free(struct gpiod_chip_info *i);
int __wrap_gpiod_chip_get_line_offset_from_name(struct gpiod_chip *c, const char *name);
struct gpiod_line_request *__wrap_gpiod_chip_request_lines(struct gpiod_chip *c, struct gpiod_request_config *rc,
                                                           struct gpiod_line_config *lc);
enum gpiod_line_value __wrap_gpiod_line_request_get_value(struct gpiod_line_request *r, unsigned int off);
int __wrap_gpiod_line_request_set_value(struct gpiod_line_request *r, unsigned int off, enum gpiod_line_value v);
void __wrap_gpiod_line_request_release(struct gpiod_line_request *r);

/* 2.x opens paths only: every chip the test knows is /dev/gpiochip0..2,
 * and the third is labelled pinctrl-bcm2835 */
static int chips[3];
struct gpiod_chip *__wrap_gpiod_chip_open(const char *path)
{
    snprintf(opened, sizeof opened, "%s", path);
    if (!strncmp(path, "/dev/gpiochip", 13) && path[13] >= '0' && path[13] <= '2' && !path[14])
        return (struct gpiod_chip *)(void *)&chips[path[13] - '0'];
    errno = ENOENT;
    return NULL;
}
void __wrap_gpiod_chip_close(struct gpiod_chip *c)
{
    (void)c;
    n_closed++;
}
struct gpiod_chip_info *__wrap_gpiod_chip_get_info(struct gpiod_chip *c)
{
    return (struct gpiod_chip_info *)(void *)c;
}
const char *__wrap_gpiod_chip_info_get_label(struct gpiod_chip_info *i)
{
    return (void *)i == (void *)&chips[2] ? "pinctrl-bcm2835" : "other";
}
void __wrap_gpiod_chip_info_free(struct gpiod_chip_info *i)
{
    (void)i;
}
int __wrap_gpiod_chip_get_line_offset_from_name(struct gpiod_chip *c, const char *name)
{
    (void)c;
    if (!strcmp(name, "DEADMAN"))
        return 17;
    if (!strcmp(name, "LED"))
        return 27;
    errno = ENOENT;
    return -1;
}
/* reads the real libgpiod configuration objects the layer built */
struct gpiod_line_request *__wrap_gpiod_chip_request_lines(struct gpiod_chip *c, struct gpiod_request_config *rc,
                                                           struct gpiod_line_config *lc)
{
    unsigned off;
    struct gpiod_line_settings *s;
    int k;
    (void)c;
    assert_int_equal(gpiod_line_config_get_num_configured_offsets(lc), 1);
    assert_int_equal(gpiod_line_config_get_configured_offsets(lc, &off, 1), 1);
    if (off != 17 && off != 27) {
        errno = EINVAL;
        return NULL;
    }
    k = off == 27;
    assert_non_null(s = gpiod_line_config_get_line_settings(lc, off));
    req_offset[k] = off;
    dir[k] = gpiod_line_settings_get_direction(s);
    bias[k] = gpiod_line_settings_get_bias(s);
    active_low[k] = gpiod_line_settings_get_active_low(s);
    out_value[k] = gpiod_line_settings_get_output_value(s);
    gpiod_line_settings_free(s);
    snprintf(consumer[k], sizeof consumer[k], "%s", gpiod_request_config_get_consumer(rc));
    n_requests++;
    return (struct gpiod_line_request *)(void *)&request_dummy[k];
}
enum gpiod_line_value __wrap_gpiod_line_request_get_value(struct gpiod_line_request *r, unsigned int off)
{
    int k = (void *)r == (void *)&request_dummy[1];
    assert_int_equal(off, req_offset[k]);
    return value[k] < 0 ? GPIOD_LINE_VALUE_ERROR : value[k] ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE;
}
int __wrap_gpiod_line_request_set_value(struct gpiod_line_request *r, unsigned int off, enum gpiod_line_value v)
{
    assert_ptr_equal(r, &request_dummy[1]);
    assert_int_equal(off, req_offset[1]);
    last_set = v == GPIOD_LINE_VALUE_ACTIVE;
    return 0;
}
void __wrap_gpiod_line_request_release(struct gpiod_line_request *r)
{
    (void)r;
    n_release++;
}

static void chip_names_as_given(void **state)
{
    const char *names[][2] = {{"gpiochip0", "/dev/gpiochip0"},
                              {"/dev/gpiochip1", "/dev/gpiochip1"},
                              {"2", "/dev/gpiochip2"}};
    wr_gpio_chip *c;
    size_t k;
    (void)state;
    for (k = 0; k < sizeof names / sizeof *names; k++) {
        assert_non_null(c = wr_gpio_chip_open(names[k][0]));
        assert_string_equal(opened, names[k][1]);
        wr_gpio_chip_close(c);
    }
    /* by label: the chip among /dev/gpiochip* whose label matches (this
     * machine's /dev is read, so only where it has such devices) */
    c = wr_gpio_chip_open("no-such-label");
    assert_null(c);
    assert_int_equal(errno, ENOENT);
    assert_null(wr_gpio_chip_open("gpiochip7"));
    assert_null(wr_gpio_chip_open(""));
}

static void requests_as_configured(void **state)
{
    wr_gpio_chip *c = wr_gpio_chip_open("gpiochip0");
    wr_gpio_line *d, *l;
    (void)state;
    assert_non_null(d = wr_gpio_line_request(c, "DEADMAN", &deadman_low));
    assert_int_equal(req_offset[0], 17);
    assert_int_equal(dir[0], GPIOD_LINE_DIRECTION_INPUT);
    assert_int_equal(bias[0], GPIOD_LINE_BIAS_PULL_UP);
    assert_true(active_low[0]);
    assert_string_equal(consumer[0], "t deadman");
    wr_gpio_line_release(d);
    assert_non_null(d = wr_gpio_line_request(c, "17", &deadman_high));
    assert_int_equal(bias[0], GPIOD_LINE_BIAS_PULL_DOWN);
    assert_false(active_low[0]);
    assert_non_null(l = wr_gpio_line_request(c, "LED", &led_on));
    assert_int_equal(req_offset[1], 27);
    assert_int_equal(dir[1], GPIOD_LINE_DIRECTION_OUTPUT);
    assert_int_equal(out_value[1], GPIOD_LINE_VALUE_ACTIVE);
    assert_string_equal(consumer[1], "t led");
    value[0] = 1;
    assert_int_equal(wr_gpio_line_get(d), 1);
    value[0] = 0;
    assert_int_equal(wr_gpio_line_get(d), 0);
    value[0] = -1;
    assert_int_equal(wr_gpio_line_get(d), -1);
    assert_int_equal(wr_gpio_line_set(l, 1), 0);
    assert_int_equal(last_set, 1);
    assert_int_equal(wr_gpio_line_set(l, 0), 0);
    assert_int_equal(last_set, 0);
    wr_gpio_line_release(l);
    wr_gpio_line_release(d);
    assert_int_equal(n_release, 3);
    errno = 0;
    assert_null(wr_gpio_line_request(c, "NOPE", &deadman_low));
    assert_int_equal(errno, ENOENT);
    assert_null(wr_gpio_line_request(c, "5", &deadman_low)); /* the chip refuses it */
    assert_int_equal(n_requests, 3);
    wr_gpio_chip_close(c);
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(chip_names_as_given),
        cmocka_unit_test(requests_as_configured),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
