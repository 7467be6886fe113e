/* Many runs in one call, spread over threads that share a counter of work: the MSD's
 * runs in blocks side by side (vectorised), the full models' runs one by one, each with
 * its equivalent stepped beside it. `threads` <= 1 runs everything on the caller's
 * thread. What a run keeps is reduced as it goes: nothing per step is stored.
 *
 * The MSD batch (the model of msd.h) holds each run's discrete matrices as a column of
 * one coefficient array G (ST_COEFS x runs, row-major): Ad (4), B0 (2x3), B1 (2x3),
 * kick Crel/M. B0 and B1 take the force input as F = -FR, so the kernels read the load
 * FR as the full models do. Metrics per run (ST_MSD_METRICS):
 *     final [m] x at t_end;  peak [m] the x of largest magnitude;  t_peak [s] its time;
 *     overshoot [-] how far x went past its final value, relative to it.
 *
 * Inputs u_right, u_left (and u_mid for the full models): (1 or runs) x (n+1) x 3 arrays
 * of (ComC [m], dComC [m/s], FR [N]): one command and load for all runs, or one each
 * (u_mid: n rows). A trajectory array of `samples` rows per run keeps every
 * `stride`-th sample (samples = 0: none kept). */
#ifndef SERVOTWIN_BATCH_H
#define SERVOTWIN_BATCH_H

#include "msd.h" /* ST_COEFS, the coefficients of one run */

#define ST_MSD_METRICS 4
#define ST_FULL_METRICS 6
#define ST_BLOCK 256 /* MSD runs per block: 17 coefficients, 2 states, 4 extremes in L1 */

/* G (ST_COEFS x runs) from one value per run of M, Kass, Krel, Crel, Cass, over dt. */
void st_msd_coefficients(long runs, const double *M, const double *Kass, const double *Krel,
                         const double *Crel, const double *Cass, double dt, double *G,
                         int threads);

/* All MSD runs: traj (runs x samples x 2 of x, v), final (runs x 2), metrics
 * (runs x ST_MSD_METRICS). */
void st_msd_batch(long runs, const double *G, double h, long n, long inputs,
                  const double *u_right, const double *u_left, long stride, long samples,
                  double *traj, double *final, double *metrics, int threads);

/* All runs of a full model (EHSA or EMA): P (runs x parameters, the model's order),
 * X0 (runs x 5 states), G the equivalents' coefficients (ST_COEFS x runs). Kept: traj
 * (runs x samples x channels), final (runs x channels), counts (runs x limits, steps
 * at each limit), metrics (runs x ST_FULL_METRICS):
 *     final, peak, t_peak, overshoot of XJ as the MSD's of x;  max_diff [m]
 *     max |XJ - x_eq|;  max_rel_diff [-] max_diff / max |x_eq|. */
enum { ST_MODEL_EHSA = 0, ST_MODEL_EMA = 1 };
void st_full_batch(int model, long runs, const double *P, const double *X0, const double *G,
                   double h, long n, long inputs, const double *u_right, const double *u_mid,
                   const double *u_left, long stride, long samples, double *traj,
                   double *final, long long *counts, double *metrics, int threads);

/* Spread body(i, ctx) for i in [0, count) over `threads` threads (the caller's one among
 * them), each taking the next i from a shared counter. */
void st_parallel_for(long count, int threads, void (*body)(long, void *), void *ctx);

#endif
