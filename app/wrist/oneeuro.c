/* oneeuro.c - see oneeuro.h. */
#include "oneeuro.h"

#include <math.h>

void wr_oneeuro_init(wr_oneeuro *f, double freq, double min_cutoff, double beta, double d_cutoff)
{
    f->min_cutoff = min_cutoff;
    f->beta = beta;
    f->d_cutoff = d_cutoff;
    f->freq = freq;
    f->x = f->dx = 0;
    f->last_t = 0;
    f->started = 0;
}

static double alpha(double freq, double cutoff)
{
    double te = 1.0 / freq, tau = 1.0 / (2 * 3.14159265358979323846 * cutoff);
    return 1.0 / (1.0 + tau / te);
}

double wr_oneeuro_filter(wr_oneeuro *f, double value, double t)
{
    double dx, a;
    if (!f->started) {
        f->started = 1;
        f->x = value;
        f->dx = 0;
        f->last_t = t;
        return value;
    }
    if (t > f->last_t)
        f->freq = 1.0 / (t - f->last_t);
    f->last_t = t;
    /* the derivative of the raw value against the last filtered one */
    dx = (value - f->x) * f->freq;
    a = alpha(f->freq, f->d_cutoff);
    f->dx = a * dx + (1 - a) * f->dx;
    a = alpha(f->freq, f->min_cutoff + f->beta * fabs(f->dx));
    f->x = a * value + (1 - a) * f->x;
    return f->x;
}
