/* gpio.c - see gpio.h. */
#define _POSIX_C_SOURCE 200809L
#include "gpio.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void wr_debounce_init(wr_debounce *d, double debounce_s, int level)
{
    d->stable = d->pending = level;
    d->since = 0;
    d->debounce_s = debounce_s;
}

int wr_debounce_update(wr_debounce *d, int raw, double t)
{
    if (!raw) { /* a release counts at once: stopping must never wait */
        d->stable = d->pending = 0;
        return 0;
    }
    if (raw == d->stable) {
        d->pending = raw;
        return d->stable;
    }
    if (raw != d->pending) { /* a new level: start timing it */
        d->pending = raw;
        d->since = t;
    }
    if (t - d->since >= d->debounce_s)
        d->stable = raw;
    return d->stable;
}

int wr_led_level(wr_led_state s, double t)
{
    double ph;
    switch (s) {
    case WR_LED_RUNNING:
        return 1;
    case WR_LED_NO_HAND:
        return fmod(t, 1.0) < 0.5;
    case WR_LED_DISABLED:
        return fmod(t, 2.0) < 0.1;
    case WR_LED_CAMERA_LOST:
        ph = fmod(t, 0.25);
        return ph < 0.125;
    case WR_LED_CALIBRATING:
        ph = fmod(t, 1.0);
        return ph < 0.1 || (ph >= 0.2 && ph < 0.3);
    case WR_LED_RECALIBRATE:
        ph = fmod(t, 2.0);
        return ph < 0.1 || (ph >= 0.2 && ph < 0.3) || (ph >= 0.4 && ph < 0.5);
    default:
        return 0;
    }
}

static struct gpiod_line *get_line(struct gpiod_chip *chip, const char *spec)
{
    const char *p = spec;
    while (isdigit((unsigned char)*p))
        p++;
    if (*spec && !*p)
        return gpiod_chip_get_line(chip, (unsigned)strtoul(spec, NULL, 10));
    return gpiod_chip_find_line(chip, spec);
}

int wr_gpio_open(wr_gpio *g, const char *chip, const char *deadman, int deadman_active_low, double debounce_s,
                 const char *led, int led_active_low, double now)
{
    memset(g, 0, sizeof *g);
    wr_debounce_init(&g->db, debounce_s, 0);
    (void)now;
    if (!(g->chip = gpiod_chip_open_lookup(chip))) {
        fprintf(stderr, "hp_wrist: GPIO chip %s: %s\n", chip, strerror(errno));
        return -1;
    }
    if (deadman && *deadman) {
        if (!(g->deadman = get_line(g->chip, deadman)) ||
            gpiod_line_request_input_flags(g->deadman, "hp_wrist deadman",
                                           deadman_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0) < 0) {
            fprintf(stderr, "hp_wrist: GPIO deadman line %s on %s: %s\n", deadman, chip, strerror(errno));
            g->deadman = NULL;
            wr_gpio_close(g);
            return -1;
        }
        g->has_deadman = 1;
    }
    if (led && *led) {
        if (!(g->led = get_line(g->chip, led)) ||
            gpiod_line_request_output_flags(g->led, "hp_wrist led",
                                            led_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0, 0) < 0) {
            fprintf(stderr, "hp_wrist: GPIO LED line %s on %s: %s\n", led, chip, strerror(errno));
            g->led = NULL;
            wr_gpio_close(g);
            return -1;
        }
    }
    return 0;
}

int wr_gpio_enabled(wr_gpio *g, double t)
{
    int v;
    if (!g->has_deadman)
        return 1;
    v = gpiod_line_get_value(g->deadman);
    return wr_debounce_update(&g->db, v == 1, t);
}

void wr_gpio_led(wr_gpio *g, wr_led_state s, double t)
{
    if (g->led)
        gpiod_line_set_value(g->led, wr_led_level(s, t));
}

void wr_gpio_close(wr_gpio *g)
{
    if (g->led) {
        gpiod_line_set_value(g->led, 0);
        gpiod_line_release(g->led);
    }
    if (g->deadman)
        gpiod_line_release(g->deadman);
    if (g->chip)
        gpiod_chip_close(g->chip);
    memset(g, 0, sizeof *g);
}
