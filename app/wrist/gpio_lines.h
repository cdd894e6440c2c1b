/* gpio_lines.h - one GPIO line requested from a chip, over whichever
 * libgpiod the wrist app is built with: gpio_lines_v1.c for libgpiod 1.6
 * (Debian 12, Raspberry Pi OS bookworm), gpio_lines_v2.c for 2.x (Debian
 * 13). The build picks one from `pkg-config --modversion libgpiod`; gpio.c
 * is written on this layer alone, so both behave the same.
 *
 * A chip is named as libgpiod 1.6's lookup names it: "gpiochip0", a path
 * ("/dev/gpiochip0"), a number ("0") or its label ("pinctrl-bcm2835"). A
 * line is an offset (a string of digits) or a line name. */
#ifndef WR_GPIO_LINES_H
#define WR_GPIO_LINES_H

typedef struct wr_gpio_chip wr_gpio_chip;
typedef struct wr_gpio_line wr_gpio_line;

/* The chip, or NULL with errno set. The caller owns it until
 * wr_gpio_chip_close. */
wr_gpio_chip *wr_gpio_chip_open(const char *chip);
void wr_gpio_chip_close(wr_gpio_chip *chip);

/* How a line is requested: an input pulled towards its inactive level (a
 * switch that comes loose reads released), or an output starting at
 * `initial` (logical, after active_low). */
typedef struct {
    int output;
    int active_low;
    int initial;
    const char *consumer; /* shown by gpioinfo */
} wr_gpio_line_cfg;

/* Requests one line of chip; NULL with errno set (ENOENT: no such line).
 * The line is the caller's until wr_gpio_line_release, which must come
 * before the chip's close. */
wr_gpio_line *wr_gpio_line_request(wr_gpio_chip *chip, const char *line, const wr_gpio_line_cfg *cfg);
/* Logical level 1 or 0; -1 when it cannot be read. */
int wr_gpio_line_get(wr_gpio_line *line);
/* 0, or -1 when it cannot be set. */
int wr_gpio_line_set(wr_gpio_line *line, int level);
void wr_gpio_line_release(wr_gpio_line *line);

/* Whether line is a string of digits (an offset), and that offset. */
int wr_gpio_line_offset(const char *line, unsigned *offset);

#endif
