"""A value given with an SI prefix is the float nearest the decimal value it names.

"0.9 mm" must be exactly the float 9e-4 (what the bare "9e-4" gives), so that a file
written with display units reads back bit for bit and a command in mm is the same run
as the command in m. The expected value comes from Python's decimal arithmetic.
"""

import math
from decimal import Decimal

from hypothesis import given, settings
from hypothesis import strategies as st

from servotwin.base import units
from servotwin.base.units import to_si
from servotwin.params import EHSA, EMA, MSD

PREFIXES = {"n": -9, "u": -6, "m": -3, "c": -2, "": 0, "k": 3, "M": 6}


@settings(max_examples=200, deadline=None)
@given(digits=st.integers(min_value=1, max_value=10**9), point=st.integers(0, 9),
       prefix=st.sampled_from(sorted(PREFIXES)))
def test_prefixed_value_is_the_nearest_float(digits, point, prefix):
    literal = str(Decimal(digits).scaleb(-point))
    expected = float(Decimal(literal).scaleb(PREFIXES[prefix]))
    assert to_si("x", f"{literal} {prefix}m", "m") == expected


def test_paper_amounts_are_exact():
    assert to_si("ComC", "0.9 mm", "m") == 9e-4
    assert to_si("ComC", "0.09 mm", "m") == 9e-5
    assert to_si("TSV", "50 us", "s") == 5e-5
    assert to_si("GAP", "1e4 mA/m", "A/m") == 10.0


def test_a_factor_not_a_power_of_ten_is_applied():
    assert abs(to_si("v", "3.6 km/h", "m/s") - 1.0) < 1e-15


def _pairs():
    """(SI unit, the same with prefixes): every prefix on every prefixable unit, alone, as
    a divisor and squared, and every parameter's display unit."""
    for unit in units.PREFIXABLE:
        for prefix in units.PREFIXES:
            yield unit, prefix + unit
            yield f"N*{unit}/m", f"N*{prefix}{unit}/m"
            yield f"V/{unit}", f"V/{prefix}{unit}"
            yield f"kg*{unit}^2", f"kg*{prefix}{unit}^2"
    for cls in (EHSA, EMA, MSD):
        for name in cls.names():
            spec = cls.default().spec(name)
            if spec.unit:
                yield spec.unit, spec.display


def test_prefixed_units_read_without_pint_are_pints_values():
    # read() and from_si() skip pint for a unit with SI prefixes; pint's own reading
    # (quantity, mismatch, in_unit) must give the same unit and the same float.
    for unit, display in _pairs():
        for literal in ("0.9", "-12.5", "3e-2", "+.7", "1e400"):
            for space in ("", " "):
                text = f"{literal}{space}{display}"
                q = units.quantity(text)
                assert q is not None and units.mismatch(q, unit) == "", text
                assert units.read(text, (unit,)) == (units.in_unit(text, q, unit), unit,
                                                     ""), text


def test_prefixed_conversions_from_si_are_correctly_rounded():
    for unit, display in _pairs():
        for value in (0.3, -1.7e-5, 123456.789, 2.0**-30):
            ours = units.from_si(value, unit, display)
            pints = float(units.registry().Quantity(value, unit).to(display).magnitude)
            assert abs(ours - pints) <= abs(pints) * 2.3e-16, (value, unit, display)
            # 1 display = 10**k unit by pint; the decimal value shifted by k, rounded once
            k = round(math.log10(units.registry().Quantity(1.0, display).to(unit).magnitude))
            assert ours == float(Decimal(value).scaleb(-k)), (value, unit, display)


def test_plain_amounts_keep_the_kinds_order_and_refusals():
    assert units.read("2 kN", ("m", "N")) == (2000.0, "N", "")
    assert units.read("2 mm", ("m", "N")) == (2e-3, "m", "")
    assert units.read("3 mm/s", ("m/s", "N/s")) == (3e-3, "m/s", "")
    assert units.read("3 mm/s", ("m", "N"))[2] == units.WRONG_DIMENSION
    assert units.read("2 Nm", ("m", "N"))[2] == units.WRONG_DIMENSION
    assert units.read("2 N/m*s", ("N*s/m",))[2] == ""  # pint reads (N/m)*s
    feet, unit, _ = units.read("2 ft", ("m", "N"))  # pint's reading
    assert unit == "m" and abs(feet - 2 * 0.3048) < 1e-15
