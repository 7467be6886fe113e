"""The evaluation harness: nominal noisy runs and faulty runs of a full model, the
monitor and the isolation on each; a table and a plot of detection delay, false alarms
and isolation (which fault was named).

Everything is sized to the actuator (DESIGN §7.4, `sizing`): commands stay inside the
equivalence's validity region, with L = the smaller of the linear step (the error at
which the current or voltage limit is reached, equivalence.linear_step) and the stroke
XJM: ramped steps of at most 0.6 L between levels within +-0.5 L, each ramp at most half
the rate limit (a flight computer's rate-limited step: an instant step between samples
would be seen up to half a sample early), one every 0.8-3 loop time constants
1/crossover (a surface under flight control is seldom at rest for long),
plus a sine of at most 0.2 L at 0.04-0.32 of the crossover. Runs last 31 (nominal) and
47 (faulty) loop time constants, faults start after 16. With `loaded`, every run also
carries a random external load within +-LOAD_SHARE of the stall force, given to the
monitor. Fault severities are relative to the actuator's own values
(faults.sized_for). The monitor is calibrated on CALIBRATION_RUNS nominal runs
(servotwin.monitoring.calibrate) unless a calibration is given.

`PAPER` is the sizing the harness had for the paper's servo (fixed 2 ms ramps), which
random_command and random_load keep as their default.
"""

import json
import math
import os
from dataclasses import dataclass

import numpy as np

from ..base.files import atomic_folder, write_table, write_text
from ..base.records import Record
from ..equivalence.derive import crossover, equivalent, linear_step, rate_limit
from ..models.signals import Ramp, Sine, Sum
from . import faults
from .identify import isolate
from .monitor import Monitor

DT = 1e-5  # [s] full-model step
EVERY = 10  # full-model steps per recorded sample: the monitor runs at 10 kHz
NOISE = 1e-6  # [m] rms transducer noise
CALIBRATION_SEED = 10_000  # seeds of the calibration runs start here, away from trials
CALIBRATION_RUNS = 10
LOAD_SEED = 50_000  # the loads' random draws are seeded this far from the commands'
LOAD_SHARE = 0.1  # of the stall force: the default EHSA's 4 kN moves it FR/Krel = 80 um


@dataclass(frozen=True)
class Sizing:
    """Commands, loads and times of the harness for one actuator, SI."""

    level: float  # levels within +-level
    step: float  # no jump between levels above this
    ramp_time: float  # each step is a ramp over this time
    sine: float  # largest sine amplitude
    f_low: float  # [Hz] sine frequencies
    f_high: float
    gap_low: float  # [s] time between steps
    gap_high: float
    t_nominal: float  # [s] nominal run
    t_fault: float  # [s] faulty run
    onset: float  # [s] fault onset
    load: float  # [N] largest external load
    lead: float  # [s] how far before an alarm isolation looks for the onset


PAPER = Sizing(5e-4, 6e-4, 2e-3, 2e-4, 1.0, 8.0, 0.01, 0.04, 0.2, 0.3, 0.1, 4e3, 0.005)
LOAD_MAX = PAPER.load  # [N] the paper servo's load bound


def sizing(params):
    """The harness sized to `params` (EHSA or EMA): see the module's docstring."""
    wc = crossover(equivalent(params).msd)
    span = min(linear_step(params), params.XJM)
    stall = params.AJ * params.PSR if hasattr(params, "AJ") else \
        params.GM * params.ISAT / params.TG
    fc = wc / (2 * math.pi)
    step = 0.6 * span
    return Sizing(level=0.5 * span, step=step, ramp_time=step / (0.5 * rate_limit(params)),
                  sine=0.2 * span, f_low=0.04 * fc, f_high=0.32 * fc, gap_low=0.78 / wc,
                  gap_high=3.125 / wc, t_nominal=31.25 / wc, t_fault=47.0 / wc,
                  onset=15.6 / wc, load=LOAD_SHARE * stall if math.isfinite(stall) else 0.0,
                  lead=0.78 / wc)


def _ramped_steps(rng, t_end, level_max, step_max, gaps, ramp_time, start):
    """Ramps over ramp_time between random levels within +-level_max, no jump above
    step_max, one every `gaps` (low, high) seconds from `start` on."""
    parts, t, level = [], start, 0.0
    while t < t_end:
        new = rng.uniform(-level_max, level_max)
        while abs(new - level) > step_max:
            new = rng.uniform(-level_max, level_max)
        slope = (new - level) / ramp_time
        parts += [Ramp(slope, t), Ramp(-slope, t + ramp_time)]
        level = new
        t += rng.uniform(*gaps)
    return parts


def random_command(rng, t_end, size=PAPER):
    """A random command of ramped steps and a sine (see the module's docstring)."""
    parts = _ramped_steps(rng, t_end, size.level, size.step, (size.gap_low, size.gap_high),
                          size.ramp_time, size.gap_low / 2)
    parts.append(Sine(rng.uniform(0.0, size.sine), rng.uniform(size.f_low, size.f_high), 0.0))
    return Sum(tuple(parts))


def random_load(rng, t_end, size=PAPER):
    """A random external load FR [N]: ramped steps within +-size.load, two to six
    gaps apart."""
    return Sum(tuple(_ramped_steps(rng, t_end, size.load, 2 * size.load,
                                   (2 * size.gap_low, 1.5 * size.gap_high), size.ramp_time,
                                   size.gap_low / 2)))


def nominal_runs(params, count, t_end=None, seed=0, noise=NOISE, loaded=False, size=None):
    """`count` nominal records, each its own random command (and load if `loaded`),
    sized to `params` unless `size` is given."""
    size = size or sizing(params)
    t_end = t_end or size.t_nominal
    rng = np.random.default_rng(seed)
    rng_load = np.random.default_rng(seed + LOAD_SEED)
    return [faults.run(params, None, random_command(rng, t_end, size),
                       random_load(rng_load, t_end, size) if loaded else None, t_end=t_end,
                       dt=DT, every=EVERY, noise=noise, seed=seed + i) for i in range(count)]


def calibration_for(params, false_alarm_rate=1e-4, runs=CALIBRATION_RUNS, t_end=None,
                    loaded=False, size=None):
    """A calibration (servotwin.monitoring.calibrate) of `params` from `runs` nominal runs."""
    from .calibrate import calibrate

    return calibrate(nominal_runs(params, runs, t_end, CALIBRATION_SEED, loaded=loaded,
                                  size=size), params, false_alarm_rate)


def calibrated_monitor(params, false_alarm_rate=1e-4, runs=CALIBRATION_RUNS, t_end=None,
                       loaded=False):
    """A monitor on `params` calibrated on `runs` nominal runs."""
    return Monitor.from_calibration(
        calibration_for(params, false_alarm_rate, runs, t_end, loaded), DT * EVERY)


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
                 f"{r['detector']} | {r['named'] or '-'} | "
                 f"{r['isolations']}/{r['isolation_trials']} |"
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


def evaluate(params, nominal=100, seed=0, names=None, trials=1, with_isolation=True,
             loaded=False, calibration=None, isolation_trials=None, size=None,
             progress=lambda items: items):
    """Run the whole evaluation on the full-model set `params`: `nominal` nominal runs
    for the false alarms, `trials` faulty runs (each its own random command and noise)
    per fault, all sized to `params` (sizing, faults.sized_for). A row gives the
    detections, the median and worst delay, and the runs in which isolation named the
    fault (alone or in its ambiguity group), tried on the first `isolation_trials`
    detected runs (default all). calibration: a servotwin.monitoring.calibrate.Calibration to
    monitor with (default: one from CALIBRATION_RUNS nominal runs).
    loaded: every run also has a random external load (random_load), known to the
    monitor; without one a leak shows only in transients (it needs a pressure to leak).
    size: another Sizing (e.g. PAPER, the harness the paper's servo had)."""
    size = size or sizing(params)
    cal = calibration or calibration_for(params, loaded=loaded, size=size)
    mon = Monitor.from_calibration(cal, DT * EVERY)
    records = nominal_runs(params, nominal, size.t_nominal, seed, loaded=loaded, size=size)
    alarms = false_alarms(mon, records)
    catalogue = faults.sized_for(params)
    # The misfit isolation may leave unexplained: the calibration records' model error.
    spread = max(cal.records.get("rms_residual", [mon.sigma]))
    context = (params, mon, size, seed, trials, with_isolation, loaded, spread,
               trials if isolation_trials is None else isolation_trials)
    rows = [_fault_row(catalogue[name].at(onset=size.onset), *context)
            for name in progress(list(names or catalogue))]
    return Evaluation(rows, nominal, alarms, nominal * size.t_nominal, mon.sigma, loaded)


def _fault_row(fault, params, mon, size, seed, trials, with_isolation, loaded, spread,
               isolation_trials):
    delays, named, isolated, tried, last = [], [], 0, 0, []
    for i in range(trials):
        command = random_command(np.random.default_rng(seed + 777 + i), size.t_fault, size)
        load = random_load(np.random.default_rng(seed + LOAD_SEED + 777 + i), size.t_fault,
                           size) if loaded else None
        rec = faults.run(params, fault, command, load, t_end=size.t_fault, dt=DT,
                         every=EVERY, noise=NOISE, seed=seed + 999 + i)
        found, delay, detectors = detect(mon, rec, fault.onset)
        if not found:
            continue
        delays.append(delay * 1e3)
        last = detectors  # of the last run that detected the fault
        if with_isolation and tried < isolation_trials:
            tried += 1
            alarm = fault.onset + delay
            name, _ = isolate(_until(rec, alarm + 8 * size.lead), params, alarm, spread, DT,
                              lead=size.lead, candidates=faults.sized_for(params))
            named.append(name or "-")
            isolated += name is not None and fault.name in name.split("|")
    return {"fault": fault.name, "acts_on": ",".join(fault.acts_on),
            "severity": fault.severity, "unit": fault.unit, "law": fault.law,
            "trials": trials, "detections": len(delays), "detected": len(delays) == trials,
            "delay_ms": float(np.median(delays)) if delays else None,
            "delay_max_ms": max(delays) if delays else None,
            "detector": ",".join(last),
            "named": " / ".join(sorted(set(named))) or None,
            "isolation_trials": tried, "isolations": isolated,
            "isolated": with_isolation and tried > 0 and isolated == tried}


def _until(rec, t_end):
    """The record up to t_end: what isolation needs after an alarm (a shorter model run)."""
    n = max(3, int(np.searchsorted(rec.t, t_end, side="right")))
    return Record(rec.t[:n], rec.ComC[:n], rec.XJ[:n], None if rec.FR is None else rec.FR[:n])


def plot(evaluation, path):
    """Detection delay per fault (bars), isolation marked; written whole or not at all."""
    import matplotlib.pyplot as plt

    from ..base.plots import finish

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


def write(evaluation, folder):
    """table.csv, table.md, summary.json and delays.png in `folder` (made if need be),
    all four or, on an error or an interrupt, none (files.atomic_folder)."""
    with atomic_folder(folder) as tmp:
        write_table(evaluation.table(), os.path.join(tmp, "table.csv"))
        write_text(evaluation.markdown(), os.path.join(tmp, "table.md"))
        write_text(json.dumps(evaluation.summary(), indent=2), os.path.join(tmp, "summary.json"))
        plot(evaluation, os.path.join(tmp, "delays.png"))
