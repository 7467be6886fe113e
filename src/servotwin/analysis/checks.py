"""Equivalence checks that predict where the full model leaves its equivalent, and why.

Eqs. 4-10 are exact for the model's linear core: an instant valve (or current), an
incompressible fluid, a rigid transmission, the linear pressure-flow law, no limit and
no friction. Every other part of a full model is a mechanism that can move it off its
equivalent. Each check here is one mechanism, with its number (the ratio that says how
much it should matter) and, for a scenario, its effect: the max_rel_diff that the linear
core plus that one mechanism shows against the equivalent on the scenario's own command
and load (one compiled run each). A check is flagged when its effect exceeds FLAG:

    lag          valve or coil lag x crossover Krel/Cass           (TSV, 2 ZSV/WSV, L/R)
    resonance    the oil column: its natural frequency, damping ratio and stiffness
                 2·BE·AJ²/VJ against Krel                           (compressible)
    transmission rotor on the screw's stiffness KT                   (EMA, finite KT)
    backlash     the play BL against the equivalent's peak motion    (EMA, BL > 0)
    limits       each limited signal's peak demand over its limit    (CorM, XSM, PSR,
                 on the linear core (what the equivalent asks)        XJM; VSAT, ISAT)
    orifice      the load's share of stall AJ·PSR and the spool's    (valve_law orifice)
                 share of XSM: the flow gain falls as sqrt(1 - share)
    friction     the dead band FSJ/Krel and the wind-up FSJ/stiffness (FSJ, FDJ > 0;
                 of the drive's compliance, which the check keeps, against the peak motion
                 (stick-slip through the oil column or the screw)
    stiffness    Kass/Krel (paper §1); the equivalent holds it exactly, but it raises the
                 crossover that the lag is measured against          (never flagged alone)

The rule (tests/test_checks.py, benchmarks/disagreement_rule.py): wherever compare finds
more than 5 % disagreement, at least one check is flagged. FLAG is below 5 % so that two
mechanisms that add up are each named.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..equivalence.derive import crossover
from ..errors import StepSizeError
from ..params import EHSA, MSD
from .metrics import LIMIT_OF

FLAG = 0.01  # effect (max_rel_diff of one mechanism alone) from which a check names a cause


@dataclass(frozen=True)
class Check:
    """One mechanism: its `number` (see the module's table), the `effect` it alone has
    on the scenario [-] (NaN without one), whether it is `flagged` and why in words."""

    name: str
    number: float
    effect: float
    flagged: bool
    text: str

    def to_dict(self):
        return {"name": self.name, "number": self.number, "effect": self.effect,
                "flagged": self.flagged, "text": self.text}


def core(p):
    """The linear core of `p` whose run is its equivalent's: the model's ideal() with the
    leakage and the linear law kept (both are in eqs. 4-10); an MSD is its own."""
    if isinstance(p, MSD):
        return p
    q = p.ideal()
    if isinstance(p, EHSA):
        q = q.replace(CLK=p.CLK, **({"valve_law": "linear"} if hasattr(p, "valve_law") else {}))
    return q


def mechanisms(p):
    """{name: the linear core with that one mechanism of `p` put back}, for those `p` has."""
    base = core(p)
    out = {}
    if isinstance(p, EHSA):
        lag = {"valve_order": p.valve_order, "TSV": p.TSV, "WSV": p.WSV, "ZSV": p.ZSV}
        if (p.valve_order == 1 and p.TSV > 0) or (p.valve_order == 2 and math.isfinite(p.WSV)):
            out["lag"] = base.replace(**lag)
        if p.compressible:
            out["resonance"] = base.replace(compressible=True, BE=p.BE, VJ=p.VJ)
        limits = {k: getattr(p, k) for k in ("CorM", "XSM", "PSR", "XJM")}
        if getattr(p, "valve_law", "linear") == "orifice":
            out["orifice"] = base.replace(valve_law="orifice", PSR=p.PSR)
    else:
        if p.L > 0:
            out["lag"] = base.replace(L=p.L)
        if math.isfinite(p.KT):
            out["transmission"] = base.replace(KT=p.KT, CT=p.CT)
            if p.BL > 0:
                out["backlash"] = base.replace(KT=p.KT, CT=p.CT, BL=p.BL)
        limits = {k: getattr(p, k) for k in ("VSAT", "ISAT", "XJM")}
    if any(math.isfinite(v) for v in limits.values()):
        out["limits"] = base.replace(**limits)
    if p.FSJ > 0 or p.FDJ > 0:
        # Friction acts through the drive's compliance, which winds up by FSJ/stiffness
        # before the surface breaks away (stick-slip): the check keeps the compliance.
        out["friction"] = base.replace(FSJ=p.FSJ, FDJ=p.FDJ, friction=p.friction, DV=p.DV,
                                       **_compliance(p))
    return out


def _compliance(p):
    """The parameters of the drive's compliance in `p`: the oil column (EHSA,
    compressible) or the transmission spring (EMA, finite KT)."""
    if isinstance(p, EHSA):
        return {"compressible": True, "BE": p.BE, "VJ": p.VJ} if p.compressible else {}
    return {"KT": p.KT, "CT": p.CT} if math.isfinite(p.KT) else {}


def compliance_stiffness(p):
    """The stiffness [N/m] of the drive's compliance: 2·BE·AJ²/VJ of the oil column,
    KT of the transmission; inf when rigid."""
    if isinstance(p, EHSA):
        return 2.0 * p.BE * p.AJ**2 / p.VJ if p.compressible else math.inf
    return p.KT


def explain(cmp, t_end=None, dt=None):
    """The checks of a Comparison `cmp` (servotwin.analysis.compare) on its own scenario."""
    from ..simulation.simulate import simulate
    from .linear import accurate_dt

    p, eq = cmp.full.params, cmp.eq
    t_end = float(cmp.full.t[-1]) if t_end is None else t_end
    dt = cmp.dt if dt is None else dt
    command, load = cmp.command, cmp.load

    def effect(q):
        h = min(dt, accurate_dt(q))  # a mechanism alone may be faster than the whole
        run = simulate(q, command, load, t_end, h)
        msd = cmp.equivalent if h == dt else simulate(eq.msd, command, load, t_end, h)
        return run, type(cmp)(run, _resampled(msd, run.t), eq).max_rel_diff

    base_run = simulate(core(p), command, load, t_end, min(dt, accurate_dt(core(p))))
    peak = float(np.max(np.abs(cmp.equivalent.position))) or 1.0
    out = []
    for name, q in mechanisms(p).items():
        try:
            run, size = effect(q)
            tail = f"alone it puts the full model {size:.1%} off its equivalent here"
        except StepSizeError:  # unstable: what damps it in the whole is another part
            run, size = base_run, math.inf
            tail = "alone it makes the loop unstable"
        number, words = NUMBERS[name](p, eq, base_run, run, peak)
        out.append(Check(name, number, size, size > FLAG, f"{words}; {tail}"))
    ratio = eq.checks.get("Kass_over_Krel", 0.0)
    out.append(Check("stiffness", ratio, math.nan, False,
                     f"Kass/Krel = {ratio:.3g} (paper §1 asks Kass << Krel; the equivalent "
                     "holds it exactly)"))
    return out


def _resampled(run, t):
    """`run` (the equivalent's) on the times `t` (every sample of the full run)."""
    import dataclasses

    if len(run.t) == len(t) and np.array_equal(run.t, t):
        return run
    channels = {k: np.interp(t, run.t, v) for k, v in run.channels.items()}
    return dataclasses.replace(run, t=t, channels=channels)


def _lag(p, eq, base, run, peak):
    lag, wc = eq.checks["lag"], crossover(eq.msd)
    if isinstance(p, EHSA):
        name = "valve lag " + ("TSV" if p.valve_order == 1 else "2 ZSV/WSV")
    else:
        name = "coil lag " + ("L/(R+KI)" if p.KI > 0 else "L/R")
    return lag * wc, (f"{name} = {lag:.3g} s against 1/crossover = {1 / wc:.3g} s "
                      f"(lag x crossover {lag * wc:.3g})")


def hydraulic(p, eq):
    """(natural frequency [rad/s], damping ratio [-], oil stiffness 2·BE·AJ²/VJ [N/m]) of
    the oil column: the lightest-damped pole pair of the linearised full model near
    sqrt(2·BE·AJ²/(VJ·MJ))."""
    from .linear import linearise

    kh = 2.0 * p.BE * p.AJ**2 / p.VJ
    wh = math.sqrt(kh / p.MJ)
    poles = np.linalg.eigvals(linearise(core(p).replace(compressible=True, BE=p.BE,
                                                        VJ=p.VJ)).A)
    pairs = poles[poles.imag > 0]
    if pairs.size == 0:
        return wh, 1.0, kh
    pole = pairs[np.argmin(np.abs(np.abs(pairs) - wh))]
    return float(abs(pole)), float(-pole.real / abs(pole)), kh


def _resonance(p, eq, base, run, peak):
    wh, zh, kh = hydraulic(p, eq)
    return zh, (f"hydraulic resonance {wh / (2 * math.pi):.4g} Hz with damping ratio "
                f"{zh:.3g}; oil stiffness 2·BE·AJ²/VJ = {kh:.3g} N/m = "
                f"{kh / max(eq.msd.Krel, 1e-300):.3g} Krel")


def _transmission(p, eq, base, run, peak):
    wt, wc = p.transmission_wn, crossover(eq.msd)
    return wt / wc, (f"transmission resonance {wt / (2 * math.pi):.4g} Hz = {wt / wc:.3g} "
                     "times the crossover")


def _backlash(p, eq, base, run, peak):
    return p.BL / peak, (f"backlash BL = {p.BL * 1e3:.3g} mm = {p.BL / peak:.3g} of the "
                         "equivalent's peak motion")


def _limits(p, eq, base, run, peak):
    uses = demands(p, base)
    worst = max(uses, key=uses.get)
    reached = [name for name, share in run.limits.items() if share > 0]
    words = ", ".join(f"{k} {v:.3g}" for k, v in uses.items() if math.isfinite(v))
    return uses[worst], (f"peak demand over limit on the linear core: {words}; "
                         f"limits reached: {', '.join(reached) or 'none'}")


def demands(p, run):
    """{signal: peak |signal| of `run` over the limit `p` sets on it} for the limited
    signals (metrics.LIMIT_OF) that `p` limits: run on the linear core, what the
    equivalent asks of each."""
    out = {}
    for name, limit in LIMIT_OF.items():
        if name in run.channels and math.isfinite(getattr(p, limit, math.inf)):
            out[name] = float(np.max(np.abs(run[name]))) / getattr(p, limit)
    return out


def _orifice(p, eq, base, run, peak):
    stall = p.AJ * p.PSR
    load = float(np.max(np.abs(base["FR"]))) / stall
    spool = float(np.max(np.abs(base["XS"]))) / p.XSM
    share = max(float(np.max(np.abs(run["PJ"]))) / p.PSR, load)
    drop = 1.0 - math.sqrt(max(0.0, 1.0 - min(share, 1.0)))
    return share, (f"orifice law: load {load:.3g} of stall AJ·PSR = {stall / 1e3:.4g} kN, "
                   f"pressure up to {share:.3g} of PSR and spool up to {spool:.3g} of XSM: "
                   f"the flow gain falls by up to {drop:.1%}")


def _friction(p, eq, base, run, peak):
    band = p.FSJ / eq.msd.Krel if eq.msd.Krel > 0 else math.inf
    wind = p.FSJ / compliance_stiffness(p)
    words = (f"friction FSJ = {p.FSJ:g} N: dead band FSJ/Krel = {band * 1e3:.3g} mm"
             + (f" plus the drive's wind-up FSJ/stiffness = {wind * 1e3:.3g} mm" if wind else "")
             + f" = {(band + wind) / peak:.3g} of the peak motion")
    return (band + wind) / peak, words


NUMBERS = {"lag": _lag, "resonance": _resonance, "transmission": _transmission,
           "backlash": _backlash, "limits": _limits, "orifice": _orifice,
           "friction": _friction}
