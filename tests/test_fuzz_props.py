"""The promise, as a property: for every command, a hostile value in any option gives
either a correct run (exit 0, every printed or written number finite) or one line on
stderr, exit 2, no traceback and no file; through the API, a servotwin error in one line
or a finite result. (benchmarks/fuzz_cli.py runs thousands of such cases; this is the
sample the CI runs.)"""

import contextlib
import io
import math
import os
import re
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import servotwin as stw
from servotwin import EHSA, MSD, sweep
from servotwin.cli.commands import main
from servotwin.errors import ServotwinError
from servotwin.models import signals

CASES = settings(max_examples=60, deadline=None,
                 suppress_health_check=[HealthCheck.too_slow])

WORDS = ["nan", "-nan", "inf", "-inf", "1e309", "-1e309", "1e308", "-1e308", "0", "-0",
         "-1", "True", "", " ", "abc", "1,5", "0x10", "1e5 kg", "9**9**9", "9" * 401,
         "-1e-300", "\u0665", "1e"]


def _not_a_plain_size(text):
    """Whether `text` is not a modest positive number: those make valid, long runs
    (faults evaluate --runs 5, a 50 s simulation), which the fuzz script covers."""
    try:
        x = float(text)
    except ValueError:
        return True
    return not 0 < x <= 1e12


hostile_text = st.one_of(
    st.sampled_from(WORDS),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10**500, max_value=10**500).map(str),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=12),
).filter(_not_a_plain_size)

SIM = ["--t-end", "0.002", "--dt", "1e-5"]
RECORD = "t,ComC,XJ\n" + "".join(f"{i * 1e-3:g},0.001,{1e-5 * i:g}\n" for i in range(40))

# Every command, the option the hostile value goes into; {in} is the inputs' folder,
# {out} the (empty) output folder.
COMMANDS = {
    "simulate t_end": lambda v: ["simulate", "msd", "--t-end", v, "--dt", "1e-4"],
    "simulate dt": lambda v: ["simulate", "msd", "--t-end", "0.002", "--dt", v],
    "simulate every": lambda v: ["simulate", "msd", *SIM, "--every", v],
    "simulate command": lambda v: ["simulate", "ehsa", *SIM, "--command", f"step:{v}mm",
                                   "--out", "{out}/r.csv"],
    "simulate sine": lambda v: ["simulate", "ehsa", *SIM, "--command", f"sine:1mm,{v}"],
    "simulate set": lambda v: ["simulate", "ehsa", *SIM, "--set", f"GAP={v}",
                               "--command", "step:1mm", "--out", "{out}/r.parquet"],
    "compare load": lambda v: ["compare", "ema", "--t-end", "0.002", "--dt", "2e-6",
                               "--load", f"step:{v}"],
    "equivalent set": lambda v: ["equivalent", "ehsa", "--set", f"MJ={v}"],
    "params model": lambda v: ["params", v],
    "sweep samples": lambda v: ["sweep", "msd", *SIM, "--tolerance", "M=2%", "--samples", v],
    "sweep vary": lambda v: ["sweep", "msd", *SIM, "--vary", f"M={v}:300:log:3",
                             "--out", "{out}/s.nc"],
    "sweep tolerance": lambda v: ["sweep", "msd", *SIM, "--tolerance", f"Krel={v}",
                                  "--samples", "3"],
    "sweep scheduler": lambda v: ["sweep", "msd", *SIM, "--vary", "M=1,2", "--scheduler",
                                  f"tcp://{v}:1"],
    "freqresp set": lambda v: ["freqresp", "msd", "--set", f"Crel={v}", "--json"],
    "validity axis": lambda v: ["validity", "ehsa", "--n", "2", "--x",
                                f"amplitude:{v}:1mm:2", "--out", "{out}/v"],
    "design wn": lambda v: ["design", "ehsa", "--wn", v, "--zeta", "0.7", "--json"],
    "monitor sigma": lambda v: ["monitor", "{in}/rec.csv", "--model", "msd", "--sigma", v],
    "identify set": lambda v: ["identify", "{in}/rec.csv", "--model", "msd", "--set",
                               f"Crel={v}"],
    "faults runs": lambda v: ["faults", "evaluate", "--runs", v, "--out", "{out}/f"],
    "faults list": lambda v: ["faults", "list", "--model", v],
    "paper format": lambda v: ["paper", "--format", v, "--out", "{out}/p"],
}
NONFINITE = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf)(?![A-Za-z_])", re.IGNORECASE)


def _run(argv):
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(autouse=True)
def _no_dask(monkeypatch):
    """No test here may wait on the network: a well-formed address is refused fast."""
    import distributed

    def refuse(*args, **kwargs):
        raise OSError("no scheduler in the tests")

    monkeypatch.setattr(distributed, "Client", refuse)


@CASES
@given(command=st.sampled_from(sorted(COMMANDS)), value=hostile_text)
def test_every_command_keeps_the_promise(command, value):
    with tempfile.TemporaryDirectory() as root:
        inputs, out = os.path.join(root, "in"), os.path.join(root, "out")
        os.mkdir(inputs)
        os.mkdir(out)
        with open(os.path.join(inputs, "rec.csv"), "w") as fh:
            fh.write(RECORD)
        argv = [a.replace("{in}", inputs).replace("{out}", out) for a in COMMANDS[command](value)]
        code, stdout, stderr = _run(argv)
        assert "Traceback" not in stderr
        assert code in (0, 2), (argv, stderr)
        if code == 2:
            lines = stderr.splitlines()
            assert len(lines) == 1 and lines[0].startswith("servotwin: error: "), (argv, stderr)
            assert stdout == ""
            assert os.listdir(out) == [], argv
        else:
            shown = stdout if argv[0] != "params" else ""  # `NAME = inf`: a limit that is off
            assert not NONFINITE.search(shown), (argv, stdout)
        assert not [n for n in os.listdir(root) if n.startswith(".servotwin-")]


hostile_value = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.booleans(), st.none(),
    st.integers(min_value=-10**500, max_value=10**500),
    st.sampled_from([np.float32(0.05), np.float64(np.nan), np.int64(-3), np.bool_(True),
                     np.float16(np.inf), [1.0], "1e309", "nan s", "0.002 s", "1 kg"]),
    st.text(max_size=10))

API = {
    "simulate t_end": lambda v: stw.simulate(MSD.default(), "step:1mm", t_end=v, dt=1e-4),
    "simulate dt": lambda v: stw.simulate(MSD.default(), "step:1mm", t_end=0.002, dt=v),
    "simulate every": lambda v: stw.simulate(MSD.default(), "step:1mm", t_end=0.002, dt=1e-4,
                                             every=v),
    "replace": lambda v: EHSA.default().replace(GAP=v),
    "step": lambda v: signals.step(v),
    "sine": lambda v: signals.sine(1e-3, v),
    "tolerance": lambda v: sweep.tolerance("AJ", v, EHSA.default()),
    "batch every": lambda v: stw.simulate_batch(MSD.default(), vary={"M": [100.0, 200.0]},
                                                t_end=0.002, dt=1e-4, every=v),
    "batch vary": lambda v: stw.simulate_batch(MSD.default(), vary={"M": [v, 200.0]},
                                               t_end=0.002, dt=1e-4, keep="final"),
}


def _finite(result):
    if hasattr(result, "channels"):
        return all(np.all(np.isfinite(c)) for c in result.channels.values())
    if hasattr(result, "data_vars"):
        return all(np.all(np.isfinite(result[v].values)) for v in result.data_vars)
    if hasattr(result, "amp"):
        return math.isfinite(result.amp)
    if hasattr(result, "width"):
        return math.isfinite(result.width)
    return all(math.isfinite(x) for x in result.to_array() if isinstance(x, float))


@settings(max_examples=150, deadline=None)
@given(call=st.sampled_from(sorted(API)), value=hostile_value)
def test_the_api_raises_a_one_line_servotwin_error_or_gives_finite_results(call, value):
    try:
        result = API[call](value)
    except ServotwinError as exc:
        assert "\n" not in str(exc) and str(exc)
        return
    assert _finite(result), (call, value)
