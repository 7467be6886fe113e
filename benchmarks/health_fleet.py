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

    python benchmarks/health_fleet.py ACTUATOR --cause

prints instead where an identification bias comes from: Krel identified (fit_msd, 3
records each) at losses of 0, 15 and 30 %, relative to the nominal one, on the actuator
as it is and with one of its features taken out (the linear valve law for the orifice
law, an incompressible column), against the formula's 1, 0.85, 0.70.
"""

import argparse
import json
import math
import os

import numpy as np
from monitor_real import params_text

from servotwin import EHSA, faults
from servotwin.cli import main as cli
from servotwin.equivalence import equivalent
from servotwin.monitoring import evaluate
from servotwin.monitoring.identify import fit_msd

FLIGHTS = 60
LOSS_PER_FLIGHT = 0.005
THRESHOLD = 0.8
TRUTH = 1 + (1 - THRESHOLD) / LOSS_PER_FLIGHT


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("actuator", nargs="?", default="aileron")
    ap.add_argument("--out", default="health-fleet")
    ap.add_argument("--cause", action="store_true",
                    help="the identified Krel's fall with and without the valve's features")
    args = ap.parse_args()
    if args.cause:
        return cause(args.actuator)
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


def cause(name):
    from monitor_real import actuator

    p = actuator(name)
    variants = {"as built": p, "linear valve law": p.replace(valve_law="linear"),
                "incompressible": p.replace(compressible=False)}
    print(f"{name}: load average {os.getloadavg()}")
    print("| variant | identified / formula Krel at nominal | identified Krel at 0, 15, 30 % "
          "loss (of its nominal) |\n|---|---|---|")
    for label, q in variants.items():
        size = evaluate.sizing(q)
        wear = faults.sized_for(q)["valve_gain"]
        means = []
        for loss in (0.0, 0.15, 0.3):
            values = []
            for s in range(3):
                command = evaluate.random_command(np.random.default_rng(20_000 + s),
                                                  size.t_nominal, size)
                rec = faults.run(q, wear.at(severity=loss, onset=0.0, law="step")
                                 if loss else None, command, t_end=size.t_nominal,
                                 noise=evaluate.NOISE, seed=30_000 + s)
                values.append(fit_msd(rec, prior=q).values["Krel"])
            means.append(float(np.mean(values)))
        print(f"| {label} | {means[0] / equivalent(q).msd.Krel:.4f} | "
              + ", ".join(f"{m / means[0]:.4f}" for m in means) + " |")


if __name__ == "__main__":
    main()
