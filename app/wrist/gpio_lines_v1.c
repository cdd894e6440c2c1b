/* gpio_lines_v1.c - gpio_lines.h on libgpiod 1.6 (see gpio_lines.h). The
 * chip and line handles are libgpiod's own, passed through as opaque
 * pointers: nothing is allocated here. */
#define _POSIX_C_SOURCE 200809L
#include "gpio_lines.h"

#include <errno.h>
#include <time.h> /* gpiod.h uses struct timespec */

#include <gpiod.h>

#ifndef GPIOD_LINE_BULK_MAX_LINES /* 1.x only */
#error "gpio_lines_v1.c needs libgpiod 1.x (gpio_lines_v2.c is for 2.x)"
#endif

wr_gpio_chip *wr_gpio_chip_open(const char *chip)
{
    return (wr_gpio_chip *)(void *)gpiod_chip_open_lookup(chip);
}

void wr_gpio_chip_close(wr_gpio_chip *chip)
{
    gpiod_chip_close((struct gpiod_chip *)(void *)chip);
}

wr_gpio_line *wr_gpio_line_request(wr_gpio_chip *chip, const char *line, const wr_gpio_line_cfg *cfg)
{
    struct gpiod_chip *c = (struct gpiod_chip *)(void *)chip;
    struct gpiod_line *l;
    unsigned off;
    int flags = cfg->active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0, rc;
    errno = 0;
    l = wr_gpio_line_offset(line, &off) ? gpiod_chip_get_line(c, off) : gpiod_chip_find_line(c, line);
    if (!l) {
        if (!errno)
            errno = ENOENT;
        return NULL;
    }
    if (cfg->output) {
        rc = gpiod_line_request_output_flags(l, cfg->consumer, flags, cfg->initial);
    } else {
        /* pulled towards inactive: up when active low */
        flags |= cfg->active_low ? GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP : GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
        rc = gpiod_line_request_input_flags(l, cfg->consumer, flags);
    }
    return rc < 0 ? NULL : (wr_gpio_line *)(void *)l;
}

int wr_gpio_line_get(wr_gpio_line *line)
{
    int v = gpiod_line_get_value((struct gpiod_line *)(void *)line);
    return v < 0 ? -1 : v != 0;
}

int wr_gpio_line_set(wr_gpio_line *line, int level)
{
    return gpiod_line_set_value((struct gpiod_line *)(void *)line, level != 0) < 0 ? -1 : 0;
}

void wr_gpio_line_release(wr_gpio_line *line)
{
    gpiod_line_release((struct gpiod_line *)(void *)line);
}
