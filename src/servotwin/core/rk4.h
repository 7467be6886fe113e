/* The step of a full model: one classical Runge-Kutta 4 step over its five states, with
 * Borello's four-case friction decision held over the step.
 *
 * A model gives its rates as `rates(x, u, K, stuck, direction, r)`: x the five states,
 * u the inputs (ComC [m], dComC [m/s], FR [N]), K its constants; it fills r[0..4] with
 * the states' time derivatives, r[ST_ACTIVE] with the active force on the surface [N]
 * (what static friction must hold) and the slots between with its algebraic signals. */
#ifndef SERVOTWIN_RK4_H
#define SERVOTWIN_RK4_H

#include "components.h"

#define ST_STATES 5
#define ST_SLOTS 12 /* rates, algebraic signals, the active force last */
#define ST_ACTIVE 11

typedef void (*st_rates_fn)(const double *x, const double *u, const void *K, int stuck,
                            double direction, double *r);

static inline void st_stage(const double *x, double g, const double *r, double *out)
{
    for (int j = 0; j < ST_STATES; j++)
        out[j] = x[j] + g * r[j];
}

/* Step of `h` [s] from the states x with the inputs at its start (right limit) `a`,
 * middle `b` and end (left limit) `c`. With `borello` a surface at rest (x[4] = 0)
 * sticks for the whole step unless its active force overcomes FSJ. Fills xn with the
 * new states and r1 with the rates at the start; returns whether it stuck, and sets
 * *direction to the direction of motion dynamic friction opposed. The model applies its
 * stops after. Always inlined: `rates` is then a known function, inlined in turn. */
static inline __attribute__((always_inline)) int
st_rk4(st_rates_fn rates, const double *x, const double *a, const double *b,
       const double *c, double h, const void *K, int borello, double FSJ, double *xn,
       double *r1, double *direction)
{
    double r2[ST_SLOTS], r3[ST_SLOTS], r4[ST_SLOTS], y[ST_STATES];
    int stuck = 0;
    *direction = st_sign(x[4]);
    if (borello && x[4] == 0.0) {
        rates(x, a, K, 1, 0.0, r1);
        stuck = st_breakaway(r1[ST_ACTIVE], FSJ, direction);
    }
    rates(x, a, K, stuck, *direction, r1);
    st_stage(x, 0.5 * h, r1, y);
    rates(y, b, K, stuck, *direction, r2);
    st_stage(x, 0.5 * h, r2, y);
    rates(y, b, K, stuck, *direction, r3);
    st_stage(x, h, r3, y);
    rates(y, c, K, stuck, *direction, r4);
    double w = h / 6.0;
    for (int j = 0; j < ST_STATES; j++)
        xn[j] = x[j] + w * (r1[j] + 2.0 * r2[j] + 2.0 * r3[j] + r4[j]);
    return stuck;
}

#endif
