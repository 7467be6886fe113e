"""Signals as the C core samples them (core/signal.h): one flat float64 array of parts
[kind, p1, p2, p3, p4, t0], then the knots of any tables, so that a run samples its
command and load inside its loop instead of from arrays built beforehand."""

import functools
import math
from typing import NamedTuple

import numpy as np

from . import signals

PART = 6
STEP, RAMP, SINE, CHIRP, TABLE = 1, 2, 3, 4, 5


class Spec(NamedTuple):
    """A signal as the core reads it: the array, its number of parts and the address of
    its first element (kept: a run passes it as it is, with no conversion)."""
    array: np.ndarray
    parts: int
    address: int


def encode(signal, t_last):
    """The Spec of `signal` on a grid ending at `t_last` [s], or None for a signal the
    core does not know (a user's own Signal subclass)."""
    try:
        return _encode(signal, t_last)
    except TypeError:  # unhashable: not one of servotwin's frozen signals
        return None


@functools.lru_cache(maxsize=256)
def _encode(signal, t_last):
    rows, knots = [], []
    parts = _flat(signal)
    if parts is None:
        return None
    offset = PART * len(parts)
    for part in parts:
        row = _row(part, t_last)
        if row is None:
            return None
        if isinstance(part, signals.Table):
            row[1], row[2] = offset + sum(len(k) for k in knots), len(part.t)
            knots.append(np.concatenate([part.t, part.v]))
        rows.append(row)
    spec = np.ascontiguousarray(np.concatenate([np.array(rows, float).ravel(), *knots])
                                if rows else np.zeros(1))
    spec.flags.writeable = False
    return Spec(spec, len(rows), spec.ctypes.data)


def _flat(signal):
    """The parts of a (nested) sum in order, Zero left out."""
    if isinstance(signal, signals.Sum):
        out = []
        for part in signal.parts:
            inner = _flat(part)
            if inner is None:
                return None
            out += inner
        return out
    return [] if isinstance(signal, signals.Zero) else [signal]


def _row(part, t_last):
    if type(part) is signals.Step:
        return [STEP, part.amp, 0.0, 0.0, 0.0, part.t0]
    if type(part) is signals.Ramp:
        return [RAMP, part.slope, 0.0, 0.0, 0.0, part.t0]
    if type(part) is signals.Sine:
        return [SINE, part.amp, 2.0 * math.pi * part.freq, 0.0, 0.0, part.t0]
    if type(part) is signals.Chirp:
        t1 = t_last if part.t1 is None else part.t1
        return [CHIRP, part.amp, part.f0, part.f1, t1 - part.t0, part.t0]
    if type(part) is signals.Table:
        return [TABLE, 0.0, 0.0, 0.0, 0.0, 0.0]
    return None
