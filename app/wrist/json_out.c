/* json_out.c - see json_out.h. */
#define _POSIX_C_SOURCE 200809L
#include "json_out.h"

#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

int wr_json_split_target(const char *target, char *host, size_t cap, const char **port)
{
    const char *colon = strrchr(target, ':'), *h = target, *p;
    size_t n;
    char *end;
    long v;
    if (!colon || !colon[1])
        return -1;
    n = (size_t)(colon - target);
    if (n >= 2 && target[0] == '[' && target[n - 1] == ']') { /* [v6 address]:port */
        h++;
        n -= 2;
    }
    if (n >= cap)
        return -1;
    if (n == 0) { /* :PORT is this machine, as db_tools view --udp :PORT listens */
        h = "localhost";
        n = strlen(h);
    }
    p = colon + 1;
    errno = 0;
    v = strtol(p, &end, 10);
    if (*end || errno || v < 1 || v > 65535)
        return -1;
    memcpy(host, h, n);
    host[n] = 0;
    *port = p;
    return 0;
}

int wr_json_open(wr_json *j, const char *target)
{
    char host[128];
    const char *port;
    struct addrinfo hints, *ai = NULL;
    int r;
    memset(j, 0, sizeof *j);
    j->fd = -1;
    if (!strcmp(target, "-"))
        return 0;
    if (wr_json_split_target(target, host, sizeof host, &port) < 0) {
        fprintf(stderr, "hp_wrist: JSON target '%s': want -, host:port or :port (port 1..65535)\n", target);
        return -1;
    }
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    if ((r = getaddrinfo(host, port, &hints, &ai)) != 0) {
        fprintf(stderr, "hp_wrist: JSON target '%s': %s\n", target, gai_strerror(r));
        return -1;
    }
    j->fd = socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
    if (j->fd < 0 || connect(j->fd, ai->ai_addr, ai->ai_addrlen) < 0 || fcntl(j->fd, F_SETFL, O_NONBLOCK) < 0) {
        fprintf(stderr, "hp_wrist: JSON target '%s': %s\n", target, strerror(errno));
        if (j->fd >= 0)
            close(j->fd);
        freeaddrinfo(ai);
        j->fd = -1;
        return -1;
    }
    freeaddrinfo(ai);
    return 0;
}

void wr_json_send(wr_json *j, const char *line, size_t len)
{
    if (j->fd < 0) {
        fwrite(line, 1, len, stdout);
        fflush(stdout);
        j->sent++;
        return;
    }
    if (send(j->fd, line, len, 0) == (ssize_t)len)
        j->sent++;
    else
        j->dropped++; /* no receiver yet (ECONNREFUSED) or a full queue: never wait */
}

void wr_json_close(wr_json *j)
{
    if (j->fd >= 0)
        close(j->fd);
    j->fd = -1;
}
