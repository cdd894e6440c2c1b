/* gpio.h - the deadman (enable) switch and the status LED through the
 * GPIO character device, with libgpiod 1.6 (Debian 12, Raspberry Pi OS
 * bookworm) or 2.x (Debian 13) through gpio_lines.h. Lines by name or by
 * offset on a chip (name, path, number or label). The deadman's input is
 * pulled towards released.
 *
 * The deadman's press is debounced in software (it counts once it has
 * held for debounce_ms); a release counts at once. A read that fails
 * counts as released, so a lost line stops the servos rather than freeing
 * them. */
#ifndef WR_GPIO_H
#define WR_GPIO_H

#include "gpio_lines.h"

typedef struct {
    int stable, pending;             /* debounced level, level being timed */
    double since;                    /* when pending began */
    double debounce_s;
} wr_debounce;

void wr_debounce_init(wr_debounce *d, double debounce_s, int level);
/* Feed a raw level at time t; returns the debounced level (a 1 must hold
 * for debounce_s, a 0 counts at once). */
int wr_debounce_update(wr_debounce *d, int raw, double t);

/* LED patterns, in priority order. */
typedef enum {
    WR_LED_RUNNING, WR_LED_NO_HAND, WR_LED_DISABLED, WR_LED_CAMERA_LOST, WR_LED_CALIBRATING, WR_LED_RECALIBRATE,
    WR_LED_OFF
} wr_led_state;

/* The LED level at time t for a state: running steady on; no hand 1 Hz
 * blink; deadman released a 100 ms flash every 2 s; camera lost 4 Hz
 * blink; calibrating two 100 ms flashes every second (hold the flat hand
 * still); calibration advised three 100 ms flashes every 2 s; off. */
int wr_led_level(wr_led_state s, double t);

typedef struct {
    wr_gpio_chip *chip;
    wr_gpio_line *deadman, *led;
    wr_debounce db;
    int has_deadman;
} wr_gpio;

/* Open chip and request the lines given ("" = not used; a string of
 * digits is an offset, anything else a line name). 0, or -1 with a
 * message on stderr. */
int wr_gpio_open(wr_gpio *g, const char *chip, const char *deadman, int deadman_active_low, double debounce_s,
                 const char *led, int led_active_low, double now);

/* The debounced deadman at time t: 1 held, 0 released (or unreadable).
 * Without a deadman line: always 1. */
int wr_gpio_enabled(wr_gpio *g, double t);

void wr_gpio_led(wr_gpio *g, wr_led_state s, double t);

/* Releases the lines (the LED is switched off first). */
void wr_gpio_close(wr_gpio *g);

#endif
