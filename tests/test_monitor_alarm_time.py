"""`servotwin monitor` says when the first alarm came in seconds, on the record's own
clock, on both paths (a record file and --stream) and in the JSON summary.

The record: an MSD at rest (command 0) whose position sensor jumps by 1 mm at row JUMP.
With sigma = 1 um the residual is 1000 sigma from that sample on, so the threshold test
fires on the jump's own sample: the first alarm is at the jump's time."""

import io
import json

import pytest

from servotwin.cli.commands import main

T0, DT, JUMP, ROWS = 0.5, 1e-4, 30, 60  # the record does not start at t = 0
SIGMA = ["--model", "msd", "--sigma", "1e-6"]


def _record(jump=JUMP):
    rows = [f"{T0 + i * DT:.6f},0,{1e-3 if jump is not None and i >= jump else 0}"
            for i in range(ROWS)]
    return "t,ComC,XJ\n" + "\n".join(rows) + "\n"


def test_a_record_gives_the_first_alarm_in_seconds_in_text_and_json(tmp_path, capsys):
    path = tmp_path / "rec.csv"
    path.write_text(_record())
    assert main(["monitor", str(path), *SIGMA]) == 0
    assert f"first alarm at t = {T0 + JUMP * DT:.6g} s" in capsys.readouterr().out
    assert main(["monitor", str(path), *SIGMA, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["first_alarm_t"] == pytest.approx(T0 + JUMP * DT, abs=1e-9)
    assert "threshold" in summary["alarm"]


def test_a_stream_gives_the_first_alarm_in_seconds_on_its_own_clock(capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO(_record()))
    assert main(["monitor", "--stream", *SIGMA]) == 0
    captured = capsys.readouterr()
    last = captured.err.strip().splitlines()[-1]
    assert last.startswith(f"servotwin: monitor: first alarm at t = {T0 + JUMP * DT:.6g} s")
    assert "sample" not in last
    # the stream's rows agree: the first flagged row is the jump's
    rows = [line.split(",") for line in captured.out.splitlines()[1:]]
    first = next(r for r in rows if int(r[2]))
    assert float(first[0]) == pytest.approx(T0 + JUMP * DT, abs=1e-9)


def test_a_stream_with_a_skipped_row_keeps_the_alarm_time_of_its_sample(capsys, monkeypatch):
    text = _record().splitlines()
    text[10] = "garbage"  # a bad row before the jump: skipped, flagged, time carried on
    monkeypatch.setattr("sys.stdin", io.StringIO("\n".join(text) + "\n"))
    assert main(["monitor", "--stream", *SIGMA]) == 2  # the bad row sets the status
    err = capsys.readouterr().err
    assert f"first alarm at t = {T0 + JUMP * DT:.6g} s" in err


def test_a_quiet_stream_says_no_alarm(capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO(_record(jump=None)))
    assert main(["monitor", "--stream", *SIGMA]) == 0
    assert capsys.readouterr().err.strip().endswith("servotwin: monitor: no alarm")
