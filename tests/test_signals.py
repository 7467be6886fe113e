"""Signals: values, analytic rates, limits at jumps, specs with units."""

import numpy as np
import pytest

import servotwin as st
from servotwin.models import signals

T = np.linspace(0.0, 0.2, 20001)


@pytest.mark.parametrize("sig", [st.ramp(0.1, t0=0.01), st.sine(1e-3, 25.0, t0=0.02),
                                 st.chirp(1e-3, 5.0, 50.0, t1=0.15, t0=0.01),
                                 st.table([0.0, 0.05, 0.1, 0.3], [0.0, 1e-3, -1e-3, 0.0])])
def test_rate_is_the_derivative_of_the_value(sig):
    # Central differences of the value match the analytic rate away from kinks.
    v = sig.value(T)
    numeric = np.gradient(v, T)
    rate = sig.rate(T)
    smooth = np.abs(np.gradient(rate, T)) * (T[1] - T[0]) < 0.05 * (np.max(np.abs(rate)) + 1e-30)
    smooth[:2] = smooth[-2:] = False
    assert np.allclose(numeric[smooth], rate[smooth], rtol=1e-3,
                       atol=1e-4 * np.max(np.abs(rate)))


def test_step_left_and_right_limits():
    s = st.step("0.9 mm", t0="10 ms")
    t = np.array([0.0, 0.01, 0.02])
    assert s.value(t) == pytest.approx([0.0, 9e-4, 9e-4], rel=1e-15)
    assert s.value(t, left=True) == pytest.approx([0.0, 0.0, 9e-4], rel=1e-15)


def test_specs_with_units_and_sums():
    s = signals.parse("step:0.9mm@0.01+sine:0.1 mm,10Hz", "command")
    t = np.array([0.005, 0.025])
    expected = np.where(t >= 0.01, 9e-4, 0.0) + 1e-4 * np.sin(2 * np.pi * 10 * t)
    assert np.allclose(s.value(t), expected, rtol=1e-12)
    load = signals.parse("step:8kN", "load")
    assert load.amp == 8000.0 and load.unit == "N"
    assert signals.parse("ramp:100 mm/s", "command").slope == pytest.approx(0.1)
    assert signals.parse("step:1e-3", "command").amp == 1e-3  # bare is SI


def test_chirp_sweeps_between_its_frequencies():
    c = st.chirp(1.0, 10.0, 100.0, t1=1.0)
    t = np.linspace(0, 1, 200001)
    up = t[1:][(c.value(t)[:-1] < 0) & (c.value(t)[1:] >= 0)]
    # Between upward zero crossings one period passes at the frequency of the midpoint.
    measured = 1 / np.diff(up)
    assert np.allclose(measured, 10.0 + 90.0 * 0.5 * (up[1:] + up[:-1]), rtol=2e-3)
    assert measured[0] < 20 and measured[-1] > 95


def test_csv_table_with_unit_in_header(tmp_path):
    path = tmp_path / "cmd.csv"
    path.write_text("t,value [mm]\n0,0\n0.01,1\n0.02,1\n")
    s = signals.parse(f"csv:{path}", "command")
    assert s.value(np.array([0.005]))[0] == pytest.approx(5e-4)
    assert s.rate(np.array([0.005]))[0] == pytest.approx(0.1)
    r = st.simulate(st.MSD(), s, t_end=0.05)
    assert r["x"][-1] == pytest.approx(1e-3, rel=1e-2)
