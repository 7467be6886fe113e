"""A monitor's calibration as a file: what `calibrate` fitted on nominal records of one
actuator (the equivalent's coefficients, the model-error filter's weights, the residual's
noise and bound, the detector's levels), all SI, read and written as commented TOML.
`Monitor.from_calibration` builds the monitor it describes; calibrate.Calibration, what
`calibrate` returns, is this with its `monitor()`."""

import math
import os
import tomllib
from dataclasses import dataclass, field

from ..base.files import write_text
from ..errors import InputFileError, ParameterError
from ..params import MSD
from ..params.msd import COEFFICIENTS

# The model-error filter's Laguerre functions of the command rate, per pole (two poles);
# the monitor's layout (monitor.py, core/monitor.h ST_LAGUERRE) holds as many.
LAGUERRE = 6
UNITS = {"M": "kg", "Kass": "N/m", "Krel": "N/m", "Crel": "N*s/m", "Cass": "N*s/m"}


@dataclass(frozen=True)
class CalibrationFile:
    """What a calibrated monitor needs, all SI; `records` says what it came from."""

    model: str
    dt: float
    msd: dict
    sigma: float
    bound0: float
    bound_v: float
    bound_j: float
    decay_time: float
    margin: float
    false_alarm_rate: float
    k: float
    rate_limit: float
    poles: tuple = (0.0, 0.0)
    weights: tuple = (0.0,) * (2 * LAGUERRE)
    records: dict = field(default_factory=dict)
    formula: dict = field(default_factory=dict)  # the parameter file's equivalent, if given

    def prior(self):
        """A stand-in for the actuator: the fitted MSD, with the rate limit that tells
        command steps from ramps (Monitor.for_model reads it from a full model)."""
        return MSD(**self.msd)

    def to_toml(self):
        lines = ["# servotwin monitor calibration: SI values, the unit after each",
                 f'model = "{self.model}"  # the actuator the records are of',
                 f"dt = {self.dt!r}  # s, the records' sample time",
                 "", "[equivalent]  # as identify fits it (median over the records)"]
        for name in COEFFICIENTS:
            note = "  apparent mass: the mass plus lagged damping x lag" if name == "M" else ""
            lines.append(f"{name} = {self.msd[name]!r}  # {UNITS[name]}{note}")
        lines += ["", ("[model_error]  # what the equivalent misses: sum of weights x the "
                       "Laguerre functions of the command rate at the poles"),
                  f"poles = {_toml_value(list(self.poles))}  # 1/s",
                  f"weights = {_toml_value(list(self.weights))}  # m per m/s",
                  "", "[residual]",
                  f"sigma = {self.sigma!r}  # m, transducer noise rms",
                  f"bound0 = {self.bound0!r}  # m, model error at rest",
                  f"bound_v = {self.bound_v!r}  # s, model error per m/s of rate envelope",
                  f"bound_j = {self.bound_j!r}  # s, model error per m/s of rate change",
                  f"decay_time = {self.decay_time!r}  # s, of the activity measures",
                  f"margin = {self.margin!r}  # the bound's widening for new commands",
                  "", "[detector]",
                  f"false_alarm_rate = {self.false_alarm_rate!r}  # 1/s, in nominal running",
                  f"k = {self.k!r}  # CUSUM reference value, sigmas",
                  f"rate_limit = {self.rate_limit!r}  # m/s, tells command steps from ramps",
                  ""]
        if self.formula:
            lines.append("[formula]  # the parameter file's equivalent (apparent mass), "
                         "against which `health` measures the identification's error")
            lines += [f"{n} = {v!r}  # {UNITS[n]}" for n, v in self.formula.items()]
            lines.append("")
        lines.append("[records]  # what the calibration came from")
        for key, value in self.records.items():
            lines.append(f"{key} = {_toml_value(value)}")
        return "\n".join(lines) + "\n"

    def write(self, path):
        if os.path.splitext(os.fspath(path))[1].lower() != ".toml":
            raise ParameterError(f"path: {os.fspath(path)!r} must end in .toml")
        write_text(self.to_toml(), path)

    @classmethod
    def read(cls, path):
        name = os.fspath(path)
        if not os.path.isfile(name):
            raise InputFileError(f"calibration {name!r} does not exist or is not a file")
        try:
            with open(name, "rb") as fh:
                data = tomllib.loads(fh.read(1_000_000).decode("utf-8-sig"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError) as exc:
            raise InputFileError(f"calibration {name!r} cannot be read as TOML: "
                                 f"{exc}") from None
        try:
            eq, res, det = data["equivalent"], data["residual"], data["detector"]
            err = data["model_error"]
            values = dict(
                model=str(data["model"]), dt=_number(data, "dt", name, positive=True),
                msd={c: _number(eq, c, name, positive=c == "M") for c in COEFFICIENTS},
                sigma=_number(res, "sigma", name, positive=True),
                bound0=_number(res, "bound0", name), bound_v=_number(res, "bound_v", name),
                bound_j=_number(res, "bound_j", name),
                decay_time=_number(res, "decay_time", name, positive=True),
                margin=_number(res, "margin", name, positive=True),
                false_alarm_rate=_number(det, "false_alarm_rate", name, positive=True),
                k=_number(det, "k", name, positive=True),
                rate_limit=_number(det, "rate_limit", name, positive=True, inf=True),
                poles=_numbers(err, "poles", 2, name), weights=_numbers(
                    err, "weights", 2 * LAGUERRE, name, signed=True),
                records=dict(data.get("records", {})),
                formula={c: _number(data["formula"], c, name, positive=c == "M")
                         for c in COEFFICIENTS if c in data.get("formula", {})})
        except (KeyError, TypeError) as exc:
            raise InputFileError(f"calibration {name!r} lacks {exc}; write it with "
                                 "`servotwin monitor calibrate`") from None
        return cls(**values)


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value)) if isinstance(value, float) else repr(value)


def _numbers(table, key, count, name, signed=False):
    values = table[key]
    if not (isinstance(values, list) and len(values) == count):
        raise InputFileError(f"calibration {name!r}: {key} must be a list of {count} "
                             "numbers")
    return tuple(_number({key: v}, key, name, signed=signed) for v in values)


def _number(table, key, name, positive=False, inf=False, signed=False):
    value = table[key]
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and (
        math.isfinite(value) or (inf and value == math.inf)) and (
        signed or (value > 0 if positive else value >= 0))
    if not ok:
        raise InputFileError(f"calibration {name!r}: {key} = {value!r} is not allowed; "
                             f"use a {'positive' if positive else 'non-negative'} number")
    return float(value)
