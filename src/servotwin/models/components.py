"""Parts the full models share, compiled: saturation, saturating integrators,
stick-slip friction and end stops. Plain SI floats in and out."""

from numba import njit

# Friction modes of the Borello four-case algorithm.
MOVING = 0
STUCK = 1


@njit(cache=True, inline="always")
def clip(x, limit):
    """x limited to [-limit, limit] (limit may be inf)."""
    return min(max(x, -limit), limit)


@njit(cache=True, inline="always")
def gate(x, rate, limit):
    """The rate of a saturating integrator: zero at a stop while pushing into it,
    so the state stays there until the drive reverses."""
    if (x >= limit and rate > 0.0) or (x <= -limit and rate < 0.0):
        return 0.0
    return rate


@njit(cache=True, inline="always")
def karnopp(active, velocity, FSJ, FDJ, DV):
    """Karnopp friction force: inside the velocity band |v| < DV it balances the active
    force up to FSJ (sticking); outside it is the Coulomb force FDJ against v."""
    if abs(velocity) < DV:
        return clip(active, FSJ)
    return FDJ if velocity > 0.0 else -FDJ


@njit(cache=True, inline="always")
def sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)
