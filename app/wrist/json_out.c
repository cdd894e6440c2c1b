/* json_out.c - see json_out.h. */
#define _POSIX_C_SOURCE 200809L
#include "json_out.h"

#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

int wr_json_open(wr_json *j, const char *target)
{
    char host[128];
    const char *colon = strrchr(target, ':');
    struct addrinfo hints, *ai = NULL;
    int r;
    memset(j, 0, sizeof *j);
    j->fd = -1;
    if (!strcmp(target, "-"))
        return 0;
    if (!colon || colon == target || (size_t)(colon - target) >= sizeof host || !colon[1]) {
        fprintf(stderr, "hp_wrist: JSON target '%s': want - or host:port\n", target);
        return -1;
    }
    memcpy(host, target, (size_t)(colon - target));
    host[colon - target] = 0;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    if ((r = getaddrinfo(host, colon + 1, &hints, &ai)) != 0) {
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
