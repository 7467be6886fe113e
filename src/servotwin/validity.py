"""The validity map of the equivalence: where the mass-spring-damper of eqs. 4-10 may
stand in for the full model.

Over a grid of two axes, each point runs the full model and its equivalent on the same
scenario and keeps the equivalence error max_rel_diff = max|XJ - x| / max|x|
(servotwin.compare), the share of steps the full model spent at each limit and the peak
use of each limited signal (metrics.limit_use). An axis is `amplitude` (a command step
[m]), `slope` (a command ramp [m/s]), `load` (a step of FR [N]) or any numeric parameter
of the model (TSV, FSJ, GAP, Kaer, L ...). Without a scenario axis the command is the
paper's step case (ComC step 0.9 mm). Each point steps at the default dt or finer, as its
fastest mode asks (linear.accurate_dt).

The equivalent is linear: its run is the sum of its unit runs (unit step, unit ramp,
unit load) scaled by the point's inputs, and one unit run serves every point with the
same equivalent and dt (a whole amplitude row, since TSV or L do not enter eqs. 4-10).
That leaves the full model's compiled run as the cost of a point: 0.60 ms for the EHSA,
1.15 ms for the EMA (`python benchmarks/validity_map.py ehsa|ema`, quiet machine); now
that the MSD's discretisation is compiled, compare() at every point costs about as much,
so the summing pays only when BLAS stalls a busy machine. The map runs in this one
process: a pool of workers would take longer to start than the default map takes.

The boundary in words is the largest rectangle of the grid, anchored at one of its
corners, inside which the error stays below the threshold, and the limits the cells
outside it reach.
"""

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

from . import signals
from .compare import Comparison
from .equivalence import equivalent
from .errors import OutputFileError, ParameterError
from .linear import accurate_dt
from .metrics import limit_use
from .params import slips
from .params.effect import refuse_inactive
from .simulate import DEFAULT_T_END, FULL_MODELS, simulate
from .units import to_si

SCENARIO_AXES = {"amplitude": "m", "slope": "m/s", "load": "N"}  # and their SI units
DEFAULT_DRIVE = {"amplitude": 9e-4}  # [m] the paper's step case
# Each limit of the kernels (Result.limits) and the signals whose peak use shows it
LIMIT_SIGNALS = {"current": ("Cor", "I"), "spool": ("XS",), "pressure": ("PJ",),
                 "voltage": ("U",), "end_stop": ("XJ",)}
FULL_USE = 0.99  # a peak use from which a signal counts as at its limit [-]
THRESHOLDS = (0.01, 0.05)
# Default axes per model: (name, low, high) on a log scale.
DEFAULT_AXES = {"ehsa": (("amplitude", 5e-5, 5e-3), ("TSV", 2e-5, 2e-3)),
                "ema": (("amplitude", 5e-5, 2e-2), ("L", 5e-6, 1e-3))}
# A second-order valve has no TSV: its lag axis is WSV, over the lags 2*ZSV/WSV
# (ZSV = 0.7) that TSV's axis spans.
SECOND_ORDER_LAG = ("WSV", 7e2, 7e4)
SHOWN = {"m": (1e3, "mm"), "s": (1e3, "ms"), "N": (1e-3, "kN"), "H": (1e3, "mH"),
         "m/s": (1e3, "mm/s")}


@dataclass(frozen=True, eq=False)
class Axis:
    """One axis of the map: `name` and its SI `values` (increasing), `unit` their SI unit."""

    name: str
    values: np.ndarray
    unit: str
    log: bool = True

    def shown(self, value):
        factor, unit = SHOWN.get(self.unit, (1.0, self.unit))
        return f"{value * factor:.3g} {unit}".strip()


def axis(p, name, lo, hi, n=40, log=True):
    """An axis `name` over [lo, hi] (SI, units allowed as text) with n points."""
    if name in SCENARIO_AXES:
        unit = SCENARIO_AXES[name]
    elif name in p.names() and p.spec(name).choices is None:
        unit = p.spec(name).unit
    else:
        raise ParameterError(f"axis {name!r} is not allowed; use amplitude, slope, load or a "
                             f"numeric {p.MODEL} parameter")
    lo_si, hi_si = (to_si(f"axis {name}", v, unit) for v in (lo, hi))
    if not (isinstance(n, int) and n >= 2):
        raise ParameterError(f"axis {name}: {n!r} points is not allowed; use 2 or more")
    if not 0 <= lo_si < hi_si or (log and lo_si <= 0):
        raise ParameterError(f"axis {name}: range {lo!r}..{hi!r} is not allowed; use "
                             f"0 {'<' if log else '<='} low < high")
    values = np.geomspace(lo_si, hi_si, n) if log else np.linspace(lo_si, hi_si, n)
    if name not in SCENARIO_AXES:
        for v in (values[0], values[-1]):  # refuse an out-of-range axis before any run
            p.replace(**{name: float(v)})
    return Axis(name, values, unit, log)


def parse_axis(p, text, n=40):
    """An axis from text NAME:LOW:HIGH[:N][:lin|log], e.g. ``TSV:0.01ms:1ms:30``."""
    parts = [s.strip() for s in text.split(":")]
    scale = parts.pop() if parts and parts[-1] in ("lin", "log") else "log"
    if len(parts) not in (3, 4):
        raise ParameterError(f"axis {text!r}: expected NAME:LOW:HIGH[:N][:lin|log], "
                             "e.g. amplitude:0.05mm:5mm:40")
    if len(parts) == 4:
        try:
            n = int(parts[3])
        except ValueError:
            raise ParameterError(f"axis {text!r}: N = {parts[3]!r} is not a whole number") from None
    return axis(p, parts[0], parts[1], parts[2], n, scale == "log")


def default_axes(p, n=40):
    spec = DEFAULT_AXES.get(p.MODEL)
    if spec is None:
        raise ParameterError(f"validity: no default axes for model {p.MODEL!r}; give --x, --y")
    if getattr(p, "valve_order", 1) == 2:
        spec = (spec[0], SECOND_ORDER_LAG)
    return tuple(axis(p, name, lo, hi, n) for name, lo, hi in spec)


def point(p, x, y, xv, yv):
    """(params, drive, dt) of one grid point; drive maps each scenario axis to its value."""
    values = {x.name: float(xv), y.name: float(yv)}
    # The axis values are SI made here, not typed: no bare-number hints on q.
    q = dataclasses.replace(p, **{k: v for k, v in values.items() if k not in SCENARIO_AXES})
    drive = {k: v for k, v in values.items() if k in SCENARIO_AXES} or DEFAULT_DRIVE
    return q, drive, accurate_dt(q)


def inputs_of(drive):
    """(command, load) Signals of a drive: a step of `amplitude` plus a ramp of `slope`
    as the command, a step of `load` as the load."""
    parts = [cls(drive[name]) for name, cls in (("amplitude", signals.Step),
                                                ("slope", signals.Ramp)) if name in drive]
    command = sum(parts[1:], parts[0]) if parts else signals.Zero()
    load = signals.Step(drive["load"]) if "load" in drive else signals.Zero()
    return command, load


def equivalent_run(msd, drive, t_end, dt, cache):
    """The run of the mass-spring-damper `msd` on `drive`: the sum of its unit runs
    (kept in `cache`) scaled by the drive, exact since it is linear."""
    parts = []
    for name, value in drive.items():
        key = (name, tuple(msd.to_array()), dt)
        if key not in cache:
            cache[key] = simulate(msd, *inputs_of({name: 1.0}), t_end=t_end, dt=dt)
        parts.append((value, cache[key]))
    channels = {k: sum(value * run.channels[k] for value, run in parts)
                for k in parts[0][1].channels}
    return dataclasses.replace(parts[0][1], channels=channels)


def _row(p, x, y, yv, t_end, cache):
    """Errors, limit shares and peak uses along the row y = yv of the grid."""
    errors, limits, uses = [], [], []
    for xv in x.values:
        q, drive, dt = point(p, x, y, xv, yv)
        eq = equivalent(q)
        full = simulate(q, *inputs_of(drive), t_end=t_end, dt=dt)
        msd = equivalent_run(eq.msd, drive, t_end, dt, cache)
        errors.append(Comparison(full=full, equivalent=msd, eq=eq).max_rel_diff)
        limits.append(full.limits)
        uses.append({k: v for k, v in limit_use(full).items() if k.endswith("_use")})
    return errors, limits, uses


@dataclass(frozen=True, eq=False)
class ValidityMap:
    """error[j, i]: max_rel_diff at (x.values[i], y.values[j]); limits[name][j, i]: share
    of steps the full model spent at that limit; uses["<S>_use"][j, i]: peak |S| over its
    limit (metrics.limit_use)."""

    params: object
    x: Axis
    y: Axis
    error: np.ndarray
    limits: dict
    uses: dict = dataclasses.field(default_factory=dict)

    def valid(self, threshold=0.01):
        return self.error < threshold

    def boundary(self, threshold=0.01):
        return boundary_text(self, threshold)

    def to_pandas(self):
        import pandas as pd

        xx, yy = np.meshgrid(self.x.values, self.y.values)
        frame = pd.DataFrame({self.x.name: xx.ravel(), self.y.name: yy.ravel(),
                              "max_rel_diff": self.error.ravel()})
        for name, share in self.limits.items():
            frame[f"at_{name}"] = share.ravel()
        for name, use in self.uses.items():
            frame[name] = use.ravel()
        return frame

    def plot(self, path=None):
        return plot_map(self, path)


def validity_map(p, x=None, y=None, t_end=DEFAULT_T_END, n=40):
    """The map of `p` (a full model) over axes x and y (Axis); an axis not given is
    the model's default one (n points) that the other is not."""
    if type(p) not in FULL_MODELS:
        raise ParameterError(f"validity: {p.MODEL!r} is not a full model; use one of "
                             f"{', '.join(c.MODEL for c in FULL_MODELS)}")
    if x is None or y is None:
        given = {a.name for a in (x, y) if a is not None}
        spare = [a for a in default_axes(p, n) if a.name not in given]
        x, y = x or spare.pop(0), y or spare.pop(0)
    if x.name == y.name:
        raise ParameterError(f"validity: both axes are {x.name!r}; choose two different ones")
    refuse_inactive(p, [a.name for a in (x, y) if a.name not in SCENARIO_AXES], "axis")
    cache = {}  # unit runs of the equivalent, shared by all rows
    with slips.named(p):
        rows = [_row(p, x, y, yv, t_end, cache) for yv in y.values]
    error = np.array([r[0] for r in rows])
    limits, uses = ({name: np.array([[cell[name] for cell in r[k]] for r in rows])
                     for name in rows[0][k][0]} for k in (1, 2))
    return ValidityMap(p, x, y, error, limits, uses)


def _rectangle(valid):
    """(rows, cols) of the largest all-valid rectangle anchored at valid[0, 0]."""
    best, width = (0, 0), valid.shape[1]
    for j in range(valid.shape[0]):
        lead = np.argmin(valid[j]) if not valid[j].all() else valid.shape[1]
        width = min(width, int(lead))
        if width == 0:
            break
        if (j + 1) * width > best[0] * best[1]:
            best = (j + 1, width)
    return best


def boundary_text(m, threshold=0.01):
    """The region where max_rel_diff < threshold, in words."""
    valid = m.valid(threshold)
    head = f"max_rel_diff < {threshold:.0%}"
    if valid.all():
        return f"{head} everywhere on the map"
    if not valid.any():
        return f"{head} nowhere on the map"
    best = None
    for fy in (False, True):
        for fx in (False, True):
            v = valid[::-1 if fy else 1, ::-1 if fx else 1]
            rows, cols = _rectangle(v)
            if best is None or rows * cols > best[0] * best[1]:
                best = (rows, cols, fx, fy)
    rows, cols, fx, fy = best
    if rows == 0:
        return f"{head} only in scattered cells ({valid.sum()} of {valid.size})"
    text = f"{head} (valid) for {_side(m.x, cols, fx)} while {_side(m.y, rows, fy)}"
    return text + _causes(m, valid)


def _side(ax, count, flipped):
    n = len(ax.values)
    if n == 1:
        return f"{ax.name} = {ax.shown(ax.values[0])}"
    if count == n:
        return f"any {ax.name} in {ax.shown(ax.values[0])} .. {ax.shown(ax.values[-1])}"
    if flipped:
        return f"{ax.name} >= {ax.shown(ax.values[n - count])}"
    return f"{ax.name} <= {ax.shown(ax.values[count - 1])}"


def _causes(m, valid):
    """What the invalid cells have in common: the limits they reach (a share of steps
    at it, or a signal's peak use of FULL_USE or more), or none."""
    bad = ~valid
    total = int(bad.sum())
    limited = np.zeros_like(bad)
    reached = []
    for name, share in m.limits.items():
        at = share > 0
        for signal in LIMIT_SIGNALS.get(name, ()):
            if f"{signal}_use" in m.uses:
                at = at | (m.uses[f"{signal}_use"] >= FULL_USE)
        hit = bad & at
        limited |= hit
        if hit.any():
            reached.append(f"{name} ({int(hit.sum())} of {total} cells)")
    free = int(np.sum(bad & ~limited))
    text = "; outside it the full model reaches " + ", ".join(reached) if reached else ""
    if free:
        text += (f"; {free} of {total} invalid cells reach no limit: there the error comes "
                 "from the dynamics the equivalent leaves out (valve or electrical lag, ...)")
    return text


def plot_map(m, path=None):
    """Heat map of max_rel_diff [%] (log colour scale) with the 1 % and 5 % contours."""
    from matplotlib.colors import LogNorm

    from .plots import finish, plt

    fig, ax = plt.subplots(figsize=(7, 5))
    factor_x, unit_x = SHOWN.get(m.x.unit, (1.0, m.x.unit))
    factor_y, unit_y = SHOWN.get(m.y.unit, (1.0, m.y.unit))
    xs, ys = m.x.values * factor_x, m.y.values * factor_y
    pct = np.maximum(m.error * 100.0, 1e-4)
    mesh = ax.pcolormesh(xs, ys, pct, shading="nearest", cmap="viridis",
                         norm=LogNorm(vmin=pct.min(), vmax=max(pct.max(), 10.0)))
    fig.colorbar(mesh, ax=ax, label="max |XJ - x| / max |x|  [%]")
    levels = [100 * t for t in THRESHOLDS if pct.min() < 100 * t < pct.max()]
    if levels:
        lines = ax.contour(xs, ys, pct, levels=levels, colors=["w", "r"][:len(levels)])
        ax.clabel(lines, fmt="%g %%", fontsize=8)
    ax.set_xscale("log" if m.x.log else "linear")
    ax.set_yscale("log" if m.y.log else "linear")
    ax.set_xlabel(f"{m.x.name} [{unit_x}]")
    ax.set_ylabel(f"{m.y.name} [{unit_y}]")
    ax.set_title(f"{m.params.MODEL.upper()}: validity of the equivalent MSD\n"
                 f"{boundary_text(m, THRESHOLDS[0])}", fontsize=8, wrap=True)
    return finish(fig, path)


def write(m, out):
    """validity.png, validity.csv and boundary.txt into the folder `out`."""
    from .files import write_table, write_text

    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise OutputFileError(f"--out {os.fspath(out)!r} cannot be made: {exc.strerror}") from None
    m.plot(os.path.join(out, "validity.png"))
    write_table(m.to_pandas(), os.path.join(out, "validity.csv"))
    text = "\n".join(boundary_text(m, t) for t in THRESHOLDS) + "\n"
    write_text(text, os.path.join(out, "boundary.txt"))
    return text
