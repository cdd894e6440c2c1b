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
