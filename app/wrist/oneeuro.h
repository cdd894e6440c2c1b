/* oneeuro.h - the One Euro filter (Casiez, Roussel, Vogel, CHI 2012): a
 * first-order low-pass filter whose cutoff rises with the signal's speed,
 * so a still hand is smoothed hard and a moving one lags little.
 *
 *   cutoff = min_cutoff + beta * |dx|,   dx low-passed at d_cutoff,
 *   alpha  = 1 / (1 + tau / Te),  tau = 1 / (2 pi cutoff), Te = sample period.
 *
 * The sample period comes from the timestamps (the first sample passes
 * through unchanged). State lives in the struct; no allocation. */
#ifndef WR_ONEEURO_H
#define WR_ONEEURO_H

typedef struct {
    double min_cutoff, beta, d_cutoff; /* Hz, 1/unit, Hz */
    double freq;                       /* Hz, from the last two timestamps */
    double x, dx;                      /* last filtered value and derivative */
    double last_t;                     /* seconds */
    int started;
} wr_oneeuro;

/* Set the parameters and forget the past. freq is the rate assumed until
 * two timestamps have been seen (it does not affect the first output). */
void wr_oneeuro_init(wr_oneeuro *f, double freq, double min_cutoff, double beta, double d_cutoff);

/* Filter one sample taken at t seconds. A timestamp that does not advance
 * keeps the previous rate. */
double wr_oneeuro_filter(wr_oneeuro *f, double value, double t);

#endif
