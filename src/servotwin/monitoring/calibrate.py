"""The monitor calibrated on nominal records of one actuator.

The equivalent leaves out what a real actuator has (a valve's or a coil's lag, a
compressible column): on a record of a real actuator its residual is dominated by a
systematic, command-dependent model error, not by transducer noise, and a threshold
set from the noise alone cannot hold. Calibration measures both on records the user
says are nominal:

1. the equivalent's coefficients as `identify` finds them (fit_msd on each record; the
   median over the records), which is what the monitor predicts with;
2. the model error itself: the equivalent and the actuator are both (nearly) linear in
   the validity region, so what the equivalent misses is a linear filter of the
   command. It is fitted, by least squares on the records' residuals, as a weighted sum
   of LAGUERRE Laguerre functions of the command rate at each of two poles, the loop's
   crossover and POLE_RATIO times it (monitor.model_error_features): an orthonormal
   basis of such filters, whose weights say nothing physical but whose sum, subtracted
   from the residual, leaves little more than the transducer noise on held-out records
   (aileron EHSA: rms 7.7 -> 1.0 um, peak 32 -> 4.6 um; see docs/monitoring.md);
3. the transducer noise sigma: the rms of the residual's sample-to-sample difference
   over sqrt(2) (robust, MAD-based), which the slow model error does not reach;
4. a bound on what the filter leaves, linear in two measures of command activity
   (monitor.activity: the rate envelope ev and the rate-change sum ej, both decaying
   with a time of a few loop time constants 1/crossover):

       |model error| <= bound0 + bound_v * ev + bound_j * ej

   fitted as the least bound (in the mean) that holds at every sample of the records,
   the residual first smoothed over SMOOTH_TIME to take the noise out (a linear
   programme), its constant part less the excursion the smoothed noise still makes
   (the detectors take the noise), then multiplied by `margin` for commands the records
   did not hold;
5. the threshold and CUSUM levels for the stated false-alarm rate (Monitor.tune), which
   then act on the residual beyond the bound, in units of sigma.

The file also keeps, for the prognosis: with a parameter file, that file's equivalent
(`[formula]`: `health` sets the identified coefficients against it to bound the
identification's scale error), and per record the misfit of the bare fitted equivalent
(`rms_equivalent`, before the model-error filter; `rms_residual` is after it), which a
state estimator running the bare equivalent (prognostics.krel_filter) must be told.

Records are refused, with the reason, when they cannot calibrate: too short, no
excitation (the command hardly moves), a limit reached (end stop, current or voltage,
spool or rate: outside the equivalent's region), or a fault already present (a record's
equivalent far from the others', or all of them far from the parameter file's).
"""

import dataclasses
import math

import numpy as np
import scipy.optimize
import scipy.stats

from ..equivalence.derive import crossover, equivalent, linear_step, rate_limit
from ..errors import InputFileError, ParameterError
from ..params import EHSA, EMA, MSD
from .calibration import CalibrationFile
from .identify import COEFFICIENTS, fit_msd
from .monitor import Monitor, activity, apparent, model_error_features

MARGIN = 1.5  # the bound is widened by this for commands the records did not hold
POLE_RATIO = 6.0  # the model-error filter's second pole, in crossovers (the first: 1)
DECAY_TIMES = (1.0, 2.0, 4.0)  # decay times of the activity tried, in 1/crossover
SMOOTH_TIME = 0.02  # of 1/crossover: the window that takes the noise off the residual
MIN_SMOOTH = 8  # samples, at least: the noise left in the bound is then sigma/sqrt(8)
MIN_LOOP_TIMES = 20.0  # records shorter in all than this many 1/crossover are too short
MIN_MOVE = 50.0  # the command must move by this many noise sigmas (and 1e-3 of stroke)
LIMIT_SHARE = 0.95  # of a limit: a record reaching it has left the equivalent's region
CONSISTENCY = 0.10  # a record's crossover this far from the others' median: not nominal
AGREEMENT = 0.25  # records' crossover this far from the parameter file's: a fault
class Calibration(CalibrationFile):
    """A calibration (calibration.CalibrationFile: its values, read and written as TOML),
    and the monitor it describes."""

    def monitor(self, dt=None):
        """The calibrated Monitor, sampled every `dt` [s] (default: the records')."""
        return Monitor.from_calibration(self, dt)


def calibrate(records, params=None, false_alarm_rate=1e-4, margin=MARGIN, k=1.0,
              names=None):
    """A Calibration from nominal `records` (Records of one actuator, one time step).
    params: the actuator's EHSA or EMA set (or MSD) if known: it starts the fit, gives
    its limits for the checks and the rate limit that tells steps from ramps; without
    it the fit starts from the default MSD (the prediction depends only on ratios to M
    when the load is unknown). names: the records' names for the messages."""
    records = list(records)
    names = list(names or [f"record {i + 1}" for i in range(len(records))])
    if not records:
        raise InputFileError("calibrate: no record given; give nominal records of the "
                             "actuator")
    dt = _common_dt(records, names)
    prior = params if params is not None else MSD.default()
    for rec, name in zip(records, names):
        _check_limits(rec, name, params)
    fits = [_fit(rec, prior, name) for rec, name in zip(records, names)]
    msd = {c: float(np.median([f.msd.as_dict()[c] for f in fits])) for c in COEFFICIENTS}
    model = MSD(**msd)
    # Too little data first: a fit of a few samples is off and would read as a fault.
    _check_length(records, dt, crossover(equivalent(params).msd)
                  if isinstance(params, (EHSA, EMA)) else crossover(model))
    _check_consistency(fits, model, names, params)
    rate = rate_limit(params) if params is not None else math.inf
    bare = Monitor.for_model(prior, dt, msd=model)
    residuals = [bare.fresh().replay(rec.ComC, rec.XJ, rec.FR)[0] for rec in records]
    rms_equivalent = [float(np.sqrt(np.mean(r**2))) for r in residuals]
    poles = (crossover(model), POLE_RATIO * crossover(model))
    weights = _fit_model_error(records, residuals, dt, poles)
    filtered = Monitor.for_model(prior, dt, msd=model)
    filtered.set_model_error(poles, weights)
    residuals = [filtered.fresh().replay(rec.ComC, rec.XJ, rec.FR)[0] for rec in records]
    sigma = _noise(residuals)
    _check_excitation(records, names, sigma, params)
    best = _fit_bound(records, residuals, dt, crossover(model), sigma)
    cal = Calibration(
        model=getattr(params, "MODEL", "msd"), dt=dt, msd=msd, sigma=sigma,
        bound0=best[0], bound_v=best[1], bound_j=best[2], decay_time=best[3],
        margin=float(margin), false_alarm_rate=float(false_alarm_rate), k=float(k),
        rate_limit=rate, poles=poles, weights=weights,
        records={"names": [str(n) for n in names],
                 "samples": [len(r.t) for r in records],
                 "crossover": [crossover(f.msd) for f in fits],
                 "rms_residual": [float(np.sqrt(np.mean(r**2))) for r in residuals],
                 "rms_equivalent": rms_equivalent,
                 "load_known": [r.FR is not None and bool(np.any(r.FR != 0)) for r in records],
                 "M_held": all("M" in f.fixed for f in fits)},
        formula={c: getattr(apparent(params), c) for c in COEFFICIENTS}
        if isinstance(params, (EHSA, EMA)) else {})
    return _holding(cal, records)


MAX_RAISES = 40  # doublings of sigma (x 1e12) tried before a calibration is refused


def _holding(cal, records):
    """`cal`, its sigma doubled until its monitor raises no alarm on the records it came
    from (the least such, kept with the measured one in records.sigma_measured). A
    transducer's noise makes this a no-op; records with none (a simulation's, sigma at
    MIN_SIGMA) leave at a command step a model error of a sample or two, which the
    smoothed bound does not see and a sigma of 1 nm does not forgive."""
    measured = cal.sigma
    for _ in range(MAX_RAISES):
        mon = cal.monitor()  # the detector levels for this rate and step are checked here
        if not any(mon.fresh().replay(r.ComC, r.XJ, r.FR)[1].any() for r in records):
            return cal
        cal = dataclasses.replace(cal, sigma=2.0 * cal.sigma,
                                  records={**cal.records, "sigma_measured": measured})
    raise ParameterError(f"records: the calibrated monitor alarms on its own records even "
                         f"at a noise of {cal.sigma:.3g} m: they are not nominal, or not "
                         "of one actuator")


def _common_dt(records, names):
    dt = records[0].dt
    for rec, name in zip(records, names):
        if abs(rec.dt - dt) > 1e-6 * dt:
            raise InputFileError(f"calibrate: {name} is sampled every {rec.dt:g} s, "
                                 f"{names[0]} every {dt:g} s; give records of one rate")
    return dt


def _fit(rec, prior, name):
    try:
        return fit_msd(rec, prior=prior)
    except ParameterError as exc:
        raise InputFileError(f"calibrate: {name}: {exc}") from None


def _check_limits(rec, name, params):
    """Refuse a record that reaches a limit of `params` (outside the equivalent)."""
    if params is None or isinstance(params, MSD):
        return
    checks = [("the end stop", np.abs(rec.XJ), params.XJM, "|XJ|")]
    checks.append((("the current or voltage limit (error ComC - XJ beyond the linear "
                    "step)"), np.abs(rec.ComC - rec.XJ), linear_step(params), "|ComC - XJ|"))
    m = max(1, round(1e-3 / rec.dt))  # rate over 1 ms: transducer noise stays small
    rate = np.abs(rec.XJ[m:] - rec.XJ[:-m]) / (m * rec.dt)
    checks.append(("the rate limit (spool or drive)", rate, rate_limit(params), "rate"))
    for what, values, limit, label in checks:
        if values.size and math.isfinite(limit) and values.max() >= LIMIT_SHARE * limit:
            j = int(np.argmax(values >= LIMIT_SHARE * limit))
            raise InputFileError(f"calibrate: {name} reaches {what} at t = {rec.t[j]:.6g} s "
                                 f"({label} {values[j]:.4g} against {limit:.4g}): outside "
                                 "the equivalent's region; give records that stay inside")


def _check_excitation(records, names, sigma, params):
    stroke = getattr(params, "XJM", math.inf)
    least = max(MIN_MOVE * sigma, 1e-3 * stroke if math.isfinite(stroke) else 0.0)
    for rec, name in zip(records, names):
        if np.ptp(rec.ComC) < least:
            raise InputFileError(f"calibrate: {name}: the command moves by "
                                 f"{np.ptp(rec.ComC):.3g} m only (at least {least:.3g} m "
                                 "needed): no excitation to calibrate on")


def _check_length(records, dt, wc):
    total = sum(len(r.t) for r in records) * dt
    if total * wc < MIN_LOOP_TIMES:
        raise InputFileError(f"calibrate: {total:.3g} s of records is too little: at "
                             f"least {MIN_LOOP_TIMES / wc:.3g} s ({MIN_LOOP_TIMES:g} loop "
                             "time constants) are needed")


def _check_consistency(fits, model, names, params):
    """Refuse records whose fitted loop differs from the others' (a fault in one) or,
    with a parameter file, all of whose loop differs from its equivalent's."""
    wc = crossover(model)
    if len(fits) >= 3:
        for fit, name in zip(fits, names):
            off = crossover(fit.msd) / wc - 1.0
            if abs(off) > CONSISTENCY:
                raise InputFileError(f"calibrate: {name}: its loop crossover "
                                     f"{crossover(fit.msd):.4g} rad/s is {off:+.0%} off the "
                                     f"records' median {wc:.4g} rad/s: a fault present in "
                                     "it? calibrate on nominal records only")
    if isinstance(params, (EHSA, EMA)):
        formula = crossover(equivalent(params).msd)
        off = wc / formula - 1.0
        if abs(off) > AGREEMENT:
            raise InputFileError(f"calibrate: the records' loop crossover {wc:.4g} rad/s "
                                 f"is {off:+.0%} off the parameter file's {formula:.4g} "
                                 "rad/s: a fault already present (a leak, a gain loss) or "
                                 "another actuator's parameters")


def _fit_model_error(records, residuals, dt, poles):
    """The weights of the Laguerre functions that best give the residuals (least
    squares over all records)."""
    feats = np.vstack([model_error_features(rec.ComC, dt, poles) for rec in records])
    target = np.concatenate(residuals)
    scale = np.sqrt(np.mean(feats**2, axis=0))
    scale[scale == 0] = 1.0
    w, *_ = np.linalg.lstsq(feats / scale, target, rcond=None)
    return tuple(float(v) for v in w / scale)


MIN_SIGMA = 1e-9  # [m] no position transducer resolves finer: the floor of sigma


def _noise(residuals):
    """The transducer noise rms: MAD of the residual's differences / sqrt(2), at least
    MIN_SIGMA (a noise-free simulated record would otherwise make a monitor that alarms
    on rounding)."""
    d = np.concatenate([np.diff(r) for r in residuals])
    return max(float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2)),
               MIN_SIGMA)


def _fit_bound(records, residuals, dt, wc, sigma):
    """(bound0, bound_v, bound_j, decay_time) of the least mean bound over the decay
    times tried, its constant part less the noise's excursion (_noise_excursion)."""
    width = max(MIN_SMOOTH, round(SMOOTH_TIME / wc / dt))
    kernel = np.ones(width) / width
    smooth = np.concatenate([np.abs(np.convolve(r, kernel, mode="same")) for r in residuals])
    stride = max(1, len(smooth) // 200_000)  # enough rows for the LP, not all of a long set
    best = None
    for share in DECAY_TIMES:
        tau = share / wc
        acts = [activity(rec.ComC, dt, tau) for rec in records]
        ev = np.concatenate([a[0] for a in acts])[::stride]
        ej = np.concatenate([a[1] for a in acts])[::stride]
        target = smooth[::stride]
        rows = np.column_stack([np.ones_like(ev), ev, ej])
        # least mean bound with bound >= smoothed |residual| at every sample
        sol = scipy.optimize.linprog(rows.mean(axis=0), A_ub=-rows, b_ub=-target,
                                     bounds=[(0, None)] * 3, method="highs")
        if sol.status != 0:
            continue
        if best is None or sol.fun < best[0]:
            best = (sol.fun, *map(float, sol.x), tau)
    if best is None:
        raise InputFileError("calibrate: no bound of the model error fits the records")
    bound0 = max(best[1] - _noise_excursion(sigma, width, len(smooth)), 0.0)
    return (bound0, *best[2:])


def _noise_excursion(sigma, width, count):
    """The level [m] the transducer noise, smoothed over `width` samples (sigma/sqrt(width)
    rms), passes once in `count` samples: what a bound above the smoothed residual at
    every sample holds of the noise. The detectors take the noise themselves (their
    levels are in sigmas), so the bound's constant part is fitted less this. Where the
    equivalent is nearly exact, it was all of that part: on the paper's EHSA 1.3 um,
    1.5 times it forgiven before the detectors, and a leak found 4.6 ms later."""
    return float(scipy.stats.norm.isf(0.5 * width / max(count, 2 * width))) * sigma / \
        math.sqrt(width)
