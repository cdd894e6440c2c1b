/* ini_file.c - see ini_file.h. */
#include "ini_file.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* fgets that counts lines and notes where each [section] starts, so the
 * handler knows where it is */
static char *reader(char *str, int num, void *stream)
{
    ini_file *f = (ini_file *)stream;
    char *r = fgets(str, num, f->fp), *q = str;
    if (r) {
        f->line++;
        while (isspace((unsigned char)*q))
            q++;
        if (*q == '[') {
            f->section_line = f->line;
            f->new_section = 1;
        }
    }
    return r;
}

int ini_file_read(ini_file *f, const char *path, char *err, size_t cap, ini_handler handler, void *user)
{
    int r;
    memset(f, 0, sizeof *f);
    f->path = path;
    f->err = err;
    f->err_cap = cap;
    err[0] = '\0';
    if (!(f->fp = fopen(path, "r"))) {
        snprintf(err, cap, "%s: %s", path, strerror(errno));
        return -1;
    }
    r = ini_parse_stream(reader, f, handler, user);
    fclose(f->fp);
    f->fp = NULL;
    if (r == 0)
        return 0;
    if (!err[0]) /* inih's own complaint: a line that is not a key, value or section */
        snprintf(err, cap, "%s:%d: not a 'key = value' line or a [section]", path, r);
    return -1;
}

int ini_bad(ini_file *f, const char *fmt, ...)
{
    char msg[300];
    va_list ap;
    if (f->err[0])
        return 0;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(f->err, f->err_cap, "%s:%d: %s", f->path, f->line, msg);
    return 0;
}

int ini_int(ini_file *f, const char *name, const char *v, long lo, long hi, int *out)
{
    char *end;
    long x;
    errno = 0;
    x = strtol(v, &end, 0);
    if (!*v || *end || errno || x < lo || x > hi)
        return ini_bad(f, "%s wants an integer %ld..%ld", name, lo, hi);
    *out = (int)x;
    return 1;
}

int ini_num(ini_file *f, const char *name, const char *v, double lo, double hi, double *out)
{
    char *end;
    double x;
    errno = 0;
    x = strtod(v, &end);
    if (!*v || *end || errno || !isfinite(x) || x < lo || x > hi)
        return ini_bad(f, "%s wants a number %g..%g", name, lo, hi);
    *out = x;
    return 1;
}

int ini_bool(ini_file *f, const char *name, const char *v, int *out)
{
    if (!strcmp(v, "1") || !strcmp(v, "yes") || !strcmp(v, "true") || !strcmp(v, "on"))
        *out = 1;
    else if (!strcmp(v, "0") || !strcmp(v, "no") || !strcmp(v, "false") || !strcmp(v, "off"))
        *out = 0;
    else
        return ini_bad(f, "%s wants yes or no, not '%s'", name, v);
    return 1;
}

int ini_str(ini_file *f, const char *name, const char *v, char *out, size_t cap)
{
    size_t n = strlen(v);
    if (n >= cap)
        return ini_bad(f, "%s is too long", name);
    memcpy(out, v, n + 1);
    return 1;
}
