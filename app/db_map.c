/* db_map.c - see db_map.h. */
#define _POSIX_C_SOURCE 200809L
#include "db_map.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

int db_map_open(db_map *d, const char *path, unsigned flags, char *err, size_t cap)
{
    struct stat sb;
    int fd, st;
    memset(d, 0, sizeof *d);
    if ((fd = open(path, O_RDONLY)) < 0 || fstat(fd, &sb) < 0) {
        snprintf(err, cap, "%s: %s", path, strerror(errno));
        if (fd >= 0)
            close(fd);
        return -1;
    }
    if (!S_ISREG(sb.st_mode) || sb.st_size == 0) {
        snprintf(err, cap, "%s: %s", path, sb.st_size == 0 && S_ISREG(sb.st_mode) ? "empty file" : "not a file");
        close(fd);
        return -1;
    }
    d->map = mmap(NULL, (size_t)sb.st_size, PROT_READ, MAP_PRIVATE, fd, 0);
    close(fd); /* the mapping keeps the file */
    if (d->map == MAP_FAILED) {
        snprintf(err, cap, "%s: cannot map (%s)", path, strerror(errno));
        d->map = NULL;
        return -1;
    }
    d->size = (size_t)sb.st_size;
    if ((st = hp_db_open(&d->db, d->map, d->size, flags)) != HP_OK) {
        snprintf(err, cap, "%s: %s", path, hp_strerror(st));
        db_map_close(d);
        return -1;
    }
    return 0;
}

void db_map_close(db_map *d)
{
    if (d->map)
        munmap(d->map, d->size);
    d->map = NULL;
    d->size = 0;
}
