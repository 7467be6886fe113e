"""What the calibration's model-error filter removes: the residual on held-out nominal
records of a real actuator, from the bare fitted equivalent and from the calibrated
monitor (equivalent + model-error filter), against 1 um of transducer noise.

    python benchmarks/model_error.py [ACTUATOR ...]     (default: aileron aileron_ema)

ACTUATOR as in benchmarks/monitor_real.py. 10 calibration records (seed 10000), 10
held-out ones (seed 1), all sized to the actuator (servotwin.monitoring.evaluate).
"""

import sys

import numpy as np
from monitor_real import actuator  # benchmarks/monitor_real.py

from servotwin import MSD, Monitor
from servotwin.monitoring import evaluate
from servotwin.monitoring.calibrate import calibrate


def main():
    names = sys.argv[1:] or ["aileron", "aileron_ema"]
    print("| actuator | monitor | held-out residual rms [um] | peak [um] |\n|---|---|---|---|")
    for name in names:
        p = actuator(name)
        cal = calibrate(evaluate.nominal_runs(p, 10, None, evaluate.CALIBRATION_SEED), p)
        held = evaluate.nominal_runs(p, 10, None, 1)
        bare = Monitor.for_model(p, cal.dt, msd=MSD(**cal.msd))
        for label, mon in (("fitted equivalent", bare), ("calibrated", Monitor.from_calibration(cal))):
            r = np.concatenate([mon.fresh().replay(h.ComC, h.XJ, h.FR)[0] for h in held])
            print(f"| {name} | {label} | {np.sqrt(np.mean(r**2)) * 1e6:.2f} | "
                  f"{np.abs(r).max() * 1e6:.1f} |")


if __name__ == "__main__":
    main()
