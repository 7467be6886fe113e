/* Parts the full models share: saturation, saturating integrators, stick-slip friction,
 * end stops and a transmission with play. Plain SI doubles in and out.
 *
 * Every function is static inline: the models' steps inline them, so that one step
 * compiles to one straight chain of floating-point operations. */
#ifndef SERVOTWIN_COMPONENTS_H
#define SERVOTWIN_COMPONENTS_H

#include <math.h>

/* max and min as Python's (and numba's): the first argument unless the second is
 * strictly larger (smaller), so a NaN first argument passes on. */
static inline double st_max(double a, double b) { return b > a ? b : a; }
static inline double st_min(double a, double b) { return b < a ? b : a; }

/* x limited to [-limit, limit] (limit may be inf); a NaN stays NaN. */
static inline double st_clip(double x, double limit)
{
    return st_min(st_max(x, -limit), limit);
}

static inline double st_sign(double x)
{
    return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

/* t - p and t + p, the operation left out when p is zero and t is not: t -+ (+-0) is t,
 * bit for bit, so the value is the same, but it no longer waits on p (a gain or a load
 * that is zero, the paper's GAD, GAS, Kaer, FR, friction): the branch, predicted, takes
 * the operation off the step's chain of latencies. */
static inline double st_minus(double t, double p)
{
    if (p == 0.0 && t != 0.0)
        return t;
    return t - p;
}

static inline double st_plus(double t, double p)
{
    if (p == 0.0 && t != 0.0)
        return t;
    return t + p;
}

/* The rate of a saturating integrator: zero at a stop while pushing into it, so the
 * state stays there until the drive reverses. */
static inline double st_gate(double x, double rate, double limit)
{
    /* Tested on x alone first: inside the stops (nearly always) the rate passes
     * untouched, and the branch, predicted, adds nothing to the rate's latency. */
    if (__builtin_expect(x < limit && x > -limit, 1))
        return rate;
    if ((x >= limit && rate > 0.0) || (x <= -limit && rate < 0.0))
        return 0.0;
    return rate;
}

/* Karnopp friction force [N]: inside the velocity band |v| < DV it balances the active
 * force up to FSJ (sticking); outside it is the Coulomb force FDJ against v. */
static inline double st_karnopp(double active, double velocity, double FSJ, double FDJ,
                                double DV)
{
    if (fabs(velocity) < DV)
        return st_clip(active, FSJ);
    return velocity > 0.0 ? FDJ : -FDJ;
}

/* Force [N] across a compliant transmission with play: `delta` [m] is how far the
 * driving side leads the driven one, `rate` [m/s] its rate, `half` [m] half the total
 * play. Inside the play no force passes. In contact the spring and damper push but
 * cannot pull: a contact that separates passes no force. With no play (half = 0) the
 * transmission is a plain spring and damper, which may pull. */
static inline double st_backlash(double delta, double rate, double half, double stiffness,
                                 double damping)
{
    if (half == 0.0)
        return stiffness * delta + damping * rate;
    if (delta > half)
        return st_max(stiffness * (delta - half) + damping * rate, 0.0);
    if (delta < -half)
        return st_min(stiffness * (delta + half) + damping * rate, 0.0);
    return 0.0;
}

/* An ideal stop: a state past its limit is put back on it, its rate into it is lost. */
static inline void st_end_stop(double *x, double *v, double limit)
{
    if (*x > limit) {
        *x = limit;
        *v = st_min(*v, 0.0);
    } else if (*x < -limit) {
        *x = -limit;
        *v = st_max(*v, 0.0);
    }
}

/* Borello's four-case algorithm for a surface at rest: it sticks unless the active
 * force overcomes static friction FSJ, and then it breaks away in the force's
 * direction. Returns whether it sticks; *direction gets the direction dynamic friction
 * opposes. */
static inline int st_breakaway(double active, double FSJ, double *direction)
{
    int stuck = fabs(active) <= FSJ;
    *direction = stuck ? 0.0 : st_sign(active);
    return stuck;
}

/* The four-case algorithm after a step that moved in `direction`: a rate `v` that
 * changed sign within the step means the surface stopped. */
static inline double st_halt(double v, double direction)
{
    return (direction != 0.0 && v * direction < 0.0) ? 0.0 : v;
}

#endif
