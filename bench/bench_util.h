/* bench_util.h - timing helpers shared by the benchmark programs. */
#ifndef BENCH_UTIL_H
#define BENCH_UTIL_H

#include <stdlib.h>
#include <time.h>

static inline double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec / 1e3;
}

static inline int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of v[0..n), sorting v. */
static inline double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof v[0], cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The q-quantile of v[0..n) (0..1; nearest rank, 1 the largest), sorting v. */
static inline double quantile(double *v, int n, double q)
{
    int r = (int)(q * n + 0.999999);
    qsort(v, (size_t)n, sizeof v[0], cmp_double);
    return v[r < 1 ? 0 : r > n ? n - 1 : r - 1];
}

#endif /* BENCH_UTIL_H */
