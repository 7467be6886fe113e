"""simulate(): a model, a command and a load in, a Result out."""

import functools
import math

import numpy as np

from ..base import memory, numbers
from ..equivalence.derive import equivalent, slowest_decay
from ..errors import ParameterError, ResultError, SignalError, StepSizeError
from ..models import ehsa as ehsa_model
from ..models import ema as ema_model
from ..models import msd as msd_model
from ..models import signals
from ..params import EHSA, EMA, MSD
from . import initial, stepsize
from .results import Result

DEFAULT_T_END = 0.05  # [s] the paper's cases, and the shortest default run
SETTLE_SPANS = 7.5  # a default run lasts this many slowest time constants: exp(-7.5) = 0.06 %
SIZED_MAX_STEPS = 1_000_000  # and at most this many steps (10 s at the default dt)
DEFAULT_DT = 1e-5  # [s] 5 steps per servovalve time constant of the default EHSA
MAX_STEPS = 50_000_000  # beyond this a run would not fit in memory as a trajectory

# The full models: parameter set type -> kernel module
FULL_MODELS = {EHSA: ehsa_model, EMA: ema_model}


def sized_t_end(params, dt=DEFAULT_DT):
    """The default duration [s] for `params`: SETTLE_SPANS time constants of its
    equivalent's slowest mode, so that a step settles well inside the run (0.05 s, the
    paper's, for its servo; 0.54 s for a 60 Hz-valve rudder EHSA), at least
    DEFAULT_T_END and at most SIZED_MAX_STEPS steps of `dt`. A set with no finite
    equivalent, or no spring to settle on, runs DEFAULT_T_END."""
    try:
        rate = slowest_decay(equivalent(params).msd)
    except (ParameterError, TypeError):  # the run's own checks then say what is wrong
        return DEFAULT_T_END
    if not (math.isfinite(rate) and rate > 0):
        return DEFAULT_T_END
    return min(max(DEFAULT_T_END, SETTLE_SPANS / rate), max(DEFAULT_T_END, SIZED_MAX_STEPS * dt))


def sized(params, t_end, dt):
    """`t_end` as given, or (None) sized_t_end of `params` at the step `dt` (checked)."""
    return sized_t_end(params, grid(DEFAULT_T_END, dt)[1]) if t_end is None else t_end


def steps(t_end, dt):
    """The number of steps of `dt` that cover `t_end`, both validated."""
    return grid(t_end, dt)[0]


def grid(t_end, dt):
    """(n, dt): the n whole steps of dt that end at t_end or, when dt does not divide
    t_end (to 1e-6 of a step), at the last step before it: a run never goes past t_end."""
    for name, value in (("t_end", t_end), ("dt", dt)):
        x = numbers.real(name, value, "s", error=StepSizeError, finite=False)
        if not math.isfinite(x) or x <= 0:
            raise StepSizeError(f"{name} = {value!r} s is not allowed; use a positive time")
    t_end, dt = float(t_end), float(dt)
    if dt > t_end:
        raise StepSizeError(f"dt = {dt:g} s is longer than t_end = {t_end:g} s")
    ratio = t_end / dt
    if not ratio <= MAX_STEPS:  # also an infinite ratio (1e300 / 1e-300)
        shown = f"{math.ceil(ratio - 1e-9)}" if math.isfinite(ratio) else f"{ratio:g}"
        raise StepSizeError(f"t_end/dt = {shown} steps is more than {MAX_STEPS}; "
                            "raise dt or shorten t_end")
    return max(1, math.floor(ratio + 1e-6)), dt


def every_of(every, n):
    """`every` checked against the run's `n` steps: at most n, so t_end is kept too."""
    return numbers.whole("every", every, 1, max(n, 1), error=StepSizeError)


def check_memory(n, every, channels, what):
    """Refuse, before anything is sampled, a run whose arrays would not fit."""
    memory.check(memory.estimate(n, n // every + 1, channels), what,
                 "raise dt, shorten t_end or keep fewer samples with every")


def check_finite(result):
    """Refuse a run whose channels are not all finite: a number that is not one is
    never written or printed."""
    for name, values in result.channels.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            i = bad[0]
            suspects = ", ".join([*result.params.far_from_default(), "the command and load"])
            raise ResultError(f"{result.model}: the run is not finite from t = "
                              f"{result.t[i]:.6g} s ({name} = {values[i]}): the inputs are "
                              f"beyond what the model can compute; look at {suspects}")
    return result


def inputs(command, load, t):
    """(command, rate, load) sampled as right limits, at step midpoints, and as left
    limits: each an array of shape (len, 3)."""
    mid = 0.5 * (t[:-1] + t[1:])
    return _stack(command, load, t, False), _stack(command, load, mid, False), \
        _stack(command, load, t, True)


def _stack(command, load, times, left):
    """(command, rate, load) at `times` as one (len, 3) array; a Zero signal costs nothing."""
    u = np.zeros((len(times), 3))
    parts = ((command, command.value, "command"), (command, command.rate, "command rate"),
             (load, load.value, "load"))
    with np.errstate(all="ignore"):  # judged below, once, by what it gives
        for j, (signal, sample, option) in enumerate(parts):
            if isinstance(signal, signals.Zero):
                continue
            u[:, j] = sample(times, left)
            if not np.isfinite(u[:, j]).all():
                bad = np.flatnonzero(~np.isfinite(u[:, j]))
                raise SignalError(f"{option}: {signal!r} is not finite from t = "
                                  f"{times[bad[0]]:g} s on; its amounts or frequencies are "
                                  "beyond the float range")
    return u


def simulate(params, command=None, load=None, t_end=None, dt=DEFAULT_DT, every=1,
             x0=None):
    """Simulate `params` (an EHSA, EMA or MSD set); returns a Result.

    command: position command ComC [m]; load: external load FR [N], positive opposing
    positive motion (the MSD sees F = -FR). Each is a Signal (``st.step("0.9 mm")``), a
    text (``"step:0.9mm"``, ``"sine:1mm,5Hz"``), a pair of arrays (t [s], values in SI),
    a pandas Series indexed by time [s], or a function of an array of times.
    t_end, dt: duration and time step [s] (t_end None: sized_t_end, the run in which
    the actuator's equivalent settles); every: keep every n-th sample.
    x0: the initial state. None starts at rest at zero; a dict sets states by name, SI
    or text with a unit (EHSA XS, VS, PJ, XJ, DXJ; EMA I, XM, VM, XJ, DXJ; MSD x, v;
    those not given start at rest, a rigid rotor with the surface), e.g.
    ``{"XJ": "2 mm", "DXJ": "10 mm/s"}``; ``"trim"`` starts where the model settles with
    the command held at its value just before t = 0 and the load at its value at t = 0
    (a constant load: the run starts in equilibrium under it).
    """
    command = signals.check_stroke(signals.parse(command if command is not None
                                                 else signals.Zero(), "command"))
    load = signals.parse(load if load is not None else signals.Zero(), "load")
    numbers.whole("every", every, 1, error=StepSizeError)
    n, dt = grid(sized(params, t_end, dt), dt)
    every = every_of(every, n)
    module = FULL_MODELS.get(type(params))
    if module is None and not isinstance(params, MSD):
        raise TypeError(f"simulate() takes an EHSA, EMA or MSD parameter set, not "
                        f"{type(params).__name__}")
    channels = len(msd_model.CHANNELS if module is None else module.CHANNELS)
    check_memory(n, every, channels, f"t_end/dt = {n} steps keeping every {every}")
    if module is None:
        result, finite = _msd(params, command, load, n, dt, every, x0)
        return result if finite else check_finite(result)
    t = np.arange(n + 1) * dt
    u_right, u_mid, u_left = inputs(command, load, t)
    return check_finite(_full(module, params, t, dt, u_right, u_mid, u_left, every, x0))


def _msd(p, command, load, n, dt, every, x0):
    """(Result, whether the core saw every value finite) of the exact stepping, the
    signals sampled inside the core (no midpoints needed); a signal the core does not
    know is sampled here, and its run is not yet judged finite."""
    if isinstance(x0, str) and x0 == "trim":
        zero = np.zeros(1)
        x0 = initial.msd_trim(p, float(command.value(zero, True)[0]),
                              -float(load.value(zero)[0]))
    else:
        x0 = initial.from_names(p, initial.MSD_STATES, {} if x0 is None else x0)
    done = msd_model.simulate(p, dt, n, every, command, load, x0)
    if done is None:
        t = np.arange(n + 1) * dt
        u_right, u_left = _stack(command, load, t, False), _stack(command, load, t, True)
        state = msd_model.run(p, dt, u_right, u_left, x0)
        keep = slice(None, None, every)
        done = {"t": t[keep], "y": u_right[keep, 0], "F": -u_right[keep, 2],
                "x": state[keep, 0], "v": state[keep, 1]}, False
    channels, finite = done
    return Result("msd", p, channels.pop("t"), channels, dict(_MSD_UNITS)), finite


_MSD_UNITS = {name: unit for name, unit, _ in msd_model.CHANNELS}


def _full(module, p, t, dt, u_right, u_mid, u_left, every, x0):
    P = p.to_array()
    stepsize.check(fastest_modes(module, p), dt, p.MODEL)
    if isinstance(x0, str) and x0 == "trim":
        state = initial.full_trim(module, p, P, dt, u_left[0, 0], u_right[0, 2], MAX_STEPS)
    else:
        state = initial.from_names(p, module.STATES, {} if x0 is None else x0)
    n = len(t) - 1
    out = np.empty((n // every + 1, len(module.CHANNELS)))
    counts = np.zeros(len(module.LIMITS), dtype=np.int64)
    module.run(P, state, dt, u_right, u_mid, u_left, every, out, counts)
    channels = {name: out[:, j] for j, (name, _, _) in enumerate(module.CHANNELS)}
    units = {name: unit for name, unit, _ in module.CHANNELS}
    limits = {name: counts[j] / n for j, name in enumerate(module.LIMITS)}
    return Result(p.MODEL, p, t[::every], channels, units, limits)


@functools.lru_cache(maxsize=256)
def fastest_modes(module, p):
    """Eigenvalues of the full model linearised about rest, friction left out (kept per
    parameter set: a sweep or a loop over commands asks again for the same set)."""
    P = p.replace(FSJ=0.0, FDJ=0.0).to_array()
    x0 = module.initial_state(p)

    def rates(x):
        return module.rates(*x, 0.0, 0.0, 0.0, P, False, 0.0)[:len(x0)]

    try:
        jac = stepsize.jacobian(rates, x0, module.STATE_SCALES)
    except ArithmeticError:  # a coefficient divided by a parameter that is ~0
        jac = np.full((len(x0), len(x0)), np.nan)
    if not np.all(np.isfinite(jac)):
        suspects = ", ".join(p.far_from_default()) or "none far from the defaults"
        raise ParameterError(f"{p.MODEL}: the model linearised at rest is not finite with "
                             f"these parameters; look at {suspects}")
    return np.linalg.eigvals(jac)
