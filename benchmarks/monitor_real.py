"""Monitoring real actuators, as a user would: `monitor calibrate` on 10 nominal records,
then `faults evaluate --calibration` with 100 held-out nominal runs and 20 faulty runs
per fault, isolation tried on every detected one (or the first --isolation-trials).

    python benchmarks/monitor_real.py ACTUATOR [--out DIR] [--isolation-trials N]

ACTUATOR:
  rudder_ehsa, elevator_ehsa, spoiler_ema   built from benchmarks/datasheets/NAME.toml
                                            by `servotwin params MODEL --datasheet`
  aileron, aileron_nullgain, aileron_ema    ../shared/examples/NAME.toml (by hand)
  paper_ehsa, paper_ema                     the defaults
Writes DIR/ACTUATOR/{params.toml, records/, monitor.toml, evaluation/, run.json} and
prints the table; run.json holds the wall times and the machine's load average (the
sandbox is shared) at the start and the end.
"""

import argparse
import contextlib
import io
import json
import os
import tempfile
import time

from servotwin import EHSA, EMA
from servotwin.cli.commands import main as cli
from servotwin.monitoring.evaluate import CALIBRATION_SEED, PAPER, evaluate, nominal_runs

HERE = os.path.dirname(os.path.abspath(__file__))
DATASHEETS = os.path.join(HERE, "datasheets")
EXAMPLES = os.path.join(HERE, "..", "..", "..", "shared", "examples")
if not os.path.isdir(EXAMPLES):
    EXAMPLES = "/work/shared/examples"
FROM_DATASHEET = {"rudder_ehsa": EHSA, "elevator_ehsa": EHSA, "spoiler_ema": EMA}
BY_HAND = {"aileron": EHSA, "aileron_nullgain": EHSA, "aileron_ema": EMA}
DEFAULTS = {"paper_ehsa": EHSA, "paper_ema": EMA}


def params_text(name):
    """The parameter file of actuator `name`, made the way its user would make it."""
    if name in FROM_DATASHEET:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert cli(["params", FROM_DATASHEET[name].MODEL, "--datasheet",
                        os.path.join(DATASHEETS, name + ".toml")]) == 0
        return out.getvalue()
    if name in BY_HAND:
        with open(os.path.join(EXAMPLES, name + ".toml")) as fh:
            return fh.read()
    if name in DEFAULTS:
        return DEFAULTS[name].default().to_toml()
    raise SystemExit(f"unknown actuator {name!r}; use one of "
                     f"{', '.join([*FROM_DATASHEET, *BY_HAND, *DEFAULTS])}")


def actuator(name):
    """The parameter set of actuator `name` (read back from params_text)."""
    cls = {**FROM_DATASHEET, **BY_HAND, **DEFAULTS}.get(name)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "params.toml")
        with open(path, "w") as fh:
            fh.write(params_text(name))
        return cls.read(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("actuator")
    ap.add_argument("--out", default="monitor-real")
    ap.add_argument("--isolation-trials", type=int, default=None,
                    help="isolation on the first N detected runs of each fault (default all)")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--load", action="store_true")
    ap.add_argument("--paper-harness", action="store_true",
                    help="the harness the paper's servo had (evaluate.PAPER: 2 ms ramps "
                         "every 10-40 ms), to set the monitor against today's on it")
    args = ap.parse_args()
    folder = os.path.join(args.out, args.actuator + ("_loaded" if args.load else "")
                          + ("_paper_harness" if args.paper_harness else ""))
    os.makedirs(os.path.join(folder, "records"), exist_ok=True)
    params = os.path.join(folder, "params.toml")
    with open(params, "w") as fh:
        fh.write(params_text(args.actuator))
    p = {**FROM_DATASHEET, **BY_HAND, **DEFAULTS}[args.actuator].read(params)
    run = {"actuator": args.actuator, "load_average_start": os.getloadavg()}
    t0 = time.time()
    if args.paper_harness:
        ev = evaluate(p, nominal=args.runs, trials=args.trials, size=PAPER,
                      isolation_trials=args.isolation_trials)
        with open(os.path.join(folder, "table.md"), "w") as fh:
            fh.write(ev.markdown())
        print(ev.markdown())
    else:
        paths = []
        for i, rec in enumerate(nominal_runs(p, 10, None, CALIBRATION_SEED, loaded=args.load)):
            paths.append(os.path.join(folder, "records", f"nominal{i + 1:02d}.csv"))
            rec.write(paths[-1])
        cal = os.path.join(folder, "monitor.toml")
        assert cli(["monitor", "calibrate", *paths, "--model", p.MODEL, "--params", params,
                    "--out", cal]) == 0
        run["calibrate_s"] = time.time() - t0
        isolation = [] if args.isolation_trials is None else \
            ["--isolation-trials", str(args.isolation_trials)]
        assert cli(["faults", "evaluate", "--model", p.MODEL, "--params", params,
                    "--calibration", cal, "--runs", str(args.runs), "--trials",
                    str(args.trials), *isolation, "--out", os.path.join(folder, "evaluation")]
                   + (["--load"] if args.load else [])) == 0
    run["total_s"] = time.time() - t0
    run["load_average_end"] = os.getloadavg()
    with open(os.path.join(folder, "run.json"), "w") as fh:
        json.dump(run, fh, indent=2)
    print(f"{args.actuator}: {run['total_s']:.0f} s; load average (1, 5, 15 min) "
          f"{run['load_average_start']} at the start, {run['load_average_end']} at the end")


if __name__ == "__main__":
    main()
