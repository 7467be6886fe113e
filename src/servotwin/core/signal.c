#include "signal.h"

#include <math.h>

static const double TWO_PI = 6.283185307179586;

/* The number of knots tt[0..m-1] <= t (or < t when `strict`). */
static long count_below(const double *tt, long m, double t, int strict)
{
    long lo = 0, hi = m;
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2;
        if (strict ? tt[mid] < t : tt[mid] <= t)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static double table_slope(const double *tt, const double *tv, long m, long seg)
{
    if (seg < 0 || seg >= m - 1)
        return 0.0;
    return (tv[seg + 1] - tv[seg]) / (tt[seg + 1] - tt[seg]);
}

static void table(const double *spec, const double *part, double t, double *s)
{
    long m = (long)part[2];
    const double *tt = spec + (long)part[1], *tv = tt + m;
    long right = count_below(tt, m, t, 0);
    double value;
    if (right == 0)
        value = tv[0];
    else if (right == m)
        value = tv[m - 1];
    else
        value = table_slope(tt, tv, m, right - 1) * (t - tt[right - 1]) + tv[right - 1];
    s[0] += value;
    s[1] += value;
    s[2] += table_slope(tt, tv, m, right - 1);
    s[3] += table_slope(tt, tv, m, count_below(tt, m, t, 1) - 1);
}

static void chirp(const double *p, double t, double *s)
{
    double amp = p[1], f0 = p[2], f1 = p[3], span = p[4] > 1e-300 ? p[4] : 1e-300;
    double t0 = p[5];
    double k = (f1 - f0) / span;
    double tau = t - t0 < 0.0 ? 0.0 : (t - t0 > span ? span : t - t0);
    double phase = TWO_PI * (f0 * tau + 0.5 * k * (tau * tau));
    double freq = f0 + k * tau;
    double after = t - t0 - span > 0.0 ? t - t0 - span : 0.0;
    phase = phase + TWO_PI * f1 * after;
    if (after > 0.0)
        freq = f1;
    double value = amp * sin(phase), rate = amp * TWO_PI * freq * cos(phase);
    s[0] += t >= t0 ? value : 0.0;
    s[1] += t > t0 ? value : 0.0;
    s[2] += t >= t0 ? rate : 0.0;
    s[3] += t > t0 ? rate : 0.0;
}


static void sine(const double *p, double t, double *s)
{
    double t0 = p[5];
    if (t < t0)
        return;
    double phase = p[2] * (t - t0);
    double value = p[1] * sin(phase), rate = p[1] * p[2] * cos(phase);
    s[0] += value;
    s[2] += rate;
    s[1] += t > t0 ? value : 0.0;
    s[3] += t > t0 ? rate : 0.0;
}

/* One part's value (right, left limits) and rate (right, left) at t added into s[0..3]. */
static void add(const double *spec, const double *p, double t, double *s)
{
    double t0 = p[5];
    switch ((int)p[0]) {
    case ST_STEP:
        s[0] += t >= t0 ? p[1] : 0.0;
        s[1] += t > t0 ? p[1] : 0.0;
        break;
    case ST_RAMP: {
        double value = p[1] * (t - t0 > 0.0 ? t - t0 : 0.0);
        s[0] += value;
        s[1] += value;
        s[2] += t >= t0 ? p[1] : 0.0;
        s[3] += t > t0 ? p[1] : 0.0;
        break;
    }
    case ST_SINE:
        sine(p, t, s);
        break;
    case ST_CHIRP:
        chirp(p, t, s);
        break;
    case ST_TABLE:
        table(spec, p, t, s);
        break;
    default:
        break;
    }
}

void st_signal_fill(const double *spec, int parts, long k0, long m, double dt, double *vr,
                    double *vl, double *rr, double *rl)
{
    for (long i = 0; i < m; i++)
        vr[i] = vl[i] = rr[i] = rl[i] = 0.0;
    for (int j = 0; j < parts; j++) {
        const double *p = spec + ST_PART * j;
        double t0 = p[5], a = p[1];
        if ((int)p[0] == ST_STEP) { /* the common case, vectorised */
            for (long i = 0; i < m; i++) {
                double t = (double)(k0 + i) * dt;
                vr[i] += t >= t0 ? a : 0.0;
                vl[i] += t > t0 ? a : 0.0;
            }
        } else if ((int)p[0] == ST_RAMP) {
            for (long i = 0; i < m; i++) {
                double t = (double)(k0 + i) * dt;
                double value = a * (t - t0 > 0.0 ? t - t0 : 0.0);
                vr[i] += value;
                vl[i] += value;
                rr[i] += t >= t0 ? a : 0.0;
                rl[i] += t > t0 ? a : 0.0;
            }
        } else {
            for (long i = 0; i < m; i++) {
                double s[4] = {0.0, 0.0, 0.0, 0.0};
                add(spec, p, (double)(k0 + i) * dt, s);
                vr[i] += s[0];
                vl[i] += s[1];
                rr[i] += s[2];
                rl[i] += s[3];
            }
        }
    }
}
