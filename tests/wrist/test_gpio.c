/* test_gpio.c - deadman and LED over the line layer (gpio_lines.h
 * replaced): lines by name or offset, active-low and the pull passed down,
 * debounce, a failing read counts as released, LED patterns, everything
 * released at the end, a clear message for a missing chip or line. The
 * layer itself is tested over libgpiod in test_gpio_lines.c. */
#include "wrist_test.h"

#include <errno.h>

#include "wrist/gpio.h"

static int chip_dummy, line_dummy[2];
static int deadman_value, led_value, n_release, chip_closed, n_lines;
static wr_gpio_line_cfg got_cfg[2];
static char got_line[2][64];

wr_gpio_chip *__wrap_wr_gpio_chip_open(const char *chip);
void __wrap_wr_gpio_chip_close(wr_gpio_chip *chip);
wr_gpio_line *__wrap_wr_gpio_line_request(wr_gpio_chip *chip, const char *line, const wr_gpio_line_cfg *cfg);
int __wrap_wr_gpio_line_get(wr_gpio_line *line);
int __wrap_wr_gpio_line_set(wr_gpio_line *line, int level);
void __wrap_wr_gpio_line_release(wr_gpio_line *line);

wr_gpio_chip *__wrap_wr_gpio_chip_open(const char *chip)
{
    if (strcmp(chip, "gpiochip0")) {
        errno = ENOENT;
        return NULL;
    }
    return (wr_gpio_chip *)(void *)&chip_dummy;
}

void __wrap_wr_gpio_chip_close(wr_gpio_chip *chip)
{
    assert_ptr_equal(chip, &chip_dummy);
    chip_closed = 1;
}

wr_gpio_line *__wrap_wr_gpio_line_request(wr_gpio_chip *chip, const char *line, const wr_gpio_line_cfg *cfg)
{
    int k = cfg->output;
    assert_ptr_equal(chip, &chip_dummy);
    assert_non_null(cfg->consumer);
    if (!strcmp(line, "NOPE")) {
        errno = ENOENT;
        return NULL;
    }
    got_cfg[k] = *cfg;
    snprintf(got_line[k], sizeof got_line[k], "%s", line);
    if (k)
        led_value = cfg->initial;
    n_lines++;
    return (wr_gpio_line *)(void *)&line_dummy[k];
}

int __wrap_wr_gpio_line_get(wr_gpio_line *line)
{
    assert_ptr_equal(line, &line_dummy[0]);
    return deadman_value;
}

int __wrap_wr_gpio_line_set(wr_gpio_line *line, int level)
{
    assert_ptr_equal(line, &line_dummy[1]);
    led_value = level;
    return 0;
}

void __wrap_wr_gpio_line_release(wr_gpio_line *line)
{
    (void)line;
    n_release++;
}

static int reset(void **state)
{
    (void)state;
    deadman_value = led_value = n_release = chip_closed = n_lines = 0;
    memset(got_cfg, 0, sizeof got_cfg);
    memset(got_line, 0, sizeof got_line);
    return 0;
}

static void lines_requested_as_configured(void **state)
{
    wr_gpio g;
    (void)state;
    assert_int_equal(wr_gpio_open(&g, "gpiochip0", "DEADMAN", 1, 0.02, "LED", 0, 0), 0);
    assert_string_equal(got_line[0], "DEADMAN");
    assert_string_equal(got_line[1], "LED");
    assert_int_equal(got_cfg[0].output, 0);
    assert_int_equal(got_cfg[0].active_low, 1);
    assert_int_equal(got_cfg[1].output, 1);
    assert_int_equal(got_cfg[1].active_low, 0);
    assert_int_equal(got_cfg[1].initial, 0); /* the LED starts off */
    wr_gpio_close(&g);
    assert_int_equal(n_release, 2);
    assert_true(chip_closed);
    assert_int_equal(led_value, 0); /* switched off before release */
    assert_int_equal(wr_gpio_open(&g, "gpiochip0", "17", 0, 0.02, "27", 1, 0), 0);
    assert_string_equal(got_line[0], "17");
    assert_string_equal(got_line[1], "27");
    assert_int_equal(got_cfg[0].active_low, 0);
    assert_int_equal(got_cfg[1].active_low, 1);
    wr_gpio_close(&g);
}

static void missing_chip_or_line_is_refused_and_released(void **state)
{
    wr_gpio g;
    (void)state;
    assert_int_equal(wr_gpio_open(&g, "gpiochip0", "NOPE", 1, 0.02, "", 0, 0), -1);
    assert_true(chip_closed);
    assert_int_equal(wr_gpio_open(&g, "gpiochip0", "DEADMAN", 1, 0.02, "NOPE", 0, 0), -1);
    assert_int_equal(n_release, 1); /* the deadman, already requested */
    assert_int_equal(wr_gpio_open(&g, "gpiochip9", "DEADMAN", 1, 0.02, "", 0, 0), -1);
    assert_int_equal(n_lines, 1);
}

static void offsets_are_digit_strings(void **state)
{
    unsigned off = 99;
    (void)state;
    assert_true(wr_gpio_line_offset("27", &off));
    assert_int_equal(off, 27);
    assert_true(wr_gpio_line_offset("0", &off));
    assert_int_equal(off, 0);
    assert_false(wr_gpio_line_offset("", &off));
    assert_false(wr_gpio_line_offset("GPIO27", &off));
    assert_false(wr_gpio_line_offset("27a", &off));
    assert_false(wr_gpio_line_offset("-1", &off));
    assert_false(wr_gpio_line_offset("12345678901", &off)); /* no wrap-around */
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
        cmocka_unit_test_setup(lines_requested_as_configured, reset),
        cmocka_unit_test_setup(missing_chip_or_line_is_refused_and_released, reset),
        cmocka_unit_test_setup(offsets_are_digit_strings, reset),
        cmocka_unit_test_setup(deadman_is_debounced_and_fails_safe, reset),
        cmocka_unit_test_setup(led_patterns, reset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
