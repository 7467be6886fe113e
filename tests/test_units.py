"""A value given with an SI prefix is the float nearest the decimal value it names.

"0.9 mm" must be exactly the float 9e-4 (what the bare "9e-4" gives), so that a file
written with display units reads back bit for bit and a command in mm is the same run
as the command in m. The expected value comes from Python's decimal arithmetic.
"""

from decimal import Decimal

from hypothesis import given, settings
from hypothesis import strategies as st

from servotwin.units import to_si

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
