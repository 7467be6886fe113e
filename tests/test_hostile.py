"""Every reproducer of issue 16 (hostile input, resource limits): one line on stderr,
exit 2, no file written and no input changed, or a correct run.

The monitor's own items (NaN samples, --stream rows, --false-alarm-rate 1e-300, records
with dt = 1e-300, Monitor.update("0.1", 0)) are tested beside the monitor.
"""

import os
import stat

import numpy as np
import pytest

import servotwin as st
from servotwin import EHSA, MSD, sweep
from servotwin.base import memory, records
from servotwin.cli.commands import main
from servotwin.errors import (
    InputFileError,
    OutputFileError,
    ResourceError,
    ResultError,
    SignalError,
    StepSizeError,
    UnitError,
)
from servotwin.models import signals

RECORD = "t,ComC,XJ\n" + "".join(f"{i * 1e-3:g},0.001,{1e-5 * i:g}\n" for i in range(40))
TABLE = "t,value\n0,0\n0.01,0.001\n"


@pytest.fixture
def where(tmp_path):
    """(input folder with a record, a command table, a parameter file; empty output
    folder)."""
    inputs, out = tmp_path / "in", tmp_path / "out"
    inputs.mkdir()
    out.mkdir()
    (inputs / "rec.csv").write_text(RECORD)
    (inputs / "cmd.csv").write_text(TABLE)
    (inputs / "p.toml").write_text('GAP = "1e4 mA/m"\n')
    return inputs, out


def _tree(folder):
    return {p.relative_to(folder): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def refused(capsys, argv, *fragments, folders=()):
    """Run the CLI; check exit 2, one error line (holding `fragments`), nothing on
    stdout, no traceback, and no change in `folders`."""
    before = [_tree(f) for f in folders]
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("servotwin: error: "), err
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    assert [_tree(f) for f in folders] == before
    return lines[0]


# ---- no input is ever overwritten ---------------------------------------------------

def test_monitor_out_naming_its_record_is_refused(capsys, where):
    inputs, _ = where
    rec = inputs / "rec.csv"
    refused(capsys, ["monitor", rec, "--model", "msd", "--out", rec], "--out", "names an input",
            folders=where)


def test_simulate_out_naming_its_command_table_is_refused(capsys, where):
    inputs, _ = where
    cmd = inputs / "cmd.csv"
    refused(capsys, ["simulate", "ehsa", "--command", f"csv:{cmd}", "--out", cmd],
            "names an input", folders=where)


def test_out_naming_the_parameter_file_through_another_path_is_refused(capsys, where):
    inputs, _ = where
    link = inputs / "link.csv"
    os.link(inputs / "rec.csv", link)  # the same file under two names
    refused(capsys, ["monitor", inputs / "rec.csv", "--model", "msd", "--out", link],
            "names an input", folders=where)


@pytest.mark.parametrize("option", ["--out", "--plot"])
def test_an_empty_output_name_is_refused(capsys, where, option):
    refused(capsys, ["simulate", "msd", option, ""], option, "empty", folders=where)


# ---- memory: refused before any allocation --------------------------------------------

@pytest.mark.parametrize("argv, fragment", [
    (["simulate", "ehsa", "--t-end", "500", "--dt", "1e-5"], "GiB"),
    (["simulate", "ehsa", "--t-end", "500", "--dt", "1e-5", "--every", "100000"], "GiB"),
    (["sweep", "ehsa", "--tolerance", "AJ=2%", "--samples", "1000000000"], "--samples"),
    (["sweep", "ehsa", "--vary", "GAP=1:10:log:1000000000"], "--vary"),
    (["sweep", "msd", "--vary", "M=1:10:30000", "--vary", "Krel=1:10:30000"], "grid"),
])
def test_requests_beyond_the_memory_budget_are_refused_at_once(capsys, where, argv, fragment):
    refused(capsys, argv, fragment, "memory", folders=where)


def test_a_trajectory_batch_beyond_the_budget_is_refused_before_sampling():
    with pytest.raises(ResourceError, match="keep='trajectory'"):
        st.simulate_batch(EHSA.default(), vary={"GAP": np.linspace(1, 10, 20_000)},
                          command="step:0.9mm", keep="trajectory")


def test_the_budget_is_a_fifth_of_the_memory_and_the_largest_run_fits_it():
    assert memory.budget() == pytest.approx(0.2 * memory.physical())
    steps = int(memory.budget() / (memory.STEP_BYTES + 9 * memory.KEPT_BYTES)) - 2
    assert memory.estimate(steps, steps + 1, 9) <= memory.budget()
    assert memory.estimate(2 * steps, 2 * steps + 1, 9) > memory.budget()


# ---- readers: regular files of bounded size, BOM allowed -------------------------------

@pytest.mark.parametrize("argv", [
    ["simulate", "ehsa", "--params", "/dev/zero"],
    ["monitor", "/dev/zero", "--model", "msd"],
    ["simulate", "ehsa", "--command", "csv:/dev/zero"],
])
def test_device_files_are_refused_without_reading_them(capsys, where, argv):
    refused(capsys, argv, "/dev/zero", "not a regular file", folders=where)


def test_a_fifo_is_refused_without_waiting_for_a_writer(capsys, where):
    inputs, _ = where
    fifo = inputs / "fifo.csv"
    os.mkfifo(fifo)
    refused(capsys, ["simulate", "ehsa", "--command", f"csv:{fifo}"], "not a regular file")


def test_a_table_above_the_size_bound_is_refused(monkeypatch, where):
    inputs, _ = where
    from servotwin.base import csvfile

    monkeypatch.setattr(csvfile, "max_table_bytes", lambda: 10)
    with pytest.raises(InputFileError, match="MiB allowed"):
        records.read(inputs / "rec.csv")


BOM = b"\xef\xbb\xbf"


def test_a_bom_is_read_in_records_tables_and_parameter_files(where):
    inputs, _ = where
    (inputs / "bom_rec.csv").write_bytes(BOM + RECORD.encode())
    (inputs / "bom_cmd.csv").write_bytes(BOM + TABLE.encode())
    (inputs / "bom.toml").write_bytes(BOM + b'GAP = "2e4 mA/m"\n')
    assert len(records.read(inputs / "bom_rec.csv").t) == 40
    assert signals.parse(f"csv:{inputs / 'bom_cmd.csv'}").v[-1] == 0.001
    assert EHSA.read(inputs / "bom.toml").GAP == pytest.approx(20.0)


def test_a_401_digit_toml_integer_is_one_line(capsys, where):
    inputs, _ = where
    (inputs / "big.toml").write_text("GAP = " + "9" * 401 + "\n")
    refused(capsys, ["simulate", "ehsa", "--params", inputs / "big.toml"], "GAP",
            "401 digits", "float range", folders=where)


def test_a_toml_integer_beyond_pythons_digit_limit_is_one_line(capsys, where):
    inputs, _ = where
    (inputs / "huge.toml").write_text("GAP = " + "9" * 5000 + "\n")
    refused(capsys, ["simulate", "ehsa", "--params", inputs / "huge.toml"], "TOML")


def test_a_toml_array_nested_20000_deep_is_one_line(capsys, where):
    inputs, _ = where
    (inputs / "deep.toml").write_text("GAP = " + "[" * 20000 + "]" * 20000 + "\n")
    refused(capsys, ["simulate", "ehsa", "--params", inputs / "deep.toml"], "nested too deep")


# ---- numbers: one gate -----------------------------------------------------------------

@pytest.mark.parametrize("argv, fragments", [
    (["simulate", "ehsa", "--t-end", "1e300", "--dt", "1e-300"], ["t_end/dt", "inf"]),
    (["simulate", "ehsa", "--every", "99999999999999999999"], ["--every", "<= 1e+09"]),
    (["simulate", "ehsa", "--every", "5001"], ["every", "<= 5000"]),
    (["sweep", "ehsa", "--tolerance", "AJ=1e308"], ["--tolerance", "float range"]),
    (["design", "ehsa", "--wn", "1e308", "--zeta", "0.7"], ["wn", "float range"]),
    (["design", "ehsa", "--wn", "inf", "--zeta", "0.7"], ["--wn", "inf"]),
    (["freqresp", "ehsa", "--set", "GAP=1e-300"], ["GAP = 1e-300"]),
    (["freqresp", "ema", "--set", "R=6.65e-137", "--set", "KT=3.43e+178"], ["R = 6.65e-137"]),
    (["simulate", "ehsa", "--command", "step:1e400mm"], ["--command", "not finite"]),
    # found by benchmarks/fuzz_cli.py
    (["design", "ehsa", "--set", "MJ=1.1e-107", "--set", "AJ=1.95e-70", "--wn", "8.68e+158",
      "--zeta", "16.6"], ["design"]),
    (["equivalent", "msd", "--set", "Crel=8.76e+186", "--set", "M=4.77e-267"],
     ["no finite equivalent", "zeta = inf", "M = 4.77e-267"]),
    (["equivalent", "ehsa", "--set", "MJ=1e-300", "--set", "CJ=1e300"],
     ["no finite equivalent", "MJ = 1e-300"]),
    # no position loop: the phase lies within 1e-14 deg of -90 over thirty decades
    (["freqresp", "msd", "--set", "Krel=5.87e-57"], ["-90", "not resolved", "Krel"]),
])
def test_extreme_numbers_are_one_line(capsys, where, argv, fragments):
    refused(capsys, argv, *fragments, folders=where)


def test_a_loop_whose_closed_response_is_one_to_the_last_bit_has_no_crossover(capsys):
    # Crel dwarfs the rest: T = 1 in floating point, T/(1 - T) infinite; python-control
    # refused it with a traceback. A real loop's margins still come from its other samples.
    import json

    code = main(["freqresp", "msd", "--set", "Crel=1.13e25", "--json"])
    out, err = capsys.readouterr()
    assert code == 0 and "Traceback" not in err, err
    margins = json.loads(out)[0]["margins"]
    assert margins["gain_crossover"] is None and margins["phase_margin_deg"] is None


def test_validity_with_an_infinite_axis_leaves_no_folder(capsys, where):
    _, out = where
    refused(capsys, ["validity", "ehsa", "--x", "amplitude:1mm:inf:2", "--out", out / "v"],
            "amplitude", "inf", folders=where)


def test_numpy_scalars_are_numbers_and_bools_are_not():
    p = MSD.default()
    r = st.simulate(p, "step:1mm", t_end=np.float32(0.05), dt=np.float64(1e-4),
                    every=np.int64(2))
    assert r.t[-1] == pytest.approx(0.05)
    assert EHSA.default().replace(GAP=np.float32(20.0)).GAP == pytest.approx(20.0)
    assert signals.step(np.float32(1e-3)).amp == pytest.approx(1e-3)
    for call in (lambda: st.simulate(p, t_end=True), lambda: st.simulate(p, dt=np.bool_(1)),
                 lambda: st.simulate(p, every=True)):
        with pytest.raises(StepSizeError, match="True"):
            call()
    with pytest.raises(SignalError, match="not a number"):
        signals.step(True)
    with pytest.raises(UnitError, match="not a number"):
        EHSA.default().replace(GAP=np.bool_(True))


def test_an_integer_beyond_the_float_range_is_one_line_through_the_api():
    with pytest.raises(UnitError, match="GAP: an integer of 401 digits"):
        EHSA.default().replace(GAP=10**400)
    with pytest.raises(StepSizeError, match="float range"):
        st.simulate(MSD.default(), t_end=10**400)


def test_a_dt_that_does_not_divide_t_end_stops_at_it():
    r = st.simulate(MSD.default(), "step:1mm", t_end=0.05, dt=3e-5)
    assert r.t[-1] <= 0.05
    assert r.t[-1] > 0.05 - 3e-5


@pytest.mark.parametrize("spec", ["step:900", "sine:900,5Hz", "step:1mm+step:2"])
def test_commands_beyond_any_stroke_are_refused_as_records_are(capsys, where, spec):
    refused(capsys, ["simulate", "ehsa", "--command", spec], "--command", "is it in mm",
            folders=where)


def test_a_command_table_in_m_meant_mm_is_refused(capsys, where):
    inputs, _ = where
    (inputs / "t900.csv").write_text("t,value\n0,0\n0.01,900\n")
    refused(capsys, ["simulate", "ehsa", "--command", f"csv:{inputs / 't900.csv'}"],
            "table of 900 m", folders=where)


# ---- results: checked finite before anything is written or printed ---------------------

@pytest.mark.parametrize("argv, fragment", [
    (["simulate", "ehsa", "--command", "sine:1mm,1e308Hz"], "--command"),
    (["compare", "ema", "--load", "step:1e308"], "nrmse"),
    (["simulate", "msd", "--set", "Krel=1e300", "--command", "step:1mm"], "Krel = 1e+300"),
])
def test_results_that_are_not_numbers_are_refused_and_not_written(capsys, where, argv,
                                                                   fragment):
    _, out = where
    refused(capsys, [*argv, "--out", out / "run.csv"], fragment, folders=where)


def test_a_batch_with_a_run_that_is_not_finite_names_the_run():
    with pytest.raises(ResultError, match="run 1"):
        st.simulate_batch(MSD.default(), vary={"Krel": [1e5, 1e300]}, command="step:1mm",
                          keep="metrics", t_end=0.01)


# ---- outputs ---------------------------------------------------------------------------

def test_files_are_written_with_the_users_umask(tmp_path):
    r = st.simulate(MSD.default(), "step:1mm", t_end=1e-3, dt=1e-4)
    old = os.umask(0o027)
    try:
        r.write(tmp_path / "a.csv")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.csv").stat().st_mode) == 0o640
    old = os.umask(0o002)
    try:
        r.write(tmp_path / "b.csv")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "b.csv").stat().st_mode) == 0o664


def test_validity_looks_at_out_before_computing_the_map(capsys, where, monkeypatch):
    from servotwin.analysis import validity

    def never(*args, **kwargs):
        raise AssertionError("the map was computed")

    monkeypatch.setattr(validity, "validity_map", never)
    inputs, _ = where
    refused(capsys, ["validity", "ehsa", "--out", inputs / "rec.csv"], "is a file")


@pytest.mark.parametrize("command", [["paper"], ["validity", "ehsa"]])
def test_folder_outputs_refuse_missing_parents_as_files_do(capsys, where, command):
    _, out = where
    refused(capsys, [*command, "--out", out / "none" / "dir"], "does not exist", folders=where)


def test_a_folder_output_is_whole_or_absent_when_writing_fails(tmp_path, monkeypatch):
    from servotwin.analysis import validity
    from servotwin.base import files

    calls = []

    def failing(text, path):
        calls.append(path)
        raise OutputFileError("disk full")

    monkeypatch.setattr(files, "write_text", failing)
    m = validity.validity_map(EHSA.default(), *validity.default_axes(EHSA.default(), n=2))
    with pytest.raises(OutputFileError, match="disk full"):
        validity.write(m, tmp_path / "v")
    assert calls and os.listdir(tmp_path) == []  # no folder, no temporary


# ---- Dask addresses --------------------------------------------------------------------

@pytest.mark.parametrize("address", ["tcp://256.1.1.1:1", "tcp://:::", "tcp://h:99999",
                                     "tcp://a b:1", "tcp://[::1", "tcp://1.2.3:4", "local:1",
                                     "tcp://-x-:80", "udp://x"])
def test_malformed_scheduler_addresses_fail_at_once(capsys, where, address, monkeypatch):
    import distributed

    def no_connect(*args, **kwargs):
        raise AssertionError("tried to connect")

    monkeypatch.setattr(distributed, "Client", no_connect)
    refused(capsys, ["sweep", "msd", "--vary", "M=1,2", "--scheduler", address],
            "--scheduler", folders=where)


def test_well_formed_addresses_pass_the_check():
    for address in ("local", "tcp://10.0.0.5:8786", "tcp://node-1.cluster:8786",
                    "tcp://[::1]:8786"):
        assert sweep.scheduler_address(address) == address


# ---- long requests say so ------------------------------------------------------------

def test_a_long_sweep_announces_its_size_and_duration_off_a_terminal(capsys):
    import argparse

    from servotwin.cli import sweep as cli_sweep

    args = argparse.Namespace(t_end=0.05, dt=1e-5)
    vary = {"GAP": np.ones(200_000)}
    assert cli_sweep._announce(EHSA.default(), vary, args)
    err = capsys.readouterr().err
    assert "200000 runs of 5000 steps" in err and err.count("\n") == 1
    assert not cli_sweep._announce(EHSA.default(), {"GAP": np.ones(10)}, args)


def test_a_transmission_too_stiff_for_a_float_prints_no_infinity(capsys):
    """Found by benchmarks/fuzz_cli.py: KT = 1e287 N/m is rigid, as KT = inf is."""
    assert main(["equivalent", "ema", "--set", "KT=1.12e+287", "--set", "TG=9.16e+42"]) == 0
    out = capsys.readouterr().out
    assert "inf" not in out and "nan" not in out and "zeta" in out


# ---- identify: a prior beyond an actuator's ----------------------------------------------

STEP_RECORD = "t,ComC,XJ,FR\n" + "".join(
    f"{i * 1e-3:g},{0.001 * (i > 3):g},{1e-5 * i:g},0\n" for i in range(60))


@pytest.mark.parametrize("argv, fragments", [
    # the prior's equivalent overflows at the record's step: no finite prediction to start
    (["--set", "GAP=1e300"], ["no finite motion", "GAP = 1e300"]),
    (["--model", "ema", "--set", "GAP=1e300"], ["no finite motion", "Krel = 8e+302"]),
    (["--model", "msd", "--set", "Krel=1e200"], ["no finite motion", "Krel = 1e+200"]),
    # the prediction does not respond to the coefficients: the fit cannot leave its start,
    # and pinv would give them a standard error of 0 (zero-width intervals, exit 0)
    (["--model", "msd", "--set", "M=1e300"], ["stuck", "M = 1e+300 held"]),
    (["--model", "msd", "--set", "Krel=1e-300"], ["stuck", "Krel = "]),
    (["--set", "GAP=1e-300"], ["stuck", "GAP = 1e-300"]),
])
def test_identify_with_a_prior_beyond_an_actuators_is_one_line(capsys, where, argv, fragments):
    inputs, _ = where
    (inputs / "step.csv").write_text(STEP_RECORD)
    refused(capsys, ["identify", inputs / "step.csv", *argv], *fragments, folders=where)


def test_identify_from_the_defaults_on_the_same_record_runs(capsys, where):
    inputs, _ = where
    (inputs / "step.csv").write_text(STEP_RECORD)
    assert main(["identify", str(inputs / "step.csv"), "--model", "msd", "--json"]) == 0
    out = capsys.readouterr().out
    assert "NaN" not in out and "Infinity" not in out


def test_a_fit_that_cannot_leave_its_start_is_refused_through_the_api():
    rec = records.from_columns({"t": np.arange(60) * 1e-3,
                                "ComC": 0.001 * (np.arange(60) > 3),
                                "XJ": 1e-5 * np.arange(60)})
    with pytest.raises(st.errors.ParameterError, match="stuck.*Krel"):
        st.fit_msd(rec, prior=MSD.default().replace(Cass=1e300))


# ---- monitor --stream: lines of any length, any bytes ----------------------------------

def _stream_bytes(data, tmp_path, *extra):
    """`monitor --stream` in its own process on `data` as standard input (bytes, as a
    pipe gives them), killed if it has not ended within a minute."""
    import subprocess
    import sys

    feed = tmp_path / "stdin"
    feed.write_bytes(data)
    with open(feed, "rb") as stdin:
        done = subprocess.run([sys.executable, "-m", "servotwin.cli", "monitor", "--stream",
                               "--model", "msd", *extra], stdin=stdin, capture_output=True, check=False,
                              text=True, timeout=60, cwd=tmp_path)
    return done.returncode, done.stdout.splitlines(), done.stderr.splitlines()


GOOD = [f"{k * 1e-4:.4g},0,0".encode() for k in range(6)]


@pytest.mark.parametrize("bad", [b"1" * 1_000_000 + b",0,0", b"2e-4," + b"0" * 1_000_000 + b",0",
                                 b'"' + b"a" * 1_000_000, b"\xff\xfe,0,0"])
def test_a_stream_row_of_a_megabyte_or_not_utf8_is_flagged_and_the_rest_monitored(tmp_path,
                                                                                   bad):
    rows = GOOD[:3] + [bad] + GOOD[4:]
    code, out, err = _stream_bytes(b"t,ComC,XJ\n" + b"\n".join(rows) + b"\n", tmp_path)
    assert code == 2 and not any("Traceback" in line for line in err)
    assert out[0] == "t,residual,flags" and out[4].endswith(",8")  # flagged INVALID
    assert [line.split(",")[2] for line in out[5:]] == ["0", "0"]  # monitored after it
    assert "row 5" in err[0] and err[-1].startswith("servotwin: error:")


def test_strict_stops_at_a_megabyte_row(tmp_path):
    data = b"t,ComC,XJ\n" + GOOD[0] + b"\n" + b"1" * 1_000_000 + b"\n" + GOOD[1] + b"\n"
    code, out, err = _stream_bytes(data, tmp_path, "--strict")
    assert code == 2 and len(err) == 1 and "longer than" in err[0]
    assert out == ["t,residual,flags", "0,0,0"]


@pytest.mark.parametrize("data", [b"t," + b"x" * 1_000_000 + b"\n0,0,0\n", bytes(range(256)) * 8])
def test_a_stream_header_of_a_megabyte_or_binary_is_one_line(tmp_path, data):
    code, out, err = _stream_bytes(data, tmp_path)
    assert code == 2 and out == [] and len(err) == 1
    assert err[0].startswith("servotwin: error: standard input, row 1:")


def test_a_stream_from_dev_zero_is_one_line_at_once(tmp_path):
    import subprocess
    import sys

    with open("/dev/zero", "rb") as stdin:
        done = subprocess.run([sys.executable, "-m", "servotwin.cli", "monitor", "--stream"],
                              stdin=stdin, capture_output=True, text=True, timeout=60,
                              check=False)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "longer than" in done.stderr


# ---- found by the fuzz run on the merged tree (benchmarks/fuzz_cli.py) -----------------

def test_compare_of_an_msd_is_one_line_and_writes_nothing(capsys, where):
    """It ran both models, wrote --out, then failed in the checks (an MSD has no ideal())
    with a traceback, leaving the file."""
    _, out = where
    refused(capsys, ["compare", "msd", "--set", "M=1.09e+33", "--command", "step:1mm",
                     "--t-end", "0.003", "--out", out / "r.parquet"], "not a full model",
            folders=where)


def test_an_msd_with_no_spring_prints_no_infinite_zeta(capsys):
    assert main(["equivalent", "msd", "--set", "Krel=0"]) == 0
    out = capsys.readouterr().out
    assert "inf" not in out and "zeta = none" in out and "wn   = 0 rad/s" in out


def test_a_design_with_no_crossover_prints_no_infinite_margin(capsys):
    """Found by the fuzz run: 'gain inf (no phase crossover) ..., phase inf deg'."""
    assert main(["design", "ehsa", "--set", "XJM=5.52e+111", "--wn", "2.25e+15",
                 "--zeta", "9.11e+03"]) == 0
    out = capsys.readouterr().out
    assert "inf" not in out and "none (no phase crossover)" in out
