"""Response metrics of any Result, as a plain dict of floats (NaN where one does not
apply). The entry point is `of_result(result, kind=None, command=None)`. Keys and units:

    final              [m]    position (XJ, or x) at the end of the run
    steady_state_error [m]    command - position at the end
    rise_time          [s]    10 % to 90 % of the position's change      (kind "step")
    settling_time_2    [s]    from the input's start until the position  (kind "step")
    settling_time_5    [s]      stays within 2 % / 5 % of its change about its final value
    overshoot          [-]    peak beyond the final value / change,      (kind "step")
                              0.226 = 22.6 %
    ramp_lag           [m]    command - position at the end              (kind "ramp")
    ramp_lag_time      [s]    ramp_lag / the command's slope             (kind "ramp")
    peak_rate          [m/s]  max |surface rate| (DXJ, or v)
    peak_rate_use      [-]    peak_rate / the model's rate limit (EHSA: GQ·XSM/AJ;
                              EMA: the no-load speed at VSAT, see equivalence.rate_limit); 0 for the MSD
    peak_<S>, <S>_use  [unit of S], [-]  max |S| and its share of its limit, for the
                              limited signals the model has: EHSA Cor/CorM, XS/XSM,
                              PJ/PSR, XJ/XJM; EMA U/VSAT, I/ISAT, XJ/XJM; the MSD none.
                              An infinite limit gives a use of 0.

`kind` is "step" (a step of the command or of the load: the position's change is
measured), "ramp" (a command moving at a constant slope at the end) or None, which takes
"ramp" when the command still moves at the end and "step" otherwise. The step metrics
take the final sample as the settled value: the run must be long enough to settle.
Crossing times are interpolated between samples.
"""

import math

import numpy as np

from ..equivalence.derive import rate_limit
from ..errors import ParameterError

# Limited signal -> the parameter that limits it (taken when the model has both).
LIMIT_OF = {"Cor": "CorM", "XS": "XSM", "PJ": "PSR", "XJ": "XJM", "U": "VSAT", "I": "ISAT"}
STEP_KEYS = ("rise_time", "settling_time_2", "settling_time_5", "overshoot")
RAMP_KEYS = ("ramp_lag", "ramp_lag_time")
KINDS = ("step", "ramp")


def of_result(result, kind=None, command=None):
    """Metrics of `result` (see the module's table). `kind`: "step", "ramp" or None
    (decided by whether the command moves at the end). `command` (a Signal) gives the
    command's slope exactly; without it the slope is read from the command channel."""
    if kind not in (None, *KINDS):
        raise ParameterError(f"metrics kind = {kind!r} is not allowed; use one of "
                             f"{', '.join(KINDS)} (or None to decide from the command)")
    t, x = result.t, result.position
    cmd = result["ComC" if "ComC" in result.channels else "y"]
    rate = result["DXJ" if "DXJ" in result.channels else "v"]
    slope = _slope(t, cmd, command)
    kind = kind or ("ramp" if slope != 0.0 else "step")
    out = {"final": float(x[-1]), "steady_state_error": float(cmd[-1] - x[-1])}
    out.update(dict.fromkeys(STEP_KEYS + RAMP_KEYS, math.nan))
    if kind == "ramp":
        lag = float(cmd[-1] - x[-1])
        out.update(ramp_lag=lag, ramp_lag_time=lag / slope if slope != 0.0 else math.nan)
    else:
        start = _start(result, cmd)
        out.update(step_metrics(t[start:], x[start:]))
    peak = float(np.max(np.abs(rate)))
    out.update(peak_rate=peak, peak_rate_use=_use(peak, rate_limit(result.params)))
    out.update(limit_use(result))
    return out


# How each metric is shown in a table: (factor from SI, unit), by the metric's SI unit.
SHOWN_UNITS = {"m": (1e3, "mm"), "s": (1e3, "ms"), "m/s": (1e3, "mm/s"), "-": (100.0, "%"),
               "A": (1e3, "mA"), "Pa": (1e-6, "MPa"), "V": (1.0, "V")}
KEY_UNITS = {"final": "m", "steady_state_error": "m", "rise_time": "s", "settling_time_2": "s",
             "settling_time_5": "s", "overshoot": "-", "ramp_lag": "m", "ramp_lag_time": "s",
             "peak_rate": "m/s", "peak_rate_use": "-", "peak_XJ": "m", "peak_XS": "m",
             "peak_Cor": "A", "peak_PJ": "Pa", "peak_U": "V", "peak_I": "A"}


def unit_of(key):
    """The SI unit of a metric key ('-' for a ratio)."""
    return KEY_UNITS.get(key, "-" if key.endswith("_use") else "")


def table(columns, params=None):
    """Text lines of a table of metrics: one row per key, one column per run
    ({name: of_result dict}), each in its display unit (mm, ms, mm/s, %; a motor current
    in A). Keys that are NaN in every column are left out."""
    names = list(columns)
    keys = [k for k in next(iter(columns.values()))
            if any(math.isfinite(columns[n].get(k, math.nan)) for n in names)]
    head = f"{'metric':<20}" + "".join(f"{n:>14}" for n in names)
    lines = [head]
    for key in keys:
        factor, unit = SHOWN_UNITS.get(unit_of(key), (1.0, unit_of(key)))
        if key == "peak_I" and isinstance(params, _ema_type()):
            factor, unit = 1.0, "A"
        cells = "".join(_cell(columns[n].get(key, math.nan) * factor) for n in names)
        lines.append(f"{key + ' [' + unit + ']':<20}{cells}")
    return lines


def _cell(value):
    return f"{'-':>14}" if not math.isfinite(value) else f"{value:>14.5g}"


def _ema_type():
    from ..params import EMA

    return EMA


def keys(p):
    """The keys of_result gives for a run of parameter set `p`, in its order."""
    from ..models import msd
    from ..simulation.simulate import FULL_MODELS

    module = FULL_MODELS.get(type(p))
    channels = {name for name, _, _ in (module.CHANNELS if module else msd.CHANNELS)}
    limited = [name for name, limit in LIMIT_OF.items()
               if name in channels and hasattr(p, limit)]
    return ["final", "steady_state_error", *STEP_KEYS, *RAMP_KEYS, "peak_rate",
            "peak_rate_use", *(k for name in limited for k in (f"peak_{name}", f"{name}_use"))]


SAMPLES = 4000  # samples per run kept for of_batch (the crossing times are interpolated)


def of_batch(base, vary, command, load, t_end, dt, names, parallel=True):
    """{name: (("run",), values)}: the of_result metrics `names` of each run of a batch
    (servotwin.simulate_batch of `base` with `vary`), from its trajectory kept at about
    SAMPLES samples; one of_result per run."""
    from ..models import signals
    from ..simulation.batch import simulate_batch
    from ..simulation.results import Result
    from ..simulation.simulate import steps

    every = max(1, math.ceil(steps(t_end, dt) / SAMPLES))
    ds = simulate_batch(base, vary=vary, command=command, load=load, t_end=t_end, dt=dt,
                        keep="trajectory", every=every, parallel=parallel)
    cmd = signals.parse(command if command is not None else signals.Zero(), "command")
    runs = ds.sizes["run"]
    channels = [name for name in ds.data_vars if "time" in ds[name].dims]
    units = {name: ds[name].attrs.get("units", "") for name in channels}
    t = ds["time"].values
    out = {name: np.empty(runs) for name in names}
    for r in range(runs):  # one per run, not per step
        p = base.replace(**{k: float(v[r]) for k, v in vary.items()})
        result = Result(base.MODEL, p, t, {c: ds[c].values[r] for c in channels}, units)
        values = of_result(result, command=cmd)
        for name in names:
            out[name][r] = values[name]
    return {name: (("run",), values, {"units": unit_of(name) if unit_of(name) != "-" else "1"})
            for name, values in out.items()}


def step_metrics(t, x):
    """Rise time, settling times and overshoot of x(t) from x[0] to x[-1]."""
    change = x[-1] - x[0]
    if change == 0.0:
        return dict.fromkeys(STEP_KEYS, math.nan)
    u = (x - x[0]) / change  # 0 at the start, 1 at the end
    rise = _first(t, u, 0.9) - _first(t, u, 0.1)
    return {"rise_time": rise, "settling_time_2": _settling(t, u, 0.02),
            "settling_time_5": _settling(t, u, 0.05),
            "overshoot": max(0.0, float(np.max(u)) - 1.0)}


def limit_use(result):
    """peak_<S> and <S>_use for each limited signal of the result's model."""
    out = {}
    for name, limit in LIMIT_OF.items():
        if name in result.channels and hasattr(result.params, limit):
            peak = float(np.max(np.abs(result[name])))
            out[f"peak_{name}"] = peak
            out[f"{name}_use"] = _use(peak, getattr(result.params, limit))
    return out


def _use(peak, limit):
    return 0.0 if math.isinf(limit) else peak / limit


def _start(result, cmd):
    """The first sample at which an input (command or load) is non-zero."""
    load = result["FR" if "FR" in result.channels else "F"]
    active = np.flatnonzero((cmd != 0.0) | (load != 0.0))
    return int(active[0]) if active.size else 0


def _slope(t, cmd, command):
    if command is not None:
        return float(command.rate(t[-1:], left=True)[0])
    if len(t) < 3:
        return 0.0
    slope = (cmd[-1] - cmd[-2]) / (t[-1] - t[-2])
    scale = max(float(np.max(np.abs(cmd))), 1e-300) / (t[-1] - t[0])
    return float(slope) if abs(slope) > 1e-9 * scale else 0.0


def _first(t, u, level):
    """The first time u reaches `level`, interpolated."""
    k = int(np.argmax(u >= level))
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - u[k - 1]) / (u[k] - u[k - 1]) * (t[k] - t[k - 1]))


def _settling(t, u, band):
    """Time from t[0] after which |u - 1| stays within `band`, interpolated."""
    outside = np.flatnonzero(np.abs(u - 1.0) > band)
    if outside.size == 0:
        return 0.0
    k = int(outside[-1])
    e0, e1 = abs(u[k] - 1.0), abs(u[k + 1] - 1.0)
    return float(t[k] + (e0 - band) / (e0 - e1) * (t[k + 1] - t[k]) - t[0])
