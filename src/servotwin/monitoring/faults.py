"""Faults of the full models, and faulty runs of them that the monitor can be fed.

A fault has a name, the parameters (or the signal) it acts on, an onset time `onset`
[s], a growth law and a severity in the unit it documents. The growth law gives the
fault's level 0..1 at time t:

    step:         1 from the onset on
    ramp:         (t - onset)/duration, reaching 1 after `duration`
    exponential:  (exp((t - onset)/duration) - 1)/(e - 1): slow at first, accelerating,
                  1 after `duration` (the usual shape of wear in prognostics)

Parameter faults (leakage, friction, valve gain, spool jam, supply pressure, torque
motor; on the EMA winding short, backlash, friction) change the kernel's parameter array
between short segments of the run (SEGMENT), the state carried from one segment to the
next: the compiled kernels are untouched and no Python loop runs per time step.

Sensor faults (bias, drift, noise) act in the feedback loop. The position transducer
reads XJ + e(t); the controller sees that reading, so the surface follows ComC - e(t),
and the record holds the reading. They are simulated by feeding the kernel ComC - e(t)
and recording XJ + e(t). The nominal transducer noise (`noise`, white, one value per
recorded sample, held between samples as a sampled sensor is) is part of e(t) in every
run.

Documented default severities (all chosen to be real degradations, none a total loss):

    EHSA leakage       CLK += 6.25e-12 m^3/(s*Pa)  (GP*CLK/GQ = 0.5: 3.75 l/min at 10 MPa)
    EHSA friction      FDJ += 1000 N, FSJ += 1500 N (2.5 % / 3.75 % of AJ*PSR = 40 kN)
    EHSA valve_gain    GQ, GP x (1 - 0.3)           (worn or silted metering edges)
    EHSA spool_jam     the spool stops where it is  (always a step; severity unused)
    EHSA supply        PSR x (1 - 0.3); GP with it, GQ with its square root (orifice flow)
    EHSA torque_motor  GM x (1 - 0.3)               (weakened magnets, coil damage)
    EMA  winding_short 20 % of the turns shorted: R, KE, GM x 0.8, L x 0.64
    EMA  backlash      BL += 0.1 mm (a rigid transmission becomes KT = 2e8 N/m)
    EMA  friction      FDJ += 1000 N, FSJ += 1500 N at the screw nut
    both sensor_bias   e += 50 um                   (a shifted transducer zero)
    both sensor_drift  e += 5 mm/s * (t - onset)    (always grows linearly)
    both sensor_noise  extra white noise of 10 um rms (a failing connector)
"""

import collections
import math
from dataclasses import dataclass, replace

import numpy as np

from ..base.records import Record
from ..errors import ParameterError
from ..models import signals
from ..simulation.simulate import FULL_MODELS, fastest_modes, inputs, steps
from ..simulation.stepsize import check

LAWS = ("step", "ramp", "exponential")
# Faults whose severity is a fraction lost: below 1 (a total loss is no longer a servo).
BOUNDS = {"valve_gain": 1.0, "supply": 1.0, "torque_motor": 1.0, "winding_short": 1.0}
SEGMENT = 5e-4  # [s] time over which a growing parameter is held constant
JAMMED_TSV = 1e12  # [s] a spool whose time constant is this long does not move in a run
WORN_KT = 2e8  # [N/m] transmission stiffness a backlash fault gives a rigid EMA


def level(law, t, onset, duration):
    """The fault level 0..1 at times `t` for a growth law."""
    t = np.asarray(t, dtype=float)
    if law == "step" or duration == 0.0:
        return np.where(t >= onset, 1.0, 0.0)
    x = np.clip((t - onset) / duration, 0.0, 1.0)  # 0 before the onset, 1 once grown
    return x if law == "ramp" else np.expm1(x) / np.expm1(1.0)  # exactly 1 when grown


@dataclass(frozen=True)
class Fault:
    """One fault: what it acts on, when it starts, how it grows, how severe it gets.

    kind: "param" (changes parameters) or "sensor" (adds to the transducer reading).
    """

    name: str
    model: str
    acts_on: tuple
    severity: float
    unit: str
    doc: str
    kind: str = "param"
    law: str = "ramp"
    onset: float = 0.1
    duration: float = 0.01

    def __post_init__(self):
        if self.law not in LAWS:
            raise ParameterError(f"fault {self.name}: law {self.law!r} is not allowed; "
                                 f"use one of {', '.join(LAWS)}")
        for key in ("onset", "duration"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f"fault {self.name}: {key} = {value!r} s is not allowed; "
                                     "use a finite time >= 0")
        # A sensor error may have either sign; a parameter fault grows a loss or a leak.
        low, high = (-math.inf, math.inf) if self.kind == "sensor" else (0.0, BOUNDS.get(
            self.name, math.inf))
        if not (math.isfinite(self.severity) and low <= self.severity < high):
            raise ParameterError(f"fault {self.name}: severity = {self.severity!r} is not "
                                 f"allowed; use a finite value in [{low:g}, {high:g})")

    def at(self, **changes):
        """A copy with another severity, onset, law or duration."""
        return replace(self, **changes)

    def level(self, t):
        return level(self.law, t, self.onset, self.duration)

    def apply(self, p, lev):
        """The parameter set `p` with this fault at level `lev` (0..1)."""
        return APPLY[self.name](p, lev * self.severity) if lev > 0.0 else p

    def error(self, t, rng_values):
        """The transducer error [m] this sensor fault adds at times `t`; `rng_values`
        are standard normal draws, one per time (used by the noise fault)."""
        lev = self.level(t)
        if self.name == "sensor_bias":
            return self.severity * lev
        if self.name == "sensor_drift":
            return self.severity * np.maximum(np.asarray(t) - self.onset, 0.0)
        return self.severity * lev * rng_values


def _leak(p, s):
    return p.replace(CLK=p.CLK + s)


def _friction(p, s):
    return p.replace(FSJ=p.FSJ + 1.5 * s, FDJ=p.FDJ + s)


def _valve_gain(p, s):
    return p.replace(GQ=p.GQ * (1.0 - s), GP=p.GP * (1.0 - s))


def _jam(p, s):
    # A first-order spool with an endless time constant keeps its position; the
    # second-order one loses its stiffness (WSV tiny) and its rate is zeroed at onset.
    return p.replace(TSV=JAMMED_TSV) if p.valve_order == 1 else p.replace(WSV=1e-9)


def _supply(p, s):
    return p.replace(PSR=p.PSR * (1.0 - s), GP=p.GP * (1.0 - s), GQ=p.GQ * math.sqrt(1.0 - s))


def _torque_motor(p, s):
    return p.replace(GM=p.GM * (1.0 - s))


def _winding(p, s):
    return p.replace(R=p.R * (1.0 - s), KE=p.KE * (1.0 - s), GM=p.GM * (1.0 - s),
                     L=p.L * (1.0 - s) ** 2)


def _backlash(p, s):
    kt = WORN_KT if math.isinf(p.KT) else p.KT
    return p.replace(KT=kt, BL=p.BL + s)


APPLY = {"leakage": _leak, "friction": _friction, "valve_gain": _valve_gain,
         "spool_jam": _jam, "supply": _supply, "torque_motor": _torque_motor,
         "winding_short": _winding, "backlash": _backlash, "ema_friction": _friction}


def _sensor(name, severity, unit, doc, law="step", duration=0.0):
    return {m: Fault(name, m, ("XJ reading",), severity, unit, doc, "sensor", law, 0.1, duration)
            for m in ("ehsa", "ema")}


def catalogue():
    """Every fault with its documented default: {(model, name): Fault}."""
    faults = [
        Fault("leakage", "ehsa", ("CLK",), 6.25e-12, "m^3/(s*Pa)",
              "internal leakage across the piston grows"),
        Fault("friction", "ehsa", ("FSJ", "FDJ"), 1000.0, "N",
              "seal friction grows: FDJ by the severity, FSJ by 1.5 times it"),
        Fault("valve_gain", "ehsa", ("GQ", "GP"), 0.3, "",
              "servovalve flow and pressure gains lose this fraction"),
        Fault("spool_jam", "ehsa", ("TSV",), 1.0, "",
              "the spool stops where it is (contamination lock)", law="step", duration=0.0),
        Fault("supply", "ehsa", ("PSR", "GP", "GQ"), 0.3, "",
              "supply pressure loses this fraction; GP follows it, GQ its square root"),
        Fault("torque_motor", "ehsa", ("GM",), 0.3, "",
              "servovalve torque-motor gain loses this fraction"),
        Fault("winding_short", "ema", ("R", "KE", "GM", "L"), 0.2, "",
              "this fraction of the winding turns is shorted"),
        Fault("backlash", "ema", ("BL", "KT"), 1e-4, "m", "transmission play grows"),
        Fault("ema_friction", "ema", ("FSJ", "FDJ"), 1000.0, "N",
              "screw and bearing friction grows: FDJ by the severity, FSJ by 1.5 times it"),
    ]
    out = {(f.model, f.name): f for f in faults}
    for name, sev, unit, doc, law in (
            ("sensor_bias", 5e-5, "m", "the transducer zero shifts", "step"),
            ("sensor_drift", 5e-3, "m/s", "the transducer zero drifts at this rate", "ramp"),
            ("sensor_noise", 1e-5, "m", "extra white transducer noise of this rms", "step")):
        for model, fault in _sensor(name, sev, unit, doc, law).items():
            out[(model, name)] = fault
    return out


def faults_for(model):
    """The default faults of one model ('ehsa' or 'ema'), by name."""
    return {name: f for (m, name), f in catalogue().items() if m == model}


# Severities relative to the actuator's own values (DESIGN §7.4), each the catalogue's
# default on the paper's servo: a leak passing, at supply pressure, LEAK_SHARE of the
# valve's full no-load flow GQ*XSM; friction of 2.5 % of the stall force AJ*PSR (EHSA)
# or 1/60 of GM*ISAT/TG (EMA); sensor errors and backlash in shares of the stroke XJM.
# The leak is not set from the null coefficient GQ/GP: with a datasheet's null pressure
# gain (30 % of supply per 1 % of current) GQ/GP is a valve's tiny null leakage, and
# half of it (0.006 L/min at 100 bar on a 20 L/min valve) changes nothing a monitor
# could see; the valve's flow capacity is what a worn seal's leak is measured against.
LEAK_SHARE = 0.4  # 6.25e-12 m^3/(s*Pa) x 200 bar = 7.5 of the paper valve's 18.75 L/min
RELATIVE = {
    "leakage": lambda p: LEAK_SHARE * p.GQ * p.XSM / p.PSR,
    "friction": lambda p: 0.025 * p.AJ * p.PSR,
    "ema_friction": lambda p: p.GM * p.ISAT / p.TG / 60.0,
    "backlash": lambda p: 2e-3 * p.XJM,
    "sensor_bias": lambda p: 1e-3 * p.XJM,
    "sensor_drift": lambda p: 0.1 * p.XJM,
    "sensor_noise": lambda p: 2e-4 * p.XJM,
}


def sized_for(params):
    """The faults of `params`' model with severities relative to its own values
    (RELATIVE); a fault whose reference is unbounded (XJM, PSR or ISAT inf) keeps the
    catalogue's."""
    out = {}
    for name, fault in faults_for(params.MODEL).items():
        rule = RELATIVE.get(name)
        value = rule(params) if rule else fault.severity
        out[name] = fault.at(severity=float(value)) if math.isfinite(value) and value > 0 \
            else fault
    return out


def get(model, name):
    table = faults_for(model)
    if name not in table:
        raise ParameterError(f"fault {name!r} is not known for the {model} model; "
                             f"use one of {', '.join(table)}")
    return table[name]


def run(params, fault=None, command=None, load=None, t_end=0.2, dt=1e-5, every=10,
        noise=1e-6, seed=0):
    """A run of the full model `params` with `fault` (or none), recorded as a Record
    of t, ComC, XJ (the transducer reading), FR every `every` steps of `dt`.

    noise: rms [m] of the nominal transducer noise; seed: of its random draws.
    The record's `truth` holds the true XJ and the model's other channels.
    """
    module = FULL_MODELS.get(type(params))
    if module is None:
        raise ParameterError(f"faults.run takes an EHSA or EMA set, not "
                             f"{type(params).__name__}")
    if fault is not None and fault.model != params.MODEL:
        raise ParameterError(f"fault {fault.name} is a fault of the {fault.model} model; "
                             f"it cannot act on the {params.MODEL} model")
    command = signals.parse(command if command is not None else signals.Zero(), "command")
    load = signals.parse(load if load is not None else signals.Zero(), "load")
    n = steps(t_end, dt)
    n -= n % every
    t, (u_right, u_mid, u_left) = _inputs(command, load, n, dt)
    comc = u_right[::every, 0].copy()
    error = _sensor_error(fault, t, dt, every, noise, seed)
    if error is not None:  # the controller acts on ComC - e: fresh arrays, not the cache's
        u_right, u_mid, u_left = (u.copy() for u in (u_right, u_mid, u_left))
        u_right[:, 0] -= error[0]
        u_mid[:, 0] -= error[1]
        u_left[:, 0] -= error[2]
        u_right[:, 1] -= error[3]
        u_mid[:, 1] -= error[4]
        u_left[:, 1] -= error[5]
    check(fastest_modes(module, params), dt, params.MODEL)
    out = np.empty((n // every + 1, len(module.CHANNELS)))
    counts = np.zeros(len(module.LIMITS), dtype=np.int64)
    # Runs without noise or sensor fault (the isolation bank's) share their unfaulted start.
    key = None if error is not None else (type(params), params.to_array().tobytes(),
                                          fingerprint(command), fingerprint(load), n, dt,
                                          every)
    _segments(module, params, fault, t, dt, every, u_right, u_mid, u_left, out, counts, key)
    names = [c[0] for c in module.CHANNELS]
    truth = {name: out[:, j] for j, name in enumerate(names)}
    keep = slice(None, None, every)
    measured = truth["XJ"] + (0.0 if error is None else error[0][keep])
    truth["ComC_loop"] = truth.pop("ComC")  # what the controller acted on: ComC - e
    truth["XJ_true"] = truth.pop("XJ")
    limits = {name: counts[j] / n for j, name in enumerate(module.LIMITS)}
    return Record(t[keep], comc, measured, truth["FR"], truth=truth, limits=limits)


_SAMPLED = collections.OrderedDict()  # (command, load, n, dt) fingerprints -> inputs
SAMPLED_KEPT = 4


def _inputs(command, load, n, dt):
    """(t, the kernel's inputs) on n steps of dt, read-only. Kept for the next runs: the
    isolation bank runs one record's command hundreds of times, and sampling it (a table
    searched at every step) costs several times the model run itself."""
    key = (fingerprint(command), fingerprint(load), n, dt)
    kept = _SAMPLED.get(key)
    if kept is None:
        t = np.arange(n + 1) * dt
        kept = (t, inputs(command, load, t))
        for u in (t, *kept[1]):
            u.flags.writeable = False
        _SAMPLED[key] = kept
        if len(_SAMPLED) > SAMPLED_KEPT:
            _SAMPLED.popitem(last=False)
    else:
        _SAMPLED.move_to_end(key)
    return kept


def fingerprint(signal):
    """A hashable value equal for signals that give the same samples: a table by its
    contents (its arrays could be changed in place between runs), the others as they
    are (frozen, compared by value)."""
    if isinstance(signal, signals.Table):
        return ("table", signal.t.tobytes(), signal.v.tobytes())
    if isinstance(signal, signals.Sum):
        return ("sum", tuple(fingerprint(p) for p in signal.parts))
    return signal


def _sensor_error(fault, t, dt, every, noise, seed):
    """The transducer error e and its rate, at each step's start, middle and end (left
    limit): six arrays, or None when there is none (no noise, no sensor fault). Noise
    is drawn once per recorded sample and held."""
    if noise == 0.0 and (fault is None or fault.kind != "sensor"):
        return None
    rng = np.random.default_rng(seed)
    samples = len(t) // every + 1
    draws = rng.standard_normal(samples)
    held = np.repeat(draws, every)[:len(t)]  # the value held over each step
    extra = rng.standard_normal(samples)
    held_extra = np.repeat(extra, every)[:len(t)]
    mid = 0.5 * (t[:-1] + t[1:])
    base = noise * held
    right = base.copy()
    midv = base[:-1].copy()
    left = np.concatenate([[base[0]], base[:-1]])  # just before t_k: step k-1's value
    rate = np.zeros(len(t))
    rate_mid = np.zeros(len(mid))
    if fault is not None and fault.kind == "sensor":
        right += fault.error(t, held_extra)
        midv += fault.error(mid, held_extra[:-1])
        left_t = np.nextafter(t, -np.inf)
        left += fault.error(left_t, np.concatenate([[held_extra[0]], held_extra[:-1]]))
        if fault.name == "sensor_drift":
            rate = np.where(t >= fault.onset, fault.severity, 0.0)
            rate_mid = np.where(mid >= fault.onset, fault.severity, 0.0)
    return right, midv, left, rate, rate_mid, np.concatenate([[rate[0]], rate[:-1]])


def _segments(module, params, fault, t, dt, every, u_right, u_mid, u_left, out, counts,
              key=None):
    """Run the kernel over stretches of constant parameters, carrying the state. With a
    `key` (the run's parameters and inputs) the stretch before the fault is taken from
    an earlier run of the same key if there is one (_nominal_start)."""
    n = len(t) - 1
    seg = max(every, round(SEGMENT / dt / every) * every)
    starts = np.arange(0, n, seg)
    if fault is None or fault.kind != "param":
        levels = np.zeros(len(starts))
    else:
        levels = fault.level(t[starts])
    x0 = module.initial_state(params).astype(float)
    begin = 0
    jammed = False
    for j in range(len(starts)):
        last = j + 1 == len(starts) or levels[j + 1] != levels[j]
        if not last:
            continue
        i0 = starts[begin]
        i1 = starts[j + 1] if j + 1 < len(starts) else n
        if begin == 0 and levels[j] == 0.0 and key is not None:
            _nominal_start(module, params, key, i1, dt, every, u_right, u_mid, u_left, x0,
                           out, counts)
            begin = j + 1
            continue
        p = fault.apply(params, levels[j]) if levels[j] > 0.0 else params
        if fault is not None and fault.name == "spool_jam" and levels[j] > 0 and not jammed:
            x0[1] = 0.0  # a jammed spool has no rate
            jammed = True
        module.run(p.to_array(), x0, dt, u_right[i0:i1 + 1], u_mid[i0:i1],
                   u_left[i0:i1 + 1], every, out[i0 // every:i1 // every + 1], counts)
        begin = j + 1


_STARTS = collections.OrderedDict()  # (run key, steps) -> (state, rows, limit counts)
STARTS_KEPT = 32


def _nominal_start(module, params, key, steps, dt, every, u_right, u_mid, u_left, x0, out,
                   counts):
    """The unfaulted first `steps` steps into `out`, `x0` and `counts`: run, or copied
    from the last runs of the same key. The isolation bank runs one record ~200 times
    with faults starting at a few instants; the stretch before them is the same."""
    rows = steps // every + 1
    kept = _STARTS.get((key, steps))
    if kept is None:
        added = np.zeros_like(counts)
        module.run(params.to_array(), x0, dt, u_right[:steps + 1], u_mid[:steps],
                   u_left[:steps + 1], every, out[:rows], added)
        kept = (x0.copy(), out[:rows].copy(), added)
        _STARTS[(key, steps)] = kept
        if len(_STARTS) > STARTS_KEPT:
            _STARTS.popitem(last=False)
    else:
        _STARTS.move_to_end((key, steps))
    x0[:] = kept[0]
    out[:rows] = kept[1]
    counts += kept[2]
