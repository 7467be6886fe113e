"""Units at the edges: text with units in, plain SI floats out.

Inner loops never see pint; they get SI floats from here.
"""

import math
import re
from decimal import Decimal
from functools import lru_cache

from .errors import UnitError

WRONG_DIMENSION = "has the wrong dimension"
WRONG_ANGLE = "mixes up cycles and radians (pint reads 1 Hz as 1 rad/s and 1 rad as 1)"
MAX_POWERS = 4  # a unit such as kg*m^2/s^2 has two

_POWER = re.compile(r"\*\*|\^")
_SHORT_EXPONENT = re.compile(r"\s*[-+]?\d(\.\d+)?(?!\s*(\d|\.|\*\*|\^))")


@lru_cache(maxsize=1)
def registry():
    # pint takes ~0.3 s to build its registry; only pay for it when a unit is read.
    import pint

    ureg = pint.UnitRegistry()
    # As datasheets write them: a screw lead in mm/rev, a pump in gpm.
    ureg.define("rev = revolution")
    ureg.define("gpm = gallon / minute")
    return ureg


def quantity(text):
    """`text` read by pint as a Quantity, or None when pint cannot read it."""
    if not _tame(text):
        return None
    ureg = registry()
    try:
        q = ureg.Quantity(text)
        # An exact integer such as (9^9)^9^... can be too large for any float.
        return ureg.Quantity(float(q.magnitude), q.units)
    except Exception:  # noqa: BLE001 - pint's parser raises many kinds; all mean "unreadable"
        return None


def _tame(text):
    """Whether pint can read `text` in bounded time.

    pint raises numbers to powers exactly, as Python integers: 9**9**9 would not
    return. Allow only a few powers, each of a one-digit literal not raised again.
    """
    powers = list(_POWER.finditer(text))
    return len(powers) <= MAX_POWERS and all(_SHORT_EXPONENT.match(text, p.end())
                                             for p in powers)


def mismatch(q, unit):
    """Why the pint quantity `q` cannot be given in `unit`; '' when it can.

    pint takes the radian as dimensionless, so it would convert 3183 Hz to 3183 rad/s
    (not 2e4) and 0.7 rad to a ratio of 0.7: a different power of the angle is refused.
    """
    ureg = registry()
    target = ureg.Quantity(1, unit) if unit else ureg.Quantity(1)
    if q.dimensionality != target.dimensionality:
        return WRONG_DIMENSION
    if _angle_power(q) != _angle_power(target):
        return WRONG_ANGLE
    return ""


def _angle_power(q):
    return dict(q.to_root_units().unit_items()).get("radian", 0)


def to_si(name, value, unit):
    """Return `value` in SI for the quantity `name`, whose SI unit is `unit`.

    `value` is a number (taken as SI already) or a string such as ``"1e4 mA/m"``.
    A string with no unit is SI too.
    """
    if isinstance(value, bool):
        raise UnitError(f"{name}: {value!r} is not a number; give a value in {unit}")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise UnitError(f"{name}: {value!r} is not a number; give a value in {unit}")
    text = value.strip()
    try:
        return float(text)
    except ValueError:
        pass
    if "," in text:
        # pint would read the decimal comma of "1,5 mA/m" as 15 mA/m.
        raise UnitError(f"{name}: {value!r} has a comma; give one value with a decimal "
                        f"point, in {unit or 'no unit'}")
    si, _, problem = read(text, (unit,))
    if problem == UNREADABLE:
        raise UnitError(f"{name}: cannot read {value!r} as a quantity; give a value in {unit}")
    if problem:
        raise UnitError(f"{name}: {value!r} {problem}; give a value in {unit or 'no unit'}")
    return si


UNREADABLE = "cannot be read as a quantity"


def read(text, kinds):
    """`text` with a unit, in the first of the SI units `kinds` it fits:
    (value, that unit, '') or, when it fits none, (nan, None, why): UNREADABLE, a
    mixed-up angle, or WRONG_DIMENSION. Callers word the error for their own input."""
    q = quantity(text) if text else None
    if q is None:
        return math.nan, None, UNREADABLE
    problems = [mismatch(q, unit) for unit in kinds]
    for unit, problem in zip(kinds, problems):
        if not problem:
            return in_unit(text, q, unit), unit, ""
    return math.nan, None, next((p for p in problems if p != WRONG_DIMENSION), WRONG_DIMENSION)


def in_unit(text, q, unit):
    """The magnitude of the quantity `q`, read from `text`, in `unit` ('' = none)."""
    target = unit or registry().dimensionless
    factor = float(registry().Quantity(1.0, q.units).to(target).magnitude)
    return _scaled(text, float(q.magnitude), factor)


_LEADING_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def _scaled(text, magnitude, factor):
    """magnitude·factor, correctly rounded when the factor is a power of ten.

    pint multiplies by the float 1e-3, so "0.9 mm" would become 0.0009000000000000001 m.
    When the text starts with the magnitude as a decimal literal, shifting that literal's
    decimal point gives the float nearest the value, the one "9e-4" would give.
    """
    literal = _LEADING_NUMBER.match(text)
    if factor > 0 and literal and float(literal.group()) == magnitude:
        k = round(math.log10(factor))
        if math.isclose(factor, 10.0**k, rel_tol=1e-12):
            return float(Decimal(literal.group()).scaleb(k))
    return magnitude * factor


def from_si(value, unit, display):
    """Convert the SI `value` (in `unit`) to the `display` unit."""
    if display == unit or not math.isfinite(value):
        return value
    ureg = registry()
    return float(ureg.Quantity(value, unit).to(display).magnitude)
