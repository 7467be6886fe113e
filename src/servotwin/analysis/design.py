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

A bandwidth target is met on the full model, not only on its equivalent: the valve or
coil lag and the oil column move the closed loop's -3 dB point (the aileron's 100 Hz
valve puts a 5.14 Hz equivalent at 5.57 Hz), so one scale of the equivalent's design is
solved for until the -3 dB bandwidth of the full model linearised about rest, read off
its frequency response, is the target. An EHSA loop is overdamped by nature (zeta >> 1:
a first-order loop at Krel/Cass): where the passive damping alone exceeds what the
overshoot asks, the overshoot cannot be reached, GAS = GAD = 0 and GAP alone meets the
bandwidth; the design says so and names the smallest bandwidth at which the overshoot
could be reached. The gain and phase margins are those of the linearised full loop
(freqresp.loop_margins).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..equivalence.derive import equivalent, rate_limit, slowest_decay
from ..errors import ParameterError
from ..models import signals
from ..simulation.simulate import DEFAULT_T_END, FULL_MODELS, MAX_STEPS
from . import freqresp, linear
from .compare import compare
from .linear import accurate_dt
from .metrics import of_result

DAMPING = ("GAS", "GAD")
CHECK_STEP = 9e-4  # [m] the paper's step case
FOLLOW = 0.01  # max_rel_diff beyond which a note blames the valve or coil lag [-]
SETTLE = 12.0  # check runs last this many slowest time constants (at least the paper's 0.05 s)
BANDWIDTH_RTOL = 1e-4  # the full model's bandwidth is solved to this share of the target
SEARCH = 30.0  # the design scale is searched over [1/SEARCH, SEARCH] times the equivalent's


def zeta_from_overshoot(overshoot):
    """The damping ratio [-] whose step overshoots by `overshoot` (a fraction in [0, 1));
    no overshoot (0) asks for critical damping, the fastest step that does not overshoot."""
    if not (isinstance(overshoot, (int, float)) and 0.0 <= overshoot < 1.0):
        raise ParameterError(f"overshoot = {overshoot!r} is not allowed; use a fraction in "
                             "[0, 1), e.g. 0.05 for 5 %")
    if overshoot == 0.0:
        return 1.0
    log = math.log(overshoot)
    return -log / math.sqrt(math.pi**2 + log**2)


def overshoot_of_zeta(zeta):
    """The step overshoot [-] of a second-order loop of damping ratio zeta (0 from 1 up)."""
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2)) if zeta < 1.0 else 0.0


def bandwidth_ratio(zeta):
    """-3 dB bandwidth / wn of the second-order system without a zero."""
    a = 1.0 - 2.0 * zeta**2
    return math.sqrt(a + math.sqrt(a * a + 1.0))


def affine_map(p):
    """(k, Cass0, M, Kass) of eqs. 4-10 for the model of `p` (see the module's text)."""
    zero = equivalent(p.replace(GAP=0.0, GAD=0.0, GAS=0.0)).msd
    k = equivalent(p.replace(GAP=1.0, GAD=0.0, GAS=0.0)).msd.Krel
    return k, zero.Cass, zero.M, zero.Kass


def targets_given(wn=None, zeta=None, bandwidth=None, overshoot=None):
    """Whether the targets are one of the two allowed sets: wn and zeta, or a bandwidth
    (and optionally an overshoot)."""
    return (wn is None) == (zeta is None) and (wn is None) != (bandwidth is None) \
        and (wn is None or overshoot is None)


def targets(wn=None, zeta=None, bandwidth=None, overshoot=None):
    """(wn [rad/s], zeta [-]) from wn and zeta, or from a bandwidth and an overshoot;
    (None, None) for a bandwidth alone (its design has no damping target)."""
    if not targets_given(wn, zeta, bandwidth, overshoot):
        raise ParameterError("design: give either wn and zeta, or a bandwidth (and "
                             "optionally an overshoot)")
    if wn is None:
        _positive("bandwidth", bandwidth, "rad/s")
        if overshoot is None:
            return None, None
        zeta = zeta_from_overshoot(overshoot)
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
    bandwidth: dict = field(default_factory=dict)
    margins: dict = field(default_factory=dict)
    unreachable: list = field(default_factory=list)
    nearest: dict = field(default_factory=dict)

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
                "msd": self.msd_metrics, "full": self.full_metrics,
                "bandwidth": self.bandwidth, "margins": self.margins,
                "unreachable": self.unreachable, "nearest": self.nearest, "notes": self.notes}


def design(p, wn=None, zeta=None, bandwidth=None, overshoot=None, damping="GAS",
           step=CHECK_STEP, phase_margin=None, fit="full"):
    """Gains of `p` for the targets, checked on the full model with a command `step` [m].

    wn and zeta are met by the equivalent. A `bandwidth` [rad/s] (with an optional
    `overshoot`, a fraction) is met by the full model linearised about rest (fit="full")
    or by the equivalent alone (fit="equivalent"). `phase_margin` [deg]: the least phase
    margin wanted; when the design has less, the nearest bandwidth that has it is named."""
    wn, zeta = targets(wn, zeta, bandwidth, overshoot)
    if bandwidth is not None and damping != "GAS":
        raise ParameterError("design: a bandwidth and an overshoot need damping by GAS; GAD "
                             "adds a zero for which the second-order laws do not hold")
    if fit not in ("full", "equivalent"):
        raise ParameterError(f"fit = {fit!r} is not allowed; use 'full' or 'equivalent'")
    if phase_margin is not None:
        _positive("phase_margin", phase_margin, "deg")
    if type(p) not in FULL_MODELS:
        raise ParameterError(f"design: {p.MODEL!r} has no gains; use a full model "
                             f"({', '.join(c.MODEL for c in FULL_MODELS)})")
    unreachable, nearest = [], {}
    if bandwidth is None:
        g = gains(p, wn, zeta, damping)
    else:
        g, zeta, unreachable = bandwidth_gains(p, bandwidth, overshoot, fit)
    q = p.replace(**g)
    _refuse_unstable(q)
    eq = equivalent(q)
    wn, zeta = (eq.wn, eq.zeta) if bandwidth is not None else (wn, zeta)
    cmd = signals.Step(_amount(step))
    t_check, dt = _check_time(eq), accurate_dt(q)
    if t_check / dt > MAX_STEPS:
        raise ParameterError(f"zeta = {zeta:g} at wn = {wn:g} rad/s: the check run would last "
                             f"{t_check:.3g} s ({t_check / dt:.3g} steps); ask for less damping")
    cmp = compare(q, cmd, t_end=t_check, dt=dt)
    full, msd = of_result(cmp.full, "step"), of_result(cmp.equivalent, "step")
    margins = freqresp.loop_margins(q)
    if phase_margin is not None and margins["phase_margin_deg"] < phase_margin:
        nearest = _nearest_margin(p, bandwidth or freqresp.closed_loop_bandwidth(q),
                                  overshoot, fit, phase_margin)
        unreachable.append(f"phase margin {phase_margin:g} deg: this design has "
                           f"{margins['phase_margin_deg']:.3g} deg; {nearest['text']}")
    bw = {"target": bandwidth, "full": freqresp.closed_loop_bandwidth(q),
          "equivalent": freqresp.closed_loop_bandwidth(eq.msd)}
    notes = list(eq.notes) + _check_notes(q, cmp, msd, cmd.amp)
    return Design(q, g, wn, zeta, cmd.amp, eq, cmp, msd, full, notes, bw, margins,
                  unreachable, nearest)


def _refuse_unstable(q):
    """The full model's loop, linearised about rest, must be stable to be checked."""
    poles = np.linalg.eigvals(linear.linearise(q).A)
    worst = poles[np.argmax(poles.real)]
    if worst.real >= 0:
        raise ParameterError(
            f"design: with {', '.join(f'{k} = {getattr(q, k):.4g}' for k in DAMPING + ('GAP',))} "
            f"(SI) the full model's loop is unstable (pole {worst:.4g} rad/s): its valve or "
            "coil dynamics cannot follow the equivalent's design; ask for a lower bandwidth "
            "or wn, or fit the bandwidth on the full model (fit 'full')")


def bandwidth_gains(p, bandwidth, overshoot=None, fit="full"):
    """(gains, zeta of the equivalent, what cannot be reached) for a -3 dB `bandwidth`
    [rad/s] and an optional `overshoot`: the equivalent's design (wn and zeta from the
    second-order laws; GAP alone when the passive damping exceeds the overshoot's zeta),
    scaled until the full model linearised about rest meets the bandwidth (fit="full")."""
    k, cass0, m, kass = affine_map(p)
    zeta = None if overshoot is None else zeta_from_overshoot(overshoot)
    passive = None if zeta is None else cass0 / (2.0 * zeta * m)  # wn where GAS = 0
    unreachable = []
    if zeta is not None and bandwidth / bandwidth_ratio(zeta) < passive:
        if overshoot > 0:
            low = passive * bandwidth_ratio(zeta)
            unreachable.append(
                f"overshoot {overshoot:.3g}: the passive damping Cass0 = {cass0:.6g} N*s/m "
                f"overdamps the loop at this bandwidth even with GAS = 0; the nearest "
                f"reachable is no overshoot, which these gains give; an overshoot of "
                f"{overshoot:.3g} needs a bandwidth >= {low:.4g} rad/s "
                f"({low / (2 * math.pi):.4g} Hz) or less passive damping")
        zeta = None

    def of_scale(s):
        if zeta is None:
            return {"GAP": s * _msd_gap(k, cass0, m, kass, bandwidth), "GAD": 0.0, "GAS": 0.0}
        # Below the wn where GAS = 0 the passive damping alone sets zeta: the gains stay
        # continuous in the scale (GAS -> 0), so the full model's bandwidth is too and
        # the solve finds its root, not the edge of the reachable zeta.
        wn = s * bandwidth / bandwidth_ratio(zeta)
        if wn >= passive:
            return gains(p, wn, zeta)
        return dict(gains(p, wn, cass0 / (2.0 * wn * m)), GAS=0.0)  # (GAS = 0 up to rounding)

    if fit == "equivalent":
        g = of_scale(1.0)
        return g, equivalent(p.replace(**g)).zeta, unreachable
    s, reached = _solve_scale(p, of_scale, bandwidth)
    if reached is not None:
        unreachable.append(f"bandwidth {bandwidth:.4g} rad/s ({bandwidth / (2 * math.pi):.4g} "
                           f"Hz): the full model's loop reaches at most {reached:.4g} rad/s "
                           f"({reached / (2 * math.pi):.4g} Hz), the design given")
    g = of_scale(s)
    achieved = equivalent(p.replace(**g)).zeta
    if zeta is not None and achieved > zeta * (1.0 + 1e-9):
        unreachable.append(
            f"overshoot {overshoot:.3g}: the full model meets this bandwidth at a wn the "
            f"passive damping Cass0 = {cass0:.6g} N*s/m alone damps to zeta = {achieved:.4g} "
            f"(GAS = 0); the nearest the equivalent reaches is its overshoot, "
            f"{overshoot_of_zeta(achieved):.3g}, which these gains give it (the check gives "
            f"the full model's)")
    return g, achieved, unreachable



def _msd_gap(k, cass0, m, kass, bandwidth):
    """GAP [SI] whose equivalent, with GAS = GAD = 0, has the -3 dB `bandwidth`: the root
    in Krel of |Krel/(Kass + Krel - M·w² + j·Cass0·w)|² = (Krel/(Kass + Krel))²/2."""
    w = bandwidth

    def excess(krel):
        static = krel / (kass + krel)
        return abs(krel / complex(kass + krel - m * w * w, cass0 * w)) ** 2 - static**2 / 2

    hi = max(m * w * w, cass0 * w, 1.0)
    while excess(hi) < 0:
        hi *= 2.0
    return brentq(excess, hi * 1e-12, hi, xtol=1e-14 * hi, rtol=1e-13) / k


def _solve_scale(p, of_scale, bandwidth):
    """(scale, None) whose full-model bandwidth is `bandwidth`; or (scale, the largest
    bandwidth) when the full model's loop cannot reach it (it goes unstable first)."""
    def ratio(log_s):
        try:
            g = of_scale(math.exp(log_s))
        except ParameterError:  # below the wn the passive damping allows: too slow
            return -1.0
        bw = freqresp.closed_loop_bandwidth(p.replace(**g))
        return math.inf if math.isnan(bw) else bw / bandwidth - 1.0

    step, limit = math.log(1.5), math.log(SEARCH)
    a, r_a = 0.0, ratio(0.0)
    direction = 1.0 if r_a <= 0 else -1.0
    while abs(a) < limit:
        b = a + direction * step
        r_b = ratio(b)
        if direction > 0 and not math.isfinite(r_b):  # unstable before reaching it
            return _fastest_stable(ratio, a, b, bandwidth)
        if (r_a <= 0) != (r_b <= 0):
            return math.exp(brentq(ratio, min(a, b), max(a, b), xtol=BANDWIDTH_RTOL / 10)), None
        a, r_a = b, r_b
    raise ParameterError(f"bandwidth = {bandwidth:.4g} rad/s is not reachable within "
                         f"{SEARCH:g} times the equivalent's gains; ask for a bandwidth "
                         "nearer the loop's own")


def _fastest_stable(ratio, a, b, bandwidth):
    """Between a stable scale `a` (below the target) and an unstable `b`: the target's
    scale if some stable scale reaches it, else the scale of the largest bandwidth."""
    stable = brentq(lambda x: 1.0 if math.isinf(ratio(x)) else -1.0, a, b, xtol=1e-6)
    best = minimize_scalar(lambda x: -ratio(x), bounds=(a, stable), method="bounded")
    if -best.fun >= 0:
        return math.exp(brentq(ratio, a, best.x, xtol=BANDWIDTH_RTOL / 10)), None
    return math.exp(best.x), bandwidth * (1.0 + ratio(best.x))


def _nearest_margin(p, bandwidth, overshoot, fit, phase_margin):
    """The largest bandwidth below `bandwidth` whose design has `phase_margin`."""
    def margin(b):
        g = bandwidth_gains(p, b, overshoot, fit)[0]
        return freqresp.loop_margins(p.replace(**g))["phase_margin_deg"] - phase_margin

    lo = bandwidth
    for _ in range(40):
        lo /= 1.5
        if margin(lo) >= 0:
            break
    else:
        return {"text": "no bandwidth down to a hundredth of it has that margin"}
    b = brentq(margin, lo, bandwidth, rtol=1e-4)
    g = bandwidth_gains(p, b, overshoot, fit)[0]
    return {"bandwidth": b, "gains": g,
            "text": f"the nearest with it is a bandwidth of {b:.4g} rad/s "
                    f"({b / (2 * math.pi):.4g} Hz), with gains (SI) "
                    + ", ".join(f"{k} = {v!r}" for k, v in g.items())}


def _amount(step):
    value, _ = signals.amount(step, ("m",), "step")
    if value == 0:
        raise ParameterError("step 0 is not allowed; check the design with a non-zero step")
    return value


def _check_time(eq):
    m = eq.msd
    slowest = slowest_decay(m)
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
