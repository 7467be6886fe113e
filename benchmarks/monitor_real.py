"""Monitoring real actuators, as a user would: `monitor calibrate` on 10 nominal records,
then `faults evaluate --calibration` with 100 held-out nominal runs and 20 faulty runs
per fault (isolation tried on the first --isolation-trials of them).

    python benchmarks/monitor_real.py ACTUATOR [--out DIR] [--isolation-trials N]

ACTUATOR: aileron (../shared/examples/aileron.toml), aileron_ema (aileron_ema.toml),
rudder, elevator (built below from datasheet values by DESIGN §7.1's formulas), or
paper_ehsa / paper_ema (the defaults). Writes DIR/ACTUATOR/{params.toml, records/,
monitor.toml, evaluation/} and prints the table.
"""

import argparse
import math
import os
import time

from servotwin import EHSA, EMA, equivalent
from servotwin.cli import main as cli
from servotwin.equivalence import crossover
from servotwin.evaluate import CALIBRATION_SEED, nominal_runs

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "examples")
if not os.path.isdir(EXAMPLES):
    EXAMPLES = "/work/shared/examples"


def from_datasheet(rated_current, rated_flow, rated_drop, supply, f90, zeta, travel, area,
                   stroke, mass, damping, volume, bulk, loop_hz):
    """An EHSA from datasheet values (SI), DESIGN §7.1, the loop gain GAP set for a
    crossover Krel/Cass of `loop_hz`; GP the secant PSR/XSM as the paper does."""
    ksf = 50.0
    p = EHSA.default().replace(
        CorM=rated_current, KSF=ksf, GM=ksf * travel / rated_current, valve_order=2,
        WSV=2 * math.pi * f90, ZSV=zeta, XSM=travel, PSR=supply,
        GQ=rated_flow * math.sqrt(supply / rated_drop) / travel, GP=supply / travel,
        compressible=True, BE=bulk, VJ=volume, AJ=area, MJ=mass, CJ=damping, XJM=stroke)
    wc = crossover(equivalent(p.replace(GAP=1.0)).msd)
    return p.replace(GAP=2 * math.pi * loop_hz / wc)


def actuator(name):
    if name == "aileron":
        return EHSA.read(os.path.join(EXAMPLES, "aileron.toml"))
    if name == "aileron_ema":
        return EMA.read(os.path.join(EXAMPLES, "aileron_ema.toml"))
    if name == "rudder":  # 57 L/min at 70 bar, 15 mA, -90 deg at 60 Hz; 280 bar; +-70 mm
        return from_datasheet(15e-3, 57 / 60000, 70e5, 280e5, 60.0, 0.8, 0.5e-3, 45e-4,
                              0.07, 400.0, 2000.0, 300e-6, 1.5e9, 4.0)
    if name == "elevator":  # 20 L/min at 70 bar, 8 mA, -90 deg at 140 Hz; 140 bar; +-25 mm
        return from_datasheet(8e-3, 20 / 60000, 70e5, 140e5, 140.0, 0.6, 0.3e-3, 15e-4,
                              0.025, 80.0, 500.0, 60e-6, 1.5e9, 8.0)
    if name == "paper_ehsa":
        return EHSA.default()
    if name == "paper_ema":
        return EMA.default()
    raise SystemExit(f"unknown actuator {name!r}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("actuator")
    ap.add_argument("--out", default="monitor-real")
    ap.add_argument("--isolation-trials", type=int, default=3)
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--load", action="store_true")
    args = ap.parse_args()
    p = actuator(args.actuator)
    folder = os.path.join(args.out, args.actuator + ("_loaded" if args.load else ""))
    os.makedirs(os.path.join(folder, "records"), exist_ok=True)
    params = os.path.join(folder, "params.toml")
    with open(params, "w") as fh:
        fh.write(p.to_toml())
    paths = []
    for i, rec in enumerate(nominal_runs(p, 10, None, CALIBRATION_SEED, loaded=args.load)):
        paths.append(os.path.join(folder, "records", f"nominal{i + 1:02d}.csv"))
        rec.write(paths[-1])
    model = p.MODEL
    t0 = time.time()
    assert cli(["monitor", "calibrate", *paths, "--model", model, "--params", params,
                "--out", os.path.join(folder, "monitor.toml")]) == 0
    t1 = time.time()
    assert cli(["faults", "evaluate", "--model", model, "--params", params, "--calibration",
                os.path.join(folder, "monitor.toml"), "--runs", str(args.runs), "--trials",
                str(args.trials), "--isolation-trials", str(args.isolation_trials),
                "--out", os.path.join(folder, "evaluation")] + (["--load"] if args.load
                                                                else [])) == 0
    print(f"calibrate {t1 - t0:.1f} s, evaluate {time.time() - t1:.1f} s")


if __name__ == "__main__":
    main()
