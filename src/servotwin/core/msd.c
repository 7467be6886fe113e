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

#define ST_CHUNK 512 /* steps whose inputs are sampled at a time: 36 kB, in L1 or L2 */

/* The signals are sampled a chunk of steps at a time into small arrays, then the chunk
 * is stepped as st_msd_run steps (the same numbers): the recurrence's loop stays as
 * tight as on inputs sampled beforehand. */
void st_msd_simulate(const double *coef, double dt, long n, long every,
                     const double *command, int command_parts, const double *load,
                     int load_parts, const double *x0, double *restrict t,
                     double *restrict y, double *restrict F, double *restrict x,
                     double *restrict v)
{
    double M = coef[0], Kass = coef[1], Krel = coef[2], Crel = coef[3], Cass = coef[4];
    double A[4] = {0.0, 1.0, -(Kass + Krel) / M, -(Cass + Crel) / M};
    double B[6] = {0.0, 0.0, 0.0, Krel / M, Crel / M, 1.0 / M};
    double Ad[4], B0[6], B1[6];
    /* Command value and rate, load value, as right and left limits; the load's rate
     * is not an input of the MSD. */
    double yr[ST_CHUNK + 1], yl[ST_CHUNK + 1], dyr[ST_CHUNK + 1], dyl[ST_CHUNK + 1];
    double fr[ST_CHUNK + 1], fl[ST_CHUNK + 1], unused[2][ST_CHUNK + 1];
    double kick = Crel / M;
    st_msd_discretise(A, B, dt, Ad, B0, B1);
    st_signal_fill(command, command_parts, 0, 1, dt, yr, yl, dyr, dyl);
    st_signal_fill(load, load_parts, 0, 1, dt, fr, fl, unused[0], unused[1]);
    double xs = x0[0], vs = x0[1] + kick * (yr[0] - yl[0]);
    t[0] = 0.0;
    y[0] = yr[0];
    F[0] = -fr[0];
    x[0] = xs;
    v[0] = vs;
    long row = 1, countdown = every;
    for (long k0 = 0; k0 < n; k0 += ST_CHUNK) {
        long m = n - k0 < ST_CHUNK ? n - k0 : ST_CHUNK;
        st_signal_fill(command, command_parts, k0 + 1, m, dt, yr + 1, yl + 1, dyr + 1,
                       dyl + 1);
        st_signal_fill(load, load_parts, k0 + 1, m, dt, fr + 1, fl + 1, unused[0],
                       unused[1]);
        for (long i = 0; i < m; i++) {
            double ur[3] = {yr[i], dyr[i], -fr[i]};
            double ul[3] = {yl[i + 1], dyl[i + 1], -fl[i + 1]};
            advance(Ad, B0, B1, ur, ul, kick * (yr[i + 1] - ul[0]), &xs, &vs);
            if (--countdown == 0) {
                countdown = every;
                t[row] = (double)(k0 + i + 1) * dt;
                y[row] = yr[i + 1];
                F[row] = -fr[i + 1];
                x[row] = xs;
                v[row] = vs;
                row++;
            }
        }
        yr[0] = yr[m];
        dyr[0] = dyr[m];
        fr[0] = fr[m];
    }
}
