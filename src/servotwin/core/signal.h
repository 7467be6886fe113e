/* Command and load signals sampled inside the core, so that a run needs no sampled
 * input arrays (the Python side's servotwin.models.signals, evaluated here per grid time).
 *
 * A signal is a sum of parts, given as one flat array of doubles: ST_PART doubles per
 * part, [kind, p1, p2, p3, p4, t0], then the knots of any tables. An empty sum is the
 * zero signal. Kinds and their numbers (SI):
 *   ST_STEP   p1 amp [m or N]                       amp from t0
 *   ST_RAMP   p1 slope [m/s or N/s]                 slope * (t - t0) from t0
 *   ST_SINE   p1 amp, p2 angular frequency [rad/s]  amp * sin(w (t - t0)) from t0
 *   ST_CHIRP  p1 amp, p2 f0 [Hz], p3 f1 [Hz], p4 span t1 - t0 [s]: linear sweep, f1 held
 *             after t0 + span
 *   ST_TABLE  p1 offset of its knots in the array, p2 their number m: m times then m
 *             values, linear between them, the end values held outside
 * A signal is sampled as a right limit (just after t) and a left limit (just before),
 * so a step on a grid point is seen exactly and the rate leaves out the Dirac of a
 * jump. */
#ifndef SERVOTWIN_SIGNAL_H
#define SERVOTWIN_SIGNAL_H

#define ST_PART 6
enum { ST_STEP = 1, ST_RAMP = 2, ST_SINE = 3, ST_CHIRP = 4, ST_TABLE = 5 };

/* The signal's value and rate at the m grid times t_i = (k0 + i) dt, i < m, into four
 * arrays: vr, vl the value as right and left limits, rr, rl the rate. Part by part over
 * all the times, so that the loops over the times vectorise. */
void st_signal_fill(const double *spec, int parts, long k0, long m, double dt, double *vr,
                    double *vl, double *rr, double *rl);

#endif
