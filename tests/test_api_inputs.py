"""Inputs the way scientists hold them: arrays, Series and functions as commands and
loads; initial conditions by state name or in trim. Checked against physics: the free
response of a damped oscillator in closed form, static stiffness under load, equilibrium
(nothing moves in trim), and the same motion whichever form the same command takes."""

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.errors import ParameterError, SignalError

KRELS = 5e7  # [N/m] the default servos' Krel (paper Fig. 10)
FR = 8e3  # [N] the paper's load case: settles at -FR/Krel = -1.6e-4 m


def free_response(m, c, k, x0, v0, t):
    """x(t) of M x'' + c x' + k x = 0 from (x0, v0), in closed form (roots of the
    characteristic polynomial; a double root by its limit)."""
    s1, s2 = np.roots([m, c, k]).astype(complex)
    if abs(s1 - s2) < 1e-9 * abs(s1):
        return np.real((x0 + (v0 - s1 * x0) * t) * np.exp(s1 * t))
    a = (v0 - s2 * x0) / (s1 - s2)
    return np.real(a * np.exp(s1 * t) + (x0 - a) * np.exp(s2 * t))


# ---- commands as arrays, Series and functions ----------------------------------------

def test_a_command_as_arrays_a_series_or_a_spec_moves_the_servo_alike():
    t = np.linspace(0.0, 0.03, 3001)  # 10 us apart: the run's grid
    y = 5e-4 * np.sin(2 * np.pi * 30 * t)
    p = st.MSD()
    spec = st.simulate(p, "sine:0.5mm,30Hz", t_end=0.03)
    for command in ((t, y), [t, y], pd.Series(y, index=t), st.table(t, y)):
        run = st.simulate(p, command, t_end=0.03)
        # the table is linear between samples 10 us apart: 1e-4 of the peak at most
        assert np.max(np.abs(run.position - spec.position)) < 1e-4 * 5e-4


def test_a_function_of_time_is_a_command_with_its_rate():
    p = st.EHSA.default()

    def sine(t):
        return -5e-4 * np.sin(2 * np.pi * 30 * t)  # a negative amplitude: the other way

    run = st.simulate(p, sine, t_end=0.03)
    spec = st.simulate(p, "sine:-0.5mm,30Hz", t_end=0.03)
    assert np.max(np.abs(run.position - spec.position)) < 1e-7 * 5e-4


def test_a_jump_written_into_a_function_is_a_jump():
    def jump(t):
        return np.where(t >= 0.01, -1e-3, 0.0)

    p = st.MSD(Crel=2e4)  # a derivative gain sees the jump's impulse
    run = st.simulate(p, jump, t_end=0.03)
    spec = st.simulate(p, "step:-1mm@0.01", t_end=0.03)
    assert np.max(np.abs(run.position - spec.position)) < 1e-9


def test_a_series_indexed_by_timedeltas_in_mm_is_read_in_si():
    t = pd.to_timedelta(np.linspace(0.0, 0.02, 5), unit="s")
    s = pd.Series([0.0, 1.0, 1.0, 1.0, 1.0], index=t)
    s.attrs["units"] = "mm"
    signal = st.simulate(st.MSD(), s, t_end=0.02)["y"]
    assert signal[-1] == pytest.approx(1e-3)


def test_a_load_as_a_function_pushes_the_msd_by_minus_fr():
    p = st.MSD()
    run = st.simulate(p, None, lambda t: np.full_like(t, FR), t_end=0.01, x0="trim")
    assert np.all(run["F"] == -FR)
    assert np.allclose(run.position, -FR / KRELS, rtol=1e-9, atol=0)


@pytest.mark.parametrize("bad, words", [
    (np.zeros(10_000), ["shape (10000,)", "(t, values)"]),
    (np.ones((3, 3)), ["shape (3, 3)"]),
    (9e-4, ["number 0.0009", "st.step(0.0009)"]),
    ({"t": [0, 1]}, ["type dict"]),
    ((np.arange(5.0), np.arange(4.0)), ["shape (5,)", "shape (4,)"]),
    ((np.arange(5.0),), ["type tuple"]),
])
def test_a_signal_that_is_not_one_gets_a_short_message_without_the_data(bad, words):
    with pytest.raises(SignalError) as info:
        st.simulate(st.EHSA.default(), bad, t_end=0.01)
    message = str(info.value)
    assert message.startswith("command: ") and "--" not in message
    assert len(message) < 400 and "\n" not in message
    for word in words:
        assert word in message


def test_a_function_that_fails_or_returns_the_wrong_shape_is_refused_by_name():
    def broken(t):
        raise ValueError("no")

    with pytest.raises(SignalError, match="command: the function broken .* ValueError"):
        st.simulate(st.EHSA.default(), broken, t_end=0.01)
    with pytest.raises(SignalError, match="load: the function <lambda> returned shape"):
        st.simulate(st.EHSA.default(), None, lambda t: t[:3], t_end=0.01)
    with pytest.raises(SignalError, match="load: the function <lambda> is not finite"):
        st.simulate(st.MSD(), None, lambda t: np.full_like(t, np.nan), t_end=0.01)


def test_a_long_table_beyond_the_stroke_is_refused_without_its_points():
    t = np.linspace(0.0, 1.0, 100_000)
    with pytest.raises(SignalError) as info:
        st.simulate(st.EHSA.default(), (t, 2.0 * np.ones_like(t)), t_end=0.01)
    assert "in mm?" in str(info.value) and len(str(info.value)) < 300


@settings(max_examples=60, deadline=None)
@given(hs.one_of(hs.none(), hs.booleans(), hs.text(max_size=20), hs.binary(max_size=10),
                 hs.lists(hs.floats(), max_size=6), hs.tuples(hs.floats(), hs.floats()),
                 hs.dictionaries(hs.text(max_size=3), hs.integers(), max_size=3)))
def test_hostile_commands_give_a_signal_error_or_a_run(value):
    try:
        st.simulate(st.MSD(), value, t_end=0.001)
    except (SignalError, ParameterError) as exc:
        assert len(str(exc)) < 600 and "\n" not in str(exc)


# ---- initial conditions --------------------------------------------------------------

@pytest.mark.parametrize("x0, v0", [(1e-3, 0.0), (-2e-3, 0.05), (0.0, -0.1)])
def test_the_msd_from_x0_follows_the_closed_form_free_response(x0, v0):
    p = st.MSD(M=200.0, Kass=1e6, Krel=5e7, Crel=1e4, Cass=5e4)  # underdamped
    run = st.simulate(p, t_end=0.02, x0={"x": x0, "v": v0})
    want = free_response(p.M, p.Cass + p.Crel, p.Kass + p.Krel, x0, v0, run.t)
    scale = max(abs(x0), abs(v0) / p.wn)
    assert np.max(np.abs(run.position - want)) < 1e-9 * scale


@pytest.mark.parametrize("model", [st.EHSA, st.EMA])
def test_the_ideal_full_models_from_a_position_follow_their_free_response(model):
    p = model.default().ideal()
    m = st.equivalent(p).msd
    run = st.simulate(p, t_end=0.02, x0={"XJ": "-1.5 mm", "DXJ": "20 mm/s"})
    want = free_response(m.M, m.Cass + m.Crel, m.Kass + m.Krel, -1.5e-3, 0.02, run.t)
    assert run.position[0] == -1.5e-3 and run["DXJ"][0] == 0.02
    assert np.max(np.abs(run.position - want)) < 1e-6 * 1.5e-3


@pytest.mark.parametrize("model", [st.EHSA, st.EMA, st.MSD])
@pytest.mark.parametrize("load", [FR, -FR])
def test_trim_under_a_constant_load_starts_at_its_static_deflection_and_stays(model, load):
    run = st.simulate(model.default(), None, st.step(load), t_end=0.02, x0="trim")
    # the paper's load case: the servo settles at -FR/Krel (Kass = 0)
    assert run.position[0] == pytest.approx(-load / KRELS, rel=1e-6)
    assert np.max(np.abs(run.position - run.position[0])) < 1e-9 * abs(load / KRELS)


def test_trim_of_a_datasheet_actuator_balances_the_load_on_the_piston():
    from servotwin.params import datasheet

    p = st.EHSA.from_datasheet(datasheet.example("ehsa"))  # orifice law, compressible
    run = st.simulate(p, "step:1mm@0.02", "step:-5kN", t_end=0.02, x0="trim", every=10)
    # at rest: AJ·PJ = Kaer·XJ + FR, and nothing moves before the command's step
    force = p.AJ * run["PJ"][0]
    assert force == pytest.approx(p.Kaer * run.position[0] - 5e3, rel=1e-6)
    assert np.max(np.abs(run["DXJ"])) < 1e-9
    assert np.max(np.abs(run.position - run.position[0])) < 1e-10


def test_trim_holds_the_command_from_before_the_start():
    p = st.EHSA.default()
    run = st.simulate(p, st.table([0.0, 1.0], [2e-3, 2e-3]), st.step(FR), t_end=0.02,
                      x0="trim")
    assert run.position[0] == pytest.approx(2e-3 - FR / KRELS, rel=1e-6)


@pytest.mark.parametrize("p, x0, words", [
    (st.EHSA.default(), {"Q": 1.0}, ["'Q' is not a state", "XS [m]", "DXJ [m/s]"]),
    (st.EHSA.default(), {"PJ": 1e5}, ["PJ is no state", "incompressible"]),
    (st.EHSA.default(), {"VS": 0.1}, ["first order"]),
    (st.EMA.default(), {"XM": 1e-3}, ["rigid"]),
    (st.EMA.default().replace(L=0.0), {"I": 1.0}, ["L = 0"]),
    (st.EHSA.default(), {"XJ": "6 cm"}, ["beyond the end stop"]),
    (st.EHSA.default(), {"XJ": "2 kN"}, ["x0 XJ"]),
    (st.MSD(), "rest", ["a str is not allowed", "'trim'"]),
    (st.MSD(Kass=0.0, Krel=0.0), "trim", ["no rest position"]),
])
def test_an_initial_state_that_cannot_be_is_refused_by_name(p, x0, words):
    with pytest.raises(st.ServotwinError) as info:
        st.simulate(p, t_end=0.01, x0=x0)
    for word in words:
        assert word in str(info.value)
    assert str(info.value).startswith("x0")


def test_a_compressible_ehsa_starts_at_a_given_pressure():
    p = st.EHSA.default().replace(compressible=True)
    run = st.simulate(p, t_end=1e-4, x0={"PJ": "1 MPa"})
    assert run["PJ"][0] == 1e6
    # the pressure pushes the piston from rest: AJ·PJ/MJ is its first acceleration
    a0 = (run["DXJ"][1] - run["DXJ"][0]) / (run.t[1] - run.t[0])
    assert a0 == pytest.approx(p.AJ * 1e6 / p.MJ, rel=0.05)


def test_the_command_line_takes_x0_and_names_its_flags(capsys, tmp_path):
    from servotwin.cli.commands import main

    out = tmp_path / "run.csv"
    assert main(["simulate", "ehsa", "--load", "step:8kN", "--x0", "trim", "--t-end", "0.01",
                 "--out", str(out)]) == 0
    frame = pd.read_csv(out)
    assert frame["XJ"].iloc[0] == pytest.approx(-FR / KRELS, rel=1e-6)
    assert main(["simulate", "ehsa", "--x0", "PJ=1", "--t-end", "0.01"]) == 2
    assert capsys.readouterr().err.startswith("servotwin: error: --x0: PJ is no state")
    assert main(["simulate", "ehsa", "--command", "step:8kN"]) == 2
    assert "error: --command: 'step:8kN' is in N" in capsys.readouterr().err


def test_python_errors_name_arguments_not_flags(tmp_path):
    with pytest.raises(st.InputFileError) as info:
        st.EHSA.read(tmp_path / "none.toml")
    assert "--" not in str(info.value) and "parameter file" in str(info.value)
    bad = tmp_path / "bad.toml"
    bad.write_text('GAP = "-1 mA/m"\n')
    with pytest.raises(ParameterError) as info:
        st.EHSA.read(bad)
    assert "--" not in str(info.value) and "GAP" in str(info.value)
    with pytest.raises(SignalError) as info:
        st.simulate(st.EHSA.default(), "stp:1mm")
    assert str(info.value).startswith("command: ")
    assert math.isfinite(st.simulate(st.EHSA.default(), "step:1mm", t_end=0.01).position[-1])


def test_a_comparison_starts_both_models_in_the_same_state():
    p = st.EHSA.default()
    trimmed = st.compare(p, None, st.step(-FR), t_end=0.02, x0="trim")
    # both at the static deflection +FR/Krel from the start, and neither moves
    assert trimmed.full.position[0] == pytest.approx(FR / KRELS, rel=1e-6)
    assert trimmed.equivalent.position[0] == pytest.approx(FR / KRELS, rel=1e-9)
    assert trimmed.max_rel_diff < 1e-6
    kicked = st.compare(p, t_end=0.02, x0={"XJ": "1 mm", "DXJ": "-10 mm/s"})
    assert kicked.equivalent.position[0] == 1e-3 and kicked.equivalent["v"][0] == -0.01
    assert kicked.max_rel_diff < 0.02  # the paper's servo: within 2 % of its equivalent
