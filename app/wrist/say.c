/* say.c - see say.h. */
#include "say.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
static void (*sink)(void *, const char *);
static void *sink_ctx;

void wr_say(const char *fmt, ...)
{
    char text[1024];
    size_t n;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    n = strlen(text);
    if (n && text[n - 1] == '\n')
        text[--n] = 0;
    pthread_mutex_lock(&mu);
    fprintf(stderr, "hp_wrist: %s\n", text);
    if (sink)
        sink(sink_ctx, text);
    pthread_mutex_unlock(&mu);
}

void wr_say_sink(void (*fn)(void *ctx, const char *text), void *ctx)
{
    pthread_mutex_lock(&mu);
    sink = fn;
    sink_ctx = ctx;
    pthread_mutex_unlock(&mu);
}
