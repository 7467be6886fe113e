"""The step of a full model, compiled: one classical Runge-Kutta 4 step over its five
states, with Borello's four-case friction decision held over the step.

The model gives its rates as `rates(x, u, K, stuck, direction)`: `x` the five states,
`u` the inputs (ComC, dComC, FR), `K` its constants; it returns a tuple whose first five
entries are the states' time derivatives and whose last is the active force on the
surface (what static friction must hold), the model's algebraic signals between.
"""

from numba import njit

from .components import breakaway, sign


@njit(cache=True, inline="always")
def rk4(rates, x, u_right, u_mid, u_left, k, h, K, borello, FSJ):
    """Step k of `h` from the states `x`, the inputs taken at its start (right limit),
    middle and end (left limit). With `borello` a surface at rest (x[4] = 0) sticks
    for the whole step unless its active force overcomes FSJ.

    Returns (the new states, the rates at the start, stuck, the direction of motion
    dynamic friction opposed); the model applies its stops after."""
    a = (u_right[k, 0], u_right[k, 1], u_right[k, 2])
    b = (u_mid[k, 0], u_mid[k, 1], u_mid[k, 2])
    c = (u_left[k + 1, 0], u_left[k + 1, 1], u_left[k + 1, 2])
    stuck = False
    direction = sign(x[4])
    if borello and x[4] == 0.0:
        stuck, direction = breakaway(rates(x, a, K, True, 0.0)[-1], FSJ)
    r1 = rates(x, a, K, stuck, direction)
    r2 = rates(stage(x, 0.5 * h, r1), b, K, stuck, direction)
    r3 = rates(stage(x, 0.5 * h, r2), b, K, stuck, direction)
    r4 = rates(stage(x, h, r3), c, K, stuck, direction)
    return combine(x, h, r1, r2, r3, r4), r1, stuck, direction


@njit(cache=True, inline="always")
def stage(x, g, r):
    """The five states `x` advanced by `g` [s] along the rates `r`."""
    return (x[0] + g * r[0], x[1] + g * r[1], x[2] + g * r[2], x[3] + g * r[3],
            x[4] + g * r[4])


@njit(cache=True, inline="always")
def combine(x, h, r1, r2, r3, r4):
    """The five states after one step of `h` from `x`, given the stages' rates."""
    w = h / 6.0
    return (x[0] + w * (r1[0] + 2.0 * r2[0] + 2.0 * r3[0] + r4[0]),
            x[1] + w * (r1[1] + 2.0 * r2[1] + 2.0 * r3[1] + r4[1]),
            x[2] + w * (r1[2] + 2.0 * r2[2] + 2.0 * r3[2] + r4[2]),
            x[3] + w * (r1[3] + 2.0 * r2[3] + 2.0 * r3[3] + r4[3]),
            x[4] + w * (r1[4] + 2.0 * r2[4] + 2.0 * r3[4] + r4[4]))
