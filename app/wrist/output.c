/* output.c - see output.h. */
#include "output.h"
#include "say.h"

#include <stdlib.h>

/* the order a step reaches them: the robot's buses first, the logs after */
const wr_bus *const wr_buses[] = {&wr_can_bus, &wr_maestro_bus, &wr_dynamixel_bus, &wr_json_bus, &wr_record_bus,
                                  NULL};

int wr_outputs_add(wr_output *out, int *n, const wr_bus *bus, void *self)
{
    if (*n >= WR_MAX_OUTPUTS)
        return -1;
    out[*n].bus = bus;
    out[*n].self = self;
    out[*n].owned = 0;
    (*n)++;
    return 0;
}

int wr_outputs_open(wr_output *out, int *n, const wr_config *cfg, const wr_output_args *args, double now)
{
    int k;
    *n = 0;
    for (k = 0; wr_buses[k]; k++) {
        const wr_bus *b = wr_buses[k];
        void *self;
        if (!b->wanted(cfg, args))
            continue;
        if (!(self = calloc(1, b->size))) {
            wr_say("no memory for the %s output\n", b->name);
            wr_outputs_close(out, n);
            return -1;
        }
        if (b->open(self, cfg, args, now) < 0) {
            free(self);
            wr_outputs_close(out, n);
            return -1;
        }
        wr_outputs_add(out, n, b, self);
        out[*n - 1].owned = 1;
    }
    return 0;
}

void wr_outputs_send(const wr_output *out, int n, const wr_step *s)
{
    int k;
    for (k = 0; k < n; k++) {
        out[k].bus->poll(out[k].self);
        out[k].bus->send(out[k].self, s);
    }
}

void wr_outputs_poll(const wr_output *out, int n)
{
    int k;
    for (k = 0; k < n; k++)
        out[k].bus->poll(out[k].self);
}

void wr_outputs_close(wr_output *out, int *n)
{
    while (*n > 0) {
        wr_output *o = &out[--*n];
        o->bus->close(o->self);
        if (o->owned)
            free(o->self);
        o->self = NULL;
    }
}

void wr_outputs_summary(const wr_output *out, int n, FILE *f)
{
    int k;
    for (k = 0; k < n; k++)
        if (out[k].bus->summary)
            out[k].bus->summary(out[k].self, f);
}
