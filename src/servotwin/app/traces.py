"""The curves of a run as the page plots them: in display units (mm, mA, MPa, V, A),
time in ms, thinned to at most MAX_POINTS samples (every n-th: the run itself keeps
every step; the CSV download has them all).

Panels: the position (command, full model, equivalent), the error (of each, and their
difference), then the full model's internal signals, each with its limit where finite
(drawn on the side the signal comes near).
"""

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.metrics import LIMIT_OF
from ..base.plots import SHOWN, SHOWN_CHANNEL

MAX_POINTS = 600
NEAR = 0.5  # a limit is drawn once the signal reaches this share of it
INTERNAL = {"ehsa": ("Cor", "XS", "PJ", "DXJ"), "ema": ("U", "I", "wM", "DXJ")}


# How a line is drawn, by what it is: the command, the full model, the equivalent, and
# the difference of the two.
STYLES = {"command": ("#222222", "dotted", 1.5), "full": ("#1f77b4", "solid", 2.0),
          "equivalent": ("#ff7f0e", "dashed", 2.0), "difference": ("#2ca02c", "solid", 1.0)}


@dataclass(frozen=True, eq=False)
class Panel:
    """One plot: `lines` maps a legend label to its samples (on Traces.t), `kinds` each
    label to its STYLES key; `limit` the signal's limit in the panel's unit (None when
    it has none or it is infinite)."""

    name: str
    unit: str
    lines: dict
    kinds: dict
    limit: float | None = None

    def limit_lines(self):
        """(upper, lower): +limit and -limit where the signal comes within NEAR of that
        side (so the plot's range takes them in), None elsewhere."""
        if self.limit is None:
            return None, None
        y = next(iter(self.lines.values()))
        upper = self.limit if np.max(y) >= NEAR * self.limit else None
        lower = -self.limit if np.min(y) <= -NEAR * self.limit else None
        return upper, lower


@dataclass(frozen=True, eq=False)
class Traces:
    t: object  # [ms]
    panels: tuple


def shown(name, unit):
    return SHOWN_CHANNEL.get(name) or SHOWN.get(unit, (1.0, unit))


def of(cmp):
    """The Traces of the Comparison `cmp`."""
    full, eq = cmp.full, cmp.equivalent
    every = max(1, math.ceil(len(full.t) / MAX_POINTS))
    keep = slice(None, None, every)
    command, xj, x = full.channels["ComC"], full.position, eq.position
    label = full.model.upper()
    panels = [
        _panel("position", "mm", ("command", "ComC", command[keep] * 1e3),
               ("full", f"XJ ({label} full)", xj[keep] * 1e3),
               ("equivalent", "x (equivalent)", x[keep] * 1e3)),
        _panel("error", "mm", ("full", "Err = ComC − XJ", (command - xj)[keep] * 1e3),
               ("equivalent", "ComC − x", (command - x)[keep] * 1e3),
               ("difference", "XJ − x", (xj - x)[keep] * 1e3)),
    ]
    for name in INTERNAL[full.model]:
        factor, unit = shown(name, full.units[name])
        lines = [("full", name, full.channels[name][keep] * factor)]
        if name == "DXJ":
            lines.append(("equivalent", "v (equivalent)", eq.channels["v"][keep] * factor))
        panels.append(_panel(name, unit, *lines, limit=_limit(full.params, name, factor)))
    return Traces(full.t[keep] * 1e3, tuple(panels))


def _panel(name, unit, *lines, limit=None):
    """A Panel of (kind, label, samples) lines."""
    return Panel(name, unit, {label: y for _, label, y in lines},
                 {label: kind for kind, label, _ in lines}, limit)


def _limit(p, name, factor):
    limit = getattr(p, LIMIT_OF.get(name, ""), math.inf)
    return limit * factor if math.isfinite(limit) else None
