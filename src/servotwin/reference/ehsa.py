"""The EHSA equations (DESIGN §2.2) as a plain-Python right-hand side for solve_ivp.

States y = (XS, VS, PJ, XJ, DXJ) as in the compiled kernel. Covered: the current limit,
first- and second-order or instant valve with the spool limit, incompressible or
compressible fluid with leakage and the pressure limit, viscous friction, aerodynamic
stiffness, external load, Karnopp friction; the end stops and the second-order spool's
limit as impacts that restart the solve. Not covered: the four-case friction algorithm,
a discrete decision rather than a rate.
"""

import numpy as np

from .driver import check_friction_law, clip, friction, held, integrate, scenario


class EHSARates:
    """dy/dt of the EHSA for parameter set `p`, command and load signals."""

    def __init__(self, p, command, load):
        check_friction_law(p)
        self.p, self.command, self.load = p, command, load

    def current(self, t, XJ, DXJ):
        p = self.p
        tt = np.array([t])
        comc = self.command.value(tt)[0]
        dcomc = self.command.rate(tt)[0]
        return clip(p.GAP * (comc - XJ) + p.GAD * (dcomc - DXJ) - p.GAS * DXJ, p.CorM)

    def spool(self, XS, VS, target):
        """(effective XS, dXS, dVS)."""
        p = self.p
        if p.valve_order == 2:
            if p.WSV == np.inf:
                return clip(target, p.XSM), 0.0, 0.0
            xs = clip(XS, p.XSM)
            acc = p.WSV**2 * (target - xs) - 2 * p.ZSV * p.WSV * VS
            pushing = (xs >= p.XSM and VS >= 0 and acc > 0) or (xs <= -p.XSM and VS <= 0
                                                                and acc < 0)
            return (xs, 0.0, 0.0) if pushing else (xs, VS, acc)
        if p.TSV == 0:
            return clip(target, p.XSM), 0.0, 0.0
        xs = clip(XS, p.XSM)
        return xs, held(xs, (target - xs) / p.TSV, p.XSM), 0.0

    def pressure(self, xs, PJ, DXJ):
        """(PJ, dPJ)."""
        p = self.p
        if p.compressible:
            pj = clip(PJ, p.PSR)
            flow = p.GQ * xs - (p.GQ / p.GP) * pj - p.AJ * DXJ - p.CLK * pj
            return pj, held(pj, 2 * p.BE / p.VJ * flow, p.PSR)
        pstar = (p.GP * xs - p.GP / p.GQ * p.AJ * DXJ) / (1 + p.GP * p.CLK / p.GQ)
        return clip(pstar, p.PSR), 0.0

    def __call__(self, t, y):
        p = self.p
        XS, VS, PJ, XJ, DXJ = y
        target = p.GM / p.KSF * self.current(t, XJ, DXJ)
        xs, dXS, dVS = self.spool(XS, VS, target)
        pj, dPJ = self.pressure(xs, PJ, DXJ)
        fr = self.load.value(np.array([t]))[0]
        active = p.AJ * pj - p.CJ * DXJ - p.Kaer * XJ - fr
        return [dXS, dVS, dPJ, DXJ, (active - friction(p, active, DXJ)) / p.MJ]


def _stops(p):
    """The ideal stops: (state index, limit, index of the rate to zero)."""
    stops = []
    if p.valve_order == 2 and np.isfinite(p.WSV) and np.isfinite(p.XSM):
        stops += [(0, p.XSM, 1), (0, -p.XSM, 1)]
    if np.isfinite(p.XJM):
        stops += [(3, p.XJM, 4), (3, -p.XJM, 4)]
    return stops


def solve(p, command=None, load=None, t_eval=None, t_end=0.05, rtol=1e-10, method="DOP853"):
    """XJ and DXJ on `t_eval` from a tight adaptive solve; returns (t, XJ, DXJ).

    An impact on a stop (second-order spool, end stops) ends the solve there; it
    restarts on the stop with the rate into it lost, as the kernel's ideal stops do.
    """
    command, load, t_eval = scenario(command, load, t_eval, t_end)
    out = integrate(EHSARates(p, command, load), np.zeros(5), t_eval, rtol, 1e-14, method,
                    _stops(p))
    return t_eval, out[3], out[4]
