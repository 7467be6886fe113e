#include "msd.h"

#include "expm.h"
#include "signal.h"

void st_msd_discretise(const double *A, const double *B, double dt, double *Ad,
                       double *B0, double *B1)
{
    double block[64] = {0.0}, e[64];
    for (int i = 0; i < 2; i++) {
        for (int j = 0; j < 2; j++)
            block[8 * i + j] = A[2 * i + j] * dt;
        for (int j = 0; j < 3; j++)
            block[8 * i + 2 + j] = B[3 * i + j] * dt;
    }
    for (int j = 0; j < 3; j++)
        block[8 * (2 + j) + 5 + j] = 1.0;
    st_expm(8, block, e);
    for (int i = 0; i < 2; i++) {
        for (int j = 0; j < 2; j++)
            Ad[2 * i + j] = e[8 * i + j];
        for (int j = 0; j < 3; j++) {
            B1[3 * i + j] = e[8 * i + 5 + j];
            B0[3 * i + j] = e[8 * i + 2 + j] - e[8 * i + 5 + j];
        }
    }
}

/* One exact step. The inputs' share is summed apart from the states' so that the chain
 * from one step to the next is one multiply and two adds. */
static inline void advance(const double *Ad, const double *B0, const double *B1,
                           const double *ur, const double *ul, double kick_jump, double *x,
                           double *v)
{
    double ix = B0[0] * ur[0] + B0[1] * ur[1] + B0[2] * ur[2]
                + (B1[0] * ul[0] + B1[1] * ul[1] + B1[2] * ul[2]);
    double iv = B0[3] * ur[0] + B0[4] * ur[1] + B0[5] * ur[2]
                + (B1[3] * ul[0] + B1[4] * ul[1] + B1[5] * ul[2]) + kick_jump;
    double xn = (Ad[0] * *x + Ad[1] * *v) + ix;
    double vn = (Ad[2] * *x + Ad[3] * *v) + iv;
    *x = xn;
    *v = vn;
}

void st_msd_run(const double *Ad_, const double *B0_, const double *B1_, double kick, long n,
                const double *u_right, const double *u_left, const double *x0,
                double *restrict out)
{
    /* Local copies: the loop's stores to out cannot change them, so they stay in
     * registers. */
    double Ad[4], B0[6], B1[6];
    for (int j = 0; j < 4; j++)
        Ad[j] = Ad_[j];
    for (int j = 0; j < 6; j++) {
        B0[j] = B0_[j];
        B1[j] = B1_[j];
    }
    double x = x0[0];
    double v = x0[1] + kick * (u_right[0] - u_left[0]);
    out[0] = x;
    out[1] = v;
    for (long k = 0; k < n; k++) {
        const double *ul = u_left + 3 * (k + 1);
        advance(Ad, B0, B1, u_right + 3 * k, ul, kick * (u_right[3 * (k + 1)] - ul[0]),
                &x, &v);
        out[2 * (k + 1)] = x;
        out[2 * (k + 1) + 1] = v;
    }
}

void st_msd_coefficients_of(double M, double Kass, double Krel, double Crel, double Cass,
                            double dt, double *g, long stride)
{
    double block[16] = {0.0}, e[16];
    block[1] = dt;
    block[4] = -(Kass + Krel) / M * dt;
    block[5] = -(Cass + Crel) / M * dt;
    block[6] = dt;
    block[11] = 1.0;
    st_expm(4, block, e);
    g[0] = e[0];
    g[stride] = e[1];
    g[2 * stride] = e[4];
    g[3 * stride] = e[5];
    double gains[3] = {Krel / M, Crel / M, -1.0 / M};
    for (int j = 0; j < 3; j++)
        for (int row = 0; row < 2; row++) {
            double g1 = e[4 * row + 3];
            g[(4 + 3 * row + j) * stride] = (e[4 * row + 2] - g1) * gains[j];
            g[(10 + 3 * row + j) * stride] = g1 * gains[j];
        }
    g[16 * stride] = Crel / M;
}

void st_msd_steps(const double *coef, double dt, long n, const double *u_right,
                  const double *u_left, double x0, double v0, double *restrict out)
{
    double g[ST_COEFS];
    st_msd_coefficients_of(coef[0], coef[1], coef[2], coef[3], coef[4], dt, g, 1);
    double x = x0, v = v0 + g[16] * (u_right[0] - u_left[0]);
    out[0] = x;
    out[1] = v;
    for (long k = 0; k < n; k++) {
        const double *ul = u_left + 3 * (k + 1);
        st_msd_advance(g, 1, &x, &v, u_right + 3 * k, ul, u_right[3 * (k + 1)] - ul[0]);
        out[2 * (k + 1)] = x;
        out[2 * (k + 1) + 1] = v;
    }
}

#define ST_CHUNK 512 /* steps whose inputs are sampled at a time: 24 kB, in L1 */

/* A signal's value (right, left limits) and rate (right, left) at steps k0 .. k0 + m - 1
 * of a chunk, from index 1 of its arrays (index 0 keeps the chunk's first step's start). */
typedef struct {
    double vr[ST_CHUNK + 1], vl[ST_CHUNK + 1], rr[ST_CHUNK + 1], rl[ST_CHUNK + 1];
} chunk;

/* The signals are sampled a chunk of steps at a time (st_signal_fill, part by part over
 * the times, vectorised), then the chunk is stepped: the recurrence's loop stays as
 * tight as on inputs sampled beforehand. A zero signal (no parts) is filled once.
 *
 * Whether every value is finite needs no test per sample: x[k+1] and v[k+1] are sums of
 * products of x[k], v[k] and the inputs of step k (the command's jump at k + 1
 * included), and a NaN or an infinity in a product or a sum gives a NaN or an infinity
 * (inf * 0 is NaN). So one value that is not finite, of a state or of an input a step
 * reads, leaves the final state not finite; the load's right limit at the last sample is
 * read by no step, and is tested apart. */
int st_msd_simulate(const double *coef, double dt, long n, long every,
                    const double *command, int command_parts, const double *load,
                    int load_parts, double x0, double v0, double *restrict out)
{
    long rows = n / every + 1;
    double *t = out, *y = out + rows, *F = out + 2 * rows, *x = out + 3 * rows;
    double *v = out + 4 * rows;
    double g[ST_COEFS];
    st_msd_coefficients_of(coef[0], coef[1], coef[2], coef[3], coef[4], dt, g, 1);
    chunk c, f;
    st_signal_fill(command, command_parts, 0, 1, dt, c.vr, c.vl, c.rr, c.rl);
    st_signal_fill(load, load_parts, 0, load_parts ? 1 : ST_CHUNK + 1, dt, f.vr, f.vl, f.rr,
                   f.rl);
    double xs = x0, vs = v0 + g[16] * (c.vr[0] - c.vl[0]);
    t[0] = 0.0;
    y[0] = c.vr[0];
    F[0] = -f.vr[0];
    x[0] = xs;
    v[0] = vs;
    long row = 1, countdown = every;
    for (long k0 = 0; k0 < n; k0 += ST_CHUNK) {
        long m = n - k0 < ST_CHUNK ? n - k0 : ST_CHUNK;
        st_signal_fill(command, command_parts, k0 + 1, m, dt, c.vr + 1, c.vl + 1, c.rr + 1,
                       c.rl + 1);
        if (load_parts)
            st_signal_fill(load, load_parts, k0 + 1, m, dt, f.vr + 1, f.vl + 1, f.rr + 1,
                           f.rl + 1);
        for (long i = 0; i < m; i++) {
            double r[3] = {c.vr[i], c.rr[i], f.vr[i]};
            double l[3] = {c.vl[i + 1], c.rl[i + 1], f.vl[i + 1]};
            st_msd_advance(g, 1, &xs, &vs, r, l, c.vr[i + 1] - l[0]);
            if (--countdown == 0) {
                countdown = every;
                t[row] = (double)(k0 + i + 1) * dt;
                y[row] = c.vr[i + 1];
                F[row] = -f.vr[i + 1];
                x[row] = xs;
                v[row] = vs;
                row++;
            }
        }
        c.vr[0] = c.vr[m];
        c.rr[0] = c.rr[m];
        f.vr[0] = f.vr[m];
    }
    return xs - xs == 0.0 && vs - vs == 0.0 && f.vr[0] - f.vr[0] == 0.0;
}
