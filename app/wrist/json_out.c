/* json_out.c - see json_out.h. */
#define _POSIX_C_SOURCE 200809L
#include "json_out.h"
#include "say.h"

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
        wr_say("JSON target '%s': want -, host:port or :port (port 1..65535)\n", target);
        return -1;
    }
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    if ((r = getaddrinfo(host, port, &hints, &ai)) != 0) {
        wr_say("JSON target '%s': %s\n", target, gai_strerror(r));
        return -1;
    }
    j->fd = socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
    if (j->fd < 0 || connect(j->fd, ai->ai_addr, ai->ai_addrlen) < 0 || fcntl(j->fd, F_SETFL, O_NONBLOCK) < 0) {
        wr_say("JSON target '%s': %s\n", target, strerror(errno));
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

/* --- the output bus --- */

static int json_wanted(const wr_config *cfg, const wr_output_args *args)
{
    return cfg->json.enabled || args->json;
}

static int json_open(void *self, const wr_config *cfg, const wr_output_args *args, double now)
{
    (void)now;
    return wr_json_open((wr_json *)self, args->json ? args->json : cfg->json.target);
}

static void json_poll(void *self)
{
    (void)self;
}

static const char *cal_name(wr_cal_state c)
{
    return c == WR_CAL_RUNNING ? "recording" : c == WR_CAL_DONE ? "in_use" : c == WR_CAL_FAILED ? "refused"
                                                                                                  : "advised";
}

static void json_send(void *self, const wr_step *s)
{
    const wr_config *c = s->cfg;
    char line[16384];
    json_line jl;
    int k, n;
    if (!s->have_frame)
        return;
    jl_begin(&jl, line, sizeof line);
    jl_printf(&jl, "{\"t\":%.6f,\"frame\":%u,\"status\":\"%s\",\"flags\":%u,\"db_index\":%d", s->t_capture,
              s->frames - 1, wr_status_name(s->status), s->flags, s->have_pose ? s->match->index : -1);
    if (s->have_pose) {
        jl_joints_array(&jl, "pose", s->est->joint_cdeg);
        jl_joints_array(&jl, "spread", s->est->spread_cdeg);
        if (s->est->robot_joints && s->robot) {
            jl_printf(&jl, ",\"robot_name\":\"%s\"", s->robot->name);
            jl_named_object(&jl, "robot", s->robot->joint_names, s->est->robot_joints, s->est->robot_cdeg);
            jl_named_object(&jl, "robot_spread", s->robot->joint_names, s->est->robot_joints,
                            s->est->robot_spread_cdeg);
        }
    }
    if (c->json.silhouette)
        jl_bitmap64_base64(&jl, "silhouette", s->silhouette);
    jl_printf(&jl, ",\"channels\":{");
    for (k = 0; k < s->nch; k++)
        jl_printf(&jl, "%s\"%s\":%.2f", k ? "," : "", c->ch[k].name, s->out[k]);
    jl_printf(&jl, "},\"latency_ms\":%.3f", s->lat_s * 1e3);
    for (k = 0; k < s->nout; k++) /* the other buses' status: the session log's counts, the servos' */
        if (s->outputs[k].bus->status_json)
            s->outputs[k].bus->status_json(s->outputs[k].self, &jl);
    if (s->cal != WR_CAL_NONE)
        jl_printf(&jl, ",\"calibration\":\"%s\"", cal_name(s->cal));
    if ((n = jl_end(&jl)) > 0)
        wr_json_send((wr_json *)self, line, (size_t)n);
}

static void json_close(void *self)
{
    wr_json_close((wr_json *)self);
}

static void json_summary(void *self, FILE *out)
{
    const wr_json *j = (const wr_json *)self;
    if (j->fd >= 0)
        fprintf(out, "; JSON %lu lines sent, %lu dropped", j->sent, j->dropped);
}

const wr_bus wr_json_bus = {"json", sizeof(wr_json), json_wanted, json_open, json_poll, json_send, json_close, NULL,
                            json_summary};
