"""Hostile samples (issue 16): a non-finite or non-numeric sample is refused and leaves
the monitor as it was, so that a later fault still raises its alarm; streams skip and
flag a bad row and go on; settings whose thresholds leave the float range get one line."""

import io
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from servotwin import MSD, ParameterError
from servotwin.cli.commands import main
from servotwin.monitoring.monitor import INVALID, Monitor

MSD0 = MSD.default()
DT = 1e-4


def _steady(mon, n=50):
    for _ in range(n):
        mon.update(0.0, 0.0)


@pytest.mark.parametrize("bad", [(math.nan, 0.0, 0.0), (0.0, math.nan, 0.0),
                                 (0.0, math.inf, 0.0), (0.0, 0.0, -math.inf)])
def test_a_non_finite_sample_is_refused_and_changes_nothing(bad):
    mon = Monitor.for_model(MSD0, DT, sigma=1e-6)
    _steady(mon)
    before = mon.state()
    with pytest.raises(ParameterError, match="finite"):
        mon.update(*bad)
    assert mon.state() == before
    _steady(mon)
    assert mon.alarm == []  # XJ = inf latched nothing
    r, flags = mon.update(0.0, 1e-2)  # a 10 mm error
    assert r == pytest.approx(1e-2, rel=1e-6) and flags


def test_replay_refuses_a_non_finite_sample_and_changes_nothing():
    mon = Monitor.for_model(MSD0, DT, sigma=1e-6)
    _steady(mon)
    before = mon.state()
    z = np.zeros(100)
    z[40] = np.nan
    with pytest.raises(ParameterError, match="sample 40"):
        mon.replay(np.zeros(100), z)
    assert mon.state() == before
    _, flags = mon.replay(np.zeros(100), np.full(100, 1e-2))
    assert flags.all()


@pytest.mark.parametrize("bad", ["0.1", None, [0.1], b"1"])
def test_a_non_number_is_a_servotwin_error(bad):
    mon = Monitor.for_model(MSD0, DT)
    with pytest.raises(ParameterError, match="must be a number"):
        mon.update(bad, 0.0)


def test_hold_carries_the_prediction_one_step():
    """A held sample is the same step as an update with the command repeated."""
    one, two = Monitor.for_model(MSD0, DT), Monitor.for_model(MSD0, DT)
    for mon in (one, two):
        mon.update(0.0, 0.0)
        mon.update(1e-4, 0.0)
    one.hold()
    two.update(1e-4, 0.0)
    a, b = one.state(), two.state()
    assert (a["x"], a["v"]) == (b["x"], b["v"])


@settings(max_examples=30, deadline=None)
@given(st.lists(st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e-3, 0.0, 2e-4]),
                min_size=1, max_size=20))
def test_no_sample_makes_the_monitor_blind(values):
    """Whatever came before, a 10 mm error after settling raises an alarm."""
    mon = Monitor.for_model(MSD0, DT, sigma=1e-6)
    for v in values:
        try:
            mon.update(0.0, v)
        except ParameterError:
            pass
    mon = mon.fresh()
    _steady(mon)
    assert mon.update(0.0, 1e-2)[1]


def _stream(monkeypatch, text, *extra):
    monkeypatch.setattr("sys.stdin", io.StringIO(text))
    return main(["monitor", "--stream", "--model", "msd", *extra])


def test_a_stream_reports_a_bad_row_flags_it_and_goes_on(capsys, monkeypatch):
    rows = [f"{k * 1e-4:.4g},0,0" for k in range(6)]
    rows[3] = "3e-4,0,oops"
    code = _stream(monkeypatch, "t,ComC,XJ\n" + "\n".join(rows) + "\n")
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert lines[0] == "t,residual,flags" and len(lines) == 7
    assert lines[4] == f"0.0003,,{INVALID}"  # no residual written for it
    assert [line.split(",")[2] for line in lines[5:]] == ["0", "0"]
    assert "row 5" in err and code == 2  # the rows after it were all monitored


def test_strict_stops_at_the_bad_row(capsys, monkeypatch):
    code = _stream(monkeypatch, "t,ComC,XJ\n0,0,0\n1e-4,nan,0\n2e-4,0,0\n", "--strict")
    out, err = capsys.readouterr()
    assert code == 2 and len(out.splitlines()) == 2 and err.count("\n") == 1


def test_a_one_sample_stream_prints_its_result(capsys, monkeypatch):
    assert _stream(monkeypatch, "t,ComC,XJ\n0,1e-4,1e-4\n") == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == ["t,residual,flags", "0,0,0"]


@pytest.mark.parametrize("rate", ["1e-300", "1e300"])
def test_a_false_alarm_rate_out_of_range_is_one_line(tmp_path, capsys, rate):
    path = tmp_path / "rec.csv"
    path.write_text("t,ComC,XJ\n0,0,0\n1e-4,0,0\n2e-4,0,0\n")
    assert main(["monitor", str(path), "--model", "msd", "--false-alarm-rate", rate]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "false_alarm_rate" in err


def test_a_record_with_a_tiny_step_is_one_line(tmp_path, capsys):
    path = tmp_path / "rec.csv"
    path.write_text("t,ComC,XJ\n0,0,0\n1e-300,0,0\n2e-300,0,0\n")
    assert main(["monitor", str(path), "--model", "msd"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert not (tmp_path / "out.csv").exists()


def test_numpy_scalars_are_settings_and_bools_are_not():
    mon = Monitor.for_model(MSD0, np.float32(1e-4), sigma=np.float64(1e-6))
    assert mon.dt == pytest.approx(1e-4)
    with pytest.raises(ParameterError, match="sigma"):
        Monitor.for_model(MSD0, DT, sigma=True)
