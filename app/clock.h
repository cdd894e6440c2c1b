/* clock.h - the programs' clocks, in seconds as doubles. */
#ifndef APP_CLOCK_H
#define APP_CLOCK_H

#include <time.h>

/* CLOCK_MONOTONIC: intervals, V4L2 timestamps */
static inline double clock_mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

/* CLOCK_REALTIME: candump log stamps */
static inline double clock_wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

#endif /* APP_CLOCK_H */
