"""Prognosis across records: one record per flight, in time order.

Each record is identified (identify.fit_msd, from the calibration's equivalent or the
parameter file's), which gives every coefficient with its 95 % interval per flight.
The coefficient a threshold names ('Krel<80%': below 80 % of its baseline; 'Cass>2e5':
an absolute value, SI) is then fitted with a degradation trend over the flights, a
straight line or, when it lowers the corrected Akaike criterion, a parabola (wear that
accelerates), by least squares. The flight at which the trend crosses the threshold is
the prognosis; its interval comes from the trend's uncertainty: DRAWS parameter sets
drawn from the fit's covariance (residual scatter included), each crossing found, and
the 2.5 and 97.5 percentiles taken (a draw that never crosses within HORIZON times the
history counts as beyond it). The baseline of a relative threshold is the
calibration's value, or the mean of the first BASELINE flights.

The equivalent the fits use is not the actuator: its coefficients are what a record
shows of it, and on a real valve they are off the parameter file's formula (on the
elevator EHSA of benchmarks/datasheets, an orifice-law valve, the identified Krel is
4.5 % below GAP (GM/KSF) GP AJ at nominal), by an amount that changes as the actuator
wears (there its fall with a valve-gain loss reads 2 % slower than the formula's, a
crossing one flight late in 41), which no scatter about the trend shows. Where the
formula is known (a calibration made with --params, or the parameter file itself),
that nominal discrepancy b = |identified / formula - 1| is taken as the 95 % bound of
the identification's scale error on changes: each draw's threshold, in identified
terms, is the baseline plus (threshold - baseline) (1 + e), e ~ N(0, (b / 1.96)^2)
(for an absolute threshold, the threshold times (1 + e)). With the parameter file
alone the baseline is the first flights' mean, so wear they already show counts in b
too: an interval on the safe side. Without the formula the interval holds the trend's
uncertainty only, and says so.

The axis is the flight number (file order) or a column of the records (`order`: its
first value in each record, e.g. flight hours); the remaining life is given in it.
"""

import math
import os
import re
from dataclasses import dataclass

import numpy as np

from ..base.files import atomic_folder, json_text, write_table, write_text
from ..errors import InputFileError, ParameterError
from .identify import COEFFICIENTS, fit_msd

DRAWS = 4000
HORIZON = 10.0  # crossings searched up to this many times the history's span ahead
BASELINE = 3  # flights averaged for a relative threshold's baseline
CONFIDENCE = 0.95
_THRESHOLD = re.compile(r"^\s*([A-Za-z]+)\s*([<>])\s*([-+0-9.eE]+)\s*(%?)\s*$")


@dataclass(frozen=True)
class Threshold:
    """coefficient < or > value (value SI, or a share of the baseline if relative)."""

    name: str
    below: bool
    value: float
    relative: bool

    @classmethod
    def parse(cls, text):
        m = _THRESHOLD.match(text or "")
        if not m or m.group(1) not in COEFFICIENTS:
            raise ParameterError(f"threshold: {text!r} is not allowed; write COEFFICIENT<"
                                 f"VALUE or >VALUE, e.g. 'Krel<80%' (of its baseline) or "
                                 f"'Cass>2e5' (SI), COEFFICIENT one of {', '.join(COEFFICIENTS)}")
        value = float(m.group(3))
        relative = m.group(4) == "%"
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"threshold: {text!r}: the value must be a positive number")
        return cls(m.group(1), m.group(2) == "<", value / 100 if relative else value, relative)

    def level(self, baseline):
        return self.value * baseline if self.relative else self.value

    def __str__(self):
        v = f"{self.value:.4g} x baseline" if self.relative else f"{self.value:.4g}"
        return f"{self.name} {'<' if self.below else '>'} {v}"


def track(records, prior, order=None):
    """A table (pandas) of every record's fitted coefficients and intervals: columns
    x (the axis), record, and per coefficient NAME, NAME_lo, NAME_hi, NAME_fixed."""
    import pandas as pd

    rows = []
    for i, rec in enumerate(records):
        x = float(i + 1)
        if order is not None:
            if order not in rec.truth:
                raise InputFileError(f"health: {rec.source} has no column {order!r} to "
                                     "order the records by")
            x = float(rec.truth[order][0])
        try:
            fit = fit_msd(rec, prior=prior)
        except ParameterError as exc:
            raise InputFileError(f"health: {rec.source}: {exc}") from None
        row = {"x": x, "record": rec.source, "rms_residual": fit.rms}
        for name in COEFFICIENTS:
            lo, hi = fit.interval(name)
            row.update({name: fit.values.get(name, fit.fixed.get(name)), f"{name}_lo": lo,
                        f"{name}_hi": hi, f"{name}_fixed": name in fit.fixed})
        rows.append(row)
    table = pd.DataFrame(rows)
    if order is not None:
        if table["x"].duplicated().any():
            raise InputFileError(f"health: two records share {order} = "
                                 f"{table['x'][table['x'].duplicated()].iloc[0]:g}")
        table = table.sort_values("x", kind="stable").reset_index(drop=True)
    return table


@dataclass
class Prognosis:
    """The trend of one coefficient and where it crosses the threshold."""

    threshold: Threshold
    level: float  # the threshold, SI
    degree: int  # 1 line, 2 parabola
    coef: np.ndarray  # polynomial coefficients (numpy.polyfit order), x in the axis
    crossing: float  # the axis value at which the trend crosses (inf: never ahead)
    interval: tuple  # CONFIDENCE interval of the crossing
    last: float  # the last record's axis value
    crossed: bool  # the last record is already past the threshold
    structure: float | None = None  # b, the identification's scale error (None: unknown)

    @property
    def remaining(self):
        return self.crossing - self.last

    def to_dict(self):
        return {"threshold": str(self.threshold), "level": self.level,
                "structure_error": self.structure,
                "trend": "line" if self.degree == 1 else "parabola",
                "trend_coefficients": [float(c) for c in self.coef],
                "crossing": self.crossing, "crossing_interval": list(self.interval),
                "last": self.last, "remaining": self.remaining, "crossed": self.crossed}


def prognose(table, threshold, baseline=None, seed=0, formula=None):
    """A Prognosis from the `track` table for `threshold` (a Threshold or its text).
    baseline: the coefficient's identified nominal value (default: the mean of the first
    BASELINE records); formula: its value by the parameter file's equivalent, whose
    gap to the baseline bounds the identification's scale error (see the module)."""
    if not isinstance(threshold, Threshold):
        threshold = Threshold.parse(threshold)
    name = threshold.name
    if table[f"{name}_fixed"].any():
        raise ParameterError(f"health: {name} is held in the fits (no load known), not "
                             f"identified: it cannot be tracked; give a threshold on Krel, "
                             "Cass or Crel")
    x, y = table["x"].to_numpy(float), table[name].to_numpy(float)
    if len(x) < 4:
        raise InputFileError(f"health: {len(x)} record(s); a trend needs at least 4")
    if baseline is None:
        baseline = float(np.mean(y[:BASELINE]))
    level = threshold.level(baseline)
    degree, coef, cov = _trend(x, y)
    last = float(x[-1])
    crossed = bool(y[-1] < level if threshold.below else y[-1] > level)
    span = max(float(x[-1] - x[0]), 1.0)
    horizon = last + HORIZON * span
    # Ahead of the last record; within the history once it is past the threshold.
    start = float(x[0]) if crossed else last
    below = threshold.below
    crossing = _crossing(coef, level, start, horizon, below)
    structure = _structure_error(baseline, formula)
    rng = np.random.default_rng(seed)
    draws = rng.multivariate_normal(coef, cov, size=DRAWS, method="svd")
    common = float(np.mean(table[f"{name}_hi"] - table[f"{name}_lo"])) / 2 / 1.96
    offsets = common * rng.standard_normal(DRAWS)
    scale = 1.0 + (structure or 0.0) / 1.96 * rng.standard_normal(DRAWS)
    levels = (baseline + (level - baseline) * scale if threshold.relative else level * scale)
    crossings = np.array([_crossing(c, lv + d, start, horizon, below)
                          for c, lv, d in zip(draws, levels, offsets)])
    q = 100 * (1 - CONFIDENCE) / 2
    # No interpolation: between two draws beyond the horizon it would give inf - inf.
    lo, hi = np.percentile(crossings, [q, 100 - q], method="inverted_cdf")
    return Prognosis(threshold, level, degree, coef, crossing, (float(lo), float(hi)), last,
                     crossed, structure)


def _structure_error(baseline, formula):
    """b = |baseline / formula - 1|, or None when the formula's value is not known."""
    if formula is None or not (math.isfinite(formula) and formula > 0):
        return None
    return abs(baseline / formula - 1.0)


def _trend(x, y):
    """(degree, coefficients, covariance) of the line or parabola the AICc picks."""
    best = None
    n = len(x)
    for degree in (1, 2):
        k = degree + 1
        if n <= k + 2:
            continue
        coef, cov = np.polyfit(x, y, degree, cov=True)
        rss = float(np.sum((np.polyval(coef, x) - y) ** 2))
        aicc = n * math.log(max(rss, 1e-300) / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)
        if best is None or aicc < best[0] - 2.0:  # the parabola must earn its term
            best = (aicc, degree, coef, cov)
    return best[1], best[2], best[3]


def _crossing(coef, level, start, horizon, below=True):
    """The first axis value in [start, horizon] where the polynomial meets `level`
    (start itself if it is there or past it already: below it for a `below`
    threshold, above it otherwise; inf if it never meets it there)."""
    shifted = np.array(coef, dtype=float)
    shifted[-1] -= level
    at_start = np.polyval(shifted, start)
    if at_start == 0 or (at_start < 0) == below:
        return start
    roots = np.roots(shifted)
    real = sorted(float(r.real) for r in roots if abs(r.imag) < 1e-9 * max(1.0, abs(r))
                  and start <= r.real <= horizon)
    return real[0] if real else math.inf


def plot(table, prognosis, path):
    import matplotlib.pyplot as plt

    from ..base.plots import finish

    name = prognosis.threshold.name
    fig, ax = plt.subplots(figsize=(8, 4))
    x = table["x"].to_numpy(float)
    y = table[name].to_numpy(float)
    ax.errorbar(x, y, yerr=[y - table[f"{name}_lo"], table[f"{name}_hi"] - y], fmt="o",
                ms=3, lw=0.8, label=f"{name} per record, 95 % interval")
    end = prognosis.crossing if math.isfinite(prognosis.crossing) else x[-1]
    grid = np.linspace(x[0], max(end, prognosis.interval[1] if math.isfinite(
        prognosis.interval[1]) else end, x[-1]) * 1.02, 200)
    ax.plot(grid, np.polyval(prognosis.coef, grid), "k-", lw=1, label="trend")
    ax.axhline(prognosis.level, color="tab:red", ls="--", lw=1,
               label=f"threshold {prognosis.threshold}")
    if math.isfinite(prognosis.crossing):
        lo, hi = prognosis.interval
        ax.axvspan(lo, hi if math.isfinite(hi) else grid[-1], color="tab:red", alpha=0.12,
                   label="crossing, 95 % interval")
        ax.axvline(prognosis.crossing, color="tab:red", lw=1)
    ax.set_xlabel("record (flight)")
    ax.set_ylabel(f"{name} [SI]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    finish(fig, path)


def markdown(table, prognosis):
    p = prognosis
    name = p.threshold.name
    lines = [f"| x | record | {name} | 95 % interval | rms residual [m] |", "|---|---|---|---|---|"]
    for _, r in table.iterrows():
        lines.append(f"| {r['x']:g} | {os.path.basename(str(r['record']))} | {r[name]:.5g} | "
                     f"[{r[f'{name}_lo']:.5g}, {r[f'{name}_hi']:.5g}] | {r['rms_residual']:.3g} |")
    if not math.isfinite(p.crossing):
        when = "no crossing ahead within the horizon"
    else:
        when = (f"{'crossed' if p.crossed else 'crossing'} at {p.crossing:.4g} (95 % "
                f"interval {p.interval[0]:.4g} to {p.interval[1]:.4g}), "
                + (f"{-p.remaining:.4g} before the last record" if p.crossed else
                   f"{p.remaining:.4g} after the last record"))
    if p.structure is None:
        structure = ("the interval holds the trend's uncertainty only: with no parameter "
                     "file's formula to set the identified baseline against, the "
                     "identification's scale error is unknown")
    else:
        structure = (f"the interval includes the identification's scale error, up to "
                     f"{p.structure:.2%} (95 %): the baseline's gap to the parameter "
                     "file's formula")
    return ("\n".join(lines) + f"\n\nThreshold {p.threshold} = {p.level:.5g}; trend "
            f"{'line' if p.degree == 1 else 'parabola'}; {when}; {structure}.\n")


def write(table, prognosis, folder):
    """table.csv, table.md, summary.json and trend.png in `folder` (made if need be), all
    four or, on an error or an interrupt, none (files.atomic_folder)."""
    with atomic_folder(folder) as tmp:
        write_table(table, os.path.join(tmp, "table.csv"))
        write_text(markdown(table, prognosis), os.path.join(tmp, "table.md"))
        write_text(json_text(prognosis.to_dict()), os.path.join(tmp, "summary.json"))
        plot(table, prognosis, os.path.join(tmp, "trend.png"))
