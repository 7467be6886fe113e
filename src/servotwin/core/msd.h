/* The two-input mass-spring-damper (paper eqs. 1-3, DESIGN §2.1), stepped exactly.
 *
 *     M x'' + Cass x' + Kass x + Crel (x' - y') + Krel (x - y) = F
 *
 * Parameters (SI, in this order, `coef`): M [kg] mass, Kass [N/m] stiffness to ground,
 *     Krel [N/m] stiffness to the wall, Crel [N*s/m] damping to the wall, Cass [N*s/m]
 *     damping to ground.
 * States: x [m] mass position, v [m/s] mass velocity.
 * Inputs: y [m] the moving wall (the command ComC), dy [m/s] its rate, F [N] external
 *     force (= -FR, the load FR opposing positive motion).
 * Outputs: t [s], y [m], F [N], x [m], v [m/s].
 *
 * The system is linear and time-invariant: each step uses its exact discrete matrices
 * with a first-order hold on the inputs, x[k+1] = Ad x[k] + B0 u[k] + B1 u[k+1], exact
 * for steps and ramps at any dt. A jump of the wall by Δy gives the damper Crel an
 * impulse: v jumps by (Crel/M) Δy, the "kick". */
#ifndef SERVOTWIN_MSD_H
#define SERVOTWIN_MSD_H

/* Ad (2x2), B0 and B1 (2x3), row-major, of the continuous A (2x2) and B (2x3) over dt
 * [s], from one 8x8 exponential of [[A dt, B dt, 0], [0, 0, I], [0, 0, 0]]. */
void st_msd_discretise(const double *A, const double *B, double dt, double *Ad,
                       double *B0, double *B1);

/* Steps the recurrence on inputs sampled beforehand: u_right, u_left are (n+1) x 3
 * arrays of (y, dy, F) as right and left limits; x0 (x, v) the state at rest before
 * any jump at t = 0; out gets (n+1) x 2 of (x, v). */
void st_msd_run(const double *Ad, const double *B0, const double *B1, double kick, long n,
                const double *u_right, const double *u_left, const double *x0,
                double *restrict out);

/* A whole run of n steps of dt from x0 with the command (the wall y) and the load FR
 * (F = -FR) sampled inside the loop (signal.h), every `every`-th sample kept: t, y, F,
 * x and v each get n / every + 1 values. */
void st_msd_simulate(const double *coef, double dt, long n, long every,
                     const double *command, int command_parts, const double *load,
                     int load_parts, const double *x0, double *restrict t,
                     double *restrict y, double *restrict F, double *restrict x,
                     double *restrict v);

#endif
