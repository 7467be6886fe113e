"""The paper servos' detection delays, monitor by harness: the monitor before issue 11
(the apparent equivalent, sigma 1.5 times the largest residual rms of 10 nominal 0.2 s
runs, no bound) and the calibrated one (`monitor calibrate` on 10 nominal records of
the sized harness), each on the harness of before (evaluate.PAPER: 2 ms ramps every
10-40 ms, onset at 0.1 s) and on the sized one (evaluate.sizing); 20 trials a fault,
detection only (isolation does not change a delay).

    python benchmarks/paper_delays.py ehsa|ema

Prints a row per fault: detections, median / worst delay [ms] in the four cells.
"""

import argparse
import dataclasses
import os

from servotwin import EHSA, EMA, Monitor
from servotwin.equivalence.derive import rate_limit
from servotwin.monitoring import evaluate
from servotwin.monitoring.monitor import apparent


def before(params):
    """The monitor of before, as a Calibration evaluate can run: no bound, no filter."""
    mon = Monitor.for_model(params, evaluate.DT * evaluate.EVERY)
    mon.calibrate(evaluate.nominal_runs(params, 10, 0.2, evaluate.CALIBRATION_SEED,
                                        size=evaluate.PAPER))
    cal = evaluate.calibration_for(params)
    return dataclasses.replace(cal, msd=apparent(params).as_dict(), sigma=mon.sigma,
                               bound0=0.0, bound_v=0.0, bound_j=0.0, margin=1.0,
                               poles=(0.0, 0.0), weights=(0.0,) * len(cal.weights),
                               rate_limit=rate_limit(params), records={})


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model", choices=("ehsa", "ema"))
    args = ap.parse_args()
    p = EHSA.default() if args.model == "ehsa" else EMA.default()
    monitors = {"before": before(p), "calibrated": evaluate.calibration_for(p)}
    cells = {}
    for size in (evaluate.PAPER, evaluate.sizing(p)):
        for cal in monitors.values():
            ev = evaluate.evaluate(p, nominal=0, trials=20, with_isolation=False,
                                   calibration=cal, size=size)
            for r in ev.rows:
                cells.setdefault(r["fault"], []).append(
                    f"{r['detections']}/{r['trials']}, {r['delay_ms']:.1f} / "
                    f"{r['delay_max_ms']:.1f}")
    print(f"{args.model}: before: sigma {monitors['before'].sigma * 1e6:.3g} um; calibrated: "
          f"sigma {monitors['calibrated'].sigma * 1e6:.3g} um, bound0 "
          f"{monitors['calibrated'].bound0 * 1e6:.3g} um; load average {os.getloadavg()}")
    print("| fault | before, PAPER | calibrated, PAPER | before, sized | calibrated, sized |\n"
          "|---|---|---|---|---|")
    for fault, row in cells.items():
        print(f"| {fault} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
