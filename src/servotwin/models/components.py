"""Parts the full models share, compiled: saturation, saturating integrators,
stick-slip friction and end stops. Plain SI floats in and out."""

from numba import njit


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
        if abs(active) <= FSJ:
            return active
        return FDJ if active > 0.0 else -FDJ
    return FDJ if velocity > 0.0 else -FDJ


@njit(cache=True, inline="always")
def sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@njit(cache=True, inline="always")
def backlash(delta, rate, half, stiffness, damping):
    """Force [N] across a compliant transmission with play: `delta` is how far the
    driving side leads the driven one, `rate` its rate, `half` half the total play.
    Inside the play no force passes. In contact the spring and damper push but cannot
    pull: a contact that separates passes no force. With no play (half = 0) the
    transmission is a plain spring and damper, which may pull."""
    if half == 0.0:
        return stiffness * delta + damping * rate
    if delta > half:
        return max(stiffness * (delta - half) + damping * rate, 0.0)
    if delta < -half:
        return min(stiffness * (delta + half) + damping * rate, 0.0)
    return 0.0


@njit(cache=True, inline="always")
def end_stop(x, v, limit):
    """An ideal stop: a state past its limit is put back on it, its rate into it is lost."""
    if x > limit:
        return limit, min(v, 0.0)
    if x < -limit:
        return -limit, max(v, 0.0)
    return x, v


@njit(cache=True, inline="always")
def breakaway(active, FSJ):
    """Borello's four-case algorithm for a surface at rest: it sticks unless the active
    force overcomes static friction FSJ, and then it breaks away in the force's
    direction. Returns (stuck, the direction dynamic friction opposes)."""
    stuck = abs(active) <= FSJ
    return stuck, 0.0 if stuck else sign(active)


@njit(cache=True, inline="always")
def halt(v, direction):
    """The four-case algorithm after a step that moved in `direction`: a rate `v` that
    changed sign within the step means the surface stopped."""
    return 0.0 if direction != 0.0 and v * direction < 0.0 else v


@njit(cache=True, inline="always")
def hold(v, active, FSJ, DV):
    """Karnopp's law after a step: a surface inside the band |v| < DV whose active force
    static friction holds (|active| <= FSJ) sticks; its residual rate is lost, so that
    a stick phase holds the surface still instead of letting it creep at up to DV."""
    return 0.0 if FSJ > 0.0 and abs(v) < DV and abs(active) <= FSJ else v
