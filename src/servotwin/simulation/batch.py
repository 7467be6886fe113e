"""simulate_batch(): many parameter sets (and commands) in one compiled, multi-core call.

    ds = st.simulate_batch(st.EHSA.default(), vary={"GAP": np.geomspace(1, 100, 50)},
                           command="step:0.9mm", keep="metrics")

The result is an xarray.Dataset with dimensions (run, time): the channels (trajectory),
their values at t_end (final) or the metrics reduced inside the kernel (metrics), the
fraction of steps each run spent at each limit, and the varied parameters as
coordinates along `run` (SI). Its attrs carry the model, the base parameter set (TOML),
the servotwin version, t_end, dt and the signals.
"""

import dataclasses
import math
import types
from collections.abc import Sequence

import numpy as np

from .. import __version__
from ..base import memory, numbers
from ..base.units import from_si, to_si
from ..equivalence.derive import RULES
from ..errors import ParameterError, ResultError, SignalError
from ..models import ehsa, ema, full_batch, msd_batch, signals
from ..models import msd as msd_model
from ..params import EHSA, EMA, MSD, slips
from ..params.base import ParamSet, _shortest
from ..params.effect import inactive, refuse_inactive
from ..params.msd import COEFFICIENTS
from . import stepsize
from .simulate import DEFAULT_DT, every_of, fastest_modes, grid, inputs, sized

KEEPS = ("trajectory", "final", "metrics")
GUARDED_RUNS = 64  # above this many runs the step-size guard checks the extreme ones only
# The full models: parameter set type -> (single-run kernel module, batch kernel code)
FULL_MODELS = {EHSA: (ehsa, full_batch.EHSA), EMA: (ema, full_batch.EMA)}


def simulate_batch(params, vary=None, command=None, load=None, t_end=None,
                   dt=DEFAULT_DT, keep="trajectory", every=1, parallel=True):
    """Simulate many runs from rest in one compiled call.

    params: a list of parameter sets of one model (EHSA, EMA or MSD), or one set with `vary`,
        a dict {name: array of values, one per run} (SI floats or text with units).
    command, load: one signal for every run, in any form st.simulate takes (a Signal,
        a text such as "step:0.9mm", a (t, values) pair, a pandas Series indexed by
        time, a function of an array of times); or a list of them, one per run. A list
        is always one signal per run; a tuple is always one signal (a (t, values) pair).
    t_end: the runs' duration [s]; None sizes it to the (first) set, as simulate does.
    keep: "trajectory" (every `every`-th sample), "final" (the channels at t_end) or
        "metrics" (final, peak, t_peak, overshoot and, for a full model, max_diff and
        max_rel_diff against its equivalent mass-spring-damper).
    parallel: False steps the runs on one thread with the GIL released, for callers that
        bring their own parallelism (Dask workers).
    """
    if keep not in KEEPS:
        raise ParameterError(f"keep = {keep!r} is not allowed; use one of {', '.join(KEEPS)}")
    numbers.whole("every", every, 1)
    runs = _runs(params, vary)
    first = params[0] if isinstance(params, Sequence) and len(params) else params
    t_end = sized(first, t_end, dt)
    n, dt = grid(t_end, dt)
    if keep == "trajectory":
        every = every_of(every, n)
    check_memory(params, runs, n, every, keep, command, load)
    base, P, coords = parameter_arrays(params, vary)
    with slips.named(base):
        return _simulate(base, P, coords, command, load, t_end, n, dt, keep, every, parallel)


def _simulate(base, P, coords, command, load, t_end, n, dt, keep, every, parallel):
    runs = P.shape[0]
    t = np.arange(n + 1) * dt
    cmds = _signals(command, "command", runs)
    loads = _signals(load, "load", runs)
    u_right, u_mid, u_left = _sampled(cmds, loads, t)
    stride = every if keep == "trajectory" else 0
    if isinstance(base, MSD):
        data = _msd(P, dt, u_right, u_left, stride, parallel, keep)
    elif type(base) in FULL_MODELS:
        _guard(base, P, coords, dt)
        data = _full(base, P, dt, u_right, u_mid, u_left, stride, parallel, keep, n)
    else:
        raise TypeError(f"simulate_batch() takes EHSA, EMA or MSD parameter sets, not "
                        f"{type(base).__name__}")
    _check_finite(base, data, coords)
    attrs = {"model": base.MODEL, "servotwin_version": __version__, "params": base.to_toml(),
             "t_end": float(t_end), "dt": float(dt), "keep": keep,
             "command": _describe(cmds), "load": _describe(loads)}
    return _dataset(base, data, coords, t[::every] if keep == "trajectory" else None, attrs)


def _runs(params, vary):
    """How many runs `params` and `vary` ask for, before any array is made."""
    if isinstance(vary, dict) and vary:
        return max(len(v) if hasattr(v, "__len__") else 1 for v in vary.values())
    return len(params) if isinstance(params, Sequence) else 1


def check_memory(params, runs, n, every, keep, command=None, load=None):
    """Refuse a batch whose arrays (inputs per distinct signal, trajectories, the
    parameters and metrics per run) would not fit, before any of them is made."""
    base = params if isinstance(params, ParamSet) else \
        params[0] if isinstance(params, Sequence) and params else None
    if not isinstance(base, (EHSA, EMA, MSD)):
        return  # parameter_arrays says what is wrong with `params`
    channels = len(_channels(base))
    kept = n // every + 1 if keep == "trajectory" else 1
    distinct = max(len(s) if isinstance(s, list) else 1 for s in (command, load))
    need = memory.estimate(n, kept, channels, signals=distinct, runs=runs,
                           per_run=len(base.names()) + 2 * channels)
    memory.check(need, f"{runs} runs of {n} steps (keep={keep!r})",
                 "run fewer at a time, keep='metrics', raise dt or shorten t_end")


def _check_finite(base, data, coords):
    """Refuse a batch with a run that is not finite, naming the first such run."""
    names = [k for k in ("final", "peak", "max_diff") if k in data] or \
        [name for name, _, _ in _channels(base)]
    for name in names:
        values = np.asarray(data[name][1])
        bad = ~np.isfinite(values.reshape(values.shape[0], -1)).all(axis=1)
        if bad.any():
            r = int(np.argmax(bad))
            where = ", ".join(f"{k} = {v[r]:g}" for k, v in coords.items()) or "the base set"
            raise ResultError(f"{base.MODEL}: run {r} ({where}) is not finite ({name}); its "
                              "inputs are beyond what the model can compute")


def metric_names(base):
    """The names of the metrics (and limit fractions) a batch of `base`'s model keeps."""
    if isinstance(base, MSD):
        return list(msd_batch.METRICS)
    module = FULL_MODELS[type(base)][0]
    return [*full_batch.METRICS, *(f"limit_{name}" for name in module.LIMITS)]


# parameter sets ---------------------------------------------------------------------
def parameter_arrays(params, vary=None):
    """(base set, P [runs x parameters] in the kernels' order, {name: values} of the
    parameters that differ between runs)."""
    if isinstance(params, ParamSet):
        return _from_vary(params, vary or {})
    if vary is not None:
        raise ParameterError("vary: give either a list of parameter sets or one set with "
                             "vary, not both")
    if not isinstance(params, Sequence) or not params or not all(
            isinstance(p, ParamSet) for p in params):
        raise ParameterError("params: expected a parameter set or a non-empty list of them")
    kinds = {type(p) for p in params}
    if len(kinds) > 1:
        raise ParameterError(f"params: all sets of one batch must be of one model, got "
                             f"{', '.join(sorted(k.MODEL for k in kinds))}")
    base = params[0]
    P = np.array([p.to_array() for p in params])
    coords = {name: np.array([getattr(p, name) for p in params])
              for j, name in enumerate(base.names()) if np.any(P[:, j] != P[0, j])}
    for name in coords:
        rules = [inactive(p, name, coords) for p in params]
        if all(rules):
            raise ParameterError(f"params: {name} differs between the sets but has no effect "
                                 f"{rules[0].why} in any of them, so the runs would be the "
                                 f"same; {rules[0].instead}")
    return base, P, coords


def _from_vary(base, vary):
    cls = type(base)
    names = base.names()
    values = {}
    for name, given in vary.items():
        spec = cls.spec(name)
        if spec.choices is not None:
            raise ParameterError(f"vary {name!r}: a switch cannot be varied as an array; "
                                 "pass a list of parameter sets instead")
        values[name] = _si_array(cls, name, given)
    refuse_inactive(base, list(values), "vary")
    lengths = {len(v) for v in values.values()}
    if len(lengths) > 1:
        raise ParameterError(f"vary: the arrays have different lengths "
                             f"{', '.join(f'{k}={len(v)}' for k, v in values.items())}; "
                             "give one value per run for each")
    runs = lengths.pop() if lengths else 1
    P = np.tile(base.to_array(), (runs, 1))
    for name, v in values.items():
        P[:, names.index(name)] = v
    _check_relations(base, values, runs)
    return base, P, values


def _si_array(cls, name, given):
    spec = cls.spec(name)
    items = np.atleast_1d(np.asarray(given, dtype=object))
    if items.ndim != 1 or len(items) == 0:
        raise ParameterError(f"vary {name!r}: expected a non-empty 1-D array of values")
    bare = all(isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)
               for x in items)
    if all(type(x) in (float, np.float64) for x in items):
        v = items.astype(float)
    else:  # text with units, other number types: one by one; ranges are checked below
        v = np.array([to_si(f"vary {name}", x, spec.unit, finite=False) for x in items])
    bad = np.isnan(v) | (np.isinf(v) & ~((v > 0) & spec.allow_inf))
    bad |= (v <= spec.lo) if spec.lo_open else (v < spec.lo)
    bad |= (v > spec.hi) & ~np.isinf(v)
    if bad.any():
        first = v[np.argmax(bad)]
        shown = spec.display or spec.unit
        slip = ""
        if bare and spec.display != spec.unit and math.isfinite(first):
            slip = "; " + slips.slip_text(name, _shortest(first), spec.unit, spec.display)
        raise ParameterError(f"vary {name}: {int(bad.sum())} value(s) outside the allowed "
                             f"range, e.g. {from_si(first, spec.unit, shown):g} {shown}; "
                             f"use {spec.allowed()}{slip}")
    return v


def _check_relations(base, values, runs):
    """The model's cross-parameter rules (e.g. FDJ <= FSJ), run by run."""
    cls = type(base)
    if cls._check_relations is ParamSet._check_relations or not values:
        return
    fixed = base.as_dict()
    for r in range(runs):
        row = types.SimpleNamespace(**{**fixed, **{k: float(v[r]) for k, v in values.items()}})
        try:
            cls._check_relations(row)
        except ParameterError as exc:
            raise ParameterError(f"vary, run {r}: {exc}") from None


def _guard(base, P, coords, dt):
    """The step-size guard on every run of a small batch, else on the runs at the
    extremes of each varied parameter (where the fastest mode is fastest)."""
    runs = P.shape[0]
    if runs <= GUARDED_RUNS:
        picks = range(runs)
    else:
        picks = sorted({0, *(int(i) for v in coords.values()
                             for i in (np.argmin(v), np.argmax(v)))})
    module = FULL_MODELS[type(base)][0]
    row = _decoder(base)
    for r in picks:
        # SI values of the batch, not a user's: no bare-number hints, no warnings
        run = dataclasses.replace(base, **row(P[r]))
        stepsize.check(fastest_modes(module, run), dt, base.MODEL)


def _decoder(base):
    """A function from one run's parameter array to {name: value}, switches decoded."""
    names = base.names()
    choices = {name: base.spec(name).choices for name in names
               if base.spec(name).choices is not None}

    def row(values):
        out = dict(zip(names, values.tolist()))
        for name, options in choices.items():
            out[name] = options[int(out[name])]
        return out

    return row


# signals -----------------------------------------------------------------------------
def _signals(given, role, runs):
    """The signals of `role` ("command" or "load"): one for every run, or (a list) one
    per run, each named by its place in an error ("command[3]: ...")."""
    if isinstance(given, list):
        _refuse_pair_as_list(given, role)
        if len(given) != runs:
            raise SignalError(f"{role}: a list of {len(given)} signals for {runs} runs; a "
                              "list gives one signal per run: give one signal for all, or "
                              f"a list of {runs}")
        named = [(s, f"{role}[{r}]") for r, s in enumerate(given)]
    elif isinstance(given, tuple) and len(given) != 2:
        raise SignalError(f"{role}: a tuple of {len(given)} items is no signal; a tuple is "
                          "one (t, values) pair: give a list for one signal per run")
    else:
        named = [(given if given is not None else signals.Zero(), role)]
    parsed = [signals.parse(s, role, name) for s, name in named]
    if role == "command":
        for s, (_, name) in zip(parsed, named):
            signals.check_stroke(s, name)
    return parsed


def _refuse_pair_as_list(given, role):
    """[t, values] as a list is one signal to st.simulate, but a list here is one signal
    per run: refuse two arrays of numbers rather than read them as two commands."""
    if len(given) == 2 and all(_numbers(x) for x in given):
        raise SignalError(f"{role}: a list of two arrays is read as one {role} per run, and "
                          f"an array is no {role}; give one (t, values) pair for every run "
                          "as a tuple, or a list of (t, values) tuples, one per run")


def _numbers(x):
    """Whether `x` is a 1-D numpy array, list or tuple of numbers: values without their
    times (a Series carries its times in its index: it is a signal)."""
    if isinstance(x, np.ndarray):
        return x.ndim == 1 and x.size > 0 and x.dtype.kind in "biuf"
    return isinstance(x, (list, tuple)) and len(x) > 0 and all(map(numbers.is_number, x))


def _sampled(cmds, loads, t):
    """(u_right, u_mid, u_left), each (1 or runs, samples, 3) of (ComC, dComC, FR)."""
    count = max(len(cmds), len(loads))
    sampled = [inputs(cmds[min(r, len(cmds) - 1)], loads[min(r, len(loads) - 1)], t)
               for r in range(count)]
    return tuple(np.ascontiguousarray(np.stack([s[i] for s in sampled])) for i in range(3))


def _describe(sigs):
    return repr(sigs[0]) if len(sigs) == 1 else f"{len(sigs)} signals, one per run"


# kernels -----------------------------------------------------------------------------
def _msd(P, dt, u_right, u_left, stride, parallel, keep):
    runs = P.shape[0]
    cols = [MSD.names().index(name) for name in COEFFICIENTS]
    G = msd_batch.coefficients(*(P[:, j] for j in cols), dt, parallel)
    samples = (u_right.shape[1] - 1) // stride + 1 if stride else 0
    traj = np.empty((runs, samples, 2))
    final = np.empty((runs, 2))
    metrics = np.empty((runs, len(msd_batch.METRICS)))
    msd_batch.run(G, dt, u_right, u_left, max(stride, 1), traj, final, metrics, parallel)
    force = {"y": u_right[:, :, 0], "F": -u_right[:, :, 2]}
    if keep == "trajectory":
        states = {"x": traj[:, :, 0], "v": traj[:, :, 1]}
        return {name: (("run", "time"), states[name] if name in states else
                       np.broadcast_to(force[name][:, ::stride], (runs, samples)))
                for name, _, _ in msd_model.CHANNELS}
    if keep == "final":
        ends = {"x": final[:, 0], "v": final[:, 1], "y": np.broadcast_to(force["y"][:, -1], runs),
                "F": np.broadcast_to(force["F"][:, -1], runs)}
        return {name: (("run",), ends[name]) for name, _, _ in msd_model.CHANNELS}
    return {name: (("run",), metrics[:, j]) for j, name in enumerate(msd_batch.METRICS)}


def _full(base, P, dt, u_right, u_mid, u_left, stride, parallel, keep, n):
    module, code = FULL_MODELS[type(base)]
    runs = P.shape[0]
    G = msd_batch.coefficients(*equivalent_coefficients(base, P), dt, parallel)
    X0 = np.tile(module.initial_state(base), (runs, 1))
    samples = n // stride + 1 if stride else 0
    channels = [name for name, _, _ in module.CHANNELS]
    traj = np.empty((runs, samples, len(channels)))
    final = np.empty((runs, len(channels)))
    counts = np.zeros((runs, len(module.LIMITS)), dtype=np.int64)
    metrics = np.empty((runs, len(full_batch.METRICS)))
    full_batch.run(code, P, X0, G, dt, u_right, u_mid, u_left, max(stride, 1), traj, final,
                   counts, metrics, parallel)
    if keep == "trajectory":
        data = {name: (("run", "time"), traj[:, :, j]) for j, name in enumerate(channels)}
    elif keep == "final":
        data = {name: (("run",), final[:, j]) for j, name in enumerate(channels)}
    else:
        data = {name: (("run",), metrics[:, j]) for j, name in enumerate(full_batch.METRICS)}
    for j, name in enumerate(module.LIMITS):
        data[f"limit_{name}"] = (("run",), counts[:, j] / n)
    return data


def equivalent_coefficients(base, P):
    """(M, Kass, Krel, Crel, Cass), each an array over the runs, of the equivalents of a
    full model's runs P (runs x parameters): equivalence's own rule (paper eqs. 4-10),
    evaluated once per distinct parameter set."""
    rule, row = RULES[type(base)], _decoder(base)
    unique, which = np.unique(P, axis=0, return_inverse=True)
    out = np.empty((5, len(unique)))
    for u, values in enumerate(unique):
        msd = rule(types.SimpleNamespace(**row(values)))[0]
        out[:, u] = [getattr(msd, name) for name in COEFFICIENTS]
    return tuple(np.ascontiguousarray(c[which.ravel()]) for c in out)


# the result --------------------------------------------------------------------------
UNITS = {"final": "m", "peak": "m", "t_peak": "s", "overshoot": "1", "max_diff": "m",
         "max_rel_diff": "1"}


def _dataset(base, data, coords, time, attrs):
    import xarray as xr

    units = {name: unit for name, unit, _ in _channels(base)}
    units.update(UNITS)
    ds = xr.Dataset(data, attrs=attrs)
    for name in ds.data_vars:
        ds[name].attrs["units"] = "1" if name.startswith("limit_") else units.get(name, "")
    ds = ds.assign_coords(run=np.arange(ds.sizes["run"]))
    if time is not None:
        ds = ds.assign_coords(time=("time", time, {"units": "s"}))
    for name, values in coords.items():
        spec = base.spec(name)
        ds = ds.assign_coords({name: ("run", np.asarray(values),
                                      {"units": spec.unit, "description": spec.doc})})
    return ds


def _channels(base):
    return msd_model.CHANNELS if isinstance(base, MSD) else FULL_MODELS[type(base)][0].CHANNELS

