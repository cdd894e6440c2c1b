/* test_gpio.c - deadman and LED with libgpiod replaced: lines by name or
 * offset, active-low requested from the library, debounce, a failing read
 * counts as released, LED patterns, everything released at the end. */
#include "wrist_test.h"

#include "wrist/gpio.h"

static int chip_dummy, line_dummy[2];
static int deadman_value, led_value, requested_flags_in, requested_flags_out, n_release, chip_closed;
static unsigned got_offset;
static char found_name[64];

struct gpiod_chip *__wrap_gpiod_chip_open_lookup(const char *d);
void __wrap_gpiod_chip_close(struct gpiod_chip *c);
struct gpiod_line *__wrap_gpiod_chip_get_line(struct gpiod_chip *c, unsigned int off);
struct gpiod_line *__wrap_gpiod_chip_find_line(struct gpiod_chip *c, const char *name);
int __wrap_gpiod_line_request_input_flags(struct gpiod_line *l, const char *consumer, int flags);
int __wrap_gpiod_line_request_output_flags(struct gpiod_line *l, const char *consumer, int flags, int v);
int __wrap_gpiod_line_get_value(struct gpiod_line *l);
int __wrap_gpiod_line_set_value(struct gpiod_line *l, int v);
void __wrap_gpiod_line_release(struct gpiod_line *l);

struct gpiod_chip *__wrap_gpiod_chip_open_lookup(const char *d)
{
    return strcmp(d, "gpiochip0") ? NULL : (struct gpiod_chip *)(void *)&chip_dummy;
}

void __wrap_gpiod_chip_close(struct gpiod_chip *c)
{
    assert_ptr_equal(c, &chip_dummy);
    chip_closed = 1;
}

struct gpiod_line *__wrap_gpiod_chip_get_line(struct gpiod_chip *c, unsigned int off)
{
    (void)c;
    got_offset = off;
    return (struct gpiod_line *)(void *)&line_dummy[off == 27];
}

struct gpiod_line *__wrap_gpiod_chip_find_line(struct gpiod_chip *c, const char *name)
{
    (void)c;
    snprintf(found_name, sizeof found_name, "%s", name);
    if (!strcmp(name, "DEADMAN"))
        return (struct gpiod_line *)(void *)&line_dummy[0];
    if (!strcmp(name, "LED"))
        return (struct gpiod_line *)(void *)&line_dummy[1];
    return NULL;
}

int __wrap_gpiod_line_request_input_flags(struct gpiod_line *l, const char *consumer, int flags)
{
    assert_ptr_equal(l, &line_dummy[0]);
    assert_non_null(consumer);
    requested_flags_in = flags;
    return 0;
}

int __wrap_gpiod_line_request_output_flags(struct gpiod_line *l, const char *consumer, int flags, int v)
{
    assert_ptr_equal(l, &line_dummy[1]);
    (void)consumer;
    requested_flags_out = flags;
    led_value = v;
    return 0;
}

int __wrap_gpiod_line_get_value(struct gpiod_line *l)
{
    assert_ptr_equal(l, &line_dummy[0]);
    return deadman_value;
}

int __wrap_gpiod_line_set_value(struct gpiod_line *l, int v)
{
    assert_ptr_equal(l, &line_dummy[1]);
    led_value = v;
    return 0;
}

void __wrap_gpiod_line_release(struct gpiod_line *l)
{
    (void)l;
    n_release++;
}

static int reset(void **state)
{
    (void)state;
    deadman_value = led_value = requested_flags_in = requested_flags_out = n_release = chip_closed = 0;
    got_offset = 0;
    found_name[0] = 0;
    return 0;
}

static void lines_by_name_and_offset(void **state)
{
    wr_gpio g;
    (void)state;
    assert_int_equal(wr_gpio_open(&g, "gpiochip0", "DEADMAN", 1, 0.02, "LED", 0, 0), 0);
    assert_string_equal(found_name, "LED");
    assert_int_equal(requested_flags_in, GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW);
    assert_int_equal(requested_flags_out, 0);
    wr_gpio_close(&g);
    assert_int_equal(n_release, 2);
    assert_true(chip_closed);
    assert_int_equal(led_value, 0); /* switched off before release */
    assert_int_equal(wr_gpio_open(&g, "gpiochip0", "17", 0, 0.02, "27", 1, 0), 0);
    assert_int_equal(got_offset, 27);
    assert_int_equal(requested_flags_in, 0);
    assert_int_equal(requested_flags_out, GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW);
    wr_gpio_close(&g);
    assert_int_equal(wr_gpio_open(&g, "gpiochip0", "NOPE", 1, 0.02, "", 0, 0), -1);
    assert_true(chip_closed);
    assert_int_equal(wr_gpio_open(&g, "gpiochip9", "DEADMAN", 1, 0.02, "", 0, 0), -1);
}

static void deadman_is_debounced_and_fails_safe(void **state)
{
    wr_gpio g;
    (void)state;
    wr_gpio_open(&g, "gpiochip0", "DEADMAN", 1, 0.02, "", 0, 0);
    assert_int_equal(wr_gpio_enabled(&g, 0.000), 0); /* starts released */
    deadman_value = 1;
    assert_int_equal(wr_gpio_enabled(&g, 0.001), 0);
    assert_int_equal(wr_gpio_enabled(&g, 0.015), 0);
    deadman_value = 0; /* a bounce */
    assert_int_equal(wr_gpio_enabled(&g, 0.016), 0);
    deadman_value = 1;
    assert_int_equal(wr_gpio_enabled(&g, 0.020), 0);
    assert_int_equal(wr_gpio_enabled(&g, 0.039), 0);
    assert_int_equal(wr_gpio_enabled(&g, 0.041), 1); /* held for 20 ms */
    deadman_value = 0;                               /* a release stops at once */
    assert_int_equal(wr_gpio_enabled(&g, 0.042), 0);
    deadman_value = 1;
    assert_int_equal(wr_gpio_enabled(&g, 0.043), 0);
    assert_int_equal(wr_gpio_enabled(&g, 0.064), 1);
    deadman_value = -1; /* the line cannot be read: released */
    assert_int_equal(wr_gpio_enabled(&g, 0.065), 0);
    wr_gpio_close(&g);
    wr_gpio_open(&g, "gpiochip0", "", 1, 0.02, "", 0, 0); /* no deadman: always enabled */
    assert_int_equal(wr_gpio_enabled(&g, 0), 1);
    wr_gpio_close(&g);
}

static void led_patterns(void **state)
{
    wr_gpio g;
    int k, on;
    (void)state;
    wr_gpio_open(&g, "gpiochip0", "", 1, 0.02, "LED", 0, 0);
    wr_gpio_led(&g, WR_LED_RUNNING, 0.7);
    assert_int_equal(led_value, 1);
    for (on = k = 0; k < 1000; k++) /* 10 s */
        on += wr_led_level(WR_LED_NO_HAND, k * 0.01 + 0.005);
    assert_int_equal(on, 500);
    for (on = k = 0; k < 1000; k++)
        on += wr_led_level(WR_LED_DISABLED, k * 0.01 + 0.005);
    assert_int_equal(on, 50); /* 100 ms every 2 s */
    for (on = k = 0; k < 1000; k++)
        on += wr_led_level(WR_LED_CAMERA_LOST, k * 0.01 + 0.001);
    assert_true(on >= 480 && on <= 520);
    assert_int_equal(wr_led_level(WR_LED_CAMERA_LOST, 0.01), 1);
    assert_int_equal(wr_led_level(WR_LED_CAMERA_LOST, 0.20), 0);
    wr_gpio_led(&g, WR_LED_OFF, 0.7);
    assert_int_equal(led_value, 0);
    wr_gpio_close(&g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(lines_by_name_and_offset, reset),
        cmocka_unit_test_setup(deadman_is_debounced_and_fails_safe, reset),
        cmocka_unit_test_setup(led_patterns, reset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
