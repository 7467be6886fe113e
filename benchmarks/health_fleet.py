"""A simulated fleet history for `servotwin health`: 60 flights of an EHSA, one record
each from the full model with 1 um transducer noise and its own random command sized
to the actuator, the valve's flow and pressure gains wearing linearly by
LOSS_PER_FLIGHT a flight (faults' valve_gain).

    python benchmarks/health_fleet.py [ACTUATOR] [--out DIR]

ACTUATOR as in monitor_real.py (an EHSA): aileron (../shared/examples/aileron.toml, the
default), aileron_nullgain, rudder_ehsa or elevator_ehsa (built from their datasheets
by `servotwin params ehsa --datasheet`), paper_ehsa.

The truth: Krel = GAP (GM/KSF) GP AJ falls with GP, so 'Krel<80%' is crossed when the
loss reaches 20 %, at flight 1 + 0.2 / LOSS_PER_FLIGHT = 41. The script calibrates the
monitor on 10 nominal records (`monitor calibrate`), then runs `servotwin health` on
the first third, the first two thirds and the whole history, and prints the predicted
crossing with its 95 % interval against the truth.
"""

import argparse
import json
import math
import os

import numpy as np
from monitor_real import params_text

from servotwin import EHSA, evaluate, faults
from servotwin.cli import main as cli

FLIGHTS = 60
LOSS_PER_FLIGHT = 0.005
THRESHOLD = 0.8
TRUTH = 1 + (1 - THRESHOLD) / LOSS_PER_FLIGHT


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("actuator", nargs="?", default="aileron")
    ap.add_argument("--out", default="health-fleet")
    args = ap.parse_args()
    os.makedirs(os.path.join(args.out, "flights"), exist_ok=True)
    params = os.path.join(args.out, "params.toml")
    with open(params, "w") as fh:
        fh.write(params_text(args.actuator))
    p = EHSA.read(params)
    size = evaluate.sizing(p)
    nominal = []
    for i, rec in enumerate(evaluate.nominal_runs(p, 10, None, evaluate.CALIBRATION_SEED)):
        nominal.append(os.path.join(args.out, f"nominal{i + 1:02d}.csv"))
        rec.write(nominal[-1])
    cal = os.path.join(args.out, "monitor.toml")
    assert cli(["monitor", "calibrate", *nominal, "--params", params, "--out", cal]) == 0
    wear = faults.sized_for(p)["valve_gain"]
    flights = []
    for n in range(1, FLIGHTS + 1):
        loss = LOSS_PER_FLIGHT * (n - 1)
        command = evaluate.random_command(np.random.default_rng(20_000 + n), size.t_nominal,
                                          size)
        rec = faults.run(p, wear.at(severity=loss, onset=0.0, law="step") if loss else None,
                         command, t_end=size.t_nominal, noise=evaluate.NOISE, seed=30_000 + n)
        flights.append(os.path.join(args.out, "flights", f"flight{n:02d}.csv"))
        rec.write(flights[-1])
    rows = []
    for share, count in (("1/3", FLIGHTS // 3), ("2/3", 2 * FLIGHTS // 3), ("all", FLIGHTS)):
        folder = os.path.join(args.out, f"health_{count}")
        assert cli(["health", *flights[:count], "--calibration", cal, "--threshold",
                    f"Krel<{THRESHOLD:.0%}", "--out", folder]) == 0
        with open(os.path.join(folder, "summary.json")) as fh:
            s = json.load(fh)
        # JSON has no infinity: a crossing beyond the horizon is written as null.
        mid, lo, hi = (math.inf if v is None else v
                       for v in (s["crossing"], *s["crossing_interval"]))
        b = "unknown" if s["structure_error"] is None else f"{s['structure_error']:.2%}"
        rows.append(f"| {share} ({count} flights) | {mid:.2f} | [{lo:.2f}, {hi:.2f}] "
                    f"| {TRUTH:g} | {'yes' if lo <= TRUTH <= hi else 'NO'} | {s['trend']} "
                    f"| {b} |")
    print(f"{args.actuator}: load average {os.getloadavg()}")
    print("| history used | predicted crossing (flight) | 95 % interval | truth | covered "
          "| trend | scale error b |\n|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
