/* json_line.c - see json_line.h. */
#include "json_line.h"

#include <stdarg.h>
#include <stdio.h>

void jl_begin(json_line *j, char *buf, size_t cap)
{
    j->buf = buf;
    j->cap = cap;
    j->len = 0;
    j->overflow = cap == 0;
    if (cap)
        buf[0] = '\0';
}

void jl_printf(json_line *j, const char *fmt, ...)
{
    va_list ap;
    int n;
    if (j->overflow)
        return;
    va_start(ap, fmt);
    n = vsnprintf(j->buf + j->len, j->cap - j->len, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= j->cap - j->len) {
        j->overflow = 1;
        return;
    }
    j->len += (size_t)n;
}

void jl_named_object(json_line *j, const char *key, const char *const *names, int n, const int32_t *cdeg)
{
    int k;
    jl_printf(j, ",\"%s\":{", key);
    for (k = 0; k < n; k++)
        jl_printf(j, "%s\"%s\":%.2f", k ? "," : "", names[k], cdeg[k] / 100.0);
    jl_printf(j, "}");
}

void jl_joints_object(json_line *j, const char *key, const int32_t cdeg[HP_JOINTS])
{
    jl_named_object(j, key, hp_joint_names, HP_JOINTS, cdeg);
}

void jl_joints_array(json_line *j, const char *key, const int32_t cdeg[HP_JOINTS])
{
    int k;
    jl_printf(j, ",\"%s\":[", key);
    for (k = 0; k < HP_JOINTS; k++)
        jl_printf(j, "%s%.2f", k ? "," : "", cdeg[k] / 100.0);
    jl_printf(j, "]");
}

int jl_end(json_line *j)
{
    jl_printf(j, "}\n");
    return j->overflow ? -1 : (int)j->len;
}

void jl_bitmap64_base64(json_line *j, const char *key, const hp_bitmap64 *b)
{
    static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    uint8_t bytes[512 + 1];
    char out[4 * 171 + 1];
    int i, n = 0, y;
    for (y = 0; y < 64; y++)
        for (i = 0; i < 8; i++)
            bytes[8 * y + i] = (uint8_t)(b->row[y] >> (8 * i));
    bytes[512] = 0;
    for (i = 0; i < 512; i += 3) { /* 512 = 3 * 170 + 2: the last group has two bytes and one '=' */
        uint32_t v = (uint32_t)bytes[i] << 16 | (uint32_t)bytes[i + 1] << 8 | (i + 2 < 512 ? bytes[i + 2] : 0u);
        out[n++] = b64[v >> 18 & 63];
        out[n++] = b64[v >> 12 & 63];
        out[n++] = b64[v >> 6 & 63];
        out[n++] = i + 2 < 512 ? b64[v & 63] : '=';
    }
    out[n] = 0;
    jl_printf(j, ",\"%s\":\"%s\"", key, out);
}
