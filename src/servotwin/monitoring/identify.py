"""Identification from a record (t, ComC, XJ[, FR]).

fit_msd: the MSD coefficients (M, Kass, Krel, Crel, Cass) with confidence intervals.
    Output error: the exact discrete MSD (the monitor's predictor, no lag) is simulated
    over the record inside the residual XJ - x(theta), and scipy.optimize.least_squares
    minimises it. An equation-error regression on the ODE would need x'' from the
    measurement: differentiating 1 um noise twice at 10 kHz makes its regressors noisier
    than its signal and biases the fit (errors in the variables); the output error is
    unbiased for white transducer noise and its Jacobian gives the covariance
    s^2 (J^T J)^-1 from which the intervals come (Student t, n - p degrees of freedom).
    Without a known load the command alone fixes only ratios to M (the record scales
    M, C, K together): then M is held at the prior's apparent mass (monitor.apparent:
    the mass plus the damping that bypasses the valve or current lag times that lag,
    which is what a lagged servo shows as its inertia), so that Krel and Cass come out
    as the formula's. With a known load M is fitted, and it is that apparent mass.
    The record is taken to start at rest; its initial position is fitted too.

fit_physical: chosen physical parameters of a full model (CLK, FSJ, FDJ, GP, GQ, GM,
    PSR, CJ ...) by the same output error with the full model in the loop, and
    `diagnose` maps the fitted change from the nominal set to the fault it points to.
"""

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize
import scipy.stats

from ..errors import ParameterError
from ..models import signals
from ..params import MSD
from ..params.msd import COEFFICIENTS
from ..simulation.simulate import FULL_MODELS, inputs

# Residuals go to the optimiser in micrometres, so that its tolerances (on the cost and
# its gradient) mean the same thing whatever the record's amplitude.
UM = 1e-6
CONFIDENCE = 0.95
PRIOR = "prior (argument prior)"  # the command line names its flags for it instead
ON_BOUND = 1e-6  # of a coefficient's fit unit (_scale): a value this near its bound 0 is on it


@dataclass(frozen=True)
class Fit:
    """Fitted values, their standard errors and CONFIDENCE intervals, all SI."""

    values: dict
    stderr: dict
    fixed: dict
    rms: float
    n: int
    dof: int

    def interval(self, name):
        if name in self.fixed:
            return (self.fixed[name], self.fixed[name])
        q = scipy.stats.t.ppf(0.5 + CONFIDENCE / 2, self.dof)
        v, s = self.values[name], self.stderr[name]
        return (v - q * s, v + q * s)

    def to_dict(self):
        out = {}
        for name in list(self.values) + list(self.fixed):
            lo, hi = self.interval(name)
            out[name] = self.values.get(name, self.fixed.get(name))
            out[f"{name}_interval"] = [lo, hi]
            out[f"{name}_fixed"] = name in self.fixed
        out.update(rms_residual=self.rms, samples=self.n, confidence=CONFIDENCE)
        return out

    @property
    def msd(self):
        return MSD(**{k: max(0.0, v) if k != "M" else v
                      for k, v in {**self.values, **self.fixed}.items()
                      if k in COEFFICIENTS})


def _load_known(record):
    return record.FR is not None and np.any(record.FR != 0.0)


def fit_msd(record, prior=None, fit=None, fixed=None):
    """Fit the MSD to `record`. prior: an MSD, EHSA or EMA whose equivalent starts the
    fit (and gives M when the load is unknown); fit: names to fit; fixed: {name: SI}."""
    from .monitor import Monitor, apparent

    start = apparent(prior if prior is not None else MSD.default())
    fixed = dict(fixed or {})
    if fit is None:
        fit = [c for c in COEFFICIENTS if c not in fixed]
        if not _load_known(record) and "M" in fit:
            fit.remove("M")
            fixed.setdefault("M", start.M)
    unknown = [n for n in list(fit) + list(fixed) if n not in COEFFICIENTS]
    if unknown:
        raise ParameterError(f"fit_msd: unknown coefficient(s) {', '.join(unknown)}; "
                             f"use {', '.join(COEFFICIENTS)}")
    if np.ptp(record.ComC) == 0 and not _load_known(record):
        raise ParameterError("fit_msd: the command is constant and no load is known: the "
                             "record excites nothing to identify")
    base = start.replace(**fixed)
    scales = np.array([_scale(base, n) for n in fit])
    y, z = record.ComC, record.XJ
    f = np.zeros_like(y) if record.FR is None else record.FR

    def predicted(theta):
        values = dict(zip(fit, theta[:-1] * scales))
        p = base.replace(**values)
        # The predictor the monitor runs beside the servo: the prior's rate limit tells
        # a command step (a jump at the sample) from a ramp, as it does on line.
        mon = Monitor.for_model(prior if prior is not None else p, record.dt, msd=p)
        x0 = theta[-1] * 1e-3
        mon.start(x0, 0.0, y[0], f[0])
        r, _ = mon.replay(y[1:], z[1:], f[1:])
        return np.concatenate([[z[0] - x0], r]) / UM

    def residual(theta):
        # A trial point whose predictor overflows is refused as a step too far: the
        # optimiser shrinks its trust region on a non-finite residual.
        try:
            return predicted(theta)
        except ParameterError:
            return np.full(len(y), np.inf)

    theta0 = np.append([getattr(base, n) / s for n, s in zip(fit, scales)], z[0] * 1e3)
    _check_start(predicted, theta0, base, fit, record.dt)
    lower = np.append([1e-9 if n == "M" else 0.0 for n in fit], -np.inf)
    sol = scipy.optimize.least_squares(residual, theta0, bounds=(lower, np.inf),
                                       xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return _fit_result(sol, fit, scales, fixed, len(y))


def _check_start(predicted, theta0, start, names, dt):
    """The fit starts from the prior's equivalent: refuse one whose prediction of the
    record is not a number (its discrete model overflows at the record's step)."""
    values = ", ".join(f"{n} = {getattr(start, n):.4g}" for n in COEFFICIENTS)
    try:
        finite = bool(np.all(np.isfinite(predicted(theta0))))
    except ParameterError:
        finite = False
    if not finite:
        raise ParameterError(f"fit_msd: the prior's equivalent ({values}) predicts no finite "
                             f"motion over the record (dt = {dt:g} s): its parameters are "
                             f"beyond an actuator's; give a {PRIOR} nearer the actuator's, e.g. "
                             f"the defaults, to fit {', '.join(names)} from")


def explain(fit, record, prior=None):
    """What a fit_msd result means, as sentences: the apparent mass and the lag it
    implies, and a warning for each coefficient the record cannot tell (an interval
    that spans zero; the load path when no load is known)."""
    from .monitor import apparent, lagged_damping

    notes, warnings = [], []
    m = {**fit.values, **fit.fixed}["M"]
    physical = _physical_mass(prior)
    c0 = lagged_damping(prior) if prior is not None else None
    meaning = ("M is an apparent mass: the moving mass plus the damping that bypasses "
               "the valve or coil lag times that lag (M + C0*tau), which is the inertia "
               "a lagged servo shows")
    if "M" in fit.fixed:
        meaning += f"; held at {m:.4g} kg (the prior's apparent mass) as no load is known"
    if physical is not None and c0:
        tau = (m - physical) / c0
        meaning += (f"; against the moving mass {physical:.4g} kg it implies a lag of "
                    f"{tau * 1e3:.3g} ms (C0 = {c0:.4g} N*s/m)")
        if prior is not None and "M" not in fit.fixed:
            expected = apparent(prior).M
            meaning += f" (the parameter file's lag gives {expected:.4g} kg)"
    notes.append(meaning)
    if not _load_known(record):
        warnings.append("no load column (or an all-zero one): the load path is not "
                        "observable, so Kass is seen only through the static gain "
                        "Krel/(Kass + Krel) and M is not identified; give FR to fit them")
    for name in fit.values:
        lo, hi = fit.interval(name)
        if lo < 0.0 < hi:
            warnings.append(f"{name}'s interval [{lo:.4g}, {hi:.4g}] spans zero: the "
                            f"record cannot tell {name} from 0")
    return notes, warnings


def _physical_mass(prior):
    """The moving mass a parameter set gives (reflected inertia included), or None."""
    from ..params import EHSA, EMA

    if isinstance(prior, EHSA):
        return prior.MJ
    if isinstance(prior, EMA):
        return prior.MJ + prior.JM / prior.TG**2
    return None


def _scale(p, name):
    """The unit a coefficient is fitted in: its start value, or for one that starts at
    or near zero (Kass, Crel often fit to the bound) a small share of the coefficient it
    adds to. A start of 1e-18 N*s/m as its own unit would scale its Jacobian column to
    nothing, and the fit would call it unidentifiable."""
    value = getattr(p, name)
    floor = {"Kass": 1e-2 * p.Krel, "Crel": 1e-5 * p.Cass}.get(name, 0.0)
    if value > floor:
        return value
    return floor or 1.0


def _fit_result(sol, names, scales, fixed, n, extra=1):
    p = len(names) + extra
    if n <= p:
        raise ParameterError(f"fit: {n} samples for {p} unknowns; give a longer record")
    dof = n - p
    s2 = float(sol.fun @ sol.fun) / dof
    jac = sol.jac
    _check_identifiable(jac[:, :len(names)], names, sol.x[:len(names)] * scales, fixed)
    # The optimiser marks a value active only at the bound itself; one a rounding of the
    # step away from 0 (Crel = 2e-7 N*s/m in a unit of 3.2, beside Cass = 3.2e5) sits on it.
    near = [n != "M" and abs(x) < ON_BOUND for n, x in zip(names, sol.x)] + [False] * extra
    se = _stderr(jac, np.where(near, -1, sol.active_mask), s2)
    values = {nm: float(sol.x[j] * scales[j]) for j, nm in enumerate(names)}
    stderr = {nm: float(se[j] * scales[j]) for j, nm in enumerate(names)}
    return Fit(values, stderr, fixed, math.sqrt(s2) * UM, n, dof)


def _stderr(jac, active, s2):
    """Standard errors from s^2 (J^T J)^-1 over the values inside their bounds. A value
    the fit left on its bound (Kass or Crel at 0: the record asks for less than
    nothing) is not a free direction: counting it as one would spread its correlation
    with the others into their intervals (Krel's 14 times wider on a datasheet EHSA
    whose Crel sits at 0) for a move the bound forbids. It is held there for the
    others' covariance, and its own error is the one the record gives it alone,
    s^2 / |J_i|^2, so that an interval about 0 still says the record cannot tell it
    from 0."""
    free = np.asarray(active) == 0
    se = np.empty(jac.shape[1])
    j = jac[:, free]
    se[free] = np.sqrt(np.maximum(np.diag(np.linalg.pinv(j.T @ j) * s2), 0.0))
    norms = np.einsum("ij,ij->j", jac[:, ~free], jac[:, ~free])
    se[~free] = np.sqrt(s2 / np.maximum(norms, 1e-300))
    return se


def _check_identifiable(jac, names, values, fixed):
    """Refuse a fit in which the record's residual does not move with a fitted value
    (a Jacobian column of zeros): it is left where it started, and the covariance's
    pseudo-inverse would give it a standard error of 0, a certainty it does not have.
    Seen when the start is so far from the record (a mass of 1e300 kg, a stiffness of
    1e-300 N/m) that the predicted motion does not respond to any change."""
    size = np.linalg.norm(jac, axis=0)
    stuck = [f"{n} = {v:.4g}" for n, v, c in zip(names, values, size)
             if not c > 1e-12 * size.max()]
    if stuck:
        held = "".join(f", {n} = {v:.4g} held" for n, v in fixed.items())
        raise ParameterError(f"fit: stuck: the record's residual does not change with "
                             f"{', '.join(stuck)} (where the fit stopped{held}), so the record "
                             f"does not identify them; start from a {PRIOR} nearer the "
                             "actuator's, e.g. the defaults")


# ---- physical parameters of a full model ----------------------------------------------

def signatures(nominal):
    """{parameter: (fault, sign of the change it makes)} for the faults of `nominal`'s
    model, read from the fault catalogue; a parameter two faults change (GQ: valve gain
    and supply) points to the first in the catalogue."""
    from . import faults

    out = {}
    for name, f in faults.faults_for(nominal.MODEL).items():
        if f.kind != "param":
            continue
        faulty = f.apply(nominal, 1.0)
        for par in f.acts_on:
            change = getattr(faulty, par) - getattr(nominal, par)
            if change != 0:
                out.setdefault(par, (name, int(np.sign(change))))
    return out


def _record_inputs(record, dt, what):
    """(model steps per record sample, command, load) of a record, its signals on the
    record's own time from its first sample (the full model runs from t = 0)."""
    every = round(record.dt / dt)
    if every < 1 or abs(every * dt - record.dt) > 1e-9 * record.dt:
        raise ParameterError(f"{what}: record step {record.dt:g} s is not a whole "
                             f"number of model steps dt = {dt:g} s")
    t = record.t - record.t[0]
    command = signals.Table(t, record.ComC)
    load = signals.Zero() if record.FR is None else signals.Table(t, record.FR)
    return every, command, load


def fit_physical(record, nominal, names=("CLK", "GQ", "FDJ"), dt=1e-5):
    """Fit the parameters `names` of the full model `nominal` (EHSA or EMA) to the
    record; returns a Fit whose values are SI. Friction is fitted as FDJ with FSJ kept
    at the nominal FSJ/FDJ ratio (1.5 when nominally frictionless)."""
    module = FULL_MODELS.get(type(nominal))
    if module is None:
        raise ParameterError(f"fit_physical takes an EHSA or EMA set, not "
                             f"{type(nominal).__name__}")
    if {"CLK", "GP"} <= set(names) and not getattr(nominal, "compressible", True):
        raise ParameterError("fit_physical: CLK and GP cannot both be fitted: with "
                             "incompressible fluid a leak acts exactly as a pressure gain "
                             "GP/(1 + GP*CLK/GQ); fit one of them")
    every, command, load = _record_inputs(record, dt, "fit_physical")
    t = np.arange((len(record.t) - 1) * every + 1) * dt
    u_right, u_mid, u_left = inputs(command, load, t)
    scales = np.array([_phys_scale(nominal, n) for n in names])
    ratio = nominal.FSJ / nominal.FDJ if nominal.FDJ > 0 else 1.5
    xj = [c[0] for c in module.CHANNELS].index("XJ")

    def params(theta):
        values = {n: v for n, v in zip(names, theta * scales)}
        if "FDJ" in values and "FSJ" not in values:
            values["FSJ"] = values["FDJ"] * ratio
        return nominal.replace(**values)

    def residual(theta):
        out = np.empty((len(record.t), len(module.CHANNELS)))
        counts = np.zeros(len(module.LIMITS), dtype=np.int64)
        x0 = module.initial_state(nominal, XJ=float(record.XJ[0]))
        module.run(params(theta).to_array(), x0, dt, u_right, u_mid, u_left, every, out,
                   counts)
        return (record.XJ - out[:, xj]) / UM

    # Every parameter starts at its scale: the nominal value, or for one nominally
    # zero (a leak, friction) a small nonzero one, off the bound where the search
    # would start with no room to move.
    theta0 = np.ones(len(names))
    sol = scipy.optimize.least_squares(residual, theta0, bounds=(0.0, np.inf),
                                       diff_step=1e-3, xtol=1e-10, ftol=1e-10)
    return _fit_result(sol, list(names), scales, {}, len(record.t), extra=0)


def _phys_scale(p, name):
    value = getattr(p, name)
    if value > 0:
        return value
    if name == "CLK":
        return 0.1 * p.GQ / p.GP  # the leak that takes a tenth of the valve's stiffness
    if name in ("FDJ", "FSJ"):
        return 1e-3 * p.AJ * p.PSR if hasattr(p, "AJ") else 100.0
    if name == "BL":
        return 1e-5
    return 1.0


def diagnose(fit, nominal, significance=3.0):
    """The fault the fitted change points to: the parameter whose change from
    `nominal` is largest in standard errors (if above `significance`) and has the sign
    its fault gives. Returns (fault name or None, {parameter: change in stderrs})."""
    scores = {}
    for name, value in fit.values.items():
        se = fit.stderr[name] or math.inf
        scores[name] = (value - getattr(nominal, name)) / se
    best, best_score = None, significance
    table = signatures(nominal)
    for name, score in scores.items():
        fault, sign = table.get(name, (None, 0))
        if fault is not None and sign * score > best_score:
            best, best_score = fault, sign * score
    return best, scores


# ---- isolation: which fault explains a record best ------------------------------------

EXPLAINED = 0.5  # a fault must remove at least this share of the nominal misfit
AMBIGUOUS = 0.01  # faults whose shares differ by less than this are not told apart
SEARCH = 20.0  # severities are searched up to this many times the documented default
WHITE = 0.25  # sensor noise: at least this share of the misfit's power is white
# Faults whose motion a model run cannot replay: a play lets the load hunt in it, and
# where it goes depends on the transducer noise the loop feeds back, so that on the
# EMAs' harness even the true backlash, replayed with another noise, explains less
# than no fault at all in some runs. They are named by what they leave instead: a
# misfit no replayable fault explains that is motion (within the loop's band), not
# the white reading sensor noise gives.
UNREPLAYABLE = ("backlash",)


def isolate(record, nominal, alarm_time, sigma, dt=1e-5, lead=0.005, candidates=None):
    """Name the fault behind an alarm at `alarm_time` [s]: a bank of single-fault fits.

    Each candidate fault of the model is put in as a step at `alarm_time - lead` and
    at `alarm_time` (a sudden fault fires the alarm at once, a growing one later; a jam
    at every instant between that the fault model can start it at) and
    its severity fitted (bounded scalar search) to the measured XJ from
    `alarm_time - lead` on, the full model in the loop. The candidate that removes the
    largest share of the nominal model's misfit, if at least EXPLAINED, is named; the
    faults within AMBIGUOUS of it are named with it, joined by '|' (from XJ alone a
    torque-motor and a valve gain loss are the same loss of Krel). A misfit no fault
    explains whose rms is more than twice `sigma` (the nominal residual rms) is told by
    its spectrum: sensor_noise if it is white (at least WHITE of its power in the
    sample-to-sample difference, white_share; noise has no trajectory to fit), else
    motion, which is an UNREPLAYABLE fault of the model's (backlash), or none named.
    Returns (name or None, {fault: (severity, share of misfit removed)}).
    """
    from . import faults

    every, command, load = _record_inputs(record, dt, "isolate")
    t0 = float(record.t[0])
    onset = max(float(alarm_time) - lead, t0)
    window = record.t >= onset
    t_end = float(record.t[-1] - t0)

    def left(fault):
        rec = faults.run(nominal, fault, command, load, t_end, dt, every, noise=0.0)
        return (record.XJ - rec.XJ)[window]

    def misfit(fault):
        return float(np.sum(left(fault) ** 2))

    unfaulted = left(None)
    base = float(np.sum(unfaulted**2))
    candidates = candidates or faults.faults_for(nominal.MODEL)
    scores = {}
    for name, fault in candidates.items():
        if name == "sensor_noise":
            continue
        # The model runs on the record's time from its first sample: onsets shift by t0.
        # A jam has no severity to fit but freezes the spool where it was at its onset,
        # so its onset is searched on every instant the model can start it at (the
        # fault runs change parameters on a grid of faults.SEGMENT) instead of two.
        starts = _jam_onsets(onset, float(alarm_time), t0) if name == "spool_jam" else \
            np.array([onset, max(float(alarm_time), onset)])
        fits = [_fit_severity(fault.at(onset=start - t0, law="step", duration=0.0), misfit)
                for start in starts]
        severity, rest = min(fits, key=lambda f: f[1])
        scores[name] = (severity, 1.0 - rest / base)
    best = max(scores, key=lambda n: scores[n][1]) if scores else None
    if best is not None and scores[best][1] >= EXPLAINED:
        group = [n for n in scores if scores[n][1] >= scores[best][1] - AMBIGUOUS]
        return "|".join(sorted(group)), scores
    rms = math.sqrt(base / max(int(window.sum()), 1))
    if rms <= 2.0 * sigma:
        return None, scores
    if white_share(unfaulted) >= WHITE:
        return "sensor_noise", scores
    hidden = sorted(n for n in candidates if n in UNREPLAYABLE)
    return ("|".join(hidden) or None), scores


def white_share(residual):
    """The share of a residual's power that is white: the (robust, MAD-based) variance
    of its sample-to-sample difference over 2, against its mean square. White noise
    gives 1; a motion within a servo loop's band, whose samples hardly differ from
    the last, about 0 (a sine of f Hz sampled every dt: 4.4 sin^2(pi f dt), the MAD
    reading a sine's spread 1.48 times its rms; f dt small)."""
    r = np.asarray(residual, dtype=float)
    power = float(np.mean(r**2))
    if r.size < 3 or power == 0.0:
        return 0.0
    d = np.diff(r)
    spread = 1.4826 * float(np.median(np.abs(d - np.median(d))))
    return spread**2 / 2.0 / power


def _jam_onsets(onset, alarm_time, t0):
    """The instants of the faults.SEGMENT grid (from the record's start t0) from `onset`
    to the alarm."""
    from .faults import SEGMENT

    first = math.ceil((onset - t0) / SEGMENT - 1e-9)
    last = math.floor((max(alarm_time, onset) - t0) / SEGMENT + 1e-9)
    return t0 + SEGMENT * np.arange(first, max(last, first) + 1)


def _fit_severity(fault, misfit):
    """(severity, misfit) of the best severity of `fault` (a jam has none to fit)."""
    from .faults import BOUNDS

    if fault.name == "spool_jam":
        return fault.severity, misfit(fault)
    high = BOUNDS.get(fault.name, SEARCH * abs(fault.severity)) * (1 - 1e-9)
    low = -high if fault.kind == "sensor" else 0.0
    sol = scipy.optimize.minimize_scalar(lambda s: misfit(fault.at(severity=s)),
                                         bounds=(low, high), method="bounded",
                                         options={"xatol": 1e-3 * abs(fault.severity)})
    return float(sol.x), float(sol.fun)
