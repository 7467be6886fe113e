#include "batch.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "ehsa.h"
#include "ema.h"
#include "expm.h"
#include "full_batch.h"
#include "msd.h"

#define ST_MAX_THREADS 256

typedef struct {
    atomic_long next;
    long count;
    void (*body)(long, void *);
    void *ctx;
} work;

static void *worker(void *arg)
{
    work *w = arg;
    for (long i = atomic_fetch_add(&w->next, 1); i < w->count;
         i = atomic_fetch_add(&w->next, 1))
        w->body(i, w->ctx);
    return NULL;
}

void st_parallel_for(long count, int threads, void (*body)(long, void *), void *ctx)
{
    work w;
    atomic_init(&w.next, 0);
    w.count = count;
    w.body = body;
    w.ctx = ctx;
    if (threads > count)
        threads = (int)count;
    if (threads > ST_MAX_THREADS)
        threads = ST_MAX_THREADS;
    pthread_t ids[ST_MAX_THREADS];
    int started = 0;
    for (int j = 1; j < threads; j++)
        if (pthread_create(&ids[started], NULL, worker, &w) == 0)
            started++;
    worker(&w); /* the caller works too; with no thread started it does everything */
    for (int j = 0; j < started; j++)
        pthread_join(ids[j], NULL);
}

/* MSD coefficients ------------------------------------------------------------------ */
typedef struct {
    const double *M, *Kass, *Krel, *Crel, *Cass;
    double dt, *G;
    long runs;
} coef_job;

static void coefficients_of(long r, void *arg)
{
    const coef_job *c = arg;
    st_msd_coefficients_of(c->M[r], c->Kass[r], c->Krel[r], c->Crel[r], c->Cass[r], c->dt,
                           c->G + r, c->runs);
}

void st_msd_coefficients(long runs, const double *M, const double *Kass, const double *Krel,
                         const double *Crel, const double *Cass, double dt, double *G,
                         int threads)
{
    coef_job c = {M, Kass, Krel, Crel, Cass, dt, G, runs};
    st_parallel_for(runs, threads, coefficients_of, &c);
}

/* MSD runs in blocks ------------------------------------------------------------------ */
typedef struct {
    const double *G, *u_right, *u_left;
    double h;
    long runs, n, inputs, stride, samples, size;
    double *traj, *final, *metrics;
} msd_job;

/* The vector width of the loops over the runs, chosen at load time for the processor
 * at hand (ifunc): AVX-512, AVX2 or the architecture's baseline. Each run is one lane
 * doing the same operations in the same order, with no fused multiply-add
 * (-ffp-contract=off): every version gives the same numbers. */
#if defined(__x86_64__) && defined(__GLIBC__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define ST_WIDEST __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
#endif
#ifndef ST_WIDEST
#define ST_WIDEST
#endif

/* Runs lo..hi-1 on the inputs ur, ul ((n+1) x 3 each), all at one step at a time: the
 * loops over the runs of the block are what the compiler vectorises. */
ST_WIDEST static void block(const msd_job *j, long lo, long hi, const double *ur, const double *ul)
{
    long m = hi - lo, n = j->n, runs = j->runs;
    /* The block's own contiguous copy: 17 short rows side by side in the L1 cache
     * rather than 17 strided streams. */
    double g[ST_COEFS][ST_BLOCK], x[ST_BLOCK], v[ST_BLOCK];
    double top[ST_BLOCK], bottom[ST_BLOCK], peak[ST_BLOCK], at[ST_BLOCK];
    for (int c = 0; c < ST_COEFS; c++)
        memcpy(g[c], j->G + c * runs + lo, sizeof(double) * m);
    for (long i = 0; i < m; i++) {
        x[i] = 0.0;
        v[i] = g[16][i] * (ur[0] - ul[0]);
        top[i] = bottom[i] = peak[i] = at[i] = 0.0;
    }
    int keep = j->samples > 0;
    for (long k = 0; k <= n; k++) {
        if (keep && k % j->stride == 0) {
            double *t = j->traj + 2 * (lo * j->samples + k / j->stride);
            for (long i = 0; i < m; i++) {
                t[2 * j->samples * i] = x[i];
                t[2 * j->samples * i + 1] = v[i];
            }
        }
        double kk = (double)k;
        for (long i = 0; i < m; i++) {
            int bigger = fabs(x[i]) > fabs(peak[i]);
            top[i] = x[i] > top[i] ? x[i] : top[i];
            bottom[i] = x[i] < bottom[i] ? x[i] : bottom[i];
            peak[i] = bigger ? x[i] : peak[i];
            at[i] = bigger ? kk : at[i];
        }
        if (k == n)
            break;
        double r0 = ur[3 * k], r1 = ur[3 * k + 1], r2 = ur[3 * k + 2];
        double r[3] = {r0, r1, r2}, l[3] = {ul[3 * k + 3], ul[3 * k + 4], ul[3 * k + 5]};
        double jump = ur[3 * k + 3] - l[0];
        for (long i = 0; i < m; i++)
            st_msd_advance(&g[0][i], ST_BLOCK, &x[i], &v[i], r, l, jump);
    }
    for (long i = 0; i < m; i++) {
        long r = lo + i;
        j->final[2 * r] = x[i];
        j->final[2 * r + 1] = v[i];
        double *mt = j->metrics + ST_MSD_METRICS * r;
        mt[0] = x[i];
        mt[1] = peak[i];
        mt[2] = at[i] * j->h;
        mt[3] = st_overshoot(x[i], top[i], bottom[i]);
    }
}

static void msd_block(long b, void *arg)
{
    const msd_job *j = arg;
    long lo = b * j->size, hi = lo + j->size < j->runs ? lo + j->size : j->runs;
    long q = j->inputs > 1 ? lo : 0; /* one command per run: a block per run */
    long rows = 3 * (j->n + 1);
    block(j, lo, hi, j->u_right + q * rows, j->u_left + q * rows);
}

void st_msd_batch(long runs, const double *G, double h, long n, long inputs,
                  const double *u_right, const double *u_left, long stride, long samples,
                  double *traj, double *final, double *metrics, int threads)
{
    long size = inputs > 1 ? 1 : ST_BLOCK;
    msd_job j = {G, u_right, u_left, h, runs, n, inputs, stride > 0 ? stride : 1, samples,
                 size, traj, final, metrics};
    st_parallel_for((runs + size - 1) / size, threads, msd_block, &j);
}

/* Full models ------------------------------------------------------------------------- */
static void ehsa_one(long r, void *arg) { st_ehsa_batch_run(r, arg); }
static void ema_one(long r, void *arg) { st_ema_batch_run(r, arg); }

void st_full_batch(int model, long runs, const double *P, const double *X0, const double *G,
                   double h, long n, long inputs, const double *u_right, const double *u_mid,
                   const double *u_left, long stride, long samples, double *traj,
                   double *final, long long *counts, double *metrics, int threads)
{
    st_full_job j = {P, X0, G, h, runs, n, inputs, stride > 0 ? stride : 1, samples,
                     model == ST_MODEL_EMA ? ST_EMA_PARAMS : ST_EHSA_PARAMS,
                     u_right, u_mid, u_left, traj, final, metrics, counts};
    st_parallel_for(runs, threads, model == ST_MODEL_EMA ? ema_one : ehsa_one, &j);
}
