/* db_map.c - see db_map.h. */
#define _POSIX_C_SOURCE 200809L
#include "db_map.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

/* PATH.checked, the record of a full check made when the image was built
 * (db_tools check --record), taken only from a read-only file system:
 * there only the image's maker wrote it, the same maker as of these
 * programs. A record elsewhere, or one that does not parse, is not read
 * (the full checks run). 1 with *rec filled, else 0. */
static int read_record(const char *path, hp_db_check_record *rec)
{
    char name[4096], line[160];
    struct statvfs vs;
    unsigned long long size;
    unsigned hcrc, dcrc;
    int ok = 0, end = 0;
    FILE *f;
    if (snprintf(name, sizeof name, "%s.checked", path) >= (int)sizeof name || !(f = fopen(name, "r")))
        return 0;
    if (fstatvfs(fileno(f), &vs) == 0 && (vs.f_flag & ST_RDONLY) && fgets(line, sizeof line, f) &&
        sscanf(line, "hpdb-checked size=%llu header_crc32=%8x data_crc32=%8x%n", &size, &hcrc, &dcrc, &end) == 3 &&
        (line[end] == '\n' || line[end] == '\0')) {
        rec->file_size = size;
        rec->header_crc32 = hcrc;
        rec->data_crc32 = dcrc;
        ok = 1;
    }
    fclose(f);
    return ok;
}

int db_map_open(db_map *d, const char *path, unsigned flags, char *err, size_t cap)
{
    hp_db_check_record rec;
    struct stat sb;
    int fd, st;
    memset(d, 0, sizeof *d);
    if ((st = hp_config_check(HP_CONFIG_SIGNATURE)) != HP_OK) { /* every program opens a database first */
        snprintf(err, cap, "%s: %s (rebuild the program against this library's hp_config.h)", path,
                 hp_strerror(st));
        return -1;
    }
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
    d->by_record = !(flags & HP_DB_TRUSTED) && read_record(path, &rec);
    st = d->by_record ? hp_db_open_checked(&d->db, d->map, d->size, &rec) : hp_db_open(&d->db, d->map, d->size, flags);
    if (st != HP_OK) {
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

int db_map_default_or_say(const char *prog, char *out, size_t cap)
{
    if (db_map_default_path(out, cap) == 0)
        return 0;
    fprintf(stderr, "%s: no --db given, and no default database at %s (make db; make install)\n", prog, out);
    return -1;
}

void db_map_close(db_map *d)
{
    if (d->map)
        munmap(d->map, d->size);
    d->map = NULL;
    d->size = 0;
}
