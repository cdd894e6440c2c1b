/* png.h - a minimal PNG writer (8-bit RGB, stored deflate blocks: no
 * compression, no dependency), for hp_sim --dump. */
#ifndef PNG_H
#define PNG_H

#include <stdint.h>

/* Write width x height RGB pixels (rows of 3 * width bytes). 0 or -1. */
int png_write_rgb(const char *path, const uint8_t *rgb, int width, int height);

#endif /* PNG_H */
