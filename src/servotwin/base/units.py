"""Units at the edges: text with units in, plain SI floats out.

Inner loops never see pint; they get SI floats from here.
"""

import math
import re
from decimal import Decimal
from functools import lru_cache

from ..errors import UnitError
from . import numbers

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


def to_si(name, value, unit, finite=True):
    """Return `value` in SI for the quantity `name`, whose SI unit is `unit`.

    `value` is a number (taken as SI already) or a string such as ``"1e4 mA/m"``.
    A string with no unit is SI too. finite=False lets NaN and infinities through, for
    callers that check the range themselves (parameter sets, where inf turns a limit off).
    """
    if not isinstance(value, str):
        return numbers.real(name, value, unit, error=UnitError, finite=finite)
    text = value.strip()
    try:
        bare = float(text)
    except ValueError:
        bare = None
    if bare is not None:
        return numbers.real(name, bare, unit, error=UnitError, finite=finite)
    if "," in text:
        # pint would read the decimal comma of "1,5 mA/m" as 15 mA/m.
        raise UnitError(f"{name}: {value!r} has a comma; give one value with a decimal "
                        f"point, in {unit or 'no unit'}")
    si, _, problem = read(text, (unit,))
    if problem == UNREADABLE:
        raise UnitError(f"{name}: cannot read {value!r} as a quantity; give a value in {unit}")
    if problem:
        raise UnitError(f"{name}: {value!r} {problem}; give a value in {unit or 'no unit'}")
    return numbers.real(name, si, unit, error=UnitError, finite=finite)


UNREADABLE = "cannot be read as a quantity"


def read(text, kinds):
    """`text` with a unit, in the first of the SI units `kinds` it fits:
    (value, that unit, '') or, when it fits none, (nan, None, why): UNREADABLE, a
    mixed-up angle, or WRONG_DIMENSION. Callers word the error for their own input."""
    plain = _plain(text, kinds)
    if plain is not None:
        return plain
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

# A number and a unit that is one of `kinds` with SI prefixes on its factors ("0.9mm",
# "50 us", "1e4 mA/m", "3 kg*cm^2"), and a conversion between such units, skip pint:
# importing pint and building its registry take 0.5-1 s, a third of a new user's first
# batch. tests/test_units.py checks every prefix on every unit here against pint's own
# reading; anything else goes to pint.
PREFIXABLE = ("m", "s", "A", "N", "V", "Pa", "Hz", "H")
PREFIXES = {"p": -12, "n": -9, "u": -6, "µ": -6, "μ": -6, "m": -3, "c": -2, "k": 3, "M": 6,
            "G": 9}
_PLAIN = re.compile(r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S+?)\s*")
_FACTOR = re.compile(r"([A-Za-zµμ]+)(?:\^([1-9]))?")


def _plain(text, kinds):
    """(value, unit, '') when `text` is a number and one of `kinds` with SI prefixes,
    else None (pint reads it)."""
    match = _PLAIN.fullmatch(text)
    if match is None:
        return None
    literal, symbol = match.groups()
    for unit in kinds:
        power = prefix_power(symbol, unit)
        if power is not None:
            return float(Decimal(literal).scaleb(power)), unit, ""
    return None


def prefix_power(symbol, unit):
    """k such that 1 `symbol` = 10**k `unit` when `symbol` is `unit` with SI prefixes on
    some of its factors (mA*s/m for A*s/m: -3; N*m/mA for N*m/A: 3); else None."""
    if symbol == unit:
        return 0
    ours, theirs = re.split(r"([*/])", symbol), re.split(r"([*/])", unit)
    if len(ours) != len(theirs) or ours[1::2] != theirs[1::2]:
        return None
    power = 0
    # pint reads a*b/c*d as ((a*b)/c)*d: only the factor right after "/" divides.
    for factor, (mine, si) in enumerate(zip(ours[::2], theirs[::2])):
        a, b = _FACTOR.fullmatch(mine), _FACTOR.fullmatch(si)
        if a is None or b is None or a[2] != b[2]:
            return None
        if a[1] != b[1]:
            prefix = a[1][:-len(b[1])]
            if b[1] not in PREFIXABLE or not a[1].endswith(b[1]) or prefix not in PREFIXES:
                return None
            sign = -1 if factor and ours[2 * factor - 1] == "/" else 1
            power += sign * int(b[2] or 1) * PREFIXES[prefix]
    return power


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
    power = prefix_power(display, unit)
    if power is not None:
        return float(Decimal(value).scaleb(-power))
    ureg = registry()
    return float(ureg.Quantity(value, unit).to(display).magnitude)
