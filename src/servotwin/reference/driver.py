"""What the EHSA and EMA reference solves share: the plain-Python saturations and
Karnopp friction, the inputs, and the solve_ivp driver that restarts on ideal stops."""

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ParameterError
from ..models import signals


def clip(x, limit):
    return min(max(x, -limit), limit)


def held(x, rate, limit):
    """A saturating integrator's rate: none while pushing into its stop."""
    return 0.0 if (x >= limit and rate > 0) or (x <= -limit and rate < 0) else rate


def check_friction_law(p):
    """The references state friction as rates: Karnopp's law, not the four-case one."""
    if (p.FSJ > 0 or p.FDJ > 0) and p.friction != "karnopp":
        raise ParameterError(f"friction = {p.friction!r}: the reference solves "
                             "'karnopp' friction only")


def friction(p, active, DXJ):
    """Karnopp friction force [N] on the surface for the active force `active`: inside
    the band |DXJ| < DV it holds an active force up to FSJ; a larger one breaks the
    surface away against dynamic friction FDJ; outside the band, Coulomb's FDJ."""
    if p.FSJ == 0 and p.FDJ == 0:
        return 0.0
    if abs(DXJ) < p.DV:
        return active if abs(active) <= p.FSJ else np.sign(active) * p.FDJ
    return np.sign(DXJ) * p.FDJ


class StickBand:
    """Karnopp's stick: a surface rate (`scale` times state `index`) that enters the
    band |v| < DV while static friction holds the active force (`active(t, y)`) is
    lost, so that the surface stands still through the stick phase. An event of
    `integrate`."""

    terminal = True
    direction = -1.0

    def __init__(self, p, index, active, scale=1.0):
        self.p, self.index, self.active, self.scale = p, index, active, scale

    def __call__(self, t, y):
        return abs(self.scale * y[self.index]) - self.p.DV

    def apply(self, t, y):
        if abs(self.active(t, y)) <= self.p.FSJ:
            y[self.index] = 0.0
        return y


def scenario(command, load, t_eval, t_end):
    """(command, load, t_eval): the signals parsed (None: zero), 501 samples by default."""
    command = signals.parse(command if command is not None else signals.Zero(), "command")
    load = signals.parse(load if load is not None else signals.Zero(), "load")
    t_eval = np.linspace(0.0, t_end, 501) if t_eval is None else np.asarray(t_eval)
    return command, load, t_eval


def integrate(rates, y0, t_eval, rtol, atol, method, stops=(), jumps=()):
    """The states on `t_eval` [one row per state] from solve_ivp, from rest at t = 0.

    `stops` are ideal stops (state index, limit, index of its rate, push): a solve that
    hits one ends there and restarts on the stop with the rate into it lost, as the
    kernels' ideal stops do. `push(t, y)` (or None) is the acceleration into the stop
    of a state resting on it: while it is positive the state is held there (the rates
    hold it; the stop's event, which would fire at once, is off) and the hold ends when
    it falls through zero. A state pushed into a stop without a `push` (a constrained
    phase of a stop that models impacts only) is refused. `jumps` are events with an
    `apply(t, y)` that gives the states after them (StickBand).
    """
    y, t0, t1 = np.array(y0, dtype=float), 0.0, float(t_eval[-1])
    out = np.zeros((len(y), len(t_eval)))
    held = None  # the stop a state rests on, pushed into it
    while True:
        events = [_event(index, limit) if k != held else _release(push)
                  for k, (index, limit, _, push) in enumerate(stops)] + list(jumps)
        sol = solve_ivp(rates, (t0, t1), y, method=method, rtol=rtol, atol=atol,
                        events=events or None, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"reference solve failed: {sol.message}")
        if sol.status == 1 and sol.t[-1] <= t0:
            index = next(stops[k][0] for k, times in enumerate(sol.t_events) if len(times))
            raise ParameterError(f"state {index} rests on its stop from t = {t0:.6g} s, which "
                                 "the reference solve does not model (impacts only)")
        inside = (t_eval >= t0) & (t_eval <= sol.t[-1])
        out[:, inside] = sol.sol(t_eval[inside])
        if sol.status != 1:
            return out
        hit = next(k for k, times in enumerate(sol.t_events) if len(times))
        y, t0 = sol.y_events[hit][0].copy(), float(sol.t_events[hit][0])
        if hit >= len(stops):
            y = jumps[hit - len(stops)].apply(t0, y)
            continue
        if hit == held:  # released: the state leaves its stop
            held = None
            continue
        index, limit, rate, push = stops[hit]
        y[index], y[rate] = limit, 0.0
        held = hit if push is not None and push(t0, y) > 0 else None


def _release(push):
    def release(t, y):
        return push(t, y)
    release.terminal = True
    release.direction = -1.0
    return release


def _event(index, limit):
    def hit(t, y):
        return y[index] - limit
    hit.terminal = True
    hit.direction = 1.0 if limit > 0 else -1.0
    return hit
