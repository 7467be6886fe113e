"""Bad input never gives a silent wrong answer or a traceback.

On the command line each malformed input gives exit status 2, one line on stderr that
names the option or parameter and the value given, nothing on stdout, and no file
written (neither --out nor --plot, nor anything else in the output folder). Through
the API each raises the specific servotwin error whose message names the culprit.
"""

import math

import numpy as np
import pytest

import servotwin as st
from servotwin import (
    EHSA,
    InputFileError,
    OutputFileError,
    ParameterError,
    SignalError,
    StepSizeError,
    StepSizeWarning,
    UnitError,
)
from servotwin.cli.commands import main
from servotwin.models import signals

# Malformed input files, written into the test's input folder by name.
FILES = {
    "header.csv": "time,value\n0,0\n0.01,1\n",
    "text.csv": "t,value\n0,0\n0.01,abc\n",
    "back.csv": "t,value\n0,0\n0.02,1\n0.01,2\n",
    "nan.csv": "t,value\n0,0\n0.01,nan\n",
    "three.csv": "t,value\n0,0,5\n0.01,1\n",
    "empty.csv": "",
    "force.csv": "t,value [kN]\n0,0\n0.01,8\n",
    "notoml.toml": "GAP = \n",
    "msd.toml": 'model = "msd"\nM = 200\n',
    "unknown.toml": 'model = "ehsa"\nGAPP = "1e4 mA/m"\n',
    "negmass.toml": "MJ = -5\n",
    "kg.toml": 'GAP = "1e4 kg"\n',
    "afile.txt": "keep me\n",
}
LATIN1 = ("latin1.toml", 'GAP = "1e4 \xb5A/m"\n'.encode("latin-1"))

SIM = ["simulate", "ehsa"]


def setting(*items):
    return SIM + [a for item in items for a in ("--set", item)]


def command(spec):
    return SIM + ["--command", spec]


def params_file(path):
    return SIM + ["--params", path]


# (id, argv, fragments the error line must hold). {in} is the input folder, {out} the
# (empty) output folder. simulate and compare get --out and --plot into {out} unless
# the case is about one of them.
CLI_CASES = [
    ("unknown-key", setting("FOO=1"), ["unknown ehsa parameter", "'FOO'"]),
    ("unknown-key-close", setting("GAPP=1"), ["'GAPP'", "did you mean GAP"]),
    ("set-without-equals", setting("GAP"), ["--set", "'GAP'", "KEY=VALUE"]),
    ("set-without-key", setting("=5"), ["--set", "'=5'", "KEY=VALUE"]),
    ("wrong-dimension", setting("GAP=1e4 kg"), ["GAP", "'1e4 kg'", "dimension", "A/m"]),
    ("unreadable-unit", setting("GAP=1e4 blorp/m"), ["GAP", "'1e4 blorp/m'", "cannot read"]),
    ("hz-for-rad-per-s", setting("WSV=3183 Hz"), ["WSV", "'3183 Hz'", "rad/s"]),
    ("radian-for-ratio", setting("ZSV=0.7 rad"), ["ZSV", "'0.7 rad'", "radians"]),
    ("decimal-comma", setting("GAP=1,5 mA/m"), ["GAP", "'1,5 mA/m'", "comma"]),
    ("power-tower", setting("GAP=9**9**9 mA/m"), ["GAP", "'9**9**9 mA/m'", "cannot read"]),
    ("empty-value", setting("GAP="), ["GAP", "''", "cannot read"]),
    ("nan", setting("GAP=nan"), ["GAP", "nan", "not allowed", "[0, inf)"]),
    ("inf-not-allowed", setting("MJ=inf"), ["MJ", "inf", "not allowed", "(0, inf) kg"]),
    ("minus-inf-limit", setting("XSM=-inf"), ["XSM", "-inf", "(0, inf] mm"]),
    ("negative-mass", setting("MJ=-200"), ["MJ", "-200 kg", "outside", "(0, inf) kg"]),
    ("zero-area", setting("AJ=0"), ["AJ", "= 0 cm^2", "(0, inf) cm^2"]),
    ("negative-stiffness-with-unit", setting("Kaer=-2 kN/mm"), ["Kaer", "-2e+06 N/m"]),
    ("fdj-above-fsj", setting("FSJ=10", "FDJ=20"), ["FDJ = 20 N", "FSJ = 10 N"]),
    ("valve-order-3", setting("valve_order=3"), ["valve_order", "'3'", "one of 1, 2"]),
    ("valve-order-bool", setting("valve_order=true"), ["valve_order", "'true'"]),
    ("friction-foo", setting("friction=foo"), ["friction", "'foo'", "'borello'"]),
    ("compressible-maybe", setting("compressible=maybe"),
     ["compressible", "'maybe'", "false, true"]),
    ("unknown-signal-kind", command("pulse:1mm"), ["--command", "'pulse:1mm'", "step:AMP"]),
    ("no-colon", command("1mm"), ["--command", "'1mm'", "step:AMP"]),
    ("missing-amplitude", command("step:"), ["--command", "'step:'", "needs 1 value"]),
    ("too-many-values", command("step:1mm,2mm"), ["--command", "'step:1mm,2mm'", "needs 1"]),
    ("sine-one-value", command("sine:1mm"), ["--command", "'sine:1mm'", "needs 2"]),
    ("empty-command", command(" "), ["--command", "empty signal"]),
    ("force-as-command", command("step:8kN"), ["--command", "'step:8kN'", "in N", "in m"]),
    ("position-as-load", SIM + ["--load", "step:1mm"], ["--load", "'step:1mm'", "in m", "in N"]),
    ("mixed-units", command("step:1mm+step:1kN"), ["--command", "mixes m and N"]),
    ("ramp-in-m", command("ramp:1mm"), ["--command", "'1mm'", "m/s"]),
    ("negative-start", command("step:1mm@-0.01"), ["--command", "'-0.01'", "negative"]),
    ("start-in-kg", command("step:1mm@5kg"), ["--command", "'5kg'", "expected s"]),
    ("empty-start", command("step:1mm@"), ["--command", "'step:1mm@'", "start time"]),
    ("zero-frequency", command("sine:1mm,0"), ["--command", "'0'", "frequency", "> 0"]),
    ("rad-per-s-as-hz", command("sine:1mm,10 rad/s"), ["--command", "'10 rad/s'", "Hz"]),
    ("nan-amplitude", command("step:nan"), ["--command", "'nan'", "not finite"]),
    ("chirp-end-first", command("chirp:1mm,1,10,0.01@0.02"), ["--command", "'0.01'", "after"]),
    ("csv-no-path", command("csv:"), ["--command", "'csv:'", "no file"]),
    ("csv-missing", command("csv:{in}/none.csv"), ["--command", "none.csv", "does not exist"]),
    ("csv-bad-header", command("csv:{in}/header.csv"), ["--command", "'time,value'", "t,value"]),
    ("csv-non-numeric", command("csv:{in}/text.csv"), ["--command", "row 3", "'0.01,abc'"]),
    ("csv-time-back", command("csv:{in}/back.csv"), ["--command", "time 0.01", "increase"]),
    ("csv-nan", command("csv:{in}/nan.csv"), ["--command", "nan", "finite"]),
    ("csv-three-columns", command("csv:{in}/three.csv"), ["--command", "'0,0,5'", "two numbers"]),
    ("csv-empty", command("csv:{in}/empty.csv"), ["--command", "empty.csv", "empty"]),
    ("csv-force-as-command", command("csv:{in}/force.csv"), ["--command", "force.csv", "in N"]),
    ("params-missing", params_file("{in}/none.toml"), ["--params", "none.toml", "does not exist"]),
    ("params-not-toml", params_file("{in}/notoml.toml"), ["--params", "notoml.toml", "TOML"]),
    ("params-not-utf8", params_file("{in}/latin1.toml"), ["--params", "latin1.toml", "TOML"]),
    ("params-a-folder", params_file("{in}"), ["--params", "TOML"]),
    ("params-wrong-model", params_file("{in}/msd.toml"),
     ["--params", "msd.toml", "'msd'", "'ehsa'"]),
    ("params-unknown-key", params_file("{in}/unknown.toml"), ["unknown.toml", "'GAPP'", "GAP"]),
    ("params-negative-mass", params_file("{in}/negmass.toml"), ["negmass.toml", "MJ", "-5 kg"]),
    ("params-wrong-unit", params_file("{in}/kg.toml"), ["kg.toml", "GAP", "'1e4 kg'"]),
    ("dt-zero", SIM + ["--dt", "0"], ["dt", "0", "positive"]),
    ("dt-negative", SIM + ["--dt=-1e-5"], ["dt", "-1e-05", "positive"]),
    ("dt-not-a-time", SIM + ["--dt", "1kg"], ["--dt", "'1kg'", "not a time"]),
    ("dt-text", SIM + ["--dt", "abc"], ["--dt", "'abc'", "not a time"]),
    ("t-end-nan", SIM + ["--t-end", "nan"], ["--t-end nan", "positive"]),
    ("dt-above-t-end", SIM + ["--dt", "0.1"], ["--dt 0.1 s", "t_end = 0.05 s"]),
    ("too-many-steps", SIM + ["--t-end", "1000", "--dt", "1e-6"], ["t_end/dt", "1000000000"]),
    ("unstable-dt", SIM + ["--dt", "2e-4"], ["--dt 0.0002 s", "unstable", "use dt <="]),
    # RK4's amplification overflows to NaN here: still unstable, not a silent wrong run.
    ("vanishing-TSV", setting("TSV=1e-300"), ["--dt 1e-05 s", "unstable", "1e+300 rad/s"]),
    ("every-zero", SIM + ["--every", "0"], ["--every", "'0'", ">= 1"]),
    ("every-fraction", SIM + ["--every", "1.5"], ["--every", "'1.5'", ">= 1"]),
    ("out-extension", SIM + ["--out", "{out}/run.txt"], ["--out", "run.txt", ".csv, .parquet"]),
    ("out-no-folder", SIM + ["--out", "{out}/none/run.csv"], ["--out", "none", "does not exist"]),
    ("out-a-folder", SIM + ["--out", "{out}/sub.csv"], ["--out", "sub.csv", "folder"]),
    ("plot-extension", SIM + ["--plot", "{out}/run.jpg"],
     ["--plot", "run.jpg", ".pdf, .png, .svg"]),
    ("plot-no-folder", SIM + ["--plot", "{out}/none/run.png"],
     ["--plot", "none", "does not exist"]),
    ("compare-unstable-dt", ["compare", "ehsa", "--dt", "2e-4"], ["--dt 0.0002 s", "unstable"]),
    ("compare-out-extension", ["compare", "ehsa", "--out", "{out}/c.json"], ["--out", "c.json"]),
    ("equivalent-unknown-key", ["equivalent", "ehsa", "--set", "FOO=1"], ["'FOO'"]),
    ("ideal-msd", ["equivalent", "msd", "--ideal"], ["--ideal", "msd"]),
    ("unknown-model", ["simulate", "ehsb"], ["model", "'ehsb'", "'ehsa'"]),
    ("unknown-subcommand", ["simulat", "ehsa"], ["'simulat'", "'simulate'"]),
    ("unknown-option", SIM + ["--tend", "1"], ["--tend"]),
    ("paper-format", ["paper", "--format", "bmp", "--out", "{out}/paper"],
     ["--format", "'bmp'", "'png'"]),
    ("paper-out-a-file", ["paper", "--out", "{in}/afile.txt"], ["--out", "afile.txt"]),
]


@pytest.fixture
def folders(tmp_path):
    """(input folder with the malformed files, empty output folder with one sub-folder
    named like a file)."""
    inputs, out = tmp_path / "in", tmp_path / "out"
    inputs.mkdir()
    out.mkdir()
    (out / "sub.csv").mkdir()
    for name, text in FILES.items():
        (inputs / name).write_text(text)
    (inputs / LATIN1[0]).write_bytes(LATIN1[1])
    return inputs, out


def _snapshot(folder):
    return {p.relative_to(folder): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def _argv(argv, inputs, out):
    argv = [a.format(**{"in": inputs, "out": out}) for a in argv]
    if argv[0] in ("simulate", "compare"):
        if "--out" not in argv:
            argv += ["--out", str(out / "run.csv")]
        if "--plot" not in argv:
            argv += ["--plot", str(out / "run.png")]
    return argv


def error_line(capsys, argv):
    """Run the CLI on bad input; return its one error line after checking the rest."""
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 2, captured
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("servotwin: error: ")
    assert "Traceback" not in captured.err
    return lines[0]


@pytest.mark.parametrize("argv, fragments", [c[1:] for c in CLI_CASES],
                         ids=[c[0] for c in CLI_CASES])
def test_cli_bad_input(capsys, folders, argv, fragments):
    inputs, out = folders
    before_in, before_out = _snapshot(inputs), _snapshot(out)
    line = error_line(capsys, _argv(argv, inputs, out))
    for fragment in fragments:
        assert fragment in line
    assert _snapshot(out) == before_out  # no --out, no --plot, no temporary file
    assert _snapshot(inputs) == before_in


def test_coarse_dt_warns_in_one_line_and_still_runs(capsys, tmp_path):
    out = tmp_path / "run.csv"
    assert main(SIM + ["--command", "step:0.9mm", "--dt", "6e-5", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("servotwin: warning: dt = 6e-05 s is coarse")
    assert "dt <=" in lines[0]
    assert out.exists() and "final position" in captured.out


# ---- the API ----------------------------------------------------------------------

def _p():
    return EHSA.default()


API_CASES = [
    ("unknown-key", lambda: _p().replace(FOO=1), ParameterError, ["'FOO'"]),
    ("unknown-key-close", lambda: _p().replace(GAPP=1), ParameterError, ["did you mean GAP"]),
    ("wrong-dimension", lambda: _p().replace(GAP="1e4 kg"), UnitError, ["GAP", "'1e4 kg'"]),
    ("unreadable-unit", lambda: _p().replace(GAP="1e4 blorp"), UnitError, ["GAP", "blorp"]),
    ("hz-for-rad-per-s", lambda: _p().replace(WSV="3183 Hz"), UnitError, ["WSV", "'3183 Hz'"]),
    ("decimal-comma", lambda: _p().replace(GAP="1,5 mA/m"), UnitError, ["GAP", "comma"]),
    ("power-tower", lambda: _p().replace(GAP="9^9^9 mA/m"), UnitError, ["GAP", "9^9^9"]),
    ("none", lambda: _p().replace(GAP=None), UnitError, ["GAP", "None", "not a number"]),
    ("bool-for-number", lambda: _p().replace(MJ=True), UnitError, ["MJ", "True"]),
    ("list", lambda: _p().replace(GAP=[1.0]), UnitError, ["GAP", "[1.0]"]),
    ("nan", lambda: _p().replace(GAP=math.nan), ParameterError, ["GAP", "nan"]),
    ("nan-text", lambda: _p().replace(CJ="nan N*s/m"), ParameterError, ["CJ", "nan"]),
    ("inf-not-allowed", lambda: _p().replace(MJ=math.inf), ParameterError, ["MJ", "inf"]),
    ("negative-mass", lambda: _p().replace(MJ=-200.0), ParameterError, ["MJ", "-200"]),
    ("negative-mass-new", lambda: EHSA(MJ=-1.0), ParameterError, ["MJ", "-1"]),
    ("zero-area", lambda: _p().replace(AJ="0 cm^2"), ParameterError, ["AJ", "0 cm^2"]),
    ("fdj-above-fsj", lambda: _p().replace(FSJ=1.0, FDJ=2.0), ParameterError, ["FDJ", "FSJ"]),
    ("valve-order-3", lambda: _p().replace(valve_order=3), ParameterError, ["valve_order", "3"]),
    ("valve-order-bool", lambda: EHSA(valve_order=True), ParameterError, ["valve_order"]),
    ("friction-foo", lambda: _p().replace(friction="foo"), ParameterError, ["friction", "'foo'"]),
    ("force-as-command", lambda: st.simulate(_p(), command="step:8kN"), SignalError,
     ["command: 'step:8kN'"]),  # the argument's name; the command line's says --command
    ("position-as-load", lambda: st.simulate(_p(), load=st.step("1 mm")), SignalError,
     ["load: ", "in m"]),
    ("number-as-command", lambda: st.simulate(_p(), command=9e-4), SignalError,
     ["0.0009", "not a signal"]),
    ("dt-zero", lambda: st.simulate(_p(), dt=0.0), StepSizeError, ["dt", "0"]),
    ("dt-nan", lambda: st.simulate(_p(), dt=math.nan), StepSizeError, ["dt", "nan"]),
    ("t-end-negative", lambda: st.simulate(_p(), t_end=-1.0), StepSizeError, ["t_end", "-1"]),
    ("dt-above-t-end", lambda: st.simulate(_p(), t_end=0.01, dt=0.02), StepSizeError,
     ["dt = 0.02 s", "t_end = 0.01 s"]),
    ("too-many-steps", lambda: st.simulate(_p(), t_end=1e3, dt=1e-6), StepSizeError,
     ["steps"]),
    ("unstable-dt", lambda: st.simulate(_p(), command=st.step(9e-4), dt=2e-4), StepSizeError,
     ["unstable", "rad/s"]),
    ("every-zero", lambda: st.simulate(_p(), every=0), StepSizeError, ["every", "0"]),
    ("step-text", lambda: st.step("abc"), SignalError, ["step amplitude", "'abc'"]),
    ("step-seconds", lambda: st.step("1 s"), SignalError, ["step amplitude", "'1 s'"]),
    ("step-nan", lambda: st.step(math.nan), SignalError, ["step amplitude", "nan"]),
    ("step-none", lambda: st.step(None), SignalError, ["step amplitude", "None"]),
    ("step-negative-start", lambda: st.step(1e-3, t0=-1.0), SignalError, ["step start", "-1"]),
    ("ramp-in-m", lambda: st.ramp("1 mm"), SignalError, ["ramp slope", "'1 mm'"]),
    ("sine-zero-frequency", lambda: st.sine(1e-3, 0.0), SignalError, ["sine frequency", "0"]),
    ("sine-rad-per-s", lambda: st.sine(1e-3, "10 rad/s"), SignalError, ["'10 rad/s'", "Hz"]),
    ("chirp-end-first", lambda: st.chirp(1e-3, 1, 10, t1=0.01, t0=0.02), SignalError,
     ["chirp end"]),
    ("parse-unknown-kind", lambda: signals.parse("pulse:1"), SignalError, ["'pulse:1'"]),
    ("parse-too-many", lambda: signals.parse("ramp:1,2"), SignalError, ["'ramp:1,2'"]),
    ("parse-force-command", lambda: signals.parse("step:8kN", "command"), SignalError,
     ["'step:8kN'", "in N"]),
    ("parse-position-load", lambda: signals.parse("step:1mm", "load"), SignalError,
     ["'step:1mm'", "in m"]),
    ("table-nan", lambda: st.table([0.0, 1.0], [0.0, math.nan]), SignalError, ["nan"]),
    ("table-time-back", lambda: st.table([0.0, 0.0], [1.0, 2.0]), SignalError, ["increase"]),
    ("table-one-row", lambda: st.table([0.0], [1.0]), SignalError, ["two rows"]),
    ("table-text", lambda: st.table(["a", "b"], [1.0, 2.0]), SignalError, ["numbers"]),
    ("table-missing-file", lambda: st.table("/nonexistent/servotwin.csv"), InputFileError,
     ["servotwin.csv", "does not exist"]),
]


@pytest.mark.parametrize("call, error, fragments", [c[1:] for c in API_CASES],
                         ids=[c[0] for c in API_CASES])
def test_api_bad_input(call, error, fragments):
    with pytest.raises(error) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    for fragment in fragments:
        assert fragment in message


@pytest.mark.parametrize("name, error, fragments", [
    ("none.toml", InputFileError, ["none.toml", "does not exist"]),
    ("notoml.toml", InputFileError, ["notoml.toml", "TOML"]),
    ("latin1.toml", InputFileError, ["latin1.toml", "TOML"]),
    ("msd.toml", ParameterError, ["msd.toml", "'msd'"]),
    ("unknown.toml", ParameterError, ["unknown.toml", "'GAPP'"]),
    ("negmass.toml", ParameterError, ["negmass.toml", "MJ"]),
    ("kg.toml", UnitError, ["kg.toml", "GAP", "'1e4 kg'"]),
])
def test_read_bad_parameter_file(folders, name, error, fragments):
    inputs, _ = folders
    with pytest.raises(error) as info:
        EHSA.read(inputs / name)
    for fragment in fragments:
        assert fragment in str(info.value)


def test_coarse_dt_warns_through_the_api():
    with pytest.warns(StepSizeWarning, match="coarse"):
        r = st.simulate(_p(), command=st.step(9e-4), dt=6e-5)
    assert np.all(np.isfinite(r.position))


@pytest.mark.parametrize("name", ["run.txt", "none/run.csv", "sub.csv"])
def test_result_write_refuses_bad_paths(folders, name):
    _, out = folders
    result = st.simulate(st.MSD.default(), command=st.step(9e-4), t_end=1e-3, dt=1e-4)
    before = _snapshot(out)
    with pytest.raises(OutputFileError) as info:
        result.write(out / name)
    assert name.split("/")[0] in str(info.value)
    assert _snapshot(out) == before


@pytest.mark.parametrize("argv, culprit", [
    (["equivalent", "ehsa", "--set", "GQ=1e-300"], "GQ = 1e-300"),
    (["simulate", "ehsa", "--set", "GQ=1e-300"], "GQ = 1e-300"),
    (["equivalent", "ema", "--set", "TG=1e-200"], "TG = 1e-200"),
    (["simulate", "ema", "--set", "TG=1e-200"], "TG = 1e-200"),
])
def test_values_in_range_whose_model_is_not_finite_name_the_parameter(argv, culprit, capsys):
    """Each value is allowed alone, but the equivalent or the linearised model they
    make overflows: one line naming the parameter, not a traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and culprit in err
