/* What the full models' batch runs share (ehsa.c, ema.c): each run's equivalent
 * mass-spring-damper stepped beside it on the same inputs by its exact matrices (the
 * column G[:, r] of st_msd_coefficients), from the full model's XJ at rest, and the
 * metrics (batch.h) reduced as the run goes. */
#ifndef SERVOTWIN_FULL_BATCH_H
#define SERVOTWIN_FULL_BATCH_H

#include <math.h>

#include "batch.h"
#include "components.h"
#include "msd.h"

/* The equivalent's state (x, v) and the tracked extremes of XJ and of the difference. */
typedef struct {
    double x, v;
    double top, bottom, peak, diff, scale;
    long at;
} st_equivalent;

/* The equivalent at rest at XJ with the kick of a command that jumps at t = 0. */
static inline void st_equivalent_start(st_equivalent *e, const double *g, long runs,
                                       double XJ, const double *ur, const double *ul)
{
    e->x = XJ;
    e->v = g[16 * runs] * (ur[0] - ul[0]);
    e->top = e->bottom = e->peak = XJ;
    e->at = 0;
    e->diff = 0.0;
    e->scale = fabs(XJ);
}

/* Step k of the equivalent, then sample k + 1 of the full model's XJ and of the
 * equivalent's x folded into the extremes. */
static inline void st_equivalent_advance(st_equivalent *e, const double *g, long runs,
                                         const double *ur, const double *ul, long k,
                                         double XJ)
{
    const double *l = ul + 3 * (k + 1);
    st_msd_advance(g, runs, &e->x, &e->v, ur + 3 * k, l, ur[3 * (k + 1)] - l[0]);
    if (fabs(XJ) > fabs(e->peak)) {
        e->peak = XJ;
        e->at = k + 1;
    }
    e->top = st_max(e->top, XJ);
    e->bottom = st_min(e->bottom, XJ);
    e->diff = st_max(e->diff, fabs(XJ - e->x));
    e->scale = st_max(e->scale, fabs(e->x));
}

/* How far the position went past its final value, as a fraction of it (0 when the
 * final value is 0 or never passed). */
static inline double st_overshoot(double final, double top, double bottom)
{
    if (final > 0.0)
        return st_max(top - final, 0.0) / final;
    if (final < 0.0)
        return st_max(final - bottom, 0.0) / -final;
    return 0.0;
}

/* The metrics of a run into its row m. */
static inline void st_equivalent_finish(const st_equivalent *e, double XJ, double h,
                                        double *m)
{
    m[0] = XJ;
    m[1] = e->peak;
    m[2] = (double)e->at * h;
    m[3] = st_overshoot(XJ, e->top, e->bottom);
    m[4] = e->diff;
    m[5] = e->scale > 0.0 ? e->diff / e->scale : e->diff;
}

/* The arguments of one full-model batch run (batch.h, st_full_batch). */
typedef struct {
    const double *P, *X0, *G;
    double h;
    long runs, n, inputs, stride, samples, params;
    const double *u_right, *u_mid, *u_left;
    double *traj, *final, *metrics;
    long long *counts;
} st_full_job;

/* ST_FULL_DRIVERS(run, batch_run, steps, CHANNELS, LIMITS) defines a full model's two
 * entry points (ehsa.h, ema.h) over its own `consts`, `constants`, `record_end` and its
 * stepping loop `steps` (x, h, n, inputs, stride, rows, out, counts, equivalent):
 *   run        one run from x0 (left at the final state), every `stride`-th sample and
 *              the last one to out, the steps at each limit to counts;
 *   batch_run  run r of a batch job (st_full_job), its equivalent stepped beside it.
 * One loop for a single run and a run in a batch: the same machine code, the same
 * numbers. A macro, as ST_RK4 is, so that `steps` stays inlined in each model. */
#define ST_FULL_DRIVERS(run, batch_run, steps, CHANNELS, LIMITS)                        \
    void run(const double *P, double *x0, double h, long n, const double *u_right,      \
             const double *u_mid, const double *u_left, long stride, double *out,       \
             long long *counts)                                                         \
    {                                                                                   \
        consts K;                                                                       \
        constants(P, &K);                                                               \
        double x[ST_STATES];                                                            \
        for (int j = 0; j < ST_STATES; j++)                                             \
            x[j] = x0[j];                                                               \
        steps(&K, x, h, n, u_right, u_mid, u_left, stride, n + 1, out, counts, NULL,    \
              NULL, 0);                                                                 \
        for (int j = 0; j < ST_STATES; j++)                                             \
            x0[j] = x[j];                                                               \
        if (n % stride == 0)                                                            \
            record_end(out + (CHANNELS) * (n / stride), &K, x, u_right + 3 * n);        \
    }                                                                                   \
                                                                                        \
    void batch_run(long r, const st_full_job *j)                                        \
    {                                                                                   \
        long q = j->inputs == 1 ? 0 : r, n = j->n;                                      \
        const double *ur = j->u_right + q * 3 * (n + 1);                                \
        const double *ul = j->u_left + q * 3 * (n + 1);                                 \
        const double *um = j->u_mid + q * 3 * n;                                        \
        const double *g = j->G + r;                                                     \
        consts K;                                                                       \
        constants(j->P + r * j->params, &K);                                            \
        double x[ST_STATES];                                                            \
        for (int i = 0; i < ST_STATES; i++)                                             \
            x[i] = j->X0[ST_STATES * r + i];                                            \
        st_equivalent e;                                                                \
        st_equivalent_start(&e, g, j->runs, x[3], ur, ul);                              \
        double *traj = j->traj + r * j->samples * (CHANNELS);                           \
        long row = steps(&K, x, j->h, n, ur, um, ul, j->stride, j->samples, traj,       \
                         j->counts + r * (LIMITS), &e, g, j->runs);                     \
        const double *a = ur + 3 * n;                                                   \
        if (row < j->samples)                                                           \
            record_end(traj + (CHANNELS) * row, &K, x, a);                              \
        record_end(j->final + (CHANNELS) * r, &K, x, a);                                \
        st_equivalent_finish(&e, x[3], j->h, j->metrics + ST_FULL_METRICS * r);         \
    }

#endif
