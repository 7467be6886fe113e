"""Calibration on the user's own nominal records (a real aileron EHSA: second-order
100 Hz valve, 5 Hz loop, +-40 mm): held-out nominal records give no alarm where the bare
equivalent alarms, a fault is still found, the file round-trips, and unsuitable records
are refused with the reason."""

import dataclasses
import io
import math

import numpy as np
import pytest

from servotwin import EHSA, InputFileError, Monitor, faults, sine, step
from servotwin.cli.commands import main
from servotwin.monitoring import evaluate
from servotwin.monitoring.calibrate import Calibration, calibrate

AILERON = EHSA.default().replace(  # ../shared/examples/aileron.toml, inlined
    GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7, XSM=3.8e-4,
    GQ=2.866, GP=5.45e10, PSR=207e5, compressible=True, BE=1.5e9, VJ=150e-6, AJ=30e-4,
    MJ=150.0, CJ=50.0, XJM=0.04)
SIZE = evaluate.sizing(AILERON)


@pytest.fixture(scope="module")
def nominal():
    return evaluate.nominal_runs(AILERON, 6, None, seed=10_000)


@pytest.fixture(scope="module")
def held_out():
    return evaluate.nominal_runs(AILERON, 12, None, seed=1)


@pytest.fixture(scope="module")
def cal(nominal):
    return calibrate(nominal, AILERON)


def test_held_out_nominal_records_raise_no_alarm(cal, held_out):
    assert evaluate.false_alarms(Monitor.from_calibration(cal), held_out) == 0
    # The bare equivalent, thresholds from the transducer noise alone, cannot hold:
    bare = Monitor.for_model(AILERON, held_out[0].dt, sigma=1e-6)
    assert evaluate.false_alarms(bare, held_out) >= len(held_out) // 2


def test_the_noise_is_the_transducer_noise(cal):
    assert cal.sigma == pytest.approx(evaluate.NOISE, rel=0.1)


def test_a_bias_and_a_gain_loss_are_still_found(cal):
    mon = Monitor.from_calibration(cal)
    for name in ("sensor_bias", "valve_gain"):
        fault = faults.sized_for(AILERON)[name].at(onset=SIZE.onset)
        command = evaluate.random_command(np.random.default_rng(5), SIZE.t_fault, SIZE)
        rec = faults.run(AILERON, fault, command, t_end=SIZE.t_fault, noise=1e-6, seed=3)
        found, delay, _ = evaluate.detect(mon, rec, fault.onset)
        assert found and delay < 0.05, name


def test_the_file_round_trips(cal, tmp_path):
    path = tmp_path / "monitor.toml"
    cal.write(path)
    text = path.read_text()
    assert "apparent mass" in text and "# m, transducer noise rms" in text
    again = Monitor.from_calibration(path)
    assert again.state() == Monitor.from_calibration(cal).state()
    assert Calibration.read(path) == cal


def test_no_excitation_is_refused(nominal):
    still = [faults.run(AILERON, None, sine(1e-6, 2.0), t_end=1.0, noise=1e-6, seed=i)
             for i in range(3)]
    with pytest.raises(InputFileError, match="no excitation"):
        calibrate(still, AILERON)


def test_a_record_at_the_end_stop_is_refused(nominal):
    far = faults.run(AILERON, None, step(0.0395) + sine(1e-3, 1.0), t_end=1.0)
    with pytest.raises(InputFileError, match="end stop"):
        calibrate([nominal[0], far], AILERON)


def test_a_fault_in_every_record_is_refused():
    leak = faults.sized_for(AILERON)["valve_gain"].at(onset=0.0, law="step")
    aged = [faults.run(AILERON, leak, evaluate.random_command(np.random.default_rng(i), 1.0,
                                                             SIZE), t_end=1.0, seed=i)
            for i in range(3)]
    with pytest.raises(InputFileError, match="fault already present"):
        calibrate(aged, AILERON)


def test_a_fault_in_one_record_is_refused(nominal):
    loss = faults.sized_for(AILERON)["valve_gain"].at(onset=0.0, law="step")
    odd = faults.run(AILERON, loss, evaluate.random_command(np.random.default_rng(9), 1.0,
                                                            SIZE), t_end=1.0, seed=9)
    with pytest.raises(InputFileError, match="record 4"):
        calibrate(nominal[:3] + [odd], None)  # without parameters: records only


def test_too_little_is_refused(nominal):
    with pytest.raises(InputFileError, match="too little"):
        calibrate([evaluate.nominal_runs(AILERON, 1, 0.3, seed=2)[0]], AILERON)


def test_too_little_is_refused_as_too_little_not_as_a_fault():
    """A record of a few loop time constants fits a loop well off the parameter file's:
    the reason given is its length, not a fault."""
    short = evaluate.nominal_runs(AILERON, 1, 0.02, seed=2)[0]
    with pytest.raises(InputFileError, match="too little"):
        calibrate([short], AILERON)


def test_cli_calibrate_then_monitor_and_stream(nominal, held_out, tmp_path, capsys,
                                               monkeypatch):
    params = tmp_path / "aileron.toml"
    params.write_text(AILERON.to_toml())
    paths = []
    for i, rec in enumerate(nominal):
        paths.append(str(tmp_path / f"n{i}.csv"))
        rec.write(paths[-1])
    out = tmp_path / "monitor.toml"
    assert main(["monitor", "calibrate", *paths, "--params", str(params), "--out",
                 str(out)]) == 0
    assert "apparent mass" in capsys.readouterr().out
    held_out[0].write(tmp_path / "rec.csv")
    assert main(["monitor", str(tmp_path / "rec.csv"), "--calibration", str(out)]) == 0
    assert "no alarm" in capsys.readouterr().out
    monkeypatch.setattr("sys.stdin", io.StringIO((tmp_path / "rec.csv").read_text()))
    assert main(["monitor", "--stream", "--calibration", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(held_out[0].t) + 1 and all(line.endswith(",0")
                                                        for line in lines[1:])
    # the calibration never overwrites a record
    assert main(["monitor", "calibrate", paths[0], "--out", paths[0]]) == 2
    assert main(["monitor", "calibrate", *paths, "--out", paths[0][:-4] + ".toml",
                 "--params", str(tmp_path / "missing.toml")]) == 2
    assert not math.isnan(Calibration.read(out).sigma)


def test_a_calibration_is_for_its_sample_rate(cal):
    from servotwin import ParameterError

    with pytest.raises(ParameterError, match="sampled every"):
        Monitor.from_calibration(cal, 2 * cal.dt)


def test_where_the_equivalent_is_exact_the_bound_forgives_no_noise():
    """Records of the MSD itself (no model error: what is left is the 1 um noise): the
    bound forgives nothing at rest and little in the mean, so the detectors, which take
    the noise themselves, see the residual whole. A bound above the smoothed residual
    at every sample, as fitted, would hold the noise's largest excursion, over a sigma."""
    from servotwin import MSD, simulate
    from servotwin.base.records import Record
    from servotwin.monitoring.monitor import activity

    msd = MSD(M=150.0, Kass=0.0, Krel=5e6, Crel=0.0, Cass=1.6e5)  # 5 Hz loop
    size = evaluate.sizing(AILERON)
    records = []
    for i in range(10):
        command = evaluate.random_command(np.random.default_rng(i), size.t_nominal, size)
        run = simulate(msd, command, t_end=size.t_nominal, dt=1e-5, every=10)
        noise = 1e-6 * np.random.default_rng(100 + i).standard_normal(len(run.t))
        records.append(Record(run.t, run.channels["y"], run.channels["x"] + noise))
    cal = calibrate(records, msd)
    assert cal.sigma == pytest.approx(1e-6, rel=0.05)
    assert cal.margin * cal.bound0 < 0.1 * cal.sigma
    bounds = [cal.margin * (cal.bound0 + cal.bound_v * ev + cal.bound_j * ej)
              for ev, ej in (activity(rec.ComC, rec.dt, cal.decay_time) for rec in records)]
    assert np.mean(np.concatenate(bounds)) < 0.3 * cal.sigma


def test_a_calibrations_monitor_is_the_one_its_file_describes(cal, tmp_path):
    from servotwin.monitoring.calibration import CalibrationFile

    path = tmp_path / "monitor.toml"
    cal.write(path)
    from_file = Monitor.from_calibration(path)
    assert cal.monitor().state() == from_file.state()
    assert Monitor.from_calibration(CalibrationFile.read(path)).state() == from_file.state()


def _steps(amplitudes, fault=None):
    """Noise-free records (a simulation's) of steps at 20 ms, healthy or with `fault`."""
    return [faults.run(EHSA.default(), fault, step(a, 0.02), t_end=0.2, noise=0.0, seed=0)
            for a in amplitudes]


def test_noise_free_step_records_give_a_monitor_that_holds_on_them_and_on_others():
    records = _steps([1e-4, 2e-4, 3e-4, -4e-4])  # both directions
    cal = calibrate(records, EHSA.default())
    # no transducer noise to measure: the floor, raised until the records pass
    assert cal.records["sigma_measured"] < cal.sigma
    assert evaluate.false_alarms(cal.monitor(), records) == 0
    assert evaluate.false_alarms(cal.monitor(), _steps([2.5e-4, -1.5e-4])) == 0
    half = dataclasses.replace(cal, sigma=cal.sigma / 2)  # the least that holds: half fails
    assert evaluate.false_alarms(half.monitor(), records) > 0


def test_a_noise_free_calibration_still_finds_a_leak():
    cal = calibrate(_steps([1e-4, 2e-4, 3e-4, -4e-4]), EHSA.default())
    leak = faults.sized_for(EHSA.default())["leakage"].at(onset=0.0)
    for rec in _steps([2.5e-4, -2.5e-4], leak):
        assert evaluate.false_alarms(cal.monitor(), [rec]) == 1
