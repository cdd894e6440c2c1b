/* db_map.h - a database file mapped read-only and opened in place (both
 * programs: the database is never copied, the kernel pages it in). */
#ifndef APP_DB_MAP_H
#define APP_DB_MAP_H

#include <stddef.h>

#include "handpose.h"

typedef struct {
    hp_db db;                        /* valid after db_map_open() returned 0 */
    void *map;                       /* the mapping; NULL when none */
    size_t size;
    int by_record;                   /* 1: PATH.checked, on a read-only file system, stood for the
                                        derived-section checks (hp_db_open_checked) */
} db_map;

/* Map path and hp_db_open() it (flags as hp_db_open takes them); without
 * HP_DB_TRUSTED, a record PATH.checked on a read-only file system (the
 * image's root) lets hp_db_open_checked skip the derived checks for the
 * bytes it names (docs/db-format.md, "A record of a full check": what is trusted). 0, or -1
 * with one line naming path and the cause in err (cap bytes); nothing is
 * left mapped then. */
int db_map_open(db_map *d, const char *path, unsigned flags, char *err, size_t cap);

/* The default database of a program installed at or built into the
 * directory of /proc/self/exe: DIR/../share/handpose/hand.hpdb (make
 * install's place), else DIR/hand.hpdb (the build tree's). Into out (cap
 * bytes); 0, or -1 with out naming the first place looked at. */
int db_map_default_path(char *out, size_t cap);

/* The database a program reads without --db: db_map_default_path's, or
 * -1 after the line "PROG: no --db given, and no default database at ..."
 * on stderr. */
int db_map_default_or_say(const char *prog, char *out, size_t cap);

/* Unmap (a db_map that never opened, or already closed, is fine). */
void db_map_close(db_map *d);

#endif
