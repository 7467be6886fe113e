"""Identification of Krel and Cass from full-model records of the default EHSA: the
errors against the formula (eqs. 4-8) and how often the 95 % intervals hold it.

    python benchmarks/identify.py [--trials 50] [--t-end 0.2]

Targets (issue 6): within 1 % noise-free, within 5 % with 1 um transducer noise, the
intervals containing the truth in >= 90 % of 50 noisy trials. Each trial is its own
random command inside the validity region (servotwin.monitoring.evaluate.random_command) and its
own noise; the record is sampled at 10 kHz. The same coverage is also counted on
records made by the MSD itself (where the formula is the exact truth), which separates
the statistics of the intervals from the mismatch between full model and MSD.

Then the calibrated equivalent (fitted to one record) against the formula's (eqs. 4-10,
with the apparent mass of servotwin.monitoring.monitor.apparent), each judged by the rms residual
it leaves on a held-out noise-free record of the same actuator.
"""

import argparse

import numpy as np

from servotwin import EHSA, equivalent, faults, simulate
from servotwin.base.records import Record
from servotwin.models import signals
from servotwin.monitoring import evaluate, identify
from servotwin.monitoring.monitor import Monitor, apparent

NAMES = ("Krel", "Cass")


def full_record(p, seed, t_end, noise):
    command = evaluate.random_command(np.random.default_rng(seed), t_end)
    return faults.run(p, None, command, t_end=t_end, noise=noise, seed=seed)


def msd_record(msd, seed, t_end, noise):
    command = evaluate.random_command(np.random.default_rng(seed), t_end)
    run = simulate(msd, command=command, t_end=t_end, dt=1e-5, every=10)
    noisy = run["x"] + noise * np.random.default_rng(seed + 1).standard_normal(len(run.t))
    return Record(run.t, run["y"], noisy)


def trials(make, prior, truth, count):
    """(worst relative error, intervals holding the truth) per coefficient."""
    worst = dict.fromkeys(NAMES, 0.0)
    hits = dict.fromkeys(NAMES, 0)
    for i in range(count):
        fit = identify.fit_msd(make(i), prior=prior)
        for name in NAMES:
            true = getattr(truth, name)
            worst[name] = max(worst[name], abs(fit.values[name] / true - 1.0))
            lo, hi = fit.interval(name)
            hits[name] += lo <= true <= hi
    return worst, hits


def report(label, worst, hits, count):
    parts = [f"{n}: worst error {worst[n] * 100:.3g} %, interval holds truth "
             f"{hits[n]}/{count}" for n in NAMES]
    print(f"{label}: " + "; ".join(parts))


def rms(msd, rec):
    r, _ = Monitor.for_model(msd, rec.dt, msd=msd).replay(rec.ComC, rec.XJ, rec.FR)
    return float(np.sqrt(np.mean(r**2)))


def calibrated_against_formula(p, t_end):
    """(case, formula rms, calibrated rms) on held-out records [m]."""
    leak = faults.get("ehsa", "leakage").severity
    cases = (("nominal actuator, rich training record", p, None),
             ("leak grown to its default severity, rich training record",
              p.replace(CLK=leak), None),
             ("nominal actuator, training record a 0.1 mm 1 Hz sine of 0.1 s", p,
              signals.sine(1e-4, 1.0)))
    out = []
    for label, actual, training in cases:
        if training is None:
            train = full_record(actual, 6, t_end, 1e-6)
        else:
            train = faults.run(actual, None, training, t_end=0.1, seed=1)
        fit = identify.fit_msd(train, prior=p)
        held_out = full_record(actual, 7, t_end, 0.0)
        out.append((label, rms(apparent(p), held_out), rms(fit.msd, held_out)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=50)
    ap.add_argument("--t-end", type=float, default=0.2)
    args = ap.parse_args()
    p = EHSA.default()
    formula = equivalent(p).msd
    n, t_end = args.trials, args.t_end
    for noise, label in ((0.0, "full model, noise-free"), (1e-6, "full model, 1 um noise")):
        count = min(n, 10) if noise == 0.0 else n
        worst, hits = trials(lambda i, s=noise: full_record(p, 200 + i, t_end, s), p,
                             formula, count)
        report(f"{label} ({count} trials)", worst, hits, count)
    worst, hits = trials(lambda i: msd_record(formula, 400 + 2 * i, t_end, 1e-6), formula,
                         formula, n)
    report(f"MSD-made records, 1 um noise ({n} trials)", worst, hits, n)
    for label, formula_rms, fit_rms in calibrated_against_formula(p, t_end):
        better = "calibrated" if fit_rms < formula_rms else "formula"
        print(f"{label}: held-out rms residual formula {formula_rms * 1e6:.3g} um, "
              f"calibrated {fit_rms * 1e6:.3g} um -> {better} better")


if __name__ == "__main__":
    main()
