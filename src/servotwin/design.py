"""Gains from targets: GAP, GAD, GAS for a wanted natural frequency and damping ratio
(or a bandwidth and an overshoot), through the inverse of eqs. 4-10, then checked on the
full model.

Eqs. 4-10 are affine in the gains, for the EHSA and the EMA alike:

    Krel = GAP·k,   Crel = GAD·k,   Cass = Cass0 + GAS·k,   M, Kass free of the gains

with k the force per unit controller output and per metre (EHSA: (GM/KSF)·GP·AJ; EMA:
GM/(R·TG)) and Cass0 the passive damping (EHSA: CJ + (GP/GQ)·AJ²; EMA: CJ + CM/TG² +
GM·KE/(R·TG²)). k and Cass0 are read off the forward map, so the inverse holds for
every model the forward map knows. With wn² = (Kass + Krel)/M and
2·zeta·wn·M = Cass + Crel:

    GAP = (M·wn² - Kass)/k
    GAS = (2·zeta·wn·M - Cass0)/k,  GAD = 0      (damping by the velocity loop), or
    GAD = (2·zeta·wn·M - Cass0)/k,  GAS = 0      (damping by the derivative term)

A bandwidth and an overshoot give zeta and wn through the second-order laws
(overshoot = exp(-pi·zeta/sqrt(1 - zeta²)); -3 dB at wn·sqrt(1 - 2zeta² +
sqrt((1 - 2zeta²)² + 1))), which hold when the damping has no zero: velocity loop only.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from . import signals
from .compare import compare
from .equivalence import equivalent, rate_limit
from .errors import ParameterError
from .linear import accurate_dt
from .metrics import of_result
from .simulate import DEFAULT_T_END, FULL_MODELS, MAX_STEPS

DAMPING = ("GAS", "GAD")
CHECK_STEP = 9e-4  # [m] the paper's step case
FOLLOW = 0.01  # max_rel_diff beyond which a note blames the valve or coil lag [-]
SETTLE = 12.0  # check runs last this many slowest time constants (at least the paper's 0.05 s)


def zeta_from_overshoot(overshoot):
    """The damping ratio [-] whose step overshoots by `overshoot` (a fraction in (0, 1))."""
    if not 0.0 < overshoot < 1.0:
        raise ParameterError(f"overshoot = {overshoot!r} is not allowed; use a fraction in "
                             "(0, 1), e.g. 0.05 for 5 %")
    log = math.log(overshoot)
    return -log / math.sqrt(math.pi**2 + log**2)


def bandwidth_ratio(zeta):
    """-3 dB bandwidth / wn of the second-order system without a zero."""
    a = 1.0 - 2.0 * zeta**2
    return math.sqrt(a + math.sqrt(a * a + 1.0))


def affine_map(p):
    """(k, Cass0, M, Kass) of eqs. 4-10 for the model of `p` (see the module's text)."""
    zero = equivalent(p.replace(GAP=0.0, GAD=0.0, GAS=0.0)).msd
    k = equivalent(p.replace(GAP=1.0, GAD=0.0, GAS=0.0)).msd.Krel
    return k, zero.Cass, zero.M, zero.Kass


def targets(wn=None, zeta=None, bandwidth=None, overshoot=None):
    """(wn [rad/s], zeta [-]) from either pair of targets."""
    if (wn is None) != (zeta is None) or (bandwidth is None) != (overshoot is None) \
            or (wn is None) == (bandwidth is None):
        raise ParameterError("design: give either wn and zeta, or bandwidth and overshoot")
    if wn is None:
        zeta = zeta_from_overshoot(overshoot)
        _positive("bandwidth", bandwidth, "rad/s")
        return bandwidth / bandwidth_ratio(zeta), zeta
    _positive("wn", wn, "rad/s")
    _positive("zeta", zeta, "")
    return wn, zeta


def _positive(name, value, unit):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} = {value!r} {unit} is not allowed; use a positive value")


def gains(p, wn, zeta, damping="GAS"):
    """{GAP, GAD, GAS} in SI that give the equivalent of `p` the wanted wn and zeta."""
    if damping not in DAMPING:
        raise ParameterError(f"damping = {damping!r} is not allowed; use GAS or GAD")
    if type(p) not in FULL_MODELS:
        raise ParameterError(f"design: {p.MODEL!r} has no gains; use a full model "
                             f"({', '.join(c.MODEL for c in FULL_MODELS)})")
    k, cass0, m, kass = affine_map(p)
    krel = m * wn * wn - kass
    if not math.isfinite(krel):
        raise ParameterError(f"wn = {wn:g} rad/s is not allowed: the stiffness it needs, "
                             f"M·wn² with M = {m:.4g} kg, is beyond the float range")
    if krel <= 0:
        raise ParameterError(f"wn = {wn:g} rad/s is not allowed: the load stiffness alone gives "
                             f"sqrt(Kass/M) = {math.sqrt(kass / m):.4g} rad/s; ask for more")
    extra = 2.0 * zeta * wn * m - cass0
    if -1e-12 * cass0 <= extra < 0:  # the passive damping itself, up to rounding
        extra = 0.0
    if extra < 0:
        raise ParameterError(
            f"zeta = {zeta:.4g} at wn = {wn:.4g} rad/s is not reachable: the passive damping "
            f"Cass0 = {cass0:.6g} N*s/m alone gives zeta = {cass0 / (2 * wn * m):.4g}; ask for "
            f"more damping or wn >= {cass0 / (2 * zeta * m):.4g} rad/s")
    out = {"GAP": krel / k, "GAD": 0.0, "GAS": 0.0}
    out[damping] = extra / k
    return out


@dataclass(frozen=True, eq=False)
class Design:
    """Designed gains and their check: the equivalent's wn and zeta, metrics of the
    equivalent and of the full model on a command step, the limits the full model
    reached and what they mean."""

    params: object
    gains: dict
    wn: float
    zeta: float
    step: float
    equivalent: object
    comparison: object
    msd_metrics: dict
    full_metrics: dict
    notes: list = field(default_factory=list)

    @property
    def limits_reached(self):
        return self.comparison.full.limits_reached

    @property
    def follows(self):
        """Whether the full model follows the design: no limit reached."""
        return not self.limits_reached

    def to_dict(self):
        """Gains (SI) first, ready for --set; then the targets and the check."""
        return {**self.gains, "set": [f"{k}={v!r}" for k, v in self.gains.items()],
                "targets": {"wn": self.wn, "zeta": self.zeta},
                "achieved": {"wn": self.equivalent.wn, "zeta": self.equivalent.zeta},
                "check_step": self.step, "max_rel_diff": self.comparison.max_rel_diff,
                "limits_reached": self.limits_reached, "follows": self.follows,
                "msd": self.msd_metrics, "full": self.full_metrics, "notes": self.notes}


def design(p, wn=None, zeta=None, bandwidth=None, overshoot=None, damping="GAS",
           step=CHECK_STEP):
    """Gains of `p` for the targets, checked on the full model with a command `step` [m]."""
    wn, zeta = targets(wn, zeta, bandwidth, overshoot)
    if bandwidth is not None and damping != "GAS":
        raise ParameterError("design: a bandwidth and an overshoot need damping by GAS; GAD "
                             "adds a zero for which the second-order laws do not hold")
    g = gains(p, wn, zeta, damping)
    q = p.replace(**g)
    eq = equivalent(q)
    cmd = signals.Step(_amount(step))
    t_check, dt = _check_time(eq), accurate_dt(q)
    if t_check / dt > MAX_STEPS:
        raise ParameterError(f"zeta = {zeta:g} at wn = {wn:g} rad/s: the check run would last "
                             f"{t_check:.3g} s ({t_check / dt:.3g} steps); ask for less damping")
    cmp = compare(q, cmd, t_end=t_check, dt=dt)
    full, msd = of_result(cmp.full, "step"), of_result(cmp.equivalent, "step")
    notes = list(eq.notes) + _check_notes(q, cmp, msd, cmd.amp)
    return Design(q, g, wn, zeta, cmd.amp, eq, cmp, msd, full, notes)


def _amount(step):
    value, _ = signals.amount(step, ("m",), "--step")
    if value == 0:
        raise ParameterError("--step 0 is not allowed; check the design with a non-zero step")
    return value


def _check_time(eq):
    m = eq.msd
    try:
        with np.errstate(all="ignore"):
            poles = np.roots([m.M, m.Cass + m.Crel, m.Kass + m.Krel])
        slowest = float(np.min(np.abs(poles.real)))
    except np.linalg.LinAlgError:  # the coefficients' ratios overflow
        slowest = math.nan
    if not (math.isfinite(slowest) and slowest > 0):
        raise ParameterError(f"design: the designed equivalent (M = {m.M:.3g} kg, "
                             f"Crel = {m.Crel:.3g} N*s/m, Krel = {m.Krel:.3g} N/m) has no "
                             "finite settling time; ask for a smaller wn or zeta")
    return max(DEFAULT_T_END, SETTLE / slowest)


def _check_notes(q, cmp, msd, step):
    """What the check run says about the design: the limits the full model reaches, its
    departure from the design without any, and a rate the design asks beyond the limit."""
    notes = [f"on a {abs(step) * 1e3:g} mm step the full model reaches its {name} limit "
             f"({share:.1%} of the steps): it cannot follow the design there "
             f"(max_rel_diff {cmp.max_rel_diff:.2%})"
             for name, share in cmp.full.limits.items() if share > 0]
    if not notes and cmp.max_rel_diff > FOLLOW:
        notes.append(f"on a {abs(step) * 1e3:g} mm step the full model departs from the design "
                     f"by {cmp.max_rel_diff:.2%} (max_rel_diff) with no limit reached: the "
                     f"{cmp.eq.checks['lag']:.3g} s valve or electrical lag, which the "
                     "equivalent leaves out, matters at this crossover")
    vmax = rate_limit(q)
    need = msd["peak_rate"]
    if math.isfinite(vmax) and need > vmax:
        notes.append(f"the design asks a surface rate of {need:.4g} m/s on this step, above "
                     f"the rate limit {vmax:.4g} m/s")
    return notes
