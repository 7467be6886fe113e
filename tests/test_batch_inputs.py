"""simulate_batch takes commands and loads in every form st.simulate takes: a (t, values)
pair, a pandas Series, a function of time, a signal or its text. The rule for many: a
list is always one signal per run, a tuple always one (t, values) signal. Checked
against physics (the MSD's static deflection, its closed-form step response) and
against st.simulate of the same input; errors are short and never print the data."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.errors import ParameterError, SignalError

T_END, DT = 0.03, 1e-5
T = np.arange(0.0, T_END + DT / 2, DT)  # the run's own grid: a table on it is exact
KRELS = [5e7, 2e8]  # [N/m] two runs of different stiffness
SETTLED = 0.3  # [s] over 50 of the default MSD's slowest time constants


def _step(amp, t0=0.002):
    return np.where(T >= t0, amp, 0.0)


def _final(base, krel, kass=None):
    """The static gain x/y of the MSD: Krel / (Kass + Krel)."""
    kass = base.Kass if kass is None else kass
    return krel / (kass + krel)


def step_response(m, y0, t):
    """x(t) of M x'' + C x' + K x = Krel y0 from rest (Crel = 0), by its eigenvalues."""
    k, c = m.Kass + m.Krel, m.Cass + m.Crel
    l1, l2 = np.roots([m.M, c, k])
    return np.real(m.Krel * y0 / k * (1 - (l2 * np.exp(l1 * t) - l1 * np.exp(l2 * t))
                                     / (l2 - l1)))


@pytest.mark.parametrize("amp", [1e-3, -2e-3])  # both directions
def test_a_t_values_pair_is_one_command_for_every_run_and_settles_at_the_static_gain(amp):
    base = st.MSD(Crel=0.0)
    ds = st.simulate_batch(base, vary={"Krel": KRELS}, command=(T, _step(amp)), t_end=T_END)
    assert ds.sizes["run"] == 2
    # The table rises over the one sample before 2 ms: to second order, a step at its
    # middle, 2 ms - DT/2.
    t0 = 0.002 - DT / 2
    for r, krel in enumerate(KRELS):
        m = base.replace(Krel=krel)
        exact = np.where(T >= t0, step_response(m, amp, np.maximum(T - t0, 0.0)), 0.0)
        assert np.max(np.abs(ds.x.values[r] - exact)) < 1e-5 * abs(amp)
    # held long enough, each settles at its static gain times the command
    ds = st.simulate_batch(base, vary={"Krel": KRELS}, command=(T, _step(amp)), t_end=SETTLED,
                           keep="final")
    assert ds.x.values == pytest.approx([_final(base, k) * amp for k in KRELS], rel=1e-4)


def test_a_pair_gives_the_trajectory_st_simulate_gives_for_it():
    for base in (st.MSD(), st.EHSA.default()):
        pair = (T, _step(5e-4))
        ds = st.simulate_batch([base], command=pair, t_end=T_END)
        one = st.simulate(base, pair, t_end=T_END)
        # the MSD's batch kernel steps by its own exact discretisation: rounding apart
        assert np.max(np.abs(ds[one.position_name].values[0] - one.position)) < 1e-12
        assert one.position[-1] > 0.9 * 5e-4  # it moved: the pair was read as one step


def test_a_series_a_function_and_a_text_command_the_same_step_alike():
    base = st.MSD()

    def runs(command):
        return st.simulate_batch(base, vary={"Krel": KRELS}, command=command,
                                 t_end=T_END).x.values

    tables = [runs(f) for f in ((T, _step(1e-3)), pd.Series(_step(1e-3), index=T))]
    jumps = [runs(f) for f in (lambda t: np.where(t >= 0.002, 1e-3, 0.0), "step:1mm@0.002",
                               st.step(1e-3, t0=0.002))]
    for group in (tables, jumps):
        for x in group[1:]:
            assert np.max(np.abs(x - group[0])) < 1e-12
    for r, krel in enumerate(KRELS):  # a jump at 2 ms; the table's, a sample earlier
        m = base.replace(Krel=krel)
        assert jumps[0][r, -1] == pytest.approx(step_response(m, 1e-3, T_END - 0.002),
                                                rel=1e-6)
        assert tables[0][r, -1] == pytest.approx(
            step_response(m, 1e-3, T_END - 0.002 + DT / 2), rel=1e-5)


def test_a_load_as_a_pair_deflects_each_run_by_minus_fr_over_its_stiffness():
    base = st.MSD()
    fr = 8e3  # [N] the paper's load case
    ds = st.simulate_batch(base, vary={"Krel": KRELS}, load=(T, np.full_like(T, fr)),
                           t_end=SETTLED)
    for r, krel in enumerate(KRELS):
        assert ds.x.values[r, -1] == pytest.approx(-fr / (base.Kass + krel), rel=1e-4)


def test_a_list_is_one_signal_per_run_each_in_any_form():
    base = st.MSD()
    commands = [(T, _step(1e-3)), pd.Series(_step(-2e-3), index=T)]
    ds = st.simulate_batch([base, base], command=commands, t_end=SETTLED)  # held after T
    assert ds.x.values[0, -1] == pytest.approx(_final(base, base.Krel) * 1e-3, rel=1e-4)
    assert ds.x.values[1, -1] == pytest.approx(_final(base, base.Krel) * -2e-3, rel=1e-4)
    loads = ["step:8kN", lambda t: np.full_like(t, -8e3)]
    ds = st.simulate_batch([base, base], load=loads, t_end=SETTLED)
    assert ds.x.values[:, -1] == pytest.approx([-8e3 / (base.Kass + base.Krel),
                                                8e3 / (base.Kass + base.Krel)], rel=1e-4)


@pytest.mark.parametrize("bad, words", [
    ([T, _step(1e-3)], ["list of two arrays", "as a tuple"]),  # st.simulate's pair, as a list
    ([T, _step(1e-3), _step(1e-3)], ["list of 3 signals for 2 runs"]),
    ((T,), ["tuple of 1 items", "list for one signal per run"]),
    ((T, _step(1e-3)[:-1]), ["shape (3001,)", "shape (3000,)"]),
    (_step(1e-3), ["shape (3001,)", "(t, values)"]),
    (["step:1mm", np.zeros(3001)], ["command[1]", "shape (3001,)"]),
    (["step:1mm", "step:2kN"], ["command[1]", "is in N"]),
    (["step:1mm", (T, np.full_like(T, 2.0))], ["command[1]", "in mm?"]),
])
def test_a_command_that_is_not_one_gets_a_short_message_without_the_data(bad, words):
    with pytest.raises(SignalError) as info:
        st.simulate_batch(st.MSD(), vary={"Krel": KRELS}, command=bad, t_end=T_END)
    message = str(info.value)
    assert message.startswith("command") and "--" not in message
    assert len(message) < 450 and "\n" not in message
    assert "0.001" not in message and "array(" not in message  # no data printed
    for word in words:
        assert word in message


def test_a_bad_load_in_a_list_is_named_by_its_run():
    with pytest.raises(SignalError, match=r"^load\[0\]: .* is in m"):
        st.simulate_batch([st.MSD(), st.MSD()], load=["step:1mm", "step:1kN"], t_end=T_END)


@settings(max_examples=40, deadline=None)
@given(hs.one_of(hs.lists(hs.one_of(hs.none(), hs.floats(), hs.text(max_size=8)),
                          max_size=4),
                 hs.tuples(hs.lists(hs.floats(), max_size=4), hs.lists(hs.floats(), max_size=4)),
                 hs.text(max_size=20)))
def test_hostile_batch_commands_give_a_servotwin_error_or_runs(value):
    try:
        ds = st.simulate_batch(st.MSD(), vary={"Krel": KRELS}, command=value, t_end=1e-3)
    except (SignalError, ParameterError) as exc:
        assert len(str(exc)) < 600 and "\n" not in str(exc)
    else:
        assert np.isfinite(ds.x.values).all()
