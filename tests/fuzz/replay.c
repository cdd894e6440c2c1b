/* replay.c - a fuzz target without libFuzzer: calls its
 * LLVMFuzzerTestOneInput on every file named (directories: every file in
 * them, in name order), each in a buffer of exactly its size. make check
 * runs the committed seeds and every crash ever found (tests/fuzz/regress)
 * through it, built plain and with ASan + UBSan.
 *
 *   fuzz_TARGET FILE|DIR...     prints "N inputs" and exits 0, or dies */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    uint8_t *buf = NULL;
    long n;
    if (!f || fseek(f, 0, SEEK_END) || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) ||
        !(buf = (uint8_t *)malloc(n ? (size_t)n : 1)) || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "replay: %s: cannot read\n", path);
        exit(2);
    }
    fclose(f);
    LLVMFuzzerTestOneInput(buf, (size_t)n);
    free(buf);
    return 1;
}

static int cmp_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int run_path(const char *path)
{
    struct stat sb;
    struct dirent *e;
    char **names = NULL;
    size_t n = 0, cap = 0, i;
    int count = 0;
    DIR *d;
    if (stat(path, &sb) != 0) {
        fprintf(stderr, "replay: %s: no such file\n", path);
        exit(2);
    }
    if (!S_ISDIR(sb.st_mode))
        return run_file(path);
    if (!(d = opendir(path)))
        exit(2);
    while ((e = readdir(d)) != NULL) {
        char full[4096];
        if (e->d_name[0] == '.')
            continue;
        snprintf(full, sizeof full, "%s/%s", path, e->d_name);
        if (n == cap && !(names = (char **)realloc(names, (cap = cap ? 2 * cap : 64) * sizeof *names)))
            exit(2);
        if (!(names[n++] = strdup(full)))
            exit(2);
    }
    closedir(d);
    qsort(names, n, sizeof *names, cmp_names);
    for (i = 0; i < n; i++) {
        count += run_path(names[i]);
        free(names[i]);
    }
    free(names);
    return count;
}

int main(int argc, char **argv)
{
    int i, count = 0;
    for (i = 1; i < argc; i++)
        count += run_path(argv[i]);
    printf("%d inputs\n", count);
    return 0;
}
