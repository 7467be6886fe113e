"""Python errors speak of arguments, the command line's of flags (issue 14).

For each kind of bad input of sweep, design, freqresp, files, validity, compare, batch,
the datasheets, signals and the exports: the Python call's error begins with the
argument's name and names no flag; the same input on the command line is one line that
begins with the flag. The CLI maps the argument to the flag of the command run (the
options of its parser), so a message that only begins with a word that is also an
option is left as it is."""

import numpy as np
import pytest

import servotwin as st
from servotwin import sweep
from servotwin.analysis import design, freqresp, validity
from servotwin.base import files
from servotwin.cli.commands import main
from servotwin.cli.common import flag_wording, flags
from servotwin.export import export_fmu, export_monitor
from servotwin.monitoring.monitor import Monitor
from servotwin.params import datasheet

EHSA = st.EHSA.default()


def _python_error(call):
    with pytest.raises(st.ServotwinError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    return message


def _cli_error(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    return err.strip().removeprefix("servotwin: error: ")


# (id, Python call, its message's head, CLI argv, its message's head)
CASES = [
    ("sweep-axis", lambda: sweep.axis("GAP", "1:2:x:3", st.EHSA),
     "spec GAP='1:2:x:3': expected", ["sweep", "ehsa", "--vary", "GAP=1:2:x:3"],
     "--vary GAP='1:2:x:3': expected"),
    ("sweep-axis-count", lambda: sweep.axis("GAP", "1:2:0", st.EHSA),
     "spec GAP='1:2:0': N", ["sweep", "ehsa", "--vary", "GAP=1:2:0"], "--vary GAP='1:2:0': N"),
    ("sweep-switch", lambda: sweep.axis("friction", "1,2", st.EHSA),
     "spec friction='1,2': friction is a switch", ["sweep", "ehsa", "--vary", "friction=1,2"],
     "--vary friction='1,2': friction is a switch"),
    ("sweep-huge-axis", lambda: sweep.axis("GAP", "1:10:log:1000000000", st.EHSA),
     "spec GAP='1:10:log:1000000000' would need", ["sweep", "ehsa", "--vary",
                                                   "GAP=1:10:log:1000000000"],
     "--vary GAP='1:10:log:1000000000' would need"),
    ("sweep-tolerance", lambda: sweep.tolerance("AJ", "2%:weird", EHSA),
     "spec AJ='2%:weird': distribution", ["sweep", "ehsa", "--tolerance", "AJ=2%:weird"],
     "--tolerance AJ='2%:weird': distribution"),
    ("sweep-tolerance-float", lambda: sweep.tolerance("AJ", "1e308", EHSA),
     "spec AJ='1e308': the width", ["sweep", "ehsa", "--tolerance", "AJ=1e308"],
     "--tolerance AJ='1e308': the width"),
    ("sweep-samples", lambda: sweep.monte_carlo(EHSA, [sweep.tolerance("AJ", "2%", EHSA)],
                                                10**9, 0),
     "samples 1000000000 would need", ["sweep", "ehsa", "--tolerance", "AJ=2%", "--samples",
                                       "1000000000"], "--samples 1000000000 would need"),
    ("sweep-scheduler", lambda: sweep.run(st.MSD(), {"M": [100.0, 200.0]},
                                          scheduler="tcp://host:99999"),
     "scheduler 'tcp://host:99999': port", ["sweep", "msd", "--vary", "M=100,200",
                                            "--scheduler", "tcp://host:99999"],
     "--scheduler 'tcp://host:99999': port"),
    ("batch-vary", lambda: st.simulate_batch(EHSA, vary={"GAP": [-1.0, 2.0]}, keep="final"),
     "vary GAP: 1 value(s) outside", ["sweep", "ehsa", "--vary", "GAP=-1,2"],
     "--vary GAP: 1 value(s) outside"),
    ("design-wn", lambda: design.design(EHSA, wn=-1.0, zeta=0.7),
     "wn = -1.0 rad/s is not allowed", ["design", "ehsa", "--wn", "-1", "--zeta", "0.7"],
     "--wn -1.0 rad/s is not allowed"),
    ("design-bandwidth", lambda: design.design(EHSA, bandwidth=0.0),
     "bandwidth = 0.0 rad/s", ["design", "ehsa", "--bandwidth", "0"], "--bandwidth 0.0 rad/s"),
    ("design-overshoot", lambda: design.design(EHSA, bandwidth=600.0, overshoot=2.0),
     "overshoot = 2.0 is not allowed", ["design", "ehsa", "--bandwidth", "600",
                                        "--overshoot", "2"], "--overshoot 2.0 is not allowed"),
    ("design-phase-margin", lambda: design.design(EHSA, bandwidth=600.0, phase_margin=-3.0),
     "phase_margin = -3.0 deg", ["design", "ehsa", "--bandwidth", "600", "--phase-margin",
                                 "-3"], "--phase-margin -3.0 deg"),
    ("design-step", lambda: design.design(EHSA, wn=1500.0, zeta=0.7, step=0.0),
     "step 0 is not allowed", ["design", "ehsa", "--wn", "1500", "--zeta", "0.7", "--step",
                               "0"], "--step 0 is not allowed"),
    ("design-step-unit", lambda: design.design(EHSA, wn=1500.0, zeta=0.7, step="1kN"),
     "step: '1kN'", ["design", "ehsa", "--wn", "1500", "--zeta", "0.7", "--step", "1kN"],
     "--step: '1kN'"),
    ("design-targets", lambda: design.design(EHSA, wn=1500.0), "design: give either wn and zeta",
     ["design", "ehsa", "--wn", "1500"], "design: give --wn and --zeta, or --bandwidth"),
    ("freqresp-amplitude", lambda: freqresp.analyse(EHSA, amplitudes=["0"]),
     "amplitudes: '0' is not allowed", ["freqresp", "ehsa", "--amplitudes", "0"],
     "--amplitudes: '0' is not allowed"),
    ("freqresp-amplitude-unit", lambda: freqresp.amplitude("1kN"), "amplitudes: '1kN'",
     ["freqresp", "ehsa", "--amplitudes", "1kN"], "--amplitudes: '1kN'"),
    ("validity-axis", lambda: validity.parse_axis(EHSA, "foo:1:2"), "axis 'foo' is not allowed",
     ["validity", "ehsa", "--x", "foo:1:2"], "--x 'foo' is not allowed"),
    ("validity-axis-n", lambda: validity.parse_axis(EHSA, "TSV:1:2:x"), "axis 'TSV:1:2:x': N",
     ["validity", "ehsa", "--y", "TSV:1:2:x"], "--y 'TSV:1:2:x': N"),
    ("validity-n", lambda: validity.validity_map(EHSA, n=1), "n = 1 is not allowed",
     ["validity", "ehsa", "--n", "1"], "--n 1 is not allowed"),
    ("compare-command", lambda: st.compare(EHSA, "stp:1"), "command: cannot read 'stp:1'",
     ["compare", "ehsa", "--command", "stp:1"], "--command: cannot read 'stp:1'"),
    ("simulate-load", lambda: st.simulate(EHSA, None, "step:1mm"), "load: 'step:1mm' is in m",
     ["simulate", "ehsa", "--load", "step:1mm"], "--load: 'step:1mm' is in m"),
    ("simulate-dt", lambda: st.simulate(EHSA, dt=0.1), "dt = 0.1 s is longer",
     ["simulate", "ehsa", "--dt", "0.1"], "--dt 0.1 s is longer"),
    ("datasheet-missing", lambda: st.EHSA.from_datasheet("/nonexistent/sheet.toml"),
     "datasheet: file '/nonexistent/sheet.toml' does not exist",
     ["params", "ehsa", "--datasheet", "/nonexistent/sheet.toml"],
     "--datasheet: file '/nonexistent/sheet.toml' does not exist"),
    ("datasheet-model", lambda: datasheet.build(st.MSD, {}), "datasheet: the msd model",
     ["params", "msd", "--datasheet", "sheet.toml"], "--datasheet: the msd model"),
]


@pytest.mark.parametrize("call, head, argv, flag_head", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_the_python_error_names_the_argument_and_the_cli_the_flag(capsys, call, head, argv,
                                                                  flag_head):
    message = _python_error(call)
    assert message.startswith(head), message
    assert not message.startswith("-") and " --" not in message, message
    cli = _cli_error(capsys, argv)
    assert cli.startswith(flag_head), cli


def test_output_paths_are_named_by_argument_and_by_flag(tmp_path, capsys):
    r = st.simulate(st.MSD(), "step:1mm", t_end=0.001)
    message = _python_error(lambda: r.write(tmp_path / "run.txt"))
    assert message.startswith("path: ") and "--" not in message
    assert _python_error(lambda: files.check_folder(tmp_path / "none" / "x")) \
        .startswith("out: folder")
    for what, argv in [("--out", ["simulate", "msd", "--out", str(tmp_path / "r.txt")]),
                       ("--plot", ["simulate", "msd", "--plot", str(tmp_path / "r.txt")]),
                       ("--out", ["validity", "ehsa", "--out", str(tmp_path / "n" / "x")])]:
        assert _cli_error(capsys, argv).startswith(f"{what}: ")
    ds = st.simulate_batch(st.MSD(), vary={"M": [100.0, 200.0]}, keep="metrics",
                           command="step:1mm", t_end=0.001)
    assert _python_error(lambda: sweep.write(ds, tmp_path / "s.txt")).startswith("path: ")
    assert _python_error(lambda: sweep.figure(ds, "speed", {}, tmp_path / "s.png")) \
        .startswith("metric 'speed': not in the results")


def test_the_exports_name_their_arguments_and_the_cli_its_out(tmp_path, capsys):
    assert _python_error(lambda: export_fmu(st.MSD(), tmp_path / "m.zip")) \
        .startswith("path '")
    assert _python_error(lambda: export_fmu(st.MSD(), tmp_path / "m.fmu", fmi=4)) \
        .startswith("fmi = 4")
    mon = Monitor.for_model(st.MSD(), 1e-4, sigma=1e-6)
    assert _python_error(lambda: export_monitor(mon, tmp_path / "none" / "c")) \
        .startswith("out '")
    assert _python_error(lambda: export_monitor(mon, tmp_path / "c", dt=1e-3)) \
        .startswith("dt = 0.001 s is not allowed")
    assert _python_error(lambda: export_monitor(3, tmp_path / "c")).startswith("source: ")
    assert _cli_error(capsys, ["export", "fmu", "msd", "--out", str(tmp_path / "m.zip")]) \
        .startswith("--out '")
    assert _cli_error(capsys, ["export", "monitor", "--model", "msd", "--sigma", "1e-6",
                               "--out", str(tmp_path / "none" / "c")]).startswith("--out '")


def test_batch_and_signal_errors_name_the_argument():
    for call, head in [
        (lambda: st.simulate_batch(st.MSD(), keep="all"), "keep = 'all'"),
        (lambda: st.simulate_batch(st.MSD(), every=0), "every"),
        (lambda: st.simulate_batch([], command="step:1mm"), "params: "),
        (lambda: st.simulate_batch(st.MSD(), vary={"M": [1.0, 2.0]}, command=["step:1mm"]),
         "command: a list of 1 signals for 2 runs"),
        (lambda: st.step("1 kg"), "step"),
    ]:
        message = _python_error(call)
        assert message.startswith(head) and "--" not in message, message


def test_a_switch_swept_on_the_command_line_is_pointed_to_set(capsys):
    cli = _cli_error(capsys, ["sweep", "ehsa", "--tolerance", "friction=2%"])
    assert cli.startswith("--tolerance friction='2%': friction is a switch")
    assert cli.endswith("--set friction=...")


@pytest.mark.parametrize("message, want", [
    ("command: cannot read", "--command: cannot read"),
    ("command rate: not finite", "--command rate: not finite"),
    ("t_end = 1 s is too long", "--t-end 1 s is too long"),
    ("vary GAP: out of range", "--vary GAP: out of range"),
    ("samples 5 would need", "--samples 5 would need"),
    ("out of range: nothing", "out of range: nothing"),  # a word, not the argument out
    ("set a finite KT first", "set a finite KT first"),
    ("seed -1: use a whole number", "seed -1: use a whole number"),  # no --seed here
    ("--command: already a flag", "--command: already a flag"),
])
def test_flag_wording_maps_only_a_leading_argument_the_command_has(message, want):
    flag_of = {"command": "--command", "t_end": "--t-end", "vary": "--vary", "out": "--out",
               "samples": "--samples", "set": "--set"}
    assert flag_wording(message, flag_of) == want


def test_a_call_maps_its_own_argument_to_the_flag_that_feeds_it():
    with pytest.raises(st.ParameterError, match=r"^--tolerance AJ='x:y': distribution"), \
            flags(spec="--tolerance"):
        sweep.tolerance("AJ", "x:y", EHSA)
    # the same library error outside the call keeps the argument's name
    with pytest.raises(st.ParameterError, match=r"^spec AJ='x:y'"):
        sweep.tolerance("AJ", "x:y", EHSA)


def test_a_monte_carlo_with_the_wrong_types_names_samples_and_seed():
    tol = [sweep.tolerance("AJ", "2%", EHSA)]
    assert _python_error(lambda: sweep.monte_carlo(EHSA, tol, 0, 1)).startswith("samples 0")
    assert _python_error(lambda: sweep.monte_carlo(EHSA, tol, 5, -1)).startswith("seed -1")
    assert _python_error(lambda: sweep.run(st.MSD(), {"M": np.array([1.0, 2.0])}, chunk=0)) \
        .startswith("chunk 0")


def test_the_papers_run_names_its_format_argument(tmp_path):
    from servotwin.analysis import paper

    assert _python_error(lambda: paper.run(tmp_path / "p", "bmp")).startswith("fmt 'bmp'")


def test_a_monte_carlo_draw_out_of_range_names_the_tolerance(capsys):
    err = _cli_error(capsys, ["sweep", "ehsa", "--tolerance", "AJ=200%", "--samples", "20",
                              "--command", "step:1mm"])
    assert err.startswith("--tolerance AJ: ") and "--vary" not in err


def test_identify_names_its_prior_argument_and_the_cli_its_flags(tmp_path, capsys):
    from servotwin.base import records
    from servotwin.monitoring.identify import fit_msd

    path = tmp_path / "rec.csv"
    assert main(["simulate", "ehsa", "--command", "step:0.5mm@5ms", "--t-end", "0.02",
                 "--every", "10", "--out", str(path)]) == 0
    bad = st.EHSA.default().replace(GAP=1e300)
    message = _python_error(lambda: fit_msd(records.read(path), prior=bad))
    assert "argument prior" in message and "--" not in message
    cli = _cli_error(capsys, ["identify", str(path), "--set", "GAP=1e300"])
    assert "prior (--set, --params)" in cli and "argument prior" not in cli
