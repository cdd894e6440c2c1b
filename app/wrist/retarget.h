/* retarget.h - from the 20 human joint angles to the robot hand's channels.
 *
 * Per channel, every frame with a pose:
 *   raw    = gain * sum_j weight_j * joint_j + offset        (degrees)
 *   target = clamp(OneEuro(raw), min, max)
 *   out    moves towards target by at most max_speed * dt
 * Without a pose (no hand, low confidence, watchdog) or with the deadman
 * released, out holds. Ramps: at start (from neutral), after every
 * re-enable and after a hold of hold_ramp_s or more, out moves at most at
 * ramp_speed until it has caught up with its target, so nothing jumps.
 *
 * Pure computation: no I/O, no allocation; the caller passes time. */
#ifndef WR_RETARGET_H
#define WR_RETARGET_H

#include "oneeuro.h"

#define WR_MAX_CHANNELS 32
#define WR_MAX_TERMS 20
#define WR_JOINTS 20

typedef struct {
    char name[32];
    int nterms;
    int joint[WR_MAX_TERMS];         /* joint index in the spec's order, or the robot's ([robot] name) */
    double weight[WR_MAX_TERMS];
    double gain, offset;
    double min, max;                 /* degrees, after gain and offset */
    double neutral, safe;            /* start pose and the pose on exit */
    double max_speed;                /* deg/s */
    double min_cutoff, beta, d_cutoff; /* One Euro; min_cutoff 0 = no filter */
    int can_slot;                    /* position in the CAN target frames; -1 none */
    int maestro_channel;             /* -1: not on the Maestro */
    double us_min, us_max;           /* Maestro pulse width at min and at max */
    int dxl_id;                      /* Dynamixel servo id; -1: not on the bus */
    double dxl_zero;                 /* its position (units) at 0 degrees */
    int dxl_direction;               /* +1 or -1: the servo's sense against the channel's */
} wr_channel_cfg;

typedef struct {
    wr_oneeuro filter;
    double target, out;
    int ramping;
} wr_channel_state;

typedef struct {
    int n;
    const wr_channel_cfg *cfg;       /* n of them, kept by the caller */
    wr_channel_state st[WR_MAX_CHANNELS];
    double ramp_speed, hold_ramp_s;
    double last_t, held_since;
    int started, enabled, holding;
} wr_retarget;

/* n <= WR_MAX_CHANNELS channels (cfg kept alive by the caller); every
 * output starts at its neutral value, ramping. */
void wr_retarget_init(wr_retarget *r, const wr_channel_cfg *cfg, int n, double ramp_speed, double hold_ramp_s);

/* One step at time t (seconds): pose = the 20 angles (or with [robot], the
 * robot's joints) in degrees, or NULL to hold; enabled = the deadman is held. */
void wr_retarget_step(wr_retarget *r, double t, const double *pose, int enabled);

/* Move every output towards its safe value at its max_speed (on exit).
 * Returns 1 once all are there. */
int wr_retarget_to_safe(wr_retarget *r, double t);

/* Output of channel c in degrees. */
double wr_retarget_out(const wr_retarget *r, int c);

#endif
