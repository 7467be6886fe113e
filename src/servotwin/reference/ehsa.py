"""The EHSA equations (DESIGN §2.2) as a plain-Python right-hand side for solve_ivp.

States y = (XS, VS, PJ, XJ, DXJ) as in the compiled kernel. Covered: the current limit,
first- and second-order or instant valve with the spool limit, incompressible or
compressible fluid with leakage, the linear law with its pressure limit or the orifice
law (DESIGN §7.2), viscous friction, aerodynamic
stiffness, external load, Karnopp friction; the end stops and the second-order spool's
limit as impacts that restart the solve. Not covered: the four-case friction algorithm,
a discrete decision rather than a rate.
"""

import numpy as np
from scipy.optimize import brentq

from .driver import StickBand, check_friction_law, clip, friction, held, integrate, scenario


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
        if self.p.valve_law == "orifice":
            return self.orifice(xs, PJ, DXJ)
        return self.linear(xs, PJ, DXJ)

    def linear(self, xs, PJ, DXJ):
        """The linear law with the supply's limit. Compressible: PJ held within ±PSR.
        Incompressible: on the spool's side the supply pushes PJ no further than PSR;
        above PSR (a load pushing fluid back) the valve is its source GP·XS, itself
        limited to PSR, behind its resistance GP/GQ."""
        p = self.p
        s = np.sign(xs)
        block = (p.GQ / p.GP + p.CLK) * p.PSR  # the flow whose blocked-port pressure is PSR

        def flow(pj, source):
            return source - (p.GQ / p.GP) * pj - p.AJ * DXJ - p.CLK * pj

        if p.compressible:  # PJ a saturating integrator within ±PSR
            pj = clip(PJ, p.PSR)
            return pj, held(pj, 2 * p.BE / p.VJ * flow(pj, p.GQ * xs), p.PSR)
        # incompressible: PJ where the flow balances
        c = p.GQ / p.GP + p.CLK  # flow per pascal
        pstar = flow(0.0, p.GQ * xs) / c
        if s * pstar <= p.PSR:
            return pstar, 0.0
        above = flow(0.0, clip(p.GQ * xs, block)) / c
        return (above if s * above >= p.PSR else s * p.PSR), 0.0

    def valve_flow(self, xs, PJ):
        """QV(XS, PJ) of the orifice law (DESIGN §7.2) [m³/s]."""
        p = self.p
        u = 1 - np.sign(xs) * PJ / p.PSR
        return p.GQ * xs * np.sign(u) * np.sqrt(abs(u)) - p.GQ / p.GP * PJ

    def orifice(self, xs, PJ, DXJ):
        """The orifice law: compressible, PJ a state; incompressible, PJ the root of
        QV(XS, PJ) = AJ·DXJ + CLK·PJ, which falls strictly with PJ (bracketed)."""
        p = self.p
        if p.compressible:
            flow = self.valve_flow(xs, PJ) - p.AJ * DXJ - p.CLK * PJ
            return PJ, 2 * p.BE / p.VJ * flow

        def balance(pj):
            return self.valve_flow(xs, pj) - p.AJ * DXJ - p.CLK * pj

        bound = p.PSR if np.isfinite(p.PSR) else 1e7  # [Pa] a start; widened until it brackets
        while balance(bound) > 0 or balance(-bound) < 0:
            bound *= 4
        return brentq(balance, -bound, bound, xtol=1e-9, rtol=1e-15), 0.0

    def spool_push(self, limit):
        """How far [m] the second-order spool's target lies beyond its stop at `limit`
        (its acceleration into the stop at rest on it, over WSV²). A target exactly on
        the stop (the default CorM·GM/KSF = XSM) holds the spool there too: a margin of
        1e-12 of the travel counts it as pushing."""
        p = self.p

        def push(t, y):
            target = p.GM / p.KSF * self.current(t, y[3], y[4])
            return np.sign(limit) * (target - limit) + 1e-12 * abs(limit)
        return push

    def __call__(self, t, y):
        p = self.p
        XS, VS, PJ, XJ, DXJ = y
        target = p.GM / p.KSF * self.current(t, XJ, DXJ)
        xs, dXS, dVS = self.spool(XS, VS, target)
        pj, dPJ = self.pressure(xs, PJ, DXJ)
        fr = self.load.value(np.array([t]))[0]
        active = p.AJ * pj - p.CJ * DXJ - p.Kaer * XJ - fr
        return [dXS, dVS, dPJ, DXJ, (active - friction(p, active, DXJ)) / p.MJ]

    def active(self, t, y):
        """The active force [N] on the surface: what static friction must hold."""
        p = self.p
        XS, VS, PJ, XJ, DXJ = y
        xs, _, _ = self.spool(XS, VS, p.GM / p.KSF * self.current(t, XJ, DXJ))
        pj, _ = self.pressure(xs, PJ, DXJ)
        return p.AJ * pj - p.CJ * DXJ - p.Kaer * XJ - self.load.value(np.array([t]))[0]


def _stops(rates):
    """The ideal stops: (state index, limit, index of the rate to zero, the push into
    it of a state held there, or None for the end stops, impacts only)."""
    p = rates.p
    stops = []
    if p.valve_order == 2 and np.isfinite(p.WSV) and np.isfinite(p.XSM):
        stops += [(0, limit, 1, rates.spool_push(limit)) for limit in (p.XSM, -p.XSM)]
    if np.isfinite(p.XJM):
        stops += [(3, p.XJM, 4, None), (3, -p.XJM, 4, None)]
    return stops


def solve(p, command=None, load=None, t_eval=None, t_end=0.05, rtol=1e-10, method="DOP853"):
    """XJ and DXJ on `t_eval` from a tight adaptive solve; returns (t, XJ, DXJ).

    An impact on a stop (second-order spool, end stops) ends the solve there; it
    restarts on the stop with the rate into it lost, as the kernel's ideal stops do; the
    spool then rests on its stop while the valve drives it there.
    """
    command, load, t_eval = scenario(command, load, t_eval, t_end)
    rates = EHSARates(p, command, load)
    stick = [StickBand(p, 4, rates.active)] if p.FSJ > 0 else []
    out = integrate(rates, np.zeros(5), t_eval, rtol, 1e-14, method, _stops(rates), stick)
    return t_eval, out[3], out[4]
