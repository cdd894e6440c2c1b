/* gpio.c - see gpio.h. */
#define _POSIX_C_SOURCE 200809L
#include "gpio.h"
#include "say.h"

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

int wr_gpio_line_offset(const char *line, unsigned *offset)
{
    const char *p = line;
    unsigned long v;
    while (isdigit((unsigned char)*p))
        p++;
    if (!*line || *p || p - line > 9)
        return 0;
    v = strtoul(line, NULL, 10);
    *offset = (unsigned)v;
    return 1;
}

/* line of g->chip, or NULL with a message */
static wr_gpio_line *request(wr_gpio *g, const char *chip, const char *what, const char *line, int output,
                             int active_low)
{
    wr_gpio_line_cfg cfg = {0, 0, 0, NULL};
    wr_gpio_line *l;
    cfg.output = output;
    cfg.active_low = active_low;
    cfg.consumer = output ? "hp_wrist led" : "hp_wrist deadman";
    errno = 0;
    if (!(l = wr_gpio_line_request(g->chip, line, &cfg)))
        wr_say("GPIO %s line %s on %s: %s\n", what, line, chip,
                errno == ENOENT ? "no such line" : strerror(errno ? errno : EIO));
    return l;
}

int wr_gpio_open(wr_gpio *g, const char *chip, const char *deadman, int deadman_active_low, double debounce_s,
                 const char *led, int led_active_low, double now)
{
    memset(g, 0, sizeof *g);
    wr_debounce_init(&g->db, debounce_s, 0);
    (void)now;
    errno = 0;
    if (!(g->chip = wr_gpio_chip_open(chip))) {
        wr_say("GPIO chip %s: %s\n", chip, strerror(errno ? errno : ENOENT));
        return -1;
    }
    if (deadman && *deadman) {
        if (!(g->deadman = request(g, chip, "deadman", deadman, 0, deadman_active_low))) {
            wr_gpio_close(g);
            return -1;
        }
        g->has_deadman = 1;
    }
    if (led && *led && !(g->led = request(g, chip, "LED", led, 1, led_active_low))) {
        wr_gpio_close(g);
        return -1;
    }
    return 0;
}

int wr_gpio_enabled(wr_gpio *g, double t)
{
    if (!g->has_deadman)
        return 1;
    return wr_debounce_update(&g->db, wr_gpio_line_get(g->deadman) == 1, t);
}

void wr_gpio_led(wr_gpio *g, wr_led_state s, double t)
{
    if (g->led)
        wr_gpio_line_set(g->led, wr_led_level(s, t));
}

void wr_gpio_close(wr_gpio *g)
{
    if (g->led) {
        wr_gpio_line_set(g->led, 0);
        wr_gpio_line_release(g->led);
    }
    if (g->deadman)
        wr_gpio_line_release(g->deadman);
    if (g->chip)
        wr_gpio_chip_close(g->chip);
    memset(g, 0, sizeof *g);
}
