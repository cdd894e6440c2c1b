/* wrist_test.h - cmocka and small helpers shared by the wrist module tests. */
#ifndef WRIST_TEST_H
#define WRIST_TEST_H

#ifndef _DEFAULT_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "assert_near.h"

/* a file with the given text, in /tmp; returns its path (static buffer) */
static inline const char *tmp_file(const char *name, const char *text)
{
    static char path[256];
    FILE *f;
    snprintf(path, sizeof path, "/tmp/hp_wrist_test_%ld_%s", (long)getpid(), name);
    f = fopen(path, "w");
    if (!f)
        fail_msg("cannot write %s", path);
    fputs(text, f);
    fclose(f);
    return path;
}

#endif
