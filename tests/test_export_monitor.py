"""The exported C99 monitor: it compiles strictly on gcc and clang, and its replay of a
record equals `servotwin monitor` on the same record."""

import shutil
import subprocess
from importlib import resources

import numpy as np
import pytest

import servotwin as st
from servotwin.cli.commands import main

COMPILERS = [c for c in ("gcc", "clang") if shutil.which(c)]
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
pytestmark = pytest.mark.skipif(not COMPILERS, reason="no C compiler")
DT = 1e-4  # [s] the record's sample time


def _datasheet_params(tmp_path, model="ehsa"):
    """The aileron EHSA (second-order valve, orifice law) or EMA (3.5 mH coil) built from
    the shipped datasheet, as a parameter file."""
    sheet = resources.files("servotwin") / "data" / f"aileron_{model}_datasheet.toml"
    p = (st.EHSA if model == "ehsa" else st.EMA).from_datasheet(str(sheet))
    path = tmp_path / f"aileron_{model}.toml"
    path.write_text(p.to_toml())
    return p, path


def _record(p, path, bias, command=None, seed=7):
    """A record of `p` sampled every DT: a step then a ramp back (or `command`), load steps
    both ways, transducer noise, and a position-sensor bias `bias` [m] from 60 % of the
    run."""
    T = 0.4
    command = command or st.step(2e-3) + st.ramp(-0.02, t0=0.2)
    load = st.step(3000.0, t0=0.1)
    r = st.simulate(p, command, load, t_end=T, dt=1e-5, every=10)
    rng = np.random.default_rng(seed)
    xj = r["XJ"] + rng.normal(0.0, 1e-6, len(r.t)) + np.where(r.t > 0.6 * T, bias, 0.0)
    data = np.column_stack([r.t, r["ComC"], xj, r["FR"]])
    np.savetxt(path, data, delimiter=",", header="t,ComC,XJ,FR", comments="", fmt="%.17g")
    return path


def _build(folder, cc):
    exe = folder / f"replay_{cc}"
    sources = [str(folder / n) for n in ("replay.c", "servotwin_monitor.c", "monitor.c")]
    done = subprocess.run([cc, *STRICT, "-o", str(exe), *sources, "-lm"],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return exe


def _replay(exe, record):
    out = subprocess.run([str(exe), str(record)], capture_output=True, text=True, check=True)
    rows = np.loadtxt(out.stdout.splitlines()[1:], delimiter=",", ndmin=2)
    return rows[:, 1], rows[:, 2].astype(int)


def _calibration(tmp_path, model, params):
    """`servotwin monitor calibrate` on two nominal records of other commands, inside the
    equivalent's region (no current or voltage limit reached)."""
    p = (st.EHSA if model == "ehsa" else st.EMA).read(str(params))
    commands = (st.sine(2e-4, 2.0), st.sine(-1e-4, 7.0) + st.step(1e-4, t0=0.25))
    nominal = [str(_record(p, tmp_path / f"nominal{k}.csv", 0.0, c, seed=k))
               for k, c in enumerate(commands)]
    out = tmp_path / "cal.toml"
    assert main(["monitor", "calibrate", *nominal, "--model", model, "--params", str(params),
                 "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("model, route", [("ehsa", "sigma"), ("ehsa", "calibrated"),
                                          ("ema", "sigma"), ("ema", "calibration file")])
def test_replay_equals_servotwin_monitor(tmp_path, model, route):
    p, params = _datasheet_params(tmp_path, model)
    record = _record(p, tmp_path / "record.csv", bias=2e-5)
    if route == "calibration file":
        common = ["--calibration", str(_calibration(tmp_path, model, params))]
    else:
        extra = ["--sigma", "3e-6"] if route == "sigma" else []
        common = ["--model", model, "--params", str(params), *extra]
    assert main(["export", "monitor", *common, "--dt", str(DT), "--out",
                 str(tmp_path / "mon")]) == 0
    assert main(["monitor", str(record), *common, "--out", str(tmp_path / "py.csv")]) == 0
    py = np.loadtxt(tmp_path / "py.csv", delimiter=",", skiprows=1)
    assert py[:, 2].any(), "the biased record must raise alarms"
    for cc in COMPILERS:
        residual, flags = _replay(_build(tmp_path / "mon", cc), record)
        assert np.max(np.abs(residual - py[:, 1])) <= 1e-12
        assert np.array_equal(np.flatnonzero(flags), np.flatnonzero(py[:, 2]))
        assert np.array_equal(flags, py[:, 2].astype(int))


def test_exported_code_has_no_heap_io_or_mutable_globals(tmp_path):
    mon = st.Monitor.for_model(st.EHSA.default(), DT, 1.5e-6)
    folder = st.export_monitor(mon, tmp_path / "mon")
    code = "".join((folder / n).read_text() for n in
                   ("servotwin_monitor.c", "servotwin_monitor.h", "monitor.c", "monitor.h"))
    for word in ("malloc", "calloc", "free(", "printf", "FILE", "stdio"):
        assert word not in code
    for cc in COMPILERS:  # the monitor alone, as a flight computer's build would take it
        obj = tmp_path / f"m_{cc}.o"
        subprocess.run([cc, *STRICT, "-c", str(folder / "servotwin_monitor.c"), "-o",
                        str(obj)], check=True)
        symbols = subprocess.run(["nm", str(obj)], capture_output=True, text=True,
                                 check=True).stdout
        assert not any(line.split()[-2] in "BbDd" for line in symbols.splitlines()
                       if len(line.split()) == 3)


def test_refuses_to_overwrite(tmp_path):
    mon = st.Monitor.for_model(st.EHSA.default(), DT, 1.5e-6)
    st.export_monitor(mon, tmp_path / "mon")
    before = (tmp_path / "mon" / "servotwin_monitor.c").read_text()
    with pytest.raises(st.OutputFileError):
        st.export_monitor(st.Monitor.for_model(st.EMA.default(), DT, 1e-6), tmp_path / "mon")
    assert (tmp_path / "mon" / "servotwin_monitor.c").read_text() == before
    assert main(["export", "monitor", "--sigma", "1e-6", "--out",
                 str(tmp_path / "mon")]) == 2
