"""Units at the edges: text with units in, plain SI floats out.

Inner loops never see pint; they get SI floats from here.
"""

import math
from functools import lru_cache

from .errors import UnitError


@lru_cache(maxsize=1)
def registry():
    # pint takes ~0.3 s to build its registry; only pay for it when a unit is read.
    import pint

    return pint.UnitRegistry()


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
    ureg = registry()
    try:
        quantity = ureg.Quantity(text)
    except Exception:
        raise UnitError(f"{name}: cannot read {value!r} as a quantity; give a value in {unit}") from None
    if not isinstance(quantity, ureg.Quantity):
        return float(quantity)
    try:
        magnitude = quantity.to(ureg.Unit(unit) if unit else ureg.dimensionless).magnitude
    except Exception:
        raise UnitError(
            f"{name}: {value!r} has the wrong dimension; expected a value in {unit or 'no unit'}"
        ) from None
    return float(magnitude)


def from_si(value, unit, display):
    """Convert the SI `value` (in `unit`) to the `display` unit."""
    if display == unit or not math.isfinite(value):
        return value
    ureg = registry()
    return float(ureg.Quantity(value, unit).to(display).magnitude)
