"""The EHSA equations (DESIGN §2.2) as a plain-Python right-hand side for solve_ivp.

States y = (XS, VS, PJ, XJ, DXJ) as in the compiled kernel. Covered: the current limit,
first- and second-order or instant valve with the spool limit, incompressible or
compressible fluid with leakage and the pressure limit, viscous friction, aerodynamic
stiffness, external load, Karnopp friction. Not covered: the four-case friction
algorithm and the end stops, which are discrete events rather than rates.
"""

import numpy as np
from scipy.integrate import solve_ivp

from .. import signals
from ..errors import ParameterError


def _clip(x, limit):
    return min(max(x, -limit), limit)


def _held(x, rate, limit):
    """A saturating integrator's rate: none while pushing into its stop."""
    return 0.0 if (x >= limit and rate > 0) or (x <= -limit and rate < 0) else rate


class EHSARates:
    """dy/dt of the EHSA for parameter set `p`, command and load signals."""

    def __init__(self, p, command, load):
        if (p.FSJ > 0 or p.FDJ > 0) and p.friction != "karnopp":
            raise ParameterError(f"friction = {p.friction!r}: the reference solves "
                                 "'karnopp' friction only")
        self.p, self.command, self.load = p, command, load

    def current(self, t, XJ, DXJ):
        p = self.p
        tt = np.array([t])
        comc = self.command.value(tt)[0]
        dcomc = self.command.rate(tt)[0]
        return _clip(p.GAP * (comc - XJ) + p.GAD * (dcomc - DXJ) - p.GAS * DXJ, p.CorM)

    def spool(self, XS, VS, target):
        """(effective XS, dXS, dVS)."""
        p = self.p
        if p.valve_order == 2:
            if p.WSV == np.inf:
                return _clip(target, p.XSM), 0.0, 0.0
            xs = _clip(XS, p.XSM)
            acc = p.WSV**2 * (target - xs) - 2 * p.ZSV * p.WSV * VS
            pushing = (xs >= p.XSM and VS >= 0 and acc > 0) or (xs <= -p.XSM and VS <= 0
                                                                and acc < 0)
            return (xs, 0.0, 0.0) if pushing else (xs, VS, acc)
        if p.TSV == 0:
            return _clip(target, p.XSM), 0.0, 0.0
        xs = _clip(XS, p.XSM)
        return xs, _held(xs, (target - xs) / p.TSV, p.XSM), 0.0

    def pressure(self, xs, PJ, DXJ):
        """(PJ, dPJ)."""
        p = self.p
        if p.compressible:
            pj = _clip(PJ, p.PSR)
            flow = p.GQ * xs - (p.GQ / p.GP) * pj - p.AJ * DXJ - p.CLK * pj
            return pj, _held(pj, 2 * p.BE / p.VJ * flow, p.PSR)
        pstar = (p.GP * xs - p.GP / p.GQ * p.AJ * DXJ) / (1 + p.GP * p.CLK / p.GQ)
        return _clip(pstar, p.PSR), 0.0

    def __call__(self, t, y):
        p = self.p
        XS, VS, PJ, XJ, DXJ = y
        target = p.GM / p.KSF * self.current(t, XJ, DXJ)
        xs, dXS, dVS = self.spool(XS, VS, target)
        pj, dPJ = self.pressure(xs, PJ, DXJ)
        fr = self.load.value(np.array([t]))[0]
        active = p.AJ * pj - p.CJ * DXJ - p.Kaer * XJ - fr
        friction = 0.0
        if p.FSJ > 0 or p.FDJ > 0:
            friction = _clip(active, p.FSJ) if abs(DXJ) < p.DV else np.sign(DXJ) * p.FDJ
        return [dXS, dVS, dPJ, DXJ, (active - friction) / p.MJ]


def _stops(p):
    """Events of the ideal stops: (state index, limit, rate index to zero)."""
    stops = []
    if p.valve_order == 2 and np.isfinite(p.WSV) and np.isfinite(p.XSM):
        stops += [(0, p.XSM, 1), (0, -p.XSM, 1)]
    if np.isfinite(p.XJM):
        stops += [(3, p.XJM, 4), (3, -p.XJM, 4)]
    events = []
    for index, limit, _ in stops:
        def hit(t, y, index=index, limit=limit):
            return y[index] - limit
        hit.terminal = True
        hit.direction = 1.0 if limit > 0 else -1.0
        events.append(hit)
    return stops, events


def solve(p, command=None, load=None, t_eval=None, t_end=0.05, rtol=1e-10, method="DOP853"):
    """XJ and DXJ on `t_eval` from a tight adaptive solve; returns (t, XJ, DXJ).

    An impact on a stop (second-order spool, end stops) ends the solve there; it
    restarts on the stop with the rate into it lost, as the kernel's ideal stops do.
    """
    command = signals.parse(command if command is not None else signals.Zero(), "command")
    load = signals.parse(load if load is not None else signals.Zero(), "load")
    t_eval = np.linspace(0.0, t_end, 501) if t_eval is None else np.asarray(t_eval)
    rates = EHSARates(p, command, load)
    stops, events = _stops(p)
    y, t0, t1 = np.zeros(5), 0.0, float(t_eval[-1])
    out = np.zeros((5, len(t_eval)))
    while True:
        sol = solve_ivp(rates, (t0, t1), y, method=method, rtol=rtol, atol=1e-14,
                        events=events or None, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"reference solve failed: {sol.message}")
        inside = (t_eval >= t0) & (t_eval <= sol.t[-1])
        out[:, inside] = sol.sol(t_eval[inside])
        if sol.status != 1:
            break
        hit = next(k for k, times in enumerate(sol.t_events) if len(times))
        index, limit, rate = stops[hit]
        y, t0 = sol.y_events[hit][0].copy(), float(sol.t_events[hit][0])
        y[index], y[rate] = limit, 0.0
    return t_eval, out[3], out[4]
