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

int db_map_default_path(char *out, size_t cap)
{
    static const char *const rel[] = {"/../share/handpose/hand.hpdb", "/hand.hpdb"};
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    size_t k;
    char *slash;
    if (n <= 0) {
        snprintf(out, cap, "share/handpose/hand.hpdb");
        return -1;
    }
    exe[n] = '\0';
    if ((slash = strrchr(exe, '/')) != NULL)
        *slash = '\0';
    for (k = 0; k < sizeof rel / sizeof rel[0]; k++) {
        struct stat sb;
        snprintf(out, cap, "%s%s", exe, rel[k]);
        if (stat(out, &sb) == 0 && S_ISREG(sb.st_mode))
            return 0;
    }
    snprintf(out, cap, "%s%s", exe, rel[0]);
    return -1;
}

void db_map_close(db_map *d)
{
    if (d->map)
        munmap(d->map, d->size);
    d->map = NULL;
    d->size = 0;
}
