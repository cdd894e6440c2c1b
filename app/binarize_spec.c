/* binarize_spec.c - see binarize_spec.h. */
#include "binarize_spec.h"

#include <stdlib.h>
#include <string.h>

int binarize_spec_parse(const char *spec, hp_binarize_params *b)
{
    char *end;
    long t;
    if (!spec || !b || !*spec)
        return -1;
    if (!strcmp(spec, "auto")) {
        b->method = HP_BINARIZE_AUTO;
        return 0;
    }
    if (!strcmp(spec, "skin")) {
        b->method = HP_BINARIZE_SKIN;
        return 0;
    }
    if (!strcmp(spec, "otsu")) {
        b->method = HP_BINARIZE_OTSU;
        return 0;
    }
    t = strtol(spec, &end, 10);
    if (*end || t < 0 || t > 255 || spec[0] == '-' || spec[0] == '+' || spec[0] == ' ')
        return -1;
    b->method = HP_BINARIZE_FIXED;
    b->threshold = (int)t;
    return 0;
}
