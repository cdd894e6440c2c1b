/* ini_file.h - what both INI readers share (an operator profile,
 * app/profile.c; hp_wrist's configuration, app/wrist/config.c): inih over
 * a file with its lines counted, the first error kept as "path:line:
 * what", and values read with their ranges checked. */
#ifndef APP_INI_FILE_H
#define APP_INI_FILE_H

#include <stddef.h>
#include <stdio.h>

#include <ini.h>

typedef struct {
    FILE *fp;
    const char *path;
    int line;                        /* the line being read (1 = the first) */
    int section_line;                /* where the last [section] line was */
    int new_section;                 /* a [section] line came; the handler clears it */
    char *err;                       /* the caller's, err_cap bytes: the first error */
    size_t err_cap;
} ini_file;

/* Read path with inih, handler(user, section, name, value) per key, into
 * f (which the call fills). 0, or -1 with one line in err (cap bytes,
 * the caller's): "path: why" when it does not open, the handler's first
 * error, or "path:line: not a 'key = value' line or a [section]". */
int ini_file_read(ini_file *f, const char *path, char *err, size_t cap, ini_handler handler, void *user);

/* Keep "path:line: " and the printf-formatted message as the error,
 * unless one is kept already (inih goes on after an error: the first
 * counts). Returns 0, inih's "stop" for the handler to return. */
int ini_bad(ini_file *f, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* name = value as an integer lo..hi (C's 0x and 0 prefixes read) into
 * *out: 1, or ini_bad's 0 with "NAME wants an integer LO..HI". */
int ini_int(ini_file *f, const char *name, const char *v, long lo, long hi, int *out);

/* As ini_int, a finite number lo..hi: "NAME wants a number LO..HI". */
int ini_num(ini_file *f, const char *name, const char *v, double lo, double hi, double *out);

/* yes/no, true/false, on/off, 1/0: "NAME wants yes or no, not 'V'". */
int ini_bool(ini_file *f, const char *name, const char *v, int *out);

/* The text as it is, into out (cap bytes): "NAME is too long". */
int ini_str(ini_file *f, const char *name, const char *v, char *out, size_t cap);

#endif
