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

/* The exact step's coefficients over dt, g[j * stride] for j < ST_COEFS: Ad (4, row-major),
 * B0 (2x3), B1 (2x3) on the inputs (ComC, dComC, FR) (so with F = -FR folded in), and the
 * kick Crel/M. Every column of B is the velocity row e2 times (Krel, Crel, 1)/M, so one
 * 4x4 exponential, [[A dt, e2 dt, 0], [0, 0, 1], [0, 0, 0]], gives Ad and the
 * first-order-hold responses G0, G1 to e2; B0 = (G0 - G1) (Krel, Crel, -1)/M, B1 = G1
 * (Krel, Crel, -1)/M. A single run and every run of a batch take theirs from here. */
#define ST_COEFS 17
void st_msd_coefficients_of(double M, double Kass, double Krel, double Crel, double Cass,
                            double dt, double *g, long stride);

/* One exact step of the MSD of coefficients g[j * stride] from (x, v): the inputs r at
 * the step's start, l at its end, each (ComC, dComC, FR), `jump` the wall's jump at the
 * new sample. The inputs' share is summed apart from the states', so that the chain from
 * one step to the next is one multiply and two adds. The one step of every MSD run,
 * alone (stride 1) or in a batch (a lane of its vector loop, or beside a full model):
 * the same operations in the same order give the same numbers. */
static inline void st_msd_advance(const double *g, long stride, double *x, double *v,
                                  const double *r, const double *l, double jump)
{
    double ix = (g[4 * stride] * r[0] + g[5 * stride] * r[1] + g[6 * stride] * r[2])
                + (g[10 * stride] * l[0] + g[11 * stride] * l[1] + g[12 * stride] * l[2]);
    double iv = (g[7 * stride] * r[0] + g[8 * stride] * r[1] + g[9 * stride] * r[2])
                + (g[13 * stride] * l[0] + g[14 * stride] * l[1] + g[15 * stride] * l[2])
                + g[16 * stride] * jump;
    double xn = (g[0] * *x + g[stride] * *v) + ix;
    double vn = (g[2 * stride] * *x + g[3 * stride] * *v) + iv;
    *x = xn;
    *v = vn;
}

/* n steps of the MSD of parameters (M, Kass, Krel, Crel, Cass) over dt from (x0, v0) at
 * rest before any jump at t = 0, on inputs sampled beforehand: u_right, u_left (n+1) x 3
 * arrays of (ComC, dComC, FR) as right and left limits; out gets (n+1) x 2 of (x, v). */
void st_msd_steps(const double *coef, double dt, long n, const double *u_right,
                  const double *u_left, double x0, double v0, double *restrict out);

/* A whole run of n steps of dt from (x0, v0) with the command (the wall y) and the load
 * FR (F = -FR) sampled inside the loop (signal.h), every `every`-th sample kept: out is
 * 5 rows of n / every + 1 values, t, y, F, x, v. Returns 1 when every value written is
 * finite, 0 when one is not (then the caller finds which). */
int st_msd_simulate(const double *coef, double dt, long n, long every,
                    const double *command, int command_parts, const double *load,
                    int load_parts, double x0, double v0, double *restrict out);

#endif
