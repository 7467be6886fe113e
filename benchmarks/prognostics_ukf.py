"""The ProgPy adapter on one actuator, as tests/test_prognostics.py runs it: ProgPy's
unscented Kalman filter over a 1 s record (1 kHz) of the full model with a 15 % valve
gain loss, from the nominal calibration's equivalent (Krel known to 30 %), then its
Monte Carlo predictor to the Krel threshold (80 % of nominal) with Krel drifting at
0.2 % of nominal a second. Prints Krel's estimate and its 2-sd (95 %) interval against the truth, and
the predicted event time against the one the drift gives.

    python benchmarks/prognostics_ukf.py [ACTUATOR]     (an EHSA, as in monitor_real.py)
"""

import argparse
import os

import numpy as np
from monitor_real import actuator
from progpy.predictors import MonteCarlo

from servotwin import faults
from servotwin.monitoring import evaluate
from servotwin.monitoring.calibrate import calibrate
from servotwin.monitoring.prognostics import follow, krel_filter

LOSS = 0.15
DRIFT = -0.002  # of nominal Krel per second


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("actuator", nargs="?", default="aileron")
    args = ap.parse_args()
    p = actuator(args.actuator)
    size = evaluate.sizing(p)
    cal = calibrate(evaluate.nominal_runs(p, 4, None, evaluate.CALIBRATION_SEED), p)
    fault = faults.sized_for(p)["valve_gain"].at(severity=LOSS, onset=0.0, law="step")
    rec = faults.run(p, fault, evaluate.random_command(np.random.default_rng(3), 1.0, size),
                     t_end=1.0, every=100)
    model, m0, ukf = krel_filter(cal, 1e-3)
    follow(ukf, rec)
    mean, sd = ukf.x.mean["Krel"], float(np.sqrt(ukf.x.cov[2, 2]))
    truth = m0.Krel * (1 - LOSS)
    print(f"{args.actuator}: Krel estimate {mean / m0.Krel:.4f} +- {2 * sd / m0.Krel:.4f} "
          f"(2 sd, 95 %) of nominal; truth {1 - LOSS:.4f}; off by {abs(mean - truth) / sd:.2f} "
          f"sd; load average {os.getloadavg()}")
    model.parameters["rate"] = {"Krel": DRIFT * m0.Krel, "Cass": 0.0}
    hold = model.InputContainer({"ComC": 0.0, "FR": 0.0})
    result = MonteCarlo(model).predict(ukf.x, lambda t, x=None: hold, dt=0.05, horizon=400,
                                       n_samples=30, events=["Krel_threshold"])
    times = np.array([t["Krel_threshold"] for t in result.time_of_event])
    expected = (mean - 0.8 * m0.Krel) / (-DRIFT * m0.Krel)
    print(f"threshold event: median {np.median(times):.2f} s [{times.min():.2f}, "
          f"{times.max():.2f}] over 30 samples; from the estimate and the drift "
          f"{expected:.2f} s; from the truth {(1 - LOSS - 0.8) / -DRIFT:.2f} s")


if __name__ == "__main__":
    main()
