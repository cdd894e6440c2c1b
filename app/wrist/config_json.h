/* config_json.h - hp_wrist --print-config: the effective configuration (the
 * file's values and every default it leaves) as one JSON object, keys as
 * the INI's (docs/hp_wrist.md), for db_tools and the tests to read instead
 * of parsing the INI again. */
#ifndef WR_CONFIG_JSON_H
#define WR_CONFIG_JSON_H

#include <stdio.h>

#include "config.h"

/* Print c to f, one object and a newline. names[0..n) are the names the
 * channels' joint indices refer to (the spec's, or the [robot]'s; NULL, 0
 * for a [robot] whose names are not known: its channels' terms are not
 * resolved yet); each channel lists its terms as {"joint", "index",
 * "weight"} and its text as written (joints_text). 0, or -1 when f
 * reports a write error. */
int wr_config_print_json(const wr_config *c, const char *const *names, int n, FILE *f);

#endif
