/* json_out.h - one JSON object per line to stdout or to a UDP host:port
 * (non-blocking: a datagram that cannot go now is dropped and counted). */
#ifndef WR_JSON_OUT_H
#define WR_JSON_OUT_H

#include <stddef.h>

#include "output.h"

typedef struct {
    int fd;                          /* UDP socket, or -1 for stdout */
    unsigned long sent, dropped;
} wr_json;

/* target: "-" (stdout), host:port, [v6 address]:port or :port (this
 * machine). 0, or -1 with a message on stderr. */
int wr_json_open(wr_json *j, const char *target);

/* The host (into host, cap bytes) and port of a UDP target; ":port" is
 * localhost. 0, or -1 when it is not of those forms. */
int wr_json_split_target(const char *target, char *host, size_t cap, const char **port);
void wr_json_send(wr_json *j, const char *line, size_t len);
void wr_json_close(wr_json *j);

/* As an output (output.h): wr_json_bus, [json] and --json; one line per
 * frame (docs/hp_wrist.md gives its keys). */

#endif
