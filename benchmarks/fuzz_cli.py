"""Fuzz the `servotwin` command line as a hostile user would, and count broken promises.

    python benchmarks/fuzz_cli.py --cases 2000 --seed 1 --jobs 2 --out benchmarks/fuzz.json

Each case is an argv for one command (every command and subcommand of `servotwin`),
with one to three options given hostile values: numbers out of float range, NaN,
infinities, bools, text, wrong units, 401-digit integers, huge counts; signal specs of
every form; --set with real and unknown names; input files that are empty, binary,
BOM-prefixed, deeply nested, /dev/zero, a folder, missing, or a record with bad rows;
outputs with wrong extensions, empty names, missing folders, or naming an input;
malformed Dask addresses; `monitor --stream` fed each input file (a 1 MB line, binary,
/dev/zero) on standard input. Everything else is kept small (short runs), so a case that
runs is quick.

Each case runs in a forked child of a process that has imported servotwin (no compiled
kernel has run in the parent, so no thread pool is shared), in its own folder, with a
timeout. A case is counted as:
  traceback     a Python traceback on stderr, or an exit status other than 0 and 2
  hang          still running after --timeout seconds (killed)
  not one line  exit 2 whose stderr is not exactly one 'servotwin: error:' line
                (warning lines before it are counted apart, as 'warned'; so are a long
                sweep's size line and a stream's first-alarm line)
  files left    a failed case that left a file in the output folder, a temporary
                (.servotwin-*) anywhere, or changed an input file
  non-finite    exit 0 with 'nan' or 'inf' printed or written as a number
Targets: 0 of each. The cases that break a promise are listed with their argv.
"""

import argparse
import json
import os
import random
import re
import signal
import sys
import tempfile
import time
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

NUMBERS = ["nan", "NaN", "inf", "-inf", "+inf", "1e308", "-1e308", "1e309", "1e-308",
           "1e-320", "1e300", "1e-300", "0", "-0", "-1", "1", "1e-5", "0.5", "2", "10",
           "9" * 401, "-" + "9" * 401, "0x10", "1_000", "", " ", "abc", "True", "false",
           "1,5", "1e5 kg", "1 mm", "10 us", "5 Hz", "9**9**9", "1e4 mA/m", "3 kN",
           "\u0665", "1e", "--", "1/0", "(1", "1e-5 s", "1 m/s", "nan mm", "inf s"]
COUNTS = ["0", "-1", "1", "2", "3", "1.5", "1e3", "99999999999999999999", "9" * 401, "",
          "abc", "True", "1000000000", "50000000", "40"]
TIMES = ["0", "-1e-5", "1e-5", "2e-4", "1e-300", "1e300", "nan", "inf", "0.003", "0.01",
         "7e-6", "3e-5", "1 ms", "10 us", "1 kg", "", "1e-320", "5e-7", "0.05"]
KINDS = ["step", "ramp", "sine", "chirp", "pulse", ""]
FILES = {
    "empty.csv": b"",
    "bom.csv": b"\xef\xbb\xbft,value\n0,0\n0.01,0.001\n",
    "bom_rec.csv": b"\xef\xbb\xbft,ComC,XJ\n" + b"".join(
        f"{i * 1e-3:g},0.001,{1e-4 * i:g}\n".encode() for i in range(40)),
    "rec.csv": b"t,ComC,XJ,FR\n" + b"".join(
        f"{i * 1e-3:g},{0.001 * (i > 3):g},{1e-5 * i:g},0\n".encode() for i in range(60)),
    "rec_mm.csv": b"t,ComC,XJ\n" + b"".join(
        f"{i * 1e-3:g},900,{i:g}\n".encode() for i in range(20)),
    "rec_nan.csv": b"t,ComC,XJ\n0,0,0\n0.001,nan,0\n0.002,0,0\n0.003,0,0\n",
    "rec_back.csv": b"t,ComC,XJ\n0,0,0\n0.002,0,0\n0.001,0,0\n0.003,0,0\n",
    "rec_text.csv": b"t,ComC,XJ\n0,0,0\n0.001,a,b\n0.002,0,0\n0.003,0,0\n",
    "rec_tiny_dt.csv": b"t,ComC,XJ\n0,0,0\n1e-300,0.001,0\n2e-300,0.001,0\n3e-300,0.001,0\n",
    "binary.csv": bytes(range(256)) * 8,
    "long_line.csv": b"t,value\n" + b"1" * 1_000_000 + b",0\n",
    "table_900.csv": b"t,value\n0,0\n0.01,900\n",
    "table_nan.csv": b"t,value\n0,0\n0.01,nan\n",
    "table_inf.csv": b"t,value\n0,0\n0.01,1e309\n",
    "p_bom.toml": b'\xef\xbb\xbfGAP = "1e4 mA/m"\n',
    "p_big.toml": b"GAP = " + b"9" * 401 + b"\n",
    "p_huge_int.toml": b"GAP = " + b"9" * 5000 + b"\n",
    "p_deep.toml": b"GAP = " + b"[" * 20000 + b"]" * 20000 + b"\n",
    "p_nan.toml": b"GAP = nan\n",
    "p_inf.toml": b"MJ = inf\n",
    "p_bad.toml": b"GAP = \n",
    "p_table.toml": b"[GAP]\nx = 1\n",
    "p_model.toml": b'model = 5\n',
    "p_latin1.toml": 'GAP = "1e4 \xb5A/m"\n'.encode("latin-1"),
    "p_ok.toml": b'GAP = "2e4 mA/m"\n',
}
SPECIAL_INPUTS = ["/dev/zero", "/dev/null", "{in}", "{in}/none.csv", "{in}/sub"]
PARAMS = {"ehsa": ["GAP", "GAD", "GAS", "TSV", "AJ", "MJ", "XSM", "XJM", "FSJ", "FDJ",
                   "valve_order", "friction", "compressible", "GQ"],
          "ema": ["TG", "L", "R", "KT", "JM"], "msd": ["M", "Kass", "Krel", "Crel", "Cass"]}
MODELS = ["ehsa", "ema", "msd"]
SCHEDULERS = ["tcp://256.1.1.1:1", "tcp://:::", "tcp://host:99999", "udp://x", "tcp://",
              "tcp://a b:1", "tcp://[::1", "tcp://-bad-:80", "tcp://1.2.3:4", "", "local:1",
              "tcp://" + "a" * 300 + ":1"]
OUT_NAMES = ["run.csv", "run.parquet", "run.txt", "", " ", "none/run.csv", "sub",
             "run.png", "run.nc", "{in}/rec.csv", "{in}/bom.csv", "{in}/p_ok.toml"]


def _number(rng):
    if rng.random() < 0.2:
        return repr(rng.choice([rng.uniform(-1e3, 1e3), 10 ** rng.uniform(-320, 308.2),
                                -(10 ** rng.uniform(-320, 308.2))]))
    return rng.choice(NUMBERS)


def _amount(rng, unit):
    x = _number(rng)
    return f"{x}{unit}" if rng.random() < 0.4 and x and unit else x


def _signal(rng, role):
    if rng.random() < 0.2:
        return "csv:" + rng.choice(["{in}/" + n for n in FILES if n.endswith(".csv")]
                                   + SPECIAL_INPUTS + [""])
    unit = rng.choice(["mm", "m", "kN", "N", "", "s", "Hz"])
    kind = rng.choice(KINDS)
    if kind in ("step", "ramp"):
        body = _amount(rng, unit)
    elif kind == "sine":
        body = f"{_amount(rng, unit)},{_amount(rng, 'Hz')}"
    else:
        body = ",".join(_number(rng) for _ in range(rng.randint(0, 5)))
    spec = f"{kind}:{body}" if kind or rng.random() < 0.5 else body
    if rng.random() < 0.3:
        spec += "@" + rng.choice(TIMES)
    if rng.random() < 0.15:
        spec += "+" + _signal(rng, role)
    return spec


def _set(rng, model):
    key = rng.choice(PARAMS.get(model, PARAMS["ehsa"]) + ["FOO", "", "GAP ", "gap"])
    return ["--set", f"{key}={_amount(rng, rng.choice(['', ' mA/m', ' kg', ' s']))}"]


def _out(rng, kinds=None):
    name = rng.choice(OUT_NAMES if kinds is None else kinds)
    return name if name.startswith("{in}") else "{out}/" + name if name.strip() else name


def _input(rng, suffix):
    names = ["{in}/" + n for n in FILES if n.endswith(suffix)]
    return rng.choice(names + SPECIAL_INPUTS)


def _scenario(rng, model, hostile):
    """The options of simulate/compare/sweep: short runs, some of them hostile."""
    args = ["--t-end", "0.003", "--dt", "1e-5"] if model != "ema" else \
        ["--t-end", "0.003", "--dt", "2e-6"]
    pool = {
        "--command": lambda: _signal(rng, "command"),
        "--load": lambda: _signal(rng, "load"),
        "--t-end": lambda: rng.choice(TIMES),
        "--dt": lambda: rng.choice(TIMES),
        "--set": None,
        "--params": lambda: _input(rng, ".toml"),
    }
    for name in rng.sample(sorted(pool), hostile):
        if name == "--set":
            args += _set(rng, model)
        else:
            args += [name, pool[name]()]
    return args


def _extreme(rng):
    """A well-formed number of any magnitude, either sign: what runs, and may overflow."""
    return f"{rng.choice([1, -1]) * 10 ** rng.uniform(-310, 308):.3g}"


def extreme_case(rng):
    """A well-formed argv whose values are finite but extreme: these get past the
    parser and the range checks, so they test the results' finiteness and the limits."""
    command = rng.choice(["simulate", "compare", "equivalent", "freqresp", "design", "sweep",
                          "simulate", "compare"])
    model = rng.choice(MODELS)
    argv = [command, model]
    for _ in range(rng.randint(1, 2)):
        name = rng.choice(PARAMS[model][:5] + PARAMS[model][5:][:3])
        value = f"{10 ** rng.uniform(-300, 300):.3g}"
        if name not in ("valve_order", "friction", "compressible"):
            argv += ["--set", f"{name}={value}"]
    if command in ("simulate", "compare", "sweep"):
        argv += ["--t-end", "0.003", "--dt", rng.choice(["1e-5", "2e-6", "7e-6"])]
        amp = _extreme(rng)
        argv += ["--command", rng.choice([f"step:{amp}mm", f"sine:{amp}mm,{_extreme(rng)[1:]}Hz",
                                          f"ramp:{amp}mm/s", f"chirp:{amp}mm,1,{_extreme(rng)[1:]}"])]
        if rng.random() < 0.5:
            argv += ["--load", f"step:{_extreme(rng)}kN"]
    if command in ("simulate", "compare") and rng.random() < 0.6:
        argv += ["--out", "{out}/" + rng.choice(["r.csv", "r.parquet"])]
    if command == "compare" and rng.random() < 0.5:
        argv += ["--json"]
    if command == "sweep":
        name = PARAMS[model][rng.randint(0, 4)]
        argv += ["--vary", f"{name}={10 ** rng.uniform(-300, 0):.3g}:{10 ** rng.uniform(0, 300):.3g}:log:3",
                 "--out", "{out}/s.nc"]
    if command == "design":
        argv += ["--wn", f"{10 ** rng.uniform(-5, 308):.3g}", "--zeta", f"{10 ** rng.uniform(-5, 5):.3g}"]
    if command in ("equivalent", "freqresp", "design") and rng.random() < 0.5:
        argv += ["--json"]
    return argv


def case(rng):
    """One argv, a list of strings with {in}/{out} placeholders."""
    if rng.random() < 0.35:
        return extreme_case(rng)
    command = rng.choice(["simulate", "compare", "equivalent", "params", "sweep", "freqresp",
                          "validity", "design", "monitor", "identify", "faults", "paper",
                          "parser"])
    model = rng.choice(MODELS + ["EHSA", "foo", ""]) if rng.random() < 0.1 else \
        rng.choice(MODELS)
    hostile = rng.randint(1, 3)
    if command in ("simulate", "compare"):
        argv = [command, model, *_scenario(rng, model, hostile)]
        if rng.random() < 0.5:
            argv += ["--every", rng.choice(COUNTS)]
        if rng.random() < 0.5:
            argv += ["--out", _out(rng)]
        if rng.random() < 0.2:
            argv += ["--plot", _out(rng, ["run.png", "run.jpg", "", "none/a.png"])]
        if command == "compare" and rng.random() < 0.5:
            argv += ["--json"]
        return argv
    if command == "equivalent":
        argv = [command, model]
        for _ in range(hostile):
            argv += _set(rng, model) if rng.random() < 0.7 else ["--params", _input(rng, ".toml")]
        return argv + (["--json"] if rng.random() < 0.5 else [])
    if command == "params":
        return [command, rng.choice(MODELS + ["x", ""])]
    if command == "sweep":
        argv = [command, model, *_scenario(rng, model, rng.randint(0, 1))]
        name = rng.choice(PARAMS.get(model, PARAMS["ehsa"]) + ["FOO"])
        if rng.random() < 0.5:
            spec = rng.choice([(f"{_number(rng)}:{_number(rng)}:{rng.choice(['lin', 'log', 'x'])}:"
                               f"{rng.choice(COUNTS)}"), ",".join(_number(rng) for _ in range(3)),
                               f"{_number(rng)}:{_number(rng)}"])
            argv += ["--vary", f"{name}={spec}"]
        else:
            width = rng.choice([_number(rng) + "%", _number(rng), "2%", "1e308"])
            argv += ["--tolerance", f"{name}={width}{rng.choice(['', ':normal', ':x'])}",
                     "--samples", rng.choice(COUNTS[:5] + ["1000000000", "abc", "9" * 401])]
            if rng.random() < 0.3:
                argv += ["--seed", rng.choice(COUNTS)]
        if rng.random() < 0.3:
            argv += ["--scheduler", rng.choice(SCHEDULERS)]
        if rng.random() < 0.3:
            argv += ["--chunk", rng.choice(COUNTS)]
        if rng.random() < 0.3:
            argv += ["--metric", rng.choice(["final", "peak", "nope", ""])]
        if rng.random() < 0.4:
            argv += ["--out", _out(rng, ["s.nc", "s.csv", "s.parquet", "s.txt", "", "none/s.nc",
                                         "{in}/rec.csv"])]
        return argv
    if command == "freqresp":
        argv = [command, model]
        for _ in range(hostile):
            argv += _set(rng, model) if rng.random() < 0.6 else \
                ["--amplitudes", ",".join(_amount(rng, "mm") for _ in range(rng.randint(0, 3)))]
        if rng.random() < 0.3:
            argv += ["--out", _out(rng, ["f.png", "f.csv", "", "none/f.png", "{in}/p_ok.toml"])]
        return argv + (["--json"] if rng.random() < 0.5 else [])
    if command == "validity":
        axis = rng.choice(["amplitude", "slope", "load", "TSV", "GAP", "FOO", "friction"])
        argv = [command, model, "--n", rng.choice(["2", "3"] + COUNTS[:3])]
        argv += ["--x", (f"{axis}:{_amount(rng, 'mm')}:{_amount(rng, 'mm')}:"
                        f"{rng.choice(['2', '3', '0', 'inf', 'x'])}")]
        if rng.random() < 0.5:
            argv += ["--y", f"{rng.choice(['TSV', 'L', 'GAP'])}:{_number(rng)}:{_number(rng)}:2"]
        argv += ["--out", rng.choice(["{out}/v", "{out}/none/v", "", "{in}/rec.csv", "{out}"])]
        return argv
    if command == "design":
        argv = [command, model]
        pairs = [("--wn", "--zeta"), ("--bandwidth", "--overshoot")]
        a, b = rng.choice(pairs)
        argv += [a, _amount(rng, rng.choice(["", " Hz", " rad/s"])), b,
                 rng.choice([_number(rng), _number(rng) + "%"])]
        if rng.random() < 0.3:
            argv += ["--step", _amount(rng, "mm")]
        if rng.random() < 0.3:
            argv += _set(rng, model)
        return argv + (["--json"] if rng.random() < 0.5 else [])
    if command == "monitor" and rng.random() < 0.3:
        # a stream: standard input from a file (the last item, '<FILE', is not an argument)
        argv = [command, "--stream", "--model", rng.choice(MODELS)]
        if rng.random() < 0.3:
            argv += ["--strict"]
        if rng.random() < 0.2:
            argv += ["--sigma", rng.choice(NUMBERS)]
        return argv + ["<" + rng.choice(["{in}/" + n for n in FILES if n.endswith(".csv")]
                                        + ["/dev/zero", "/dev/null"])]
    if command in ("monitor", "identify"):
        argv = [command, _input(rng, ".csv"), "--model", rng.choice(MODELS)]
        if command == "monitor" and rng.random() < 0.5:
            argv += ["--sigma", rng.choice(NUMBERS)]
        if command == "monitor" and rng.random() < 0.5:
            argv += ["--out", _out(rng)]
        if rng.random() < 0.3:
            argv += _set(rng, "ehsa")
        return argv
    if command == "faults":
        if rng.random() < 0.5:
            return ["faults", "list", "--model", rng.choice(["ehsa", "ema", "msd", ""])]
        return ["faults", "evaluate", "--model", rng.choice(["ehsa", "ema", "x"]),
                "--runs", rng.choice(COUNTS[:4]), "--trials", rng.choice(COUNTS[:4]),
                "--fault", rng.choice(["leak", "nope", ""]),
                "--out", rng.choice(["{out}/f", "{out}/none/f", "", "{in}/rec.csv"])]
    if command == "paper":
        return ["paper", "--out", rng.choice(["{out}/none/p", "", "{in}/rec.csv"]),
                "--format", rng.choice(["png", "jpg", ""])]
    # the parser alone: unknown commands and options, stray values
    return rng.choice([["--bogus"], ["simulate"], ["simulate", "ehsa", "--t-end"], [""],
                       ["simulate", "ehsa", "--every", "1", "--every"], ["sweep", "ehsa"],
                       [model, "simulate"], ["simulate", "ehsa", "extra"], ["\x00"]])


# ---- running one case -----------------------------------------------------------------

def _prepare(folder):
    inputs, out = os.path.join(folder, "in"), os.path.join(folder, "out")
    os.makedirs(os.path.join(inputs, "sub"))
    os.makedirs(out)
    for name, data in FILES.items():
        with open(os.path.join(inputs, name), "wb") as fh:
            fh.write(data)
    return inputs, out


def _snapshot(folder):
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = os.path.join(root, name)
            out[os.path.relpath(path, folder)] = os.path.getsize(path) if name in files else -1
    return out


def _child(argv, folder, stdin):
    os.chdir(folder)
    for fd, name in ((1, "stdout"), (2, "stderr")):
        handle = os.open(os.path.join(folder, name), os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(handle, fd)
    os.dup2(os.open(stdin, os.O_RDONLY), 0)
    sys.stdin = open(0, closefd=False)  # noqa: SIM115 - the child lives until os._exit
    code = 1
    try:
        from servotwin.cli.commands import main

        code = main(argv)
    except SystemExit as exc:  # argparse --help/--version
        code = exc.code if isinstance(exc.code, int) else 1
    except BaseException:  # noqa: BLE001 - this is what the fuzz looks for
        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


NONFINITE = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf|infinity)(?![A-Za-z_])", re.IGNORECASE)


def _nonfinite_files(out):
    """Files in `out` holding a non-finite number (CSV text, Parquet, netCDF)."""
    bad = []
    for root, _, files in os.walk(out):
        for name in files:
            path = os.path.join(root, name)
            if _has_nonfinite(path):
                bad.append(os.path.relpath(path, out))
    return bad


def _has_nonfinite(path):
    import numpy as np

    ext = os.path.splitext(path)[1]
    try:
        if ext == ".csv":
            import pandas as pd

            frame = pd.read_csv(path)
            numeric = frame.select_dtypes("number")
            return bool(frame.isna().to_numpy().any() or
                        not np.isfinite(numeric.to_numpy(float)).all())
        if ext == ".parquet":
            import pandas as pd

            numeric = pd.read_parquet(path).select_dtypes("number")
            return not np.isfinite(numeric.to_numpy(float)).all()
        if ext == ".nc":
            import xarray as xr

            with xr.open_dataset(path) as ds:
                return any(not np.isfinite(ds[v].values.astype(float)).all()
                           for v in ds.data_vars if ds[v].dtype.kind in "fiu")
        if ext in (".json", ".md", ".txt"):
            with open(path) as fh:
                return bool(NONFINITE.search(fh.read()))
    except Exception:  # noqa: BLE001 - an unreadable output is a broken promise too
        return True
    return False


def _values(argv, stdout):
    """The printed text that stands for results: a parameter file's `NAME = inf` is a
    limit switched off, a value the user may give, not a result."""
    if argv[:1] == ["params"]:
        values = (ln.partition("#")[0].strip() for ln in stdout.splitlines())
        return "\n".join(v for v in values if not re.fullmatch(r"\w+ = inf", v))
    return stdout


def run_case(argv_template, timeout):
    folder = tempfile.mkdtemp(prefix="fuzz-")
    inputs, out = _prepare(folder)
    argv = [a.replace("{in}", inputs).replace("{out}", out) for a in argv_template]
    stdin = argv.pop()[1:] if argv and argv[-1].startswith("<") else os.devnull
    before_in = _snapshot(inputs)
    start = time.monotonic()
    pid = os.fork()
    if pid == 0:
        _child(argv, folder, stdin)
    status, hung = None, False
    while True:
        done, raw = os.waitpid(pid, os.WNOHANG)
        if done:
            status = os.waitstatus_to_exitcode(raw)
            break
        if time.monotonic() - start > timeout:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            hung = True
            break
        time.sleep(0.02)
    seconds = time.monotonic() - start
    with open(os.path.join(folder, "stdout"), errors="replace") as fh:
        stdout = fh.read()
    with open(os.path.join(folder, "stderr"), errors="replace") as fh:
        stderr = fh.read()
    result = {"argv": argv_template, "status": status, "seconds": round(seconds, 2),
              "problems": []}
    lines = stderr.splitlines()
    errors = [ln for ln in lines if ln.startswith("servotwin: error:")]
    others = [ln for ln in lines if not ln.startswith(("servotwin: error:", "servotwin: warning:",
                                                          "servotwin: sweep:",
                                                          "servotwin: monitor:"))]
    if hung:
        result["problems"].append("hang")
    elif "Traceback (most recent call last)" in stderr or status not in (0, 2):
        result["problems"].append("traceback")
        result["stderr_tail"] = lines[-3:]
    elif status == 2 and (len(errors) != 1 or others):
        result["problems"].append("not one line")
        result["stderr_tail"] = lines[-3:]
    if status == 2 and len(lines) > len(errors):
        result["warned"] = True
    tmp = [p for p in _snapshot(folder) if ".servotwin-" in p]
    if not hung and status != 0 and (_snapshot(out) or _snapshot(inputs) != before_in or tmp):
        result["problems"].append("files left")
        result["left"] = sorted(_snapshot(out)) + tmp
    if status == 0 and (NONFINITE.search(_values(argv_template, stdout)) or
                        _nonfinite_files(out)):
        result["problems"].append("non-finite")
        result["stdout_head"] = stdout[:300]
    import shutil

    shutil.rmtree(folder, ignore_errors=True)
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2, help="cases run at once")
    ap.add_argument("--timeout", type=float, default=120.0, help="[s] a case running longer "
                    "is a hang")
    ap.add_argument("--out", default=None, help="write the results as JSON")
    args = ap.parse_args()
    # Import everything a case may need once, here: each forked case starts warm. No
    # compiled kernel runs in this process (a thread pool does not survive a fork).
    import importlib

    import pandas  # noqa: F401 - imported before any thread forks: no import lock held
    import xarray  # noqa: F401

    import servotwin.cli.commands

    for name in ("simulation.batch", "analysis.sweep", "analysis.compare", "analysis.design",
                 "analysis.freqresp", "analysis.validity", "monitoring.identify",
                 "monitoring.monitor", "monitoring.evaluate", "monitoring.faults",
                 "analysis.paper", "base.plots", "base.records", "analysis.linear"):
        importlib.import_module(f"servotwin.{name}")
    from servotwin.base.units import registry

    registry()
    servotwin.cli.commands.parser()
    rng = random.Random(args.seed)
    cases = [case(rng) for _ in range(args.cases)]
    results = []
    start = time.monotonic()
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(args.jobs) as pool:
        for i, r in enumerate(pool.map(lambda c: run_case(c, args.timeout), cases)):
            results.append(r)
            if r["problems"]:
                print(f"case {i}: {', '.join(r['problems'])}: {r['argv']}", flush=True)
            if (i + 1) % 100 == 0:
                print(f"{i + 1} cases, {time.monotonic() - start:.0f} s", flush=True)
    counts = {k: sum(k in r["problems"] for r in results)
              for k in ("traceback", "hang", "not one line", "files left", "non-finite")}
    summary = {"cases": len(results), "seed": args.seed,
               "commands": _by_command(results),
               "exit_0": sum(r["status"] == 0 for r in results),
               "exit_2": sum(r["status"] == 2 for r in results),
               "warned": sum(bool(r.get("warned")) for r in results),
               "seconds": round(time.monotonic() - start, 1), **counts}
    print(json.dumps(summary, indent=2))
    if args.out:
        with open(args.out, "w") as fh:
            json.dump({"summary": summary,
                       "broken": [r for r in results if r["problems"]],
                       "slowest": sorted(results, key=lambda r: -r["seconds"])[:20]},
                      fh, indent=1)
    return 0 if not any(counts.values()) else 1


def _by_command(results):
    out = {}
    for r in results:
        name = r["argv"][0] if r["argv"] else ""
        out[name] = out.get(name, 0) + 1
    return out


if __name__ == "__main__":
    sys.exit(main())
