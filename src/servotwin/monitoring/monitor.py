"""A streaming fault monitor on the equivalent mass-spring-damper.

Each sample k brings the command ComC_k [m], the measured position XJ_k [m] and, where
it is known, the load FR_k [N]. The monitor steps the MSD with its exact discrete
matrices (servotwin.models.msd.discretise), the command and load taken piecewise
linear between samples, predicts XJ_k, and tests the residual r_k = XJ_k - prediction.
A command step is the exception: an increment faster than the servo can follow (twice
its rate limit, equivalence.rate_limit) and more than JUMP times the one before is taken
as a jump at the sample (the command held before it, as a step sampled on its edge is),
not as a ramp over the interval, which would lead the true step by half a sample and
leave a residual of about 1 % of the step. On the MSD itself (no rate limit) every
increment is a ramp. The tests:

    threshold  |r_k| > c*sigma                    (a sudden large fault)
    CUSUM      g+ = max(0, g+ + r/sigma - k)      (a small persistent offset)
               g- = max(0, g- - r/sigma - k),     alarm when g+ or g- > h

c and h come from the false-alarm rate wanted (alarms per second of nominal running),
shared equally by the threshold and the two CUSUM sides: c from the Gaussian tail,
h from Siegmund's approximation of the CUSUM's in-control run length.

The predictor runs open loop on the command: it is never corrected by the
measurement. So the residual is the whole effect of a fault on the trajectory (a leak
or a gain loss shows as the accumulated tracking difference, a jam as a growing gap),
and the transducer noise enters once, not fed back into the prediction. The price:
model mismatch (an unknown load, the lag the MSD leaves out) goes into the residual
undiminished. An observer corrected by the measurement would shrink that, but it
shrinks a slow fault's signature by the same factor, leaving only its fast transient.
The mismatch is kept small instead by predicting with the *apparent* equivalent
(`apparent`): a lag tau (valve TSV, or 2 ZSV/WSV; electrical L/R) in the force path
turns (M s^2 + C0 s)(1 + tau s) into (M + C0 tau) s^2 + C0 s + M tau s^3, where C0 is
the damping that does not pass through the lag (CJ and the valve's flow-pressure term
for the EHSA; CJ and CM/TG^2 for the EMA). Dropping the s^3 term, the MSD with mass
M + C0 tau matches the full model to second order; on the default EHSA it divides the
worst mismatch on validity-region commands by about 3.5. `sigma` is then calibrated on
nominal data (Monitor.calibrate) rather than set to the bare transducer noise.

On a real actuator that is not enough (a 100 Hz valve, a compressible column, a coil
of some mH), and servotwin.monitoring.calibrate fits from the user's nominal records what the
monitor then subtracts and forgives (Monitor.from_calibration): the model error, as a
weighted sum of Laguerre functions of the command rate (set_model_error), and a bound
on what is left, growing with the command's recent activity (set_bound, activity()).
The tests act on the residual beyond that bound. Both are zero on the bare equivalent.

A sample that is not finite is refused (update raises, replay refuses the arrays)
and leaves the monitor as it was; hold() lets a lost sample's time pass.

`update()` is one compiled call per sample (on-board use); `replay()` runs whole arrays
in one compiled loop. `state()` / `Monitor.restore()` save and restore everything as a
dict of floats (JSON-ready).
"""

import ctypes
import functools
import math

import numpy as np
import scipy.optimize
import scipy.stats

from ..equivalence.derive import equivalent, rate_limit
from ..errors import ParameterError
from ..models.core import address, check_fields, lib
from ..models.msd import discretise, matrices
from .calibration import LAGUERRE, CalibrationFile

# Detector flags, as bits of the integer update() returns.
THRESHOLD, CUSUM_HIGH, CUSUM_LOW = 1, 2, 4
FLAGS = {THRESHOLD: "threshold", CUSUM_HIGH: "cusum_high", CUSUM_LOW: "cusum_low"}
INVALID = 8  # a sample refused (not finite): the stream's flag for a row it skipped

# Layout of the monitor's one float array: constants, then the running state.
# The calibrated model-error filter (monitoring.calibrate): LAGUERRE (calibration) functions of the
# command rate at each of two poles, pole_a0 and pole_a1 (per sample: a = exp(-p dt)),
# weighted by w0..; bound0 [m], bound_v, bound_j [s] and decay (per sample) bound what
# the filter leaves. All 0 for a monitor on the bare equivalent.
_W = tuple(f"w{j}" for j in range(2 * LAGUERRE))
_L = tuple(f"l{j}" for j in range(2 * LAGUERRE))
_CONST = ("a00", "a01", "a10", "a11", "px0", "px1", "qx0", "qx1", "pv0", "pv1", "qv0", "qv1",
          "inv_sigma", "k", "h", "c", "eq_y", "eq_f", "crel_m", "jump",
          "bound0", "bound_v", "bound_j", "decay", "inv_dt", "pole_a0", "pole_a1") + _W
_STATE = ("x", "v", "y", "F", "gp", "gm", "started", "n", "alarm", "first", "dy", "ev",
          "ej") + _L
FIELDS = _CONST + _STATE
_I = {name: j for j, name in enumerate(FIELDS)}
X, V, Y, F, GP, GM, STARTED, N, ALARM, FIRST, DY, EV, EJ = (_I[n] for n in _STATE[:13])
W0, L0, POLE0 = _I["w0"], _I["l0"], _I["pole_a0"]
EQ_Y, EQ_F, CREL_M, JUMP_STEP = _I["eq_y"], _I["eq_f"], _I["crel_m"], _I["jump"]
INV_SIGMA, K_REF, H, C = _I["inv_sigma"], _I["k"], _I["h"], _I["c"]
B0, BV, BJ, DECAY, INV_DT = (_I[n] for n in ("bound0", "bound_v", "bound_j", "decay", "inv_dt"))
check_fields("monitor", FIELDS)  # the C core's recurrence (core/monitor.h) reads s by position
# A fast increment larger than JUMP (core/monitor.c) times the previous one is a step: a
# sine or a ramp changes its increment by far less from one sample to the next.
JUMP_RATE = 2.0  # x the servo's rate limit: a command it cannot follow as a ramp


def model_error_features(ComC, dt, poles):
    """The 2 x LAGUERRE Laguerre functions of the command rate at the two `poles` [1/s]
    (samples x functions): the model error of the equivalent is fitted as their
    weighted sum (servotwin.monitoring.calibrate)."""
    y = np.ascontiguousarray(ComC, dtype=np.float64)
    s = np.zeros(len(FIELDS))
    s[INV_DT] = 1.0 / dt
    s[POLE0:POLE0 + 2] = [math.exp(-p * dt) for p in poles]
    out = np.zeros((len(y), 2 * LAGUERRE))
    lib.st_monitor_features(len(y), address(y), address(s), address(out))
    return out


def activity(ComC, dt, decay_time):
    """(rate envelope, rate-change sum) [m/s] of a command sampled every `dt`, decaying
    with `decay_time` [s]: the two measures of command activity the calibrated bound of
    the model error is linear in (servotwin.monitoring.calibrate)."""
    y = np.ascontiguousarray(ComC, dtype=np.float64)
    ev, ej = np.zeros_like(y), np.zeros_like(y)
    lib.st_monitor_activity(len(y), address(y), math.exp(-dt / decay_time), 1.0 / dt,
                            address(ev), address(ej))
    return ev, ej


@functools.lru_cache(maxsize=64)
def cusum_threshold(k, arl):
    """The CUSUM threshold h whose in-control average run length is `arl` samples for
    N(0,1) increments and reference value k (Siegmund's approximation, in logarithms so
    that a run length of 1e300 samples does not overflow)."""
    def log_arl(h):
        x = 2 * k * (h + 1.166)
        if x < 1.0:
            return math.log((math.expm1(x) - x) / (2 * k * k))
        return x + math.log1p(-(x + 1) * math.exp(-x)) - math.log(2 * k * k)

    if not (math.isfinite(arl) and arl > 0):
        raise ParameterError(f"monitor false_alarm_rate gives {arl:.3g} samples between "
                             "alarms; use a rate and a time step whose product is a "
                             "normal positive number")
    if math.log(arl) <= log_arl(0.0):
        raise ParameterError(f"monitor false_alarm_rate gives {arl:.3g} samples between "
                             f"alarms, fewer than the CUSUM gives at h = 0 "
                             f"({math.exp(log_arl(0.0)):.3g}): lower the rate or sample "
                             "faster")
    # log_arl grows as 2k*h for large h: the bracket's top lies past log(arl)/(2k).
    top = (math.log(arl) + math.log(2 * k * k) + 2.0) / (2 * k) + 1.0
    return scipy.optimize.brentq(lambda h: log_arl(h) - math.log(arl), 0.0, top)


# The smallest alarm probability per sample a threshold is computed for: below it the
# Gaussian tail and the CUSUM run length leave the range of a float.
MIN_PER_SAMPLE = 1e-290


def lagged_damping(params):
    """C0 [N*s/m]: the damping that does not pass through the lag (see above); None for
    an MSD."""
    from ..params import EHSA, EMA

    if isinstance(params, EHSA):
        lam = 1.0 + params.GP * params.CLK / params.GQ
        return params.CJ + params.GP / params.GQ * params.AJ**2 / lam
    if isinstance(params, EMA):
        return params.CJ + params.CM / params.TG**2
    return None


def apparent(params):
    """The equivalent MSD of `params` with the apparent mass M + C0*tau (see above);
    an MSD is returned as it is."""
    eq = equivalent(params)
    c0 = lagged_damping(params)
    if c0 is None:
        return eq.msd
    return eq.msd.replace(M=eq.msd.M + c0 * eq.checks.get("lag", 0.0))


def _positive(name, value):
    """A positive finite number (numpy scalars too, bools not) as a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)) \
            or not (math.isfinite(value) and value > 0):
        raise ParameterError(f"monitor {name} = {value!r} is not allowed; use a positive "
                             "finite number")
    return float(value)


@functools.lru_cache(maxsize=64)
def _gauss_threshold(tail):
    """c with P(N(0,1) > c) = tail."""
    return float(scipy.stats.norm.isf(tail))


class Monitor:
    """The streaming monitor. Build it with Monitor.for_model(params, dt, ...)."""

    def __init__(self, s, msd, dt):
        self._s = s
        self.msd = msd
        self.dt = dt

    @classmethod
    def for_model(cls, params, dt, sigma=1e-6, false_alarm_rate=1e-4, k=1.0, msd=None):
        """A monitor on the apparent equivalent of `params` (EHSA, EMA or MSD), sampled
        every `dt` [s]; `sigma` [m] the rms of the nominal residual, `false_alarm_rate`
        [1/s] the alarms per second allowed in nominal running, `k` the CUSUM reference
        value in sigmas (half the offset it detects fastest). `msd` (an MSD) replaces
        the equivalent, e.g. by an identified one."""
        dt, sigma, false_alarm_rate, k = (_positive(name, value) for name, value in (
            ("dt", dt), ("sigma", sigma), ("false_alarm_rate", false_alarm_rate), ("k", k)))
        model = msd if msd is not None else apparent(params)
        s = np.zeros(len(FIELDS))
        ad, b0, b1 = discretise(*matrices(model), dt)
        # Inputs (y, dy, F) with y and F linear between samples, dy their slope.
        rate = (b0[:, 1] + b1[:, 1]) / dt
        s[0:4] = ad.ravel()
        s[4], s[5] = b0[0, 0] - rate[0], b1[0, 0] + rate[0]
        s[6], s[7] = b0[0, 2], b1[0, 2]
        s[8], s[9] = b0[1, 0] - rate[1], b1[1, 0] + rate[1]
        s[10], s[11] = b0[1, 2], b1[1, 2]
        stiffness = model.Kass + model.Krel
        s[EQ_Y], s[EQ_F] = model.Krel / stiffness, 1.0 / stiffness
        s[CREL_M] = model.Crel / model.M
        s[JUMP_STEP] = JUMP_RATE * rate_limit(params) * dt  # inf for the MSD: no jumps
        s[INV_DT] = 1.0 / dt
        if not np.all(np.isfinite(s[:12])):
            raise ParameterError(f"monitor dt = {dt!r} s: the equivalent's discrete model "
                                 "is not finite at this step; use a time step the "
                                 "transducer can sample at")
        mon = cls(s, model, dt)
        mon.tune(sigma, false_alarm_rate, k)
        return mon

    @classmethod
    def from_calibration(cls, calibration, dt=None):
        """The monitor a calibration describes (as calibrate returns it, or the path of
        its TOML file), sampled every `dt` [s] (default: the records')."""
        cal = calibration if isinstance(calibration, CalibrationFile) else \
            CalibrationFile.read(calibration)
        dt = cal.dt if dt is None else dt
        if abs(dt - cal.dt) > 1e-6 * cal.dt:
            # The model-error filter and the thresholds are per sample of the records.
            raise ParameterError(f"the calibration was made on records sampled every "
                                 f"{cal.dt:g} s, not {dt:g} s: calibrate on records of "
                                 "this rate")
        mon = cls.for_model(cal.prior(), dt, sigma=cal.sigma,
                            false_alarm_rate=cal.false_alarm_rate, k=cal.k)
        mon.set_bound(cal.bound0 * cal.margin, cal.bound_v * cal.margin,
                      cal.bound_j * cal.margin, cal.decay_time, cal.rate_limit)
        if any(cal.poles):
            mon.set_model_error(cal.poles, cal.weights)
        return mon

    def set_model_error(self, poles, weights):
        """Subtract the model error sum w_j phi_j from the residual, phi the Laguerre
        functions of the command rate at the two `poles` [1/s] (model_error_features):
        what the calibration fitted to nominal records."""
        s = self._s
        s[POLE0:POLE0 + 2] = [math.exp(-p * self.dt) for p in poles]
        s[W0:W0 + 2 * LAGUERRE] = weights

    def set_bound(self, bound0, bound_v, bound_j, decay_time, rate_limit=math.inf):
        """Forgive the residual up to bound0 + bound_v*ev + bound_j*ej [m], ev and ej the
        command's activity (see activity(); decay_time [s]): the model error measured on
        nominal records (servotwin.monitoring.calibrate). rate_limit [m/s] tells command steps from
        ramps where the model is an MSD (inf: every increment a ramp)."""
        s = self._s
        s[B0], s[BV], s[BJ] = bound0, bound_v, bound_j
        s[DECAY] = math.exp(-self.dt / decay_time)
        s[JUMP_STEP] = JUMP_RATE * rate_limit * self.dt

    def tune(self, sigma, false_alarm_rate, k=1.0):
        """Set the detector for residual rms `sigma` [m] and `false_alarm_rate` [1/s]:
        a third of the rate to each of the threshold and the two CUSUM sides."""
        per_sample = false_alarm_rate * self.dt / 3.0
        if not MIN_PER_SAMPLE <= per_sample < 1.0:
            raise ParameterError(f"monitor false_alarm_rate = {false_alarm_rate:g} /s at "
                                 f"dt = {self.dt:g} s gives an alarm probability of "
                                 f"{per_sample:.3g} per sample; allowed: {MIN_PER_SAMPLE:g} "
                                 "to 1 (raise the rate or the time step)")
        s = self._s
        s[INV_SIGMA] = 1.0 / sigma
        s[K_REF] = k
        s[C] = _gauss_threshold(per_sample / 2.0)
        s[H] = cusum_threshold(k, 1.0 / per_sample)
        self.sigma = sigma
        self.false_alarm_rate = false_alarm_rate

    def calibrate(self, records, false_alarm_rate=None, k=None, margin=1.5):
        """Set sigma to `margin` times the largest residual rms of nominal `records`
        (each replayed from a fresh start), then tune."""
        rms = []
        for rec in records:
            trial = self.fresh()
            r, _ = trial.replay(rec.ComC, rec.XJ, rec.FR)
            rms.append(float(np.sqrt(np.mean(r**2))))
        self.tune(margin * max(rms), false_alarm_rate or self.false_alarm_rate,
                  k or float(self._s[K_REF]))
        return self.sigma

    # running --------------------------------------------------------------------------
    def start(self, XJ, DXJ=0.0, ComC=0.0, FR=0.0):
        """Set the predicted state at the current sample (instead of starting from the
        first reading at rest); the next update() is the following sample."""
        s = self._s
        s[X], s[V], s[Y], s[F], s[STARTED] = XJ, DXJ, ComC, -FR, 1.0

    def update(self, ComC, XJ, FR=0.0):
        """One sample: (residual [m], flags) with flags a bitmask of THRESHOLD,
        CUSUM_HIGH, CUSUM_LOW (0: no alarm on this sample). A sample that is not three
        finite numbers is refused (ParameterError) and the monitor left as it was: call
        hold() to let the prediction pass the sample's time."""
        r = ctypes.c_double()
        try:
            flags = lib.st_monitor_update(address(self._s), ComC, XJ, -FR, ctypes.byref(r))
        except (ctypes.ArgumentError, TypeError):
            raise ParameterError(f"monitor update: ComC = {ComC!r}, XJ = {XJ!r}, FR = "
                                 f"{FR!r}: each must be a number (m, m, N)") from None
        if flags == INVALID:
            raise ParameterError(f"monitor update: ComC = {ComC!r}, XJ = {XJ!r}, FR = "
                                 f"{FR!r}: a sample must be finite numbers; refused, the "
                                 "monitor's state unchanged")
        return r.value, flags

    def hold(self):
        """Let one sample's time pass without a reading (a refused or lost sample): the
        prediction advances on the last good command and load; nothing is tested."""
        lib.st_monitor_hold(address(self._s))

    def replay(self, ComC, XJ, FR=None, out=None):
        """Whole arrays at once (continuing from the current state):
        (residuals [m], flags per sample as uint8). `out`: a (float64, uint8) pair of
        arrays of the record's length to fill instead of new ones (no allocation, no
        page faults on first touch: the path for long or repeated replays)."""
        y = np.ascontiguousarray(ComC, dtype=np.float64)
        z = np.ascontiguousarray(XJ, dtype=np.float64)
        f = np.zeros(0) if FR is None else np.ascontiguousarray(FR, dtype=np.float64)
        if not (y.shape == z.shape and y.ndim == 1 and (FR is None or f.shape == y.shape)):
            raise ParameterError(f"replay: ComC, XJ and FR must be 1-D arrays of one length, "
                                 f"not {y.shape}, {z.shape}, {f.shape}")
        residual, flags = (np.empty_like(y), np.empty(y.shape, dtype=np.uint8)) \
            if out is None else out
        if not (residual.dtype == np.float64 and flags.dtype == np.uint8
                and residual.shape == flags.shape == y.shape):
            raise ParameterError(f"replay: out must be a float64 and a uint8 array of "
                                 f"shape {y.shape}")
        load = None if FR is None else address(f)
        bad = lib.st_monitor_first_bad(len(y), address(y), address(z), load)
        if bad >= 0:
            raise ParameterError(f"replay: sample {bad} (ComC = {y[bad]!r}, XJ = {z[bad]!r}"
                                 f"{'' if FR is None else f', FR = {f[bad]!r}'}) is not "
                                 "finite; refused, the monitor's state unchanged")
        lib.st_monitor_replay(address(self._s), len(y), address(y), address(z), load,
                              address(residual), address(flags, np.uint8))
        return residual, flags

    # state ----------------------------------------------------------------------------
    @property
    def alarm(self):
        """The detectors that have fired since the start, as names."""
        code = int(self._s[ALARM])
        return [name for bit, name in FLAGS.items() if code & bit]

    @property
    def first_alarm(self):
        """The sample index of the first alarm, or None."""
        return int(self._s[FIRST]) if self._s[ALARM] else None

    @property
    def first_alarm_t(self):
        """The time [s] of the first alarm, from the monitor's first sample at t = 0
        (its sample index times dt), or None."""
        first = self.first_alarm
        return None if first is None else first * self.dt

    def detector(self):
        """The detector state: CUSUM sums, their threshold, the threshold test, the first
        alarm (sample index and time [s])."""
        s = self._s
        return {"cusum_high": float(s[GP]), "cusum_low": float(s[GM]), "h": float(s[H]),
                "c": float(s[C]), "sigma": self.sigma, "alarm": self.alarm,
                "first_alarm": self.first_alarm, "first_alarm_t": self.first_alarm_t}

    def state(self):
        """Everything, as a dict of floats: Monitor.restore(state) continues exactly."""
        out = {name: float(v) for name, v in zip(FIELDS, self._s)}
        out.update(dt=self.dt, sigma=self.sigma, false_alarm_rate=self.false_alarm_rate,
                   msd=self.msd.as_dict())
        return out

    @classmethod
    def restore(cls, state):
        from ..params import MSD

        missing = [n for n in FIELDS + ("dt", "sigma", "false_alarm_rate", "msd")
                   if n not in state]
        if missing:
            raise ParameterError(f"monitor state lacks {', '.join(missing)}")
        s = np.array([float(state[n]) for n in FIELDS])
        mon = cls(s, MSD(**state["msd"]), float(state["dt"]))
        mon.sigma = float(state["sigma"])
        mon.false_alarm_rate = float(state["false_alarm_rate"])
        return mon

    def fresh(self):
        """The same monitor, its running state back at the start."""
        mon = Monitor.restore(self.state())
        mon._s[len(_CONST):] = 0.0
        return mon
