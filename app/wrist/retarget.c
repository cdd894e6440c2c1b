/* retarget.c - see retarget.h. */
#include "retarget.h"

#include <math.h>

void wr_retarget_init(wr_retarget *r, const wr_channel_cfg *cfg, int n, double ramp_speed, double hold_ramp_s)
{
    int c;
    r->n = n < 0 ? 0 : n > WR_MAX_CHANNELS ? WR_MAX_CHANNELS : n;
    r->cfg = cfg;
    r->ramp_speed = ramp_speed;
    r->hold_ramp_s = hold_ramp_s;
    r->started = 0;
    r->enabled = 0;
    r->holding = 1;
    r->last_t = r->held_since = 0;
    for (c = 0; c < r->n; c++) {
        wr_oneeuro_init(&r->st[c].filter, 30.0, cfg[c].min_cutoff, cfg[c].beta, cfg[c].d_cutoff);
        r->st[c].out = r->st[c].target = cfg[c].neutral;
        r->st[c].ramping = 1;
    }
}

static double clamp(double v, double lo, double hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* out towards target by at most speed * dt; 1 when it arrived */
static int approach(double *out, double target, double speed, double dt)
{
    double step = speed * dt, d = target - *out;
    if (fabs(d) <= step) {
        *out = target;
        return 1;
    }
    *out += d > 0 ? step : -step;
    return 0;
}

/* Time since the last step, bounded: after a stall (a long frame gap) the
 * speed limit still applies as for one 100 ms step. */
static double elapsed(wr_retarget *r, double t)
{
    double dt = r->started ? t - r->last_t : 0;
    r->started = 1;
    r->last_t = t;
    return dt < 0 ? 0 : dt > 0.1 ? 0.1 : dt;
}

void wr_retarget_step(wr_retarget *r, double t, const double *pose, int enabled)
{
    double dt = elapsed(r, t);
    int c, k, follow = pose && enabled;

    if (enabled && !r->enabled) /* re-enabled: ramp from where it stands */
        for (c = 0; c < r->n; c++)
            r->st[c].ramping = 1;
    r->enabled = enabled;
    if (!follow) {
        if (!r->holding)
            r->held_since = t;
        r->holding = 1;
    } else if (r->holding) {
        if (t - r->held_since >= r->hold_ramp_s)
            for (c = 0; c < r->n; c++)
                r->st[c].ramping = 1;
        r->holding = 0;
    }
    for (c = 0; c < r->n; c++) {
        const wr_channel_cfg *cf = &r->cfg[c];
        wr_channel_state *s = &r->st[c];
        double raw, speed;
        if (pose) { /* the filter sees every pose, so it is settled on re-enable */
            raw = 0;
            for (k = 0; k < cf->nterms; k++)
                raw += cf->weight[k] * pose[cf->joint[k]];
            raw = cf->gain * raw + cf->offset;
            if (cf->min_cutoff > 0)
                raw = wr_oneeuro_filter(&s->filter, raw, t);
            s->target = clamp(raw, cf->min, cf->max);
        }
        if (!follow)
            continue;
        speed = s->ramping && r->ramp_speed < cf->max_speed ? r->ramp_speed : cf->max_speed;
        if (approach(&s->out, s->target, speed, dt))
            s->ramping = 0;
        s->out = clamp(s->out, cf->min, cf->max);
    }
}

int wr_retarget_to_safe(wr_retarget *r, double t)
{
    double dt = elapsed(r, t);
    int c, done = 1;
    for (c = 0; c < r->n; c++)
        done &= approach(&r->st[c].out, clamp(r->cfg[c].safe, r->cfg[c].min, r->cfg[c].max), r->cfg[c].max_speed, dt);
    return done;
}

double wr_retarget_out(const wr_retarget *r, int c)
{
    return c >= 0 && c < r->n ? r->st[c].out : 0;
}
