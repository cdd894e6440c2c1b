/* binarize_spec.h - how both programs name a binarization: hp_sim
 * --binarize and hp_wrist's [camera] binarize. */
#ifndef APP_BINARIZE_SPEC_H
#define APP_BINARIZE_SPEC_H

#include "handpose.h"

/* "auto", "skin", "otsu" or a luma level 0..255 (HP_BINARIZE_FIXED with
 * that threshold) into b's method and threshold; b's other fields are
 * left as they are. 0, or -1 for anything else (b unchanged). */
int binarize_spec_parse(const char *spec, hp_binarize_params *b);

#define BINARIZE_SPEC_HELP "auto, skin, otsu or a level 0..255"

#endif
