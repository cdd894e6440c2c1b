/* gpio_lines_v2.c - gpio_lines.h on libgpiod 2.x (see gpio_lines.h).
 *
 * 2.x opens chips by path only, so the lookup of 1.6 (name, number, path
 * or label) is done here. A line is one request of one offset; its small
 * handle is allocated here (as libgpiod allocates its own) when the app
 * starts, never per frame.
 *
 * The deadman is debounced by gpio.c, not by the kernel: a kernel debounce
 * would delay a release as much as a press, and a release must stop the
 * servos at once. */
#define _POSIX_C_SOURCE 200809L
#include "gpio_lines.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gpiod.h>

#ifdef GPIOD_LINE_BULK_MAX_LINES
#error "gpio_lines_v2.c needs libgpiod 2.x (gpio_lines_v1.c is for 1.x)"
#endif

struct wr_gpio_line {
    struct gpiod_line_request *req;
    unsigned offset;
};

/* the chip whose label is `label`, among /dev/gpiochip* */
static struct gpiod_chip *open_by_label(const char *label)
{
    char path[300];
    struct dirent *e;
    struct gpiod_chip *c = NULL;
    DIR *d = opendir("/dev");
    if (!d)
        return NULL;
    while (!c && (e = readdir(d))) {
        struct gpiod_chip_info *info;
        if (strncmp(e->d_name, "gpiochip", 8))
            continue;
        snprintf(path, sizeof path, "/dev/%s", e->d_name);
        if (!(c = gpiod_chip_open(path)))
            continue;
        info = gpiod_chip_get_info(c);
        if (!info || strcmp(gpiod_chip_info_get_label(info), label)) {
            gpiod_chip_close(c);
            c = NULL;
        }
        if (info)
            gpiod_chip_info_free(info);
    }
    closedir(d);
    if (!c)
        errno = ENOENT;
    return c;
}

wr_gpio_chip *wr_gpio_chip_open(const char *chip)
{
    char path[300];
    unsigned n;
    struct gpiod_chip *c;
    if (!chip || !*chip) {
        errno = EINVAL;
        return NULL;
    }
    if (chip[0] == '/')
        c = gpiod_chip_open(chip);
    else if (wr_gpio_line_offset(chip, &n)) {
        snprintf(path, sizeof path, "/dev/gpiochip%u", n);
        c = gpiod_chip_open(path);
    } else if (!strncmp(chip, "gpiochip", 8) && !strchr(chip, '/')) {
        snprintf(path, sizeof path, "/dev/%s", chip);
        c = gpiod_chip_open(path);
    } else
        c = open_by_label(chip);
    return (wr_gpio_chip *)(void *)c;
}

void wr_gpio_chip_close(wr_gpio_chip *chip)
{
    gpiod_chip_close((struct gpiod_chip *)(void *)chip);
}

/* the settings, line config and request config of one line, then the request */
static struct gpiod_line_request *request(struct gpiod_chip *c, unsigned off, const wr_gpio_line_cfg *cfg)
{
    struct gpiod_line_settings *s = gpiod_line_settings_new();
    struct gpiod_line_config *lc = gpiod_line_config_new();
    struct gpiod_request_config *rc = gpiod_request_config_new();
    struct gpiod_line_request *req = NULL;
    int ok = s && lc && rc;
    if (ok) {
        gpiod_line_settings_set_active_low(s, cfg->active_low != 0);
        if (cfg->output)
            ok = !gpiod_line_settings_set_direction(s, GPIOD_LINE_DIRECTION_OUTPUT) &&
                 !gpiod_line_settings_set_output_value(
                     s, cfg->initial ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE);
        else /* pulled towards inactive: up when active low */
            ok = !gpiod_line_settings_set_direction(s, GPIOD_LINE_DIRECTION_INPUT) &&
                 !gpiod_line_settings_set_bias(s, cfg->active_low ? GPIOD_LINE_BIAS_PULL_UP
                                                                  : GPIOD_LINE_BIAS_PULL_DOWN);
    }
    if (ok && !gpiod_line_config_add_line_settings(lc, &off, 1, s)) {
        gpiod_request_config_set_consumer(rc, cfg->consumer);
        req = gpiod_chip_request_lines(c, rc, lc);
    } else if (!errno)
        errno = ENOMEM;
    if (rc)
        gpiod_request_config_free(rc);
    if (lc)
        gpiod_line_config_free(lc);
    if (s)
        gpiod_line_settings_free(s);
    return req;
}

wr_gpio_line *wr_gpio_line_request(wr_gpio_chip *chip, const char *line, const wr_gpio_line_cfg *cfg)
{
    struct gpiod_chip *c = (struct gpiod_chip *)(void *)chip;
    wr_gpio_line *l;
    unsigned off;
    int named;
    if (!wr_gpio_line_offset(line, &off)) {
        named = gpiod_chip_get_line_offset_from_name(c, line);
        if (named < 0) {
            errno = ENOENT;
            return NULL;
        }
        off = (unsigned)named;
    }
    if (!(l = malloc(sizeof *l))) {
        errno = ENOMEM;
        return NULL;
    }
    l->offset = off;
    if (!(l->req = request(c, off, cfg))) {
        int e = errno;
        free(l);
        errno = e;
        return NULL;
    }
    return l;
}

int wr_gpio_line_get(wr_gpio_line *line)
{
    enum gpiod_line_value v = gpiod_line_request_get_value(line->req, line->offset);
    return v == GPIOD_LINE_VALUE_ERROR ? -1 : v == GPIOD_LINE_VALUE_ACTIVE;
}

int wr_gpio_line_set(wr_gpio_line *line, int level)
{
    return gpiod_line_request_set_value(line->req, line->offset,
                                        level ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE) < 0
               ? -1
               : 0;
}

void wr_gpio_line_release(wr_gpio_line *line)
{
    gpiod_line_request_release(line->req);
    free(line);
}
