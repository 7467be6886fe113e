"""The evaluation harness: nominal noisy runs and faulty runs of a full model, the
monitor and the isolation on each; a table and a plot of detection delay, false alarms
and isolation (which fault was named).

Commands stay inside the equivalence's validity region of the default EHSA: steps of
at most STEP_MAX between levels within +-LEVEL_MAX, each reached by a ramp over
RAMP_TIME (a flight computer's rate-limited step; the monitor reads an instant step on
a sample instant as a jump there, but one between samples, at a random time, would be
seen up to half a sample early and raise false alarms), plus a sine of at most
SINE_MAX at 1-8 Hz. The error stays below 0.7 mm, short of the current limit
CorM/GAP = 1 mm, and the spool below XSM. With `loaded`, every run also carries a
random external load within +-LOAD_MAX, given to the monitor: FR/Krel adds at most
80 um of error and AJ*PJ stays a tenth of AJ*PSR.
"""

import json
import os
import tempfile
from dataclasses import dataclass

import numpy as np

from . import faults
from .errors import OutputFileError
from .files import write_table, write_text
from .identify import isolate
from .monitor import Monitor
from .signals import Ramp, Sine, Sum

LEVEL_MAX = 5e-4  # [m]
STEP_MAX = 6e-4  # [m]
RAMP_TIME = 2e-3  # [s]
SINE_MAX = 2e-4  # [m]
LOAD_MAX = 4e3  # [N] a tenth of AJ*PSR; moves the default EHSA by FR/Krel = 80 um
LOAD_SEED = 50_000  # the loads' random draws are seeded this far from the commands'
DT = 1e-5  # [s] full-model step
EVERY = 10  # full-model steps per recorded sample: the monitor runs at 10 kHz
NOISE = 1e-6  # [m] rms transducer noise
CALIBRATION_SEED = 10_000  # seeds of the calibration runs start here, away from trials


def _ramped_steps(rng, t_end, level_max, step_max, gaps):
    """Ramps over RAMP_TIME between random levels within +-level_max, no jump above
    step_max, one every `gaps` (low, high) seconds from 5 ms on."""
    parts, t, level = [], 0.005, 0.0
    while t < t_end:
        new = rng.uniform(-level_max, level_max)
        while abs(new - level) > step_max:
            new = rng.uniform(-level_max, level_max)
        slope = (new - level) / RAMP_TIME
        parts += [Ramp(slope, t), Ramp(-slope, t + RAMP_TIME)]
        level = new
        t += rng.uniform(*gaps)
    return parts


def random_command(rng, t_end):
    """A random command of ramped steps every 10-40 ms and a sine (see above)."""
    parts = _ramped_steps(rng, t_end, LEVEL_MAX, STEP_MAX, (0.01, 0.04))
    parts.append(Sine(rng.uniform(0.0, SINE_MAX), rng.uniform(1.0, 8.0), 0.0))
    return Sum(tuple(parts))


def random_load(rng, t_end):
    """A random external load FR [N]: ramped steps every 20-60 ms within +-LOAD_MAX."""
    return Sum(tuple(_ramped_steps(rng, t_end, LOAD_MAX, 2 * LOAD_MAX, (0.02, 0.06))))


def nominal_runs(params, count, t_end, seed, noise=NOISE, loaded=False):
    """`count` nominal records, each its own random command (and load if `loaded`)."""
    rng = np.random.default_rng(seed)
    rng_load = np.random.default_rng(seed + LOAD_SEED)
    return [faults.run(params, None, random_command(rng, t_end),
                       random_load(rng_load, t_end) if loaded else None, t_end=t_end, dt=DT,
                       every=EVERY, noise=noise, seed=seed + i) for i in range(count)]


def calibrated_monitor(params, false_alarm_rate=1e-4, runs=10, t_end=0.2, loaded=False):
    """A monitor on `params` whose sigma is calibrated on `runs` nominal runs."""
    mon = Monitor.for_model(params, DT * EVERY, false_alarm_rate=false_alarm_rate)
    mon.calibrate(nominal_runs(params, runs, t_end, CALIBRATION_SEED, loaded=loaded))
    return mon


@dataclass
class Evaluation:
    """The outcome: per fault a row, and the nominal false-alarm count."""

    rows: list
    nominal_runs: int
    false_alarms: int
    nominal_seconds: float
    sigma: float
    loaded: bool = False

    def table(self):
        import pandas as pd

        return pd.DataFrame(self.rows)

    def markdown(self):
        head = ("| fault | acts on | severity | law | detected | delay median / max [ms] | "
                "detectors (last run) | named | isolated |\n"
                "|---|---|---|---|---|---|---|---|---|\n")
        lines = [f"| {r['fault']} | {r['acts_on']} | {r['severity']:g} {r['unit']} | "
                 f"{r['law']} | {r['detections']}/{r['trials']} | {_delay(r)} | "
                 f"{r['detector']} | {r['named'] or '-'} | {r['isolations']}/{r['trials']} |"
                 for r in self.rows]
        tail = (f"\nFalse alarms: {self.false_alarms} in {self.nominal_runs} nominal runs "
                f"({self.nominal_seconds:g} s of running); residual sigma "
                f"{self.sigma * 1e6:.3g} um; "
                f"{'random known load' if self.loaded else 'no load'}.\n")
        return head + "\n".join(lines) + "\n" + tail

    def summary(self):
        return {"false_alarms": self.false_alarms, "nominal_runs": self.nominal_runs,
                "nominal_seconds": self.nominal_seconds, "sigma": self.sigma,
                "loaded": self.loaded,
                "faults": self.rows}


def _delay(row):
    if row["delay_ms"] is None:
        return ""
    return f"{row['delay_ms']:.1f} / {row['delay_max_ms']:.1f}"


def false_alarms(monitor, records):
    """How many of the records raise any alarm."""
    count = 0
    for rec in records:
        trial = monitor.fresh()
        _, flags = trial.replay(rec.ComC, rec.XJ, rec.FR)
        count += bool(flags.any())
    return count


def detect(monitor, record, onset):
    """(detected, delay [s] from onset, detectors fired) of one faulty record; an alarm
    before the onset counts as not detected (it would be a false alarm)."""
    trial = monitor.fresh()
    trial.replay(record.ComC, record.XJ, record.FR)
    k = trial.first_alarm
    if k is None or record.t[k] < onset:
        return False, None, trial.alarm
    return True, float(record.t[k] - onset), trial.alarm


def evaluate(params, nominal=100, t_nominal=0.2, t_fault=0.3, onset=0.1, seed=0,
             names=None, trials=1, with_isolation=True, loaded=False,
             progress=lambda items: items):
    """Run the whole evaluation on the full-model set `params`: `nominal` nominal runs
    for the false alarms, `trials` faulty runs (each its own random command and noise)
    per fault. A row gives the detections, the median and worst delay, and the runs in
    which isolation named the fault (alone or in its ambiguity group).
    loaded: every run also has a random external load (random_load), known to the
    monitor; without one a leak shows only in transients (it needs a pressure to leak)."""
    mon = calibrated_monitor(params, loaded=loaded)
    records = nominal_runs(params, nominal, t_nominal, seed, loaded=loaded)
    alarms = false_alarms(mon, records)
    catalogue = faults.faults_for(params.MODEL)
    rows = [_fault_row(params, mon, catalogue[name].at(onset=onset), t_fault, seed, trials,
                       with_isolation, loaded) for name in progress(list(names or catalogue))]
    return Evaluation(rows, nominal, alarms, nominal * t_nominal, mon.sigma, loaded)


def _fault_row(params, mon, fault, t_fault, seed, trials, with_isolation, loaded):
    delays, named, isolated, last = [], [], 0, []
    for i in range(trials):
        command = random_command(np.random.default_rng(seed + 777 + i), t_fault)
        load = random_load(np.random.default_rng(seed + LOAD_SEED + 777 + i), t_fault) \
            if loaded else None
        rec = faults.run(params, fault, command, load, t_end=t_fault, dt=DT, every=EVERY,
                         noise=NOISE, seed=seed + 999 + i)
        found, delay, detectors = detect(mon, rec, fault.onset)
        if not found:
            continue
        delays.append(delay * 1e3)
        last = detectors  # of the last run that detected the fault
        if with_isolation:
            name, _ = isolate(rec, params, fault.onset + delay, mon.sigma, DT)
            named.append(name or "-")
            isolated += name is not None and fault.name in name.split("|")
    return {"fault": fault.name, "acts_on": ",".join(fault.acts_on),
            "severity": fault.severity, "unit": fault.unit, "law": fault.law,
            "trials": trials, "detections": len(delays), "detected": len(delays) == trials,
            "delay_ms": float(np.median(delays)) if delays else None,
            "delay_max_ms": max(delays) if delays else None,
            "detector": ",".join(last),
            "named": " / ".join(sorted(set(named))) or None,
            "isolations": isolated, "isolated": with_isolation and isolated == trials}


def plot(evaluation, path):
    """Detection delay per fault (bars), isolation marked; written whole or not at all."""
    import matplotlib.pyplot as plt

    from .plots import finish

    rows = evaluation.rows
    fig, ax = plt.subplots(figsize=(8, 3.8))
    delays = [r["delay_ms"] if r["delay_ms"] is not None else 0.0 for r in rows]
    colours = ["tab:green" if r["isolated"] else "tab:orange" if r["detected"] else "tab:red"
               for r in rows]
    ax.bar(range(len(rows)), delays, color=colours)
    ax.axhline(50.0, color="k", ls=":", lw=1, label="50 ms")
    ax.set_xticks(range(len(rows)), [r["fault"] for r in rows], rotation=30, ha="right")
    ax.set_ylabel("detection delay [ms]")
    ax.set_title(f"green: named correctly, orange: detected only, red: missed; "
                 f"{evaluation.false_alarms} false alarms in {evaluation.nominal_runs} "
                 f"nominal runs{' (random known load)' if evaluation.loaded else ''}",
                 fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    finish(fig, path)


def check_folder(folder):
    """Refuse an output folder that cannot be made or written, before any work."""
    parent = os.path.dirname(os.path.abspath(folder))
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise OutputFileError(f"--out: {folder!r} is a file; give a folder")
    if not os.path.isdir(parent):
        raise OutputFileError(f"--out: folder {parent!r} does not exist")
    if not os.access(folder if os.path.isdir(folder) else parent, os.W_OK):
        raise OutputFileError(f"--out: {folder!r} is not writable")


def write(evaluation, folder):
    """table.csv, table.md, summary.json and delays.png in `folder` (created): all four
    are made in a temporary folder beside it first, so a failure leaves none."""
    check_folder(folder)
    parent = os.path.dirname(os.path.abspath(folder))
    try:
        with tempfile.TemporaryDirectory(prefix=".servotwin-", dir=parent) as tmp:
            write_table(evaluation.table(), os.path.join(tmp, "table.csv"))
            write_text(evaluation.markdown(), os.path.join(tmp, "table.md"))
            write_text(json.dumps(evaluation.summary(), indent=2),
                       os.path.join(tmp, "summary.json"))
            plot(evaluation, os.path.join(tmp, "delays.png"))
            os.makedirs(folder, exist_ok=True)
            for name in sorted(os.listdir(tmp)):
                os.replace(os.path.join(tmp, name), os.path.join(folder, name))
    except OSError as exc:
        raise OutputFileError(f"--out {folder!r} cannot be written: "
                              f"{exc.strerror or exc}") from None
