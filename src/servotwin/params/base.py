"""Parameter sets: frozen dataclasses of SI floats, validated on creation.

Each field carries a `Spec` (SI unit, the unit it is shown in, a one-line description
and its allowed range). Values may be given with units as text (``"1e4 mA/m"``); a
bare number is SI. Files are TOML, one ``KEY = "value unit"`` line per parameter.

A set remembers which values came as bare numbers through `replace` (and so --set and
parameter files): its errors name them with their SI and usual units (params.slips).
Setting a parameter that the configuration does not use warns (params.effect).
"""

import contextvars
import dataclasses
import difflib
import functools
import math
import os
import tomllib
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..base import numbers
from ..base.readers import MAX_PARAMS_BYTES, read_text
from ..base.units import from_si, to_si
from ..errors import InputFileError, ParameterError, ServotwinError
from .effect import IneffectiveParameterWarning, inactive
from .slips import slip_text, with_slips

# The bare-number parameters ({name: hint}) of the set being built by `replace`; a set
# built directly (EHSA(...), dataclasses.replace) has none: SI by the Python contract.
_BARE = contextvars.ContextVar("bare", default=None)


@dataclass(frozen=True)
class Spec:
    """What a parameter means and which values it may take."""

    unit: str
    doc: str
    display: str
    lo: float
    hi: float
    lo_open: bool
    allow_inf: bool
    choices: tuple | None

    def allowed(self):
        if self.choices is not None:
            return "one of " + ", ".join(_choice_text(c) for c in self.choices)
        low = "(" if self.lo_open else "["
        high = "]" if self.allow_inf and self.hi == math.inf else ")" if self.hi == math.inf else "]"
        unit = f" {self.display}" if self.display else ""
        lo = from_si(self.lo, self.unit, self.display) if math.isfinite(self.lo) else self.lo
        hi = from_si(self.hi, self.unit, self.display) if math.isfinite(self.hi) else self.hi
        return f"a value in {low}{lo:g}, {hi:g}{high}{unit}"


def param(default, unit, doc, *, display=None, lo=0.0, hi=math.inf, lo_open=False,
          allow_inf=False, choices=None):
    """A dataclass field for a physical parameter, `default` in SI `unit`."""
    spec = Spec(unit, doc, unit if display is None else display, lo, hi, lo_open,
                allow_inf, None if choices is None else tuple(choices))
    return field(default=default, metadata={"spec": spec})


def option(default, doc, choices):
    """A dataclass field for a model switch (valve order, friction law, on/off)."""
    return param(default, "", doc, display="", choices=choices)


# Stick-slip friction at the surface, the same four parameters on every full model.
def static_friction():
    return param(0.0, "N", "static (break-away) friction force at the surface")


def dynamic_friction():
    return param(0.0, "N", "dynamic (Coulomb) friction force, <= FSJ")


def friction_law():
    return option("borello", "stick-slip law: 'borello' (four-case algorithm) or "
                             "'karnopp' (velocity band DV)", ("borello", "karnopp"))


def stick_band():
    return param(1e-5, "m/s", "Karnopp stick velocity band", display="mm/s", lo_open=True)


def check_friction(p):
    """Dynamic friction FDJ may not exceed static friction FSJ."""
    if p.FDJ > p.FSJ:
        raise ParameterError(
            f"FDJ = {p.FDJ:g} N is larger than FSJ = {p.FSJ:g} N; "
            "dynamic friction must not exceed static friction"
        )


@dataclass(frozen=True)
class ParamSet:
    """Base of the EHSA, EMA and MSD parameter sets."""

    MODEL = ""

    def __post_init__(self):
        bare = _BARE.get() or {}
        try:
            for f in dataclasses.fields(self):
                object.__setattr__(self, f.name,
                                   _check_value(f.name, getattr(self, f.name), _spec(f)))
            self._check_relations()
        except ServotwinError as exc:
            if not bare:
                raise
            raise type(exc)(with_slips(str(exc), bare, self.names())) from None
        object.__setattr__(self, "_bare", bare)

    def _check_relations(self):
        """Cross-parameter checks; subclasses add theirs."""

    # construction -------------------------------------------------------------------
    @classmethod
    def default(cls):
        return cls()

    @classmethod
    def names(cls):
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def spec(cls, name):
        return _spec(_field(cls, name))

    @classmethod
    def from_dict(cls, values, base=None):
        """Build a set from ``{name: value}`` (values may carry units), over `base`."""
        base = cls() if base is None else base
        return base.replace(**values)

    def replace(self, **values):
        """A copy with some parameters changed; values may carry units as text. Setting
        one that the configuration does not use (TSV of a second-order valve...) to a
        value other than its default warns (IneffectiveParameterWarning)."""
        cls = type(self)
        parsed = {name: _parse(cls, name, value) for name, value in values.items()}
        bare = {n: h for n, h in self.slips().items() if n not in values}
        given = {name: _slip(cls, name, value) for name, value in values.items()}
        bare.update({name: hint for name, hint in given.items() if hint})
        token = _BARE.set({n: bare[n] for n in _fields(cls) if n in bare})
        try:
            new = dataclasses.replace(self, **parsed)
        finally:
            _BARE.reset(token)
        _warn_ineffective(self, new, parsed)
        return new

    def slips(self):
        """{name: hint} of the values given as bare numbers whose usual unit is not SI:
        ``GAP = 865 A/m (a bare number is SI; '865 mA/m'?)``."""
        return dict(getattr(self, "_bare", {}))

    def far_from_default(self, factor=1e6):
        """The numeric parameters more than `factor` times away from their defaults (or
        off a zero default by more than nothing): where to look when the model they make
        is not finite."""
        default = _default(type(self))
        slips = self.slips()
        out = []
        for name in self.names():
            v, d = getattr(self, name), getattr(default, name)
            if self.spec(name).choices is not None or v == d:
                continue
            if d == 0 or v == 0 or math.isinf(v) != math.isinf(d) or \
                    not 1 / factor <= abs(v / d) <= factor:
                out.append(slips.get(name, f"{name} = {v:g}"))
        return out

    def as_dict(self):
        return {name: getattr(self, name) for name in self.names()}

    def to_array(self):
        """The parameters as float64 in field order: what the compiled kernels read.

        A switch is stored as the position of its value among its choices.
        """
        return np.array([_code(getattr(self, f.name), _spec(f))
                         for f in dataclasses.fields(self)], dtype=np.float64)

    # files --------------------------------------------------------------------------
    @classmethod
    def read(cls, path, base=None):
        """Read a TOML parameter file; keys it leaves out keep their `base` values."""
        name = os.fspath(path)
        text = read_text(name, "TOML parameter file", MAX_PARAMS_BYTES)
        try:
            data = tomllib.loads(text)
        except RecursionError:  # arrays or tables nested thousands deep
            raise InputFileError(f"cannot read parameter file {name!r} as TOML: nested too "
                                 "deep") from None
        except ValueError as exc:  # TOMLDecodeError, or an integer of over 4300 digits
            reason = str(exc).splitlines()[0][:200]
            raise InputFileError(f"cannot read parameter file {name!r} as TOML: "
                                 f"{reason}") from None
        model = data.pop("model", cls.MODEL)
        if model != cls.MODEL:
            raise ParameterError(
                f"parameter file {name!r} holds parameters of model {model!r}, "
                f"expected {cls.MODEL!r}"
            )
        try:
            return cls.from_dict(data, base)
        except ServotwinError as exc:
            raise type(exc)(f"parameter file {name!r}: {exc}") from None

    def to_toml(self, sources=None, header=()):
        """The set as TOML text, each value in its usual unit with its description and,
        from `sources` ({name: text}), where it came from; `header`: comment lines."""
        lines = [f"# servotwin parameters, model {self.MODEL}; a bare number is SI",
                 *(f"# {line}" for line in header), f'model = "{self.MODEL}"']
        for name in self.names():
            spec = self.spec(name)
            if sources and name in sources:
                lines.append(f"# {name}: {sources[name]}")
            lines.append(f"{name} = {_format(name, getattr(self, name), spec)}  # {spec.doc}")
        return "\n".join(lines) + "\n"

    def __str__(self):
        return self.to_toml()

    def __repr__(self):
        changed = [f"{name} = {self.shown(name)}" for name in self.off_default()]
        shown = f"; off the defaults: {', '.join(changed)}" if changed else "; the defaults"
        return f"<{type(self).__name__}: {len(self.names())} parameters{shown}>"

    def _repr_html_(self):
        """The set as a table: each parameter in its usual unit, with what it means;
        those off the defaults marked."""
        from ..base.summary import table

        off = set(self.off_default())
        rows = [(name + (" *" if name in off else ""), self.shown(name), self.spec(name).doc)
                for name in self.names()]
        note = " (* off the defaults)" if off else ""
        return (f"<div><strong>{type(self).__name__} parameters{note}</strong>"
                f"{table(rows, ('parameter', 'value', 'meaning'))}</div>")

    def shown(self, name):
        """The value of `name` as text in its usual unit, to 4 digits: '1e4 mA/m'."""
        value, spec = getattr(self, name), self.spec(name)
        if spec.choices is not None:
            return str(value).lower() if isinstance(value, bool) else str(value)
        if math.isinf(value):
            return "inf"
        return f"{from_si(value, spec.unit, spec.display):.4g} {spec.display}".rstrip()

    def off_default(self):
        """The names of the parameters whose values differ from the defaults."""
        default = _default(type(self))
        return [n for n in self.names() if getattr(self, n) != getattr(default, n)]


def _slip(cls, name, value):
    """The hint for `value` of `name` if it is a bare number (or text of one) and the
    parameter's usual unit is not SI; '' otherwise."""
    spec = cls.spec(name)
    if spec.choices is not None or spec.display == spec.unit or isinstance(value, bool):
        return ""
    if isinstance(value, str):
        try:
            number = float(value.strip())
        except ValueError:
            return ""
        text = value.strip()
    elif isinstance(value, (int, float, np.integer, np.floating)):
        number, text = float(value), None
    else:
        return ""
    if text is None or not math.isfinite(number):
        text = _shortest(number) if math.isfinite(number) else str(number)
    return slip_text(name, text, spec.unit, spec.display)


@functools.cache
def _default(cls):
    return cls()


def _warn_ineffective(old, new, parsed):
    """Warn for each parameter set here to a new value, off its default, that `new`'s
    configuration does not use."""
    default = _default(type(new))
    for name in parsed:
        value = getattr(new, name)
        if value == getattr(default, name) or value == getattr(old, name):
            continue
        rule = inactive(new, name)
        if rule is not None:
            shown = _format(name, value, new.spec(name)).strip('"')
            hint = new.slips().get(name)
            warnings.warn(f"{name} = {shown} has no effect {rule.why}"
                          + (f"; {hint}" if hint else ""),
                          IneffectiveParameterWarning, stacklevel=3)


@functools.cache
def _fields(cls):
    return {f.name: f for f in dataclasses.fields(cls)}


def _field(cls, name):
    found = _fields(cls).get(name)
    if found is not None:
        return found
    close = difflib.get_close_matches(name, [f.name for f in dataclasses.fields(cls)], n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else f"; known: {', '.join(cls.names())}"
    raise ParameterError(f"unknown {cls.MODEL} parameter {name!r}{hint}")


def _code(value, spec):
    return float(spec.choices.index(value) if spec.choices is not None else value)


def _spec(f):
    return f.metadata["spec"]


def _parse(cls, name, value):
    spec = _spec(_field(cls, name))
    if spec.choices is not None:
        return _parse_choice(name, value, spec)
    return to_si(name, value, spec.unit, finite=False)  # the range check words inf


def _parse_choice(name, value, spec):
    given = value
    if isinstance(value, str):
        text = value.strip().lower()
        for choice in spec.choices:
            if text == str(choice).lower():
                return choice
        try:
            value = float(text)
        except ValueError:
            raise ParameterError(f"{name}: {given!r} is not allowed; "
                                 f"use {spec.allowed()}") from None
    for choice in spec.choices:
        if not isinstance(choice, str) and not isinstance(value, bool) and value == choice:
            return choice
        if isinstance(choice, bool) and value is choice:
            return choice
    raise ParameterError(f"{name}: {given!r} is not allowed; use {spec.allowed()}")


def _choice_text(choice):
    # As a TOML file or --set writes it: true, not True.
    return str(choice).lower() if isinstance(choice, bool) else repr(choice)


def _check_value(name, value, spec):
    if spec.choices is not None:
        if value not in spec.choices or type(value) is not type(spec.choices[0]):
            return _parse_choice(name, value, spec)
        return value
    if isinstance(value, str):
        value = to_si(name, value, spec.unit, finite=False)
    if not numbers.is_number(value):
        raise ParameterError(f"{name}: {value!r} is not a number; use {spec.allowed()}")
    value = numbers.real(name, value, spec.unit, finite=False)
    if math.isnan(value) or (math.isinf(value) and not (spec.allow_inf and value > 0)):
        raise ParameterError(f"{name} = {value!r} is not allowed; use {spec.allowed()}")
    below = value <= spec.lo if spec.lo_open else value < spec.lo
    if below or value > spec.hi:
        shown = from_si(value, spec.unit, spec.display)
        raise ParameterError(f"{name} = {shown:g} {spec.display} is outside the allowed range; "
                             f"use {spec.allowed()}")
    return value


def _format(name, value, spec):
    if spec.choices is not None:
        return str(value).lower() if isinstance(value, bool) else repr(value).replace("'", '"')
    if math.isinf(value):
        return "inf"
    text = _shortest(from_si(value, spec.unit, spec.display))
    candidate = f'"{text} {spec.display}"' if spec.display else text
    if spec.display and to_si(name, candidate.strip('"'), spec.unit, finite=False) != value:
        # The conversion does not round-trip to the bit: write SI so the file reads back exactly.
        return f'"{_shortest(value)} {spec.unit}"' if spec.unit else _shortest(value)
    return candidate


def _shortest(x):
    """The shortest decimal text that reads back as `x` exactly: 1e4, not 10000.0."""
    for digits in range(1, 18):
        text = f"{x:.{digits}g}"
        if float(text) == x:
            break
    mantissa, _, exponent = text.partition("e")
    if not exponent:
        return mantissa
    if -4 <= int(exponent) < 4:
        plain = repr(float(text))
        return plain.removesuffix(".0")
    return f"{mantissa}e{int(exponent)}"
