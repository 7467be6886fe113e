"""The streaming monitor: exact prediction, one-sample and array paths agreeing, state
round trips, detector thresholds against their statistics, and no false alarm on 100
nominal noisy runs of the default EHSA."""

import io
import json
import math

import numpy as np
import pytest
import scipy.integrate
from hypothesis import given, settings
from hypothesis import strategies as st

from servotwin import EHSA, MSD, ParameterError, faults
from servotwin import simulate as st_simulate
from servotwin.cli.commands import main
from servotwin.monitoring import evaluate
from servotwin.monitoring.monitor import Monitor, apparent, cusum_threshold

MSD0 = MSD.default()
DT = 1e-4


def _ramps(t):
    """A piecewise-linear command with kinks on the sample grid, and its load."""
    y = np.interp(t, [0, 0.003, 0.006, 0.02, 0.03], [0, 4e-4, 4e-4, -2e-4, -2e-4])
    f = np.interp(t, [0, 0.01, 0.015, 0.03], [0, 0, 5e3, 5e3])
    return y, f


def test_prediction_is_the_exact_msd_response():
    """Against an independent adaptive solve of M x'' + Cass x' + Krel (x - y) = -FR."""
    p = MSD0.replace(Crel=2e3, Kass=1e6)
    t = np.arange(301) * DT
    y, fr = _ramps(t)

    def rhs(tt, s):
        yy, ff = _ramps(np.array([tt]))
        dy = np.interp(tt, [0, 0.003, 0.006, 0.02, 0.03], [4e-4 / 0.003, 0, -6e-4 / 0.014, 0, 0])
        dy = (np.interp(tt + 1e-9, t, y) - np.interp(tt - 1e-9, t, y)) / 2e-9
        acc = (-p.Kass * s[0] - p.Cass * s[1] - p.Crel * (s[1] - dy) - p.Krel * (s[0] - yy[0])
               - ff[0]) / p.M
        return [s[1], acc]

    ref = scipy.integrate.solve_ivp(rhs, (0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-11,
                                    atol=1e-15, max_step=DT / 4).y[0]
    mon = Monitor.for_model(p, DT)
    r, _ = mon.replay(y, ref, fr)
    assert np.max(np.abs(r)) < 1e-9 * np.max(np.abs(ref))


def test_update_and_replay_agree_bit_for_bit():
    rng = np.random.default_rng(1)
    y = 1e-4 * rng.standard_normal(500).cumsum() * 0.01
    z = y + 1e-6 * rng.standard_normal(500)
    fr = 100.0 * rng.standard_normal(500)
    one, arrays = Monitor.for_model(EHSA.default(), DT), Monitor.for_model(EHSA.default(), DT)
    singles = [one.update(a, b, c) for a, b, c in zip(y, z, fr)]
    r, flags = arrays.replay(y, z, fr)
    assert np.array_equal(r, [s[0] for s in singles])
    assert np.array_equal(flags, [s[1] for s in singles])
    assert one.state() == arrays.state()


def test_replay_fills_given_arrays():
    rng = np.random.default_rng(2)
    y = 1e-4 * rng.standard_normal(200)
    z = y + 1e-6 * rng.standard_normal(200)
    buffers = (np.empty(200), np.empty(200, dtype=np.uint8))
    r, flags = Monitor.for_model(EHSA.default(), DT).replay(y, z, out=buffers)
    assert r is buffers[0] and flags is buffers[1]
    r_new, f_new = Monitor.for_model(EHSA.default(), DT).replay(y, z)
    assert np.array_equal(r, r_new) and np.array_equal(flags, f_new)
    with pytest.raises(ParameterError, match="out must be"):
        Monitor.for_model(EHSA.default(), DT).replay(y, z, out=(np.empty(200), np.empty(200)))


@settings(max_examples=20, deadline=None)
@given(split=st.integers(min_value=1, max_value=299))
def test_state_round_trips_through_json(split):
    rng = np.random.default_rng(split)
    y = np.full(300, 2e-4)
    z = y + 3e-6 * rng.standard_normal(300)
    whole = Monitor.for_model(EHSA.default(), DT, sigma=1e-6)
    r_all, f_all = whole.replay(y, z)
    first = Monitor.for_model(EHSA.default(), DT, sigma=1e-6)
    first.replay(y[:split], z[:split])
    second = Monitor.restore(json.loads(json.dumps(first.state())))
    r_rest, f_rest = second.replay(y[split:], z[split:])
    assert np.array_equal(r_rest, r_all[split:]) and np.array_equal(f_rest, f_all[split:])
    assert second.first_alarm == whole.first_alarm


def test_cusum_threshold_gives_its_run_length():
    """Siegmund's h against the simulated in-control run length of N(0,1) increments."""
    k, arl = 0.5, 200.0
    h = cusum_threshold(k, arl)
    rng = np.random.default_rng(0)
    lengths = []
    for _ in range(1500):
        g, n = 0.0, 0
        while g <= h:
            g = max(0.0, g + rng.standard_normal() - k)
            n += 1
        lengths.append(n)
    assert np.mean(lengths) == pytest.approx(arl, rel=0.12)


def test_threshold_follows_the_false_alarm_rate():
    mon = Monitor.for_model(MSD0, DT, sigma=1e-6, false_alarm_rate=3.0)
    per_sample = 3.0 * DT / 3
    assert math.erfc(mon.detector()["c"] / math.sqrt(2)) == pytest.approx(per_sample, rel=1e-9)


def test_apparent_mass_adds_the_lagged_damping():
    p = EHSA.default()
    m = apparent(p)
    assert m.M == pytest.approx(p.MJ + (p.CJ + p.GP / p.GQ * p.AJ**2) * p.TSV, rel=1e-12)
    assert apparent(p.replace(TSV=0.0)).M == p.MJ


def test_no_false_alarm_in_100_nominal_runs():
    """Default EHSA, 1 um transducer noise, random ramped steps and sines kept inside
    the validity region (no current, spool or pressure limit reached)."""
    p = EHSA.default()
    mon = evaluate.calibrated_monitor(p)
    records = evaluate.nominal_runs(p, 100, 0.15, seed=1)
    assert all(share == 0 for rec in records for share in rec.limits.values())
    assert evaluate.false_alarms(mon, records) == 0


def test_a_step_bias_fires_the_threshold_at_once():
    mon = Monitor.for_model(EHSA.default(), DT, sigma=1e-6)
    y = np.zeros(100)
    z = np.where(np.arange(100) >= 50, 5e-5, 0.0)
    mon.replay(y, z)
    assert mon.first_alarm == 50 and "threshold" in mon.alarm


@pytest.mark.parametrize("bad", [{"sigma": 0.0}, {"false_alarm_rate": -1.0},
                                 {"k": math.inf}])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ParameterError, match=next(iter(bad))):
        Monitor.for_model(MSD0, DT, **bad)


def test_cli_monitor_replay_and_stream(tmp_path, capsys, monkeypatch):
    rec = faults.run(EHSA.default(), faults.get("ehsa", "sensor_bias").at(onset=0.01),
                     evaluate.random_command(np.random.default_rng(0), 0.02), t_end=0.02)
    path = tmp_path / "rec.csv"
    rec.write(path)
    assert main(["monitor", str(path), "--model", "msd", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["first_alarm_t"] == pytest.approx(0.01) and summary["samples"] == 201
    monkeypatch.setattr("sys.stdin", io.StringIO(path.read_text()))
    assert main(["monitor", "--stream", "--model", "msd"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "t,residual,flags" and len(lines) == 202
    flags = [int(line.split(",")[2]) for line in lines[1:]]
    assert flags.index(next(f for f in flags if f)) == 100


def test_cli_stream_names_the_bad_row(capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO("t,ComC,XJ\n0,0,0\n1e-4,0,0\n1e-4,0,0\n"))
    assert main(["monitor", "--stream", "--model", "msd"]) == 2
    assert "row 4" in capsys.readouterr().err
    # A stroke of metres is millimetres read as metres, as records.read says too.
    monkeypatch.setattr("sys.stdin", io.StringIO("t,ComC,XJ\n0,0,0\n1e-4,2,2\n2e-4,2,2\n"))
    assert main(["monitor", "--stream", "--model", "msd"]) == 2
    assert "row 3" in capsys.readouterr().err


def test_instant_steps_are_not_read_as_ramps():
    """A nominal record of instant command steps on sample instants (a digital command,
    updated at the samples) gives no alarm. Read as ramps over one sample, a 0.3 mm step
    leaves a residual of ~0.8 % of the step (half a sample's travel at the peak rate),
    which the CUSUM takes for a fault; held to the sample and then jumped, it leaves
    only the lag the equivalent leaves out."""
    p = EHSA.default()
    r = st_simulate(p, "step:0.3mm@0.01+step:-0.3mm@0.05", t_end=0.1, every=10)
    mon = Monitor.for_model(p, DT)
    residual, flags = mon.replay(r["ComC"], r["XJ"])
    assert not flags.any()
    assert np.max(np.abs(residual)) < 0.4e-2 * 3e-4


def test_a_false_alarm_rate_the_cusum_cannot_give_is_refused():
    with pytest.raises(ParameterError, match="false_alarm_rate"):
        Monitor.for_model(MSD0, DT, false_alarm_rate=1e5)
