"""Command and load signals: step, ramp, sine, chirp, tables, and sums of them.

A signal is a function of time with an analytic rate. The solvers sample it on their
grid as right limits (value just after t) and left limits (just before), so a step at a
grid point is seen exactly, and the rate excludes the Dirac of a jump (the jump itself
is the difference of the two limits).

Amounts are SI floats or text with a unit (``"0.9 mm"``, ``"8 kN"``); a bare number is
SI. A command is a position [m], a load a force [N].
"""

import functools
import math
import re
from dataclasses import dataclass

import numpy as np

from ..base import numbers, units
from ..base.csvfile import read_rows
from ..base.records import MAX_POSITION
from ..errors import InputFileError, SignalError

# What each role's amounts are measured in: (value, rate)
ROLES = {"command": ("m", "m/s"), "load": ("N", "N/s")}
FORMS = "step:AMP[@T0], ramp:SLOPE[@T0], sine:AMP,FREQ[@T0], chirp:AMP,F0,F1[,T1][@T0], csv:PATH"


class Signal:
    """Base of all signals. `unit` is the SI unit of the value, None when given bare."""

    unit = None

    def value(self, t, left=False):
        raise TypeError(f"{type(self).__name__} gives no value")

    def rate(self, t, left=False):
        raise TypeError(f"{type(self).__name__} gives no rate")

    def __add__(self, other):
        return Sum((self, other))


def _active(t, t0, left):
    return t > t0 if left else t >= t0


@dataclass(frozen=True)
class Zero(Signal):
    def value(self, t, left=False):
        return np.zeros_like(t, dtype=float)

    rate = value


@dataclass(frozen=True)
class Step(Signal):
    """A step of height `amp` at `t0`."""

    amp: float
    t0: float = 0.0
    unit: str | None = None

    def value(self, t, left=False):
        return np.where(_active(t, self.t0, left), self.amp, 0.0)

    def rate(self, t, left=False):
        return np.zeros_like(t, dtype=float)


@dataclass(frozen=True)
class Ramp(Signal):
    """A ramp of slope `slope` from `t0`."""

    slope: float
    t0: float = 0.0
    unit: str | None = None

    def value(self, t, left=False):
        return self.slope * np.maximum(t - self.t0, 0.0)

    def rate(self, t, left=False):
        return np.where(_active(t, self.t0, left), self.slope, 0.0)


@dataclass(frozen=True)
class Sine(Signal):
    """amp·sin(2π·freq·(t − t0)) from `t0`."""

    amp: float
    freq: float
    t0: float = 0.0
    unit: str | None = None

    def value(self, t, left=False):
        w = 2.0 * math.pi * self.freq
        return np.where(_active(t, self.t0, left), self.amp * np.sin(w * (t - self.t0)), 0.0)

    def rate(self, t, left=False):
        w = 2.0 * math.pi * self.freq
        return np.where(_active(t, self.t0, left), self.amp * w * np.cos(w * (t - self.t0)), 0.0)


@dataclass(frozen=True)
class Chirp(Signal):
    """A linear sweep amp·sin(φ(t)) from `f0` at `t0` to `f1` at `t1` [Hz]; it holds `f1`
    after `t1`. With `t1` None the sweep spans the run."""

    amp: float
    f0: float
    f1: float
    t1: float | None = None
    t0: float = 0.0
    unit: str | None = None

    def _phase(self, t):
        t1 = float(t[-1]) if self.t1 is None else self.t1
        span = max(t1 - self.t0, 1e-300)
        k = (self.f1 - self.f0) / span
        tau = np.clip(t - self.t0, 0.0, span)
        phase = 2.0 * math.pi * (self.f0 * tau + 0.5 * k * tau**2)
        freq = self.f0 + k * tau
        after = np.maximum(t - self.t0 - span, 0.0)
        return phase + 2.0 * math.pi * self.f1 * after, np.where(after > 0, self.f1, freq)

    def value(self, t, left=False):
        t = np.asarray(t, dtype=float)
        phase, _ = self._phase(t)
        return np.where(_active(t, self.t0, left), self.amp * np.sin(phase), 0.0)

    def rate(self, t, left=False):
        t = np.asarray(t, dtype=float)
        phase, freq = self._phase(t)
        return np.where(_active(t, self.t0, left),
                        self.amp * 2.0 * math.pi * freq * np.cos(phase), 0.0)


@dataclass(frozen=True, eq=False, repr=False)
class Table(Signal):
    """Linear interpolation in a table (t, value); it holds the end values outside it."""

    t: np.ndarray
    v: np.ndarray
    unit: str | None = None

    def __repr__(self):  # never the data: a table may hold a million points
        return f"a table of {len(self.t)} points from t = {self.t[0]:g} s to {self.t[-1]:g} s"

    def value(self, t, left=False):
        return np.interp(t, self.t, self.v)

    def rate(self, t, left=False):
        slopes = np.diff(self.v) / np.diff(self.t)
        side = "left" if left else "right"
        seg = np.searchsorted(self.t, t, side=side) - 1
        inside = (seg >= 0) & (seg < len(slopes))
        return np.where(inside, slopes[np.clip(seg, 0, len(slopes) - 1)], 0.0)


@dataclass(frozen=True)
class Sum(Signal):
    parts: tuple

    @property
    def unit(self):
        units = {p.unit for p in self.parts} - {None}
        return units.pop() if len(units) == 1 else (None if not units else "mixed")

    def value(self, t, left=False):
        return sum(p.value(t, left) for p in self.parts)

    def rate(self, t, left=False):
        return sum(p.rate(t, left) for p in self.parts)


# A callable's rate is its one-sided difference over this step [s]: its round-off,
# eps·|value|/H, is 2e-7 of the value per second, and the step sits well inside any
# time step a servo model is run at (>= 1 us).
H = 1e-9


@dataclass(frozen=True, eq=False, repr=False)
class Function(Signal):
    """A function of time f(t) given by the user: it takes an array of times [s] and
    returns the values (SI) at them. f(t) is the value at t, f(t - H) the one just
    before; each side's rate is the difference of two points on that side alone, so a
    jump written into f is seen as a jump, not as a rate."""

    f: object
    name: str = "command"

    def __repr__(self):
        return f"the function {getattr(self.f, '__name__', type(self.f).__name__)}"

    def _at(self, t):
        try:
            out = np.asarray(self.f(t), dtype=float)
        except (TypeError, ValueError, ArithmeticError) as exc:
            raise SignalError(f"{self.name}: {self!r} called on an array of times raised "
                              f"{type(exc).__name__}: {str(exc)[:120]}; it must take an array "
                              "of times [s] and return the values at them (numpy functions "
                              "do; np.vectorize wraps one that takes a single time)") from None
        if out.shape == ():
            return np.full(t.shape, float(out))
        if out.shape != t.shape:
            raise SignalError(f"{self.name}: {self!r} returned shape {out.shape} for "
                              f"{t.shape[0]} times; it must return one value per time")
        return out

    def value(self, t, left=False):
        t = np.asarray(t, dtype=float)
        return self._at(t - H) if left else self._at(t)

    def rate(self, t, left=False):
        t = np.asarray(t, dtype=float)
        side = -1.0 if left else 1.0
        return side * (self._at(t + 2 * side * H) - self._at(t + side * H)) / H


# ---- constructors with units --------------------------------------------------------

_DIMENSIONS = {"m": "[length]", "N": "[force]", "m/s": "[length] / [time]",
               "N/s": "[force] / [time]", "s": "[time]", "Hz": "1 / [time]"}


def amount(text, kinds, what="amount"):
    """Read `text` (number or text with a unit) as SI; return (value, unit or None).

    `kinds` are the SI units the amount may have, e.g. ("m", "N").
    """
    if isinstance(text, str):
        value, unit = _parse_amount(text.strip(), kinds, what)
    else:
        value, unit = numbers.real(what, text, error=SignalError, finite=False), None
    if not math.isfinite(value):
        raise SignalError(f"{what}: {text!r} is not finite")
    return value, unit


def _parse_amount(text, kinds, what):
    try:
        return float(text), None
    except ValueError:
        pass
    value, unit, problem = units.read(text, kinds)
    if problem == units.UNREADABLE:
        raise SignalError(f"{what}: cannot read {text!r} as a number with a unit")
    if problem:
        problem = "has the wrong unit" if problem == units.WRONG_DIMENSION else problem
        raise SignalError(f"{what}: {text!r} {problem}; expected {' or '.join(kinds)}")
    return value, unit


def _time(text, what):
    value, _ = amount(text, ("s",), what)
    if value < 0:
        raise SignalError(f"{what}: {text!r} is negative; a time must be >= 0 s")
    return value


def _freq(text, what):
    value, _ = amount(text, ("Hz",), what)
    if value <= 0:
        raise SignalError(f"{what}: {text!r} is not positive; a frequency must be > 0 Hz")
    return value


def step(amp, t0=0.0):
    """A step of `amp` (position or force, units allowed) at `t0`."""
    value, unit = amount(amp, ("m", "N"), "step amplitude")
    return Step(value, _time(t0, "step start"), unit)


def ramp(slope, t0=0.0):
    value, unit = amount(slope, ("m/s", "N/s"), "ramp slope")
    return Ramp(value, _time(t0, "ramp start"), None if unit is None else unit.split("/")[0])


def sine(amp, freq, t0=0.0):
    value, unit = amount(amp, ("m", "N"), "sine amplitude")
    return Sine(value, _freq(freq, "sine frequency"), _time(t0, "sine start"), unit)


def chirp(amp, f0, f1, t1=None, t0=0.0):
    value, unit = amount(amp, ("m", "N"), "chirp amplitude")
    start = _time(t0, "chirp start")
    end = None if t1 is None else _time(t1, "chirp end")
    if end is not None and end <= start:
        raise SignalError(f"chirp end {t1!r} must come after its start {t0!r}")
    return Chirp(value, _freq(f0, "chirp f0"), _freq(f1, "chirp f1"), end, start, unit)


def table(source, values=None, what="table"):
    """A table from arrays (t [s], values in SI) or from a CSV file with columns t,value.

    The value column may name its unit in brackets: ``value [mm]``.
    """
    if values is not None:
        try:
            t, v = np.asarray(source, float), np.asarray(values, float)
        except (TypeError, ValueError):
            raise SignalError(f"{what}: times and values must be arrays of numbers") from None
        return _table(t, v, None, what, SignalError)
    return read_table(source)


def from_series(series, what="table"):
    """A table from a pandas Series: its index the times (seconds as numbers, or
    timedeltas or datetimes, counted from the first), its values SI or in the unit its
    ``attrs["units"]`` names."""
    import pandas as pd

    index = series.index
    if isinstance(index, pd.DatetimeIndex):
        index = index - index[0]
    t = index.total_seconds() if isinstance(index, pd.TimedeltaIndex) else index
    given = series.attrs.get("units")
    scale, unit = (1.0, None) if given is None else \
        amount(f"1 {given}", ("m", "N"), f"{what} units")
    try:
        v = np.asarray(series.to_numpy(), float) * scale
        t = np.asarray(t, float)
    except (TypeError, ValueError):
        raise SignalError(f"{what}: a Series needs numbers as values and times (seconds, "
                          "timedeltas or datetimes) as its index") from None
    return _table(t, v, unit, what, SignalError)


def read_table(path):
    name, rows = read_rows(path, "signal file")
    if not rows:
        raise InputFileError(f"signal file {name!r} is empty; expected a header 't,value' "
                             "and rows")
    head = [h.strip() for h in rows[0]]
    unit_match = re.fullmatch(r"value\s*\[(.+)\]", head[1]) if len(head) == 2 else None
    if len(head) != 2 or head[0] not in ("t", "t [s]") or not (head[1] == "value" or unit_match):
        raise InputFileError(f"signal file {name!r}: header is {','.join(head)!r}; "
                             "expected 't,value' (or 'value [unit]')")
    t, v = [], []
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue  # a blank line, often the last one
        try:
            if len(row) != 2:
                raise ValueError
            t.append(float(row[0]))
            v.append(float(row[1]))
        except ValueError:
            raise InputFileError(f"signal file {name!r}, row {number}: {','.join(row)!r} "
                                 "is not two numbers (t,value)") from None
    unit = None
    scale = 1.0
    if unit_match:
        scale, unit = amount(f"1 {unit_match.group(1)}", ("m", "N"), f"signal file {name!r} unit")
    return _table(np.array(t), np.array(v) * scale, unit, f"signal file {name!r}",
                  InputFileError)


def _table(t, v, unit, what, error):
    if t.ndim != 1 or t.shape != v.shape or len(t) < 2:
        raise error(f"{what}: needs at least two rows of (t, value) of equal length, "
                    f"not times of shape {t.shape} and values of shape {v.shape}")
    bad = np.flatnonzero(~(np.isfinite(t) & np.isfinite(v)))
    if bad.size:
        i = bad[0]
        raise error(f"{what}, data row {i + 1}: ({t[i]:g}, {v[i]:g}) is not finite; "
                    "every time and value must be a finite number")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = back[0] + 1
        raise error(f"{what}, data row {i + 1}: time {t[i]:g} does not increase "
                    f"(previous {t[i - 1]:g}); times must strictly increase")
    return Table(t, v, unit)


# ---- the command-line form ----------------------------------------------------------

_SPLIT = re.compile(r"\+(?=(?:step|ramp|sine|chirp|csv):)")


KINDS = ("a Signal (servotwin.step(9e-4), st.sine('1 mm', '5 Hz')...), a text such as "
         "'step:0.9mm', a pair of arrays (t, values), a pandas Series indexed by time or "
         "a function of an array of times")


def parse(spec, role="command", name=None):
    """A signal from what a user holds: a Signal; a text such as ``step:0.9mm@0.01`` or
    ``step:1mm+sine:0.1mm,10Hz``; a pair of arrays (t [s], values in SI); a pandas
    Series indexed by time; or a function f(t) of an array of times. `role` is
    'command' (position) or 'load' (force); `name` is what an error calls the input
    (default: the role, the argument's name)."""
    name = name or role
    if isinstance(spec, Signal):
        return check_role(spec, role, name)
    if isinstance(spec, str):
        if not spec.strip():
            raise SignalError(f"{name}: empty signal; use {FORMS}")
        if "csv:" in spec:
            return _parse_text(spec, role, name)  # a file may change: read it each time
        return _parse_cached(spec, role, name)
    return check_role(_from_data(spec, name), role, name)


def _from_data(spec, name):
    """A signal from arrays, a Series or a function; errors name the type and shape,
    never the data."""
    if type(spec).__name__ == "Series" and hasattr(spec, "index"):
        return from_series(spec, name)
    if isinstance(spec, (tuple, list)) and len(spec) == 2:
        return table(spec[0], spec[1], name)
    if callable(spec):
        return Function(spec, name)
    if isinstance(spec, (int, float, np.number)) and not isinstance(spec, bool):
        raise SignalError(f"{name}: the number {spec!r} is not a signal; one held from t = 0 "
                          f"is st.step({spec!r}); give {KINDS}")
    shape = getattr(spec, "shape", None)
    what = f"an array of shape {shape}" if shape is not None else \
        f"a value of type {type(spec).__name__}"
    hint = "; an array of values needs its times: give (t, values)" if shape else ""
    raise SignalError(f"{name}: {what} is not a signal{hint}; give {KINDS}")


def _parse_text(spec, role, option):
    parts = [_parse_one(part.strip(), option) for part in _SPLIT.split(spec.strip())]
    signal = parts[0] if len(parts) == 1 else Sum(tuple(parts))
    return check_role(signal, role, option, spec)


# Reading units costs pint about 1 ms per amount, more than a short run: a sweep or a
# loop that passes the same text each time reads it once. Signals are frozen values.
_parse_cached = functools.lru_cache(maxsize=256)(_parse_text)


def _parse_one(text, option):
    kind, sep, rest = text.partition(":")
    if not sep or kind not in ("step", "ramp", "sine", "chirp", "csv"):
        raise SignalError(f"{option}: cannot read {text!r}; use {FORMS}")
    if kind == "csv":
        if not rest.strip():
            raise SignalError(f"{option}: {text!r} names no file; use csv:PATH")
        try:
            return read_table(rest.strip())
        except InputFileError as exc:
            raise InputFileError(f"{option}: {exc}") from None
    body, at, start = rest.partition("@")
    if at and not start.strip():
        raise SignalError(f"{option}: {text!r} has no start time after '@'; use e.g. "
                          f"{kind}:...@0.01")
    args = [a.strip() for a in body.split(",")]
    makers = {"step": (step, 1, 1), "ramp": (ramp, 1, 1), "sine": (sine, 2, 2),
              "chirp": (chirp, 3, 4)}
    maker, least, most = makers[kind]
    if not least <= len(args) <= most or any(not a for a in args):
        raise SignalError(f"{option}: {text!r} needs {least if least == most else f'{least}-{most}'} "
                          f"value(s) after '{kind}:'; use {FORMS}")
    try:
        return maker(*args, t0=start or 0.0)
    except SignalError as exc:
        raise SignalError(f"{option}: {exc}") from None


def check_role(signal, role, option=None, spec=None):
    """Refuse a force as a command or a position as a load."""
    option = option or role
    expected = ROLES[role][0]
    shown = spec if spec is not None else signal
    if signal.unit not in (None, expected):
        given = "mixes m and N" if signal.unit == "mixed" else f"is in {signal.unit}"
        raise SignalError(f"{option}: {shown!r} {given}; a {role} is in {expected}")
    return signal


def check_stroke(signal, option="command"):
    """Refuse, before a run, a position command beyond any actuator's stroke, as the
    record reader does: most likely mm read as m (a ramp grows without bound and is
    not judged by its slope)."""
    for part in _parts(signal):
        peak = float(np.max(np.abs(part.v))) if isinstance(part, Table) else \
            abs(getattr(part, "amp", 0.0))
        if peak > MAX_POSITION:
            raise SignalError(f"{option}: a {type(part).__name__.lower()} of {peak:g} m is "
                              f"beyond {MAX_POSITION:g} m; is it in mm? give the unit, e.g. "
                              f"step:{peak:g}mm or 'value [mm]' in a table's header")
    return signal


def _parts(signal):
    return [q for p in signal.parts for q in _parts(p)] if isinstance(signal, Sum) else [signal]
