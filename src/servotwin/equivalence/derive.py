"""The equivalence full model -> two-input mass-spring-damper (paper eqs. 4-10).

EHSA (eqs. 4-8), with internal leakage CLK dividing every valve term by
lam = 1 + GP·CLK/GQ (the leakage flow CLK·PJ takes part of the valve's flow GQ·XS;
solving P* = GP·XS - (GP/GQ)(AJ·DXJ + CLK·P*) for P* gives the factor):

    M    = MJ
    Kass = Kaer
    Krel = GAP·(GM/KSF)·GP·AJ / lam
    Crel = GAD·(GM/KSF)·GP·AJ / lam
    Cass = CJ + [(GP/GQ)·AJ² + GAS·(GM/KSF)·GP·AJ] / lam

The equivalence is exact for an instant valve with no limit reached, incompressible
fluid and no friction. `Equivalent.checks` says how far a parameter set is from that:
the valve lag against the loop crossover Krel/Cass, and Kass/Krel (paper §1).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..params import EHSA, EMA, MSD

# Valve or electrical lag x crossover above which the equivalent, which has no lag, may
# miss a step response by more than 1 %. Measured on the default servos (step and load
# cases): the step error is 0.4-0.9 times lag x crossover (EHSA 0.77: 0.6 % at the default
# TSV = 50 us, 1.2 % at 100 us), so the note starts where the worst of them reaches 1 %.
LAG_LIMIT = 0.0125
STIFFNESS_LIMIT = 0.1  # Kass/Krel above which the servo leaves a marked residual error


@dataclass(frozen=True)
class Equivalent:
    """The mass-spring-damper equivalent of a full model, with its validity checks."""

    msd: MSD
    source: object
    checks: dict = field(default_factory=dict)
    notes: tuple = ()

    @property
    def zeta(self):
        return self.msd.zeta

    @property
    def wn(self):
        return self.msd.wn

    def to_dict(self):
        """M, Kass, Krel, Crel, Cass in SI, with zeta, wn and the checks."""
        out = self.msd.as_dict()
        out.update(zeta=self.zeta, wn=self.wn, crossover=crossover(self.msd), **self.checks)
        out["notes"] = list(self.notes)
        return out

    def to_statespace(self):
        """A control.StateSpace with inputs (y, dy, F), states (x, v), output x."""
        import control

        from ..models.msd import matrices

        a, b = matrices(self.msd)
        return control.ss(a, b, [[1.0, 0.0]], [[0.0, 0.0, 0.0]], inputs=["y", "dy", "F"],
                          states=["x", "v"], outputs=["x"], name=f"{self.source.MODEL}_msd")

    def _summary_rows(self):
        from ..base.summary import quantity

        m = self.msd
        rows = [(name, f"{getattr(m, name):.6g} {m.spec(name).unit}") for name in m.names()]
        rows += [("zeta", f"{self.zeta:.4g}"), ("wn", f"{self.wn:.6g} rad/s"),
                 ("crossover Krel/Cass", f"{crossover(m):.6g} rad/s")]
        rows += [(name, f"{value:.4g}" if name not in CHECK_UNITS else
                  quantity(value, CHECK_UNITS[name])) for name, value in self.checks.items()]
        return rows + [("note", note) for note in self.notes]

    def __repr__(self):
        m = self.msd
        coefficients = ", ".join(f"{n} = {getattr(m, n):.4g} {m.spec(n).unit}" for n in m.names())
        notes = f"; {len(self.notes)} note(s)" if self.notes else ""
        return (f"<Equivalent of {self.source.MODEL.upper()}: {coefficients}; zeta "
                f"{self.zeta:.4g}, wn {self.wn:.4g} rad/s{notes}>")

    def _repr_html_(self):
        from ..base.summary import block

        return block(f"Equivalent mass-spring-damper of the {self.source.MODEL.upper()}",
                     self._summary_rows())


# The units of the checks (the others are ratios)
CHECK_UNITS = {"lag": "s", "hydraulic_wn": "rad/s", "transmission_wn": "rad/s",
               "linear_step": "m", "rate_limit": "m/s"}


def slowest_decay(msd):
    """How fast the MSD's slowest mode decays [1/s]: |Re| of its slowest pole; nan when
    the coefficients' ratios overflow, 0 with no spring (Kass + Krel = 0)."""
    try:
        with np.errstate(all="ignore"):
            poles = np.roots([msd.M, msd.Cass + msd.Crel, msd.Kass + msd.Krel])
        return float(np.min(np.abs(poles.real)))
    except np.linalg.LinAlgError:
        return math.nan


def crossover(msd):
    """The position loop's crossover Krel/Cass [rad/s] (the first-order loop it makes
    when the mass is negligible)."""
    return msd.Krel / msd.Cass if msd.Cass > 0 else math.inf


def equivalent(p):
    """The equivalent mass-spring-damper of an EHSA or EMA parameter set (an MSD
    returns itself)."""
    if isinstance(p, MSD):
        return _finite(Equivalent(p, p), p)
    rule = RULES.get(type(p))
    if rule is None:
        raise TypeError(f"equivalent() takes an EHSA, EMA or MSD set, not {type(p).__name__}")
    try:
        msd, lag, lag_name = rule(p)
    except (ParameterError, ArithmeticError) as exc:
        raise _no_finite(p, exc) from None
    return _finite(_with_checks(msd, p, lag, lag_name), p)


def _no_finite(p, why):
    suspects = ", ".join(p.far_from_default()) or "none far from the defaults"
    return ParameterError(f"{p.MODEL}: these parameters give no finite equivalent ({why}); "
                          f"look at {suspects}")


def _finite(eq, p):
    """Refuse an equivalent whose zeta or wn goes beyond the float range (a mass of
    1e-267 kg under a damping of 1e186 N*s/m): finite coefficients, no finite number to
    give. With no spring at all (Kass + Krel = 0) zeta is infinite by definition."""
    m = eq.msd
    if m.Kass + m.Krel > 0 and not (math.isfinite(m.zeta) and math.isfinite(m.wn)):
        raise _no_finite(p, f"zeta = {m.zeta:.4g}, wn = {m.wn:.4g} rad/s from M = {m.M:.4g} kg, "
                            f"Kass + Krel = {m.Kass + m.Krel:.4g} N/m, Crel + Cass = "
                            f"{m.Crel + m.Cass:.4g} N*s/m")
    return eq


def ehsa_to_msd(p):
    """Eqs. 4-8 with the leakage correction; returns (MSD, valve lag [s], its name)."""
    lam = 1.0 + p.GP * p.CLK / p.GQ
    gain = p.GM / p.KSF * p.GP * p.AJ / lam  # force on the piston per unit current [N/A]
    msd = MSD(M=p.MJ, Kass=p.Kaer, Krel=p.GAP * gain, Crel=p.GAD * gain,
              Cass=p.CJ + p.GP / p.GQ * p.AJ**2 / lam + p.GAS * gain)
    if p.valve_order == 2:
        lag = 0.0 if math.isinf(p.WSV) else 2.0 * p.ZSV / p.WSV
        return msd, lag, "2 ZSV/WSV"
    return msd, p.TSV, "TSV"


def ema_to_msd(p):
    """DESIGN §2.4 with the inner current loop; returns (MSD, electrical lag [s], its name).

    With L = 0 the current is I = Uc/R - KE*wM/(R + KI) (KI = 0: voltage drive), so the
    motor pushes the surface with Krel·Err + Crel·dErr/dt and damps it with the back-EMF
    term GM·KE/((R + KI)·TG²); the rotor adds JM/TG² to the mass and CM/TG² to Cass.
    """
    gain = p.GM / (p.R * p.TG)  # force on the surface per volt of demand [N/V]
    msd = MSD(M=p.MJ + p.JM / p.TG**2, Kass=p.Kaer, Krel=p.GAP * gain, Crel=p.GAD * gain,
              Cass=p.CJ + p.CM / p.TG**2 + p.GM * p.KE / ((p.R + p.KI) * p.TG**2)
              + p.GAS * gain)
    if p.KI > 0:
        return msd, p.L / (p.R + p.KI), "L/(R+KI)"
    return msd, p.L / p.R, "L/R"


RULES = {EHSA: ehsa_to_msd, EMA: ema_to_msd}


def linear_step(p):
    """The largest command step [m] that the controller passes without reaching a limit
    (GAD = 0): EHSA the amplifier's CorM or the spool's XSM; EMA the drive's VSAT, which
    the demand Uc = GAP·step meets as Uc·(R + KI)/R at the start (no current yet), or
    the stall current Uc/R (with or without the current loop) against ISAT. A step beyond
    it saturates the servo at its start, where the equivalent keeps growing linearly."""
    if p.GAP == 0:
        return math.inf
    if isinstance(p, EHSA):
        return min(p.CorM, p.XSM * p.KSF / p.GM) / p.GAP
    return min(p.VSAT * p.R / (p.R + p.KI), p.ISAT * p.R) / p.GAP


def rate_limit(p):
    """The unloaded surface's largest rate [m/s] (inf for the MSD): EHSA the spool at XSM passing GQ·XSM
    of flow into AJ; EMA the drive at VSAT against the back-EMF and viscous losses,
    GM·VSAT/(R·TG) / (CJ + CM/TG² + GM·KE/(R·TG²)) (VSAT·TG/KE when lossless)."""
    if isinstance(p, MSD):
        return math.inf
    if isinstance(p, EHSA):
        return p.GQ * p.XSM / p.AJ
    emf = p.GM * p.KE / (p.R * p.TG**2)
    return p.GM * p.VSAT / (p.R * p.TG) / (p.CJ + p.CM / p.TG**2 + emf)


def _with_checks(msd, p, lag, lag_name):
    wc = crossover(msd)
    ratio = msd.Kass / msd.Krel if msd.Krel > 0 else math.inf
    checks = {"lag": lag, "lag_x_crossover": lag * wc, "Kass_over_Krel": ratio,
              "linear_step": linear_step(p), "rate_limit": rate_limit(p)}
    notes = []
    if lag * wc > LAG_LIMIT:
        notes.append(f"{lag_name} = {lag:.3g} s is not small against 1/crossover = "
                     f"{1 / wc:.3g} s: the equivalent, which has no lag, may miss a step "
                     "response by more than 1 %")
    if math.isinf(ratio):
        notes.append("Krel = 0: no position feedback, so the surface does not follow the "
                     "command (paper §1 asks Kass << Krel)")
    elif ratio > STIFFNESS_LIMIT:
        notes.append(f"Kass/Krel = {ratio:.3g}: the servo leaves a residual error of "
                     f"{ratio / (1 + ratio):.1%} of the command (paper §1 asks Kass << Krel)")
    if getattr(p, "compressible", False):
        wh = math.sqrt(2.0 * p.BE * p.AJ**2 / (p.VJ * p.MJ))
        checks["hydraulic_wn"] = wh
        if wh < 10 * wc:
            notes.append(f"hydraulic natural frequency {wh:.4g} rad/s is within a decade "
                         f"of the crossover {wc:.4g} rad/s: compressibility matters")
    wt = p.transmission_wn if math.isfinite(getattr(p, "KT", math.inf)) else math.inf
    if math.isfinite(wt):  # a KT so stiff that wt overflows is rigid, as KT = inf is
        checks["transmission_wn"] = wt
        if wt < 10 * wc:
            notes.append(f"transmission natural frequency {wt:.4g} rad/s is within a decade "
                         f"of the crossover {wc:.4g} rad/s: its compliance matters")
    if getattr(p, "BL", 0.0) > 0:
        notes.append(f"backlash BL = {p.BL:g} m: inside the play the surface is not driven; "
                     "expect lost motion up to BL, and hunting across the play when "
                     "friction and damping are small")
    if getattr(p, "FSJ", 0.0) > 0 or getattr(p, "FDJ", 0.0) > 0:
        notes.append(f"friction FSJ = {p.FSJ:g} N: expect a dead band up to "
                     f"FSJ/Krel = {p.FSJ / msd.Krel:.3g} m")
    return Equivalent(msd, p, checks, tuple(notes))
