/* say.h - hp_wrist's messages: each one a line "hp_wrist: ..." on stderr,
 * and to the session log when one is recording (its event records, so a
 * review of the session has the faults, reconnects and calibration in
 * time: docs/session-log.md). Callable from any thread. */
#ifndef WR_SAY_H
#define WR_SAY_H

/* printf-formatted; a trailing newline is the line's end (added if missing). */
void wr_say(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Where messages go besides stderr: fn(ctx, text without "hp_wrist: " and
 * the newline), called under a lock; NULL to stop. One sink at a time. */
void wr_say_sink(void (*fn)(void *ctx, const char *text), void *ctx);

#endif
