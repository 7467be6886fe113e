/* The streaming fault monitor's recurrence (servotwin.monitoring.monitor): the equivalent
 * mass-spring-damper (msd.h) stepped open loop on the command from one sample to the
 * next, the residual r = XJ - prediction (less the calibrated model error), its
 * threshold and two-sided CUSUM tests.
 *
 * Per sample: y [m] the command ComC, z [m] the measured position XJ, f [N] the force
 * on the MSD (= -FR, the load; 0 when it is not known). The monitor's whole state is one
 * array s of ST_MONITOR_FIELDS doubles, laid out as st_monitor_layout names them:
 *   constants  a00..a11 the MSD's discrete Ad; px0, px1, qx0, qx1, pv0, pv1, qv0, qv1 its
 *              first-order-hold gains of (y, f) at the previous and this sample for x and
 *              v; inv_sigma [1/m]; k the CUSUM reference [sigmas]; h the CUSUM threshold;
 *              c the threshold test [sigmas]; eq_y [-], eq_f [m/N] the static equilibrium
 *              x = eq_y y + eq_f f; crel_m [1/s] Crel/M (the kick of a jump); jump [m]
 *              the increment above which a command step is a jump; bound0 [m], bound_v
 *              [s], bound_j [s] the model-error bound on the activity ev, ej; decay (per
 *              sample); inv_dt [1/s]; pole_a0, pole_a1 the Laguerre poles per sample
 *              (0: none); w0..w11 their weights [m*s/m]
 *   running    x [m], v [m/s] the prediction; y [m], F [N] the last inputs; gp, gm the
 *              CUSUM sums; started; n samples seen; alarm (flags so far); first (the
 *              sample of the first alarm); dy [m] the last increment of y; ev, ej [m/s]
 *              the command activity; l0..l11 the Laguerre functions.
 * Flags: 1 threshold, 2 CUSUM high, 4 CUSUM low; ST_MONITOR_INVALID a sample refused
 * (not finite, the state untouched). */
#ifndef SERVOTWIN_MONITOR_H
#define SERVOTWIN_MONITOR_H

#define ST_LAGUERRE 6
#define ST_MONITOR_INVALID 8

enum {
    MON_A00, MON_A01, MON_A10, MON_A11, MON_PX0, MON_PX1, MON_QX0, MON_QX1, MON_PV0,
    MON_PV1, MON_QV0, MON_QV1, MON_INV_SIGMA, MON_K, MON_H, MON_C, MON_EQ_Y, MON_EQ_F,
    MON_CREL_M, MON_JUMP, MON_BOUND0, MON_BOUND_V, MON_BOUND_J, MON_DECAY, MON_INV_DT,
    MON_POLE0, MON_POLE1, MON_W0,
    MON_X = MON_W0 + 2 * ST_LAGUERRE, MON_V, MON_Y, MON_F, MON_GP, MON_GM, MON_STARTED,
    MON_N, MON_ALARM, MON_FIRST, MON_DY, MON_EV, MON_EJ, MON_L0,
    ST_MONITOR_FIELDS = MON_L0 + 2 * ST_LAGUERRE
};

/* The names of s's fields in order: what the Python side checks its layout against. */
extern const char st_monitor_layout[];

/* One sample; *r gets the residual [m] (nan for a refused sample). Returns the flags. */
int st_monitor_update(double *s, double y, double z, double f, double *r);

/* One sample with no usable reading: the prediction advances on the inputs held from
 * the last good sample; nothing is tested. */
void st_monitor_hold(double *s);

/* n samples (all finite): residual [m] and flags of each. f (the load FR [N], negated
 * here) may be NULL: no load known. */
void st_monitor_replay(double *s, long n, const double *y, const double *z, const double *f,
                       double *residual, unsigned char *flags);

/* The index of the first sample of (y, z, f) not all finite, or -1; f may be NULL. */
long st_monitor_first_bad(long n, const double *y, const double *z, const double *f);

/* The command activity (ev, ej [m/s]) at every sample of the command y. */
void st_monitor_activity(long n, const double *y, double decay, double inv_dt, double *ev,
                         double *ej);

/* The Laguerre functions of the command rate at every sample of y (n x 2 ST_LAGUERRE),
 * with the poles and inv_dt of s. */
void st_monitor_features(long n, const double *y, const double *s, double *out);

#endif
