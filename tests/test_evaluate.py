"""The evaluation harness: every fault at its default severity detected, the required
ones within 50 ms of onset, faults named, and the table and plot written."""

import json
import os
import signal

import numpy as np
import pytest

from servotwin import EHSA, EMA, faults
from servotwin.base import interrupt
from servotwin.cli.commands import main
from servotwin.monitoring import evaluate

FAST = ("leakage", "friction", "valve_gain", "spool_jam", "sensor_bias")


@pytest.fixture(scope="module")
def ehsa_evaluation():
    return evaluate.evaluate(EHSA.default(), nominal=5, with_isolation=False)


def test_every_ehsa_fault_is_detected(ehsa_evaluation):
    rows = {r["fault"]: r for r in ehsa_evaluation.rows}
    assert set(rows) == set(faults.faults_for("ehsa"))
    assert all(r["detected"] for r in rows.values())
    assert ehsa_evaluation.false_alarms == 0


@pytest.mark.parametrize("name", FAST)
def test_required_faults_within_50_ms(ehsa_evaluation, name):
    row = next(r for r in ehsa_evaluation.rows if r["fault"] == name)
    assert 0.0 <= row["delay_ms"] < 50.0


def test_no_false_alarm_with_a_known_load():
    """Nominal runs with a random load given to the monitor: the MSD carries the load
    exactly (F = -FR), and no limit of the validity region is reached."""
    p = EHSA.default()
    mon = evaluate.calibrated_monitor(p, runs=3, loaded=True)
    records = evaluate.nominal_runs(p, 20, 0.15, seed=2, loaded=True)
    peaks = [np.max(np.abs(rec.FR)) for rec in records]
    assert min(peaks) > 0.0 and 0.5 * evaluate.LOAD_MAX < max(peaks) <= evaluate.LOAD_MAX
    assert all(share == 0 for rec in records for share in rec.limits.values())
    assert evaluate.false_alarms(mon, records) == 0


def test_every_ema_fault_is_detected():
    ev = evaluate.evaluate(EMA.default(), nominal=3, with_isolation=False)
    assert all(r["detected"] for r in ev.rows) and ev.false_alarms == 0


@pytest.mark.parametrize("name", ["leakage", "spool_jam", "sensor_bias", "torque_motor"])
def test_isolation_names_the_fault(name):
    """A torque-motor loss is named together with the valve-gain and supply losses:
    from XJ alone all three are the same loss of Krel."""
    ev = evaluate.evaluate(EHSA.default(), nominal=1, names=[name])
    row = ev.rows[0]
    assert row["isolated"], row
    if name == "torque_motor":
        assert "valve_gain" in row["named"].split("|")


def test_outputs_are_written(ehsa_evaluation, tmp_path):
    evaluate.write(ehsa_evaluation, tmp_path / "out")
    names = sorted(os.listdir(tmp_path / "out"))
    assert names == ["delays.png", "summary.json", "table.csv", "table.md"]
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(summary["faults"]) == len(ehsa_evaluation.rows)
    assert (tmp_path / "out" / "delays.png").read_bytes()[:4] == b"\x89PNG"


def test_outputs_interrupted_while_plotting_leave_the_folder_as_it_was(ehsa_evaluation,
                                                                        tmp_path, monkeypatch):
    """An interrupt after three of the four files: none of them reaches the folder."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "table.md").write_text("earlier run\n")

    def interrupted(evaluation, path):
        raise interrupt.Interrupted(signal.SIGINT)

    monkeypatch.setattr(evaluate, "plot", interrupted)
    with pytest.raises(interrupt.Interrupted):
        evaluate.write(ehsa_evaluation, out)
    assert os.listdir(out) == ["table.md"] and (out / "table.md").read_text() == "earlier run\n"
    assert os.listdir(tmp_path) == ["out"]  # no temporary folder left beside it


def test_cli_faults_evaluate(tmp_path, capsys):
    out = tmp_path / "ev"
    assert main(["faults", "evaluate", "--fault", "leakage", "--runs", "2", "--trials", "1",
                 "--load", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| leakage |" in text and "False alarms: 0 in 2" in text
    assert "random known load" in text
    row = json.loads((out / "summary.json").read_text())["faults"][0]
    assert row["detected"] and row["delay_ms"] < 50.0
    assert (out / "table.csv").exists()


def test_cli_unknown_fault_is_one_line(capsys):
    assert main(["faults", "evaluate", "--fault", "leak"]) == 2
    err = capsys.readouterr().err
    assert "leak" in err and err.count("\n") == 1


def test_cli_unwritable_out_fails_before_any_run(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["faults", "evaluate", "--out", str(blocker)]) == 2
    assert "is a file" in capsys.readouterr().err
    assert main(["faults", "evaluate", "--out", str(tmp_path / "no" / "dir")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert sorted(os.listdir(tmp_path)) == ["file"]
