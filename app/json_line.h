/* json_line.h - one JSON object per line, built in a caller's buffer
 * (both programs' JSON output: hp_sim --json, hp_wrist's JSON lines). */
#ifndef APP_JSON_LINE_H
#define APP_JSON_LINE_H

#include <stddef.h>
#include <stdint.h>

#include "handpose.h"

typedef struct {
    char *buf;
    size_t cap, len;
    int overflow;                    /* something did not fit: the line is incomplete */
} json_line;

/* Start a line in buf (cap bytes; the caller owns it). */
void jl_begin(json_line *j, char *buf, size_t cap);

/* Append printf-formatted text as it is (keys, numbers, punctuation). */
void jl_printf(json_line *j, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* ,"key":{"thumb_cmc_flex":v0,...} of 20 values in 0.01 degree, printed in degrees. */
void jl_joints_object(json_line *j, const char *key, const int32_t cdeg[HP_JOINTS]);

/* ,"key":"..." the 64 rows of b, each as 8 little-endian bytes (pixel x in
 * bit x), base64 (RFC 4648): what a viewer decodes with its standard library. */
void jl_bitmap64_base64(json_line *j, const char *key, const hp_bitmap64 *b);

/* ,"key":{"names[0]":v0,...}: n values in 0.01 degree, as degrees (a robot's joints). */
void jl_named_object(json_line *j, const char *key, const char *const *names, int n, const int32_t *cdeg);

/* ,"key":[v0,...,v19], the same values as an array in joint order. */
void jl_joints_array(json_line *j, const char *key, const int32_t cdeg[HP_JOINTS]);

/* Close the line with "}\n". Its length, or -1 if it did not fit. */
int jl_end(json_line *j);

#endif
