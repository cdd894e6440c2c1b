/* png.c - PNG with stored (uncompressed) deflate blocks: the chunk CRCs are
 * hp_crc32 (the same CRC-32), the zlib stream ends with Adler-32. */
#include "png.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "handpose_stages.h"

static void be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24); p[1] = (uint8_t)(v >> 16); p[2] = (uint8_t)(v >> 8); p[3] = (uint8_t)v;
}

static int chunk(FILE *fp, const char *type, const uint8_t *data, uint32_t n)
{
    uint8_t hdr[8], crc[4];
    uint32_t c;
    be32(hdr, n);
    memcpy(hdr + 4, type, 4);
    c = hp_crc32(0, hdr + 4, 4);
    c = hp_crc32(c, data, n);
    be32(crc, c);
    return fwrite(hdr, 1, 8, fp) == 8 && (n == 0 || fwrite(data, 1, n, fp) == n) && fwrite(crc, 1, 4, fp) == 4 ? 0 : -1;
}

int png_write_rgb(const char *path, const uint8_t *rgb, int width, int height)
{
    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    size_t row = (size_t)width * 3 + 1, raw_n = row * (size_t)height;
    size_t nblocks = (raw_n + 65534) / 65535, z_n = 2 + raw_n + 5 * nblocks + 4, i, pos = 0;
    uint8_t ihdr[13], *raw = (uint8_t *)malloc(raw_n), *z = (uint8_t *)malloc(z_n);
    uint32_t a = 1, b = 0;
    FILE *fp;
    int y, ok;
    if (!raw || !z) {
        free(raw);
        free(z);
        return -1;
    }
    for (y = 0; y < height; y++) { /* filter type 0 on every row */
        raw[(size_t)y * row] = 0;
        memcpy(raw + (size_t)y * row + 1, rgb + (size_t)y * (size_t)width * 3, (size_t)width * 3);
    }
    z[pos++] = 0x78; /* zlib header: deflate, 32K window, no dictionary */
    z[pos++] = 0x01;
    for (i = 0; i < raw_n; i += 65535) {
        size_t n = raw_n - i < 65535 ? raw_n - i : 65535;
        z[pos++] = (uint8_t)(i + n == raw_n); /* BFINAL on the last, BTYPE 00: stored */
        z[pos++] = (uint8_t)n;
        z[pos++] = (uint8_t)(n >> 8);
        z[pos++] = (uint8_t)~n;
        z[pos++] = (uint8_t)(~n >> 8);
        memcpy(z + pos, raw + i, n);
        pos += n;
    }
    for (i = 0; i < raw_n; i++) { /* Adler-32 of the uncompressed data */
        a = (a + raw[i]) % 65521u;
        b = (b + a) % 65521u;
    }
    be32(z + pos, b << 16 | a);
    pos += 4;
    be32(ihdr, (uint32_t)width);
    be32(ihdr + 4, (uint32_t)height);
    ihdr[8] = 8;  /* bit depth */
    ihdr[9] = 2;  /* colour type RGB */
    ihdr[10] = ihdr[11] = ihdr[12] = 0;
    fp = fopen(path, "wb");
    ok = fp && fwrite(sig, 1, 8, fp) == 8 && !chunk(fp, "IHDR", ihdr, 13) &&
         !chunk(fp, "IDAT", z, (uint32_t)pos) && !chunk(fp, "IEND", NULL, 0);
    if (fp && fclose(fp))
        ok = 0;
    free(raw);
    free(z);
    return ok ? 0 : -1;
}
