"""The validity map of the equivalence: where the mass-spring-damper of eqs. 4-10 may
stand in for the full model.

Over a grid of two axes, each point runs the full model and its equivalent on the same
scenario and keeps the equivalence error max_rel_diff = max|XJ - x| / max|x|
(servotwin.analysis.compare), the share of steps the full model spent at each limit and the peak
use of each limited signal (metrics.limit_use). An axis is `amplitude` (a command step
[m]), `slope` (a command ramp [m/s]), `load` (a step of FR [N]), `load_share` (a step
of FR as a share of the stall force) or any numeric parameter of the model (TSV, WSV,
FSJ, GAP, Kaer, L ...). Without a command axis the command is the design step
(design_step: the paper's 0.9 mm on its servo). Each point steps at the default dt or finer, as its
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

Sized to the actuator (DESIGN §7.4): the default axes are those of the parameters that
act in the set (a command step's amplitude, or with the orifice law the load as a share
of stall, against WSV for a second-order valve, TSV for a first-order one, L for an
EMA), each spanning the set's own value; the runs last long enough to settle (from the
equivalent's slowest pole); the design point (the set's own values) is marked, and the
regions where a limit is reached, or where the full loop is unstable, are drawn and
named.
"""

import dataclasses
import os
from dataclasses import dataclass

import numpy as np

from ..base.units import to_si
from ..equivalence.derive import equivalent, slowest_decay
from ..errors import ParameterError
from ..models import signals
from ..params import slips
from ..params.effect import refuse_inactive
from ..simulation.simulate import DEFAULT_T_END, FULL_MODELS, simulate
from .compare import Comparison
from .linear import accurate_dt
from .metrics import limit_use

# Scenario axes and their SI units; load_share is a load step as a share of stall force
SCENARIO_AXES = {"amplitude": "m", "slope": "m/s", "load": "N", "load_share": ""}
DEFAULT_DRIVE = {"amplitude": 9e-4}  # [m] the paper's step case
# Each limit of the kernels (Result.limits) and the signals whose peak use shows it
LIMIT_SIGNALS = {"current": ("Cor", "I"), "spool": ("XS",), "pressure": ("PJ",),
                 "voltage": ("U",), "end_stop": ("XJ",)}
FULL_USE = 0.99  # a peak use from which a signal counts as at its limit [-]
THRESHOLDS = (0.01, 0.05)
SPAN = 10.0  # a default parameter axis spans the set's value / SPAN .. value x SPAN
STEP_SHARE = (0.9, 0.02)  # the design step: 0.9 of the linear step, at most 2 % of XJM
AMPLITUDE_SPAN = (1 / 20, 50.0)  # the amplitude axis about the design step (to 0.9 XJM)
LOAD_SHARES = (0.0, 1.1)  # the load_share axis (linear)
SETTLE = 8.0  # runs last this many of the equivalent's slowest time constants ...
SHOWN = {"m": (1e3, "mm"), "s": (1e3, "ms"), "N": (1e-3, "kN"), "H": (1e3, "mH"),
         "m/s": (1e3, "mm/s"), "rad/s": (1 / (2 * np.pi), "Hz")}


@dataclass(frozen=True, eq=False)
class Axis:
    """One axis of the map: `name` and its SI `values` (increasing), `unit` their SI unit."""

    name: str
    values: np.ndarray
    unit: str
    log: bool = True

    @property
    def display(self):
        """(factor from SI, unit) the axis is shown in."""
        if self.name == "load_share":
            return 100.0, "% of stall"
        return SHOWN.get(self.unit, (1.0, self.unit))

    def shown(self, value):
        factor, unit = self.display
        return f"{value * factor:.3g} {unit}".strip()


def axis(p, name, lo, hi, n=40, log=True):
    """An axis `name` over [lo, hi] (SI, units allowed as text) with n points."""
    if name in SCENARIO_AXES:
        unit = SCENARIO_AXES[name]
    elif name in p.names() and p.spec(name).choices is None:
        unit = p.spec(name).unit
    else:
        raise ParameterError(f"axis {name!r} is not allowed; use amplitude, slope, load, "
                             f"load_share or a numeric {p.MODEL} parameter")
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


def design_step(p):
    """The design point's command step [m]: 0.9 of the largest step the controller
    passes without a limit (equivalence.linear_step; the paper's 0.9 mm), at most 2 % of
    the stroke."""
    from ..equivalence.derive import linear_step

    share, stroke = STEP_SHARE
    step = min(share * linear_step(p), stroke * getattr(p, "XJM", np.inf))
    return step if np.isfinite(step) else DEFAULT_DRIVE["amplitude"]


def stall(p):
    """The stall force [N]: AJ·PSR of the EHSA, GM·ISAT/TG of the EMA."""
    return p.AJ * p.PSR if p.MODEL == "ehsa" else p.GM * p.ISAT / p.TG


def acting(p):
    """The parameter of the set that sets its unmodelled dynamics: WSV of a second-order
    valve, TSV of a first-order one, L of an EMA."""
    if p.MODEL == "ehsa":
        return "WSV" if p.valve_order == 2 else "TSV"
    return "L"


def default_axes(p, n=40):
    """(x, y): the design step's amplitude (or, with the orifice law, the load as a share
    of stall) against the acting parameter (see acting), each spanning the set's own
    value."""
    if p.MODEL not in ("ehsa", "ema"):
        raise ParameterError(f"validity: no default axes for model {p.MODEL!r}; give both "
                             "axes, x and y")
    if getattr(p, "valve_law", "linear") == "orifice" and np.isfinite(stall(p)):
        x = axis(p, "load_share", *LOAD_SHARES, n, log=False)
    else:
        step, (lo, hi) = design_step(p), AMPLITUDE_SPAN
        top = min(hi * step, 0.9 * getattr(p, "XJM", np.inf))
        x = axis(p, "amplitude", lo * step, top, n)
    return x, axis(p, acting(p), *_span(p, acting(p)), n)


def _span(p, name):
    """value/SPAN .. value·SPAN, or, for an instant valve or coil, a range about the
    loop's crossover (lag x crossover from 1e-3 to 1)."""
    from ..equivalence.derive import crossover

    value = getattr(p, name)
    if 0 < value < np.inf:
        return value / SPAN, value * SPAN
    wc = crossover(equivalent(p).msd)
    if name == "WSV":
        return 2 * wc, 2e3 * wc
    if name == "TSV":
        return 1e-3 / wc, 1.0 / wc
    return 1e-3 * p.R / wc, p.R / wc


def run_length(p):
    """The default run [s]: SETTLE slowest time constants of the equivalent, at least
    the paper's 0.05 s."""
    return max(DEFAULT_T_END, SETTLE / slowest_decay(equivalent(p).msd))


def design_point(p, x, y):
    """The set's own place on the map: its parameter values, the design step on an
    amplitude axis, no load on a load axis (None where the axis has no such place)."""
    place = {"amplitude": design_step(p), "load": 0.0, "load_share": 0.0, "slope": None}
    return tuple(place.get(a.name) if a.name in SCENARIO_AXES else getattr(p, a.name)
                 for a in (x, y))


def point(p, x, y, xv, yv):
    """(params, drive, dt) of one grid point; drive maps each scenario axis to its value
    (a load share to its load; with no command axis, the design step is the command)."""
    values = {x.name: float(xv), y.name: float(yv)}
    # The axis values are SI made here, not typed: no bare-number hints on q.
    q = dataclasses.replace(p, **{k: v for k, v in values.items() if k not in SCENARIO_AXES})
    drive = {k: v for k, v in values.items() if k in SCENARIO_AXES}
    if "load_share" in drive:
        drive["load"] = drive.pop("load_share") * stall(q)
        if not {"amplitude", "slope"} & drive.keys():
            drive["amplitude"] = design_step(q)
    return q, drive or {"amplitude": design_step(p)}, accurate_dt(q)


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
    """Errors, limit shares, peak uses and stability along the row y = yv of the grid
    (an unstable point has an infinite error, no limits and no uses)."""
    errors, limits, uses, unstable = [], [], [], []
    for xv in x.values:
        q, drive, dt = point(p, x, y, xv, yv)
        eq = equivalent(q)
        if not _stable(q):
            errors.append(np.inf)
            limits.append({})
            uses.append({})
            unstable.append(True)
            continue
        full = simulate(q, *inputs_of(drive), t_end=t_end, dt=dt)
        msd = equivalent_run(eq.msd, drive, t_end, dt, cache)
        errors.append(Comparison(full=full, equivalent=msd, eq=eq).max_rel_diff)
        limits.append(full.limits)
        uses.append({k: v for k, v in limit_use(full).items() if k.endswith("_use")})
        unstable.append(False)
    return errors, limits, uses, unstable


def _stable(q):
    """Whether the full loop of `q`, linearised about rest, is stable."""
    from .linear import linearise

    return bool(np.max(np.linalg.eigvals(linearise(q).A).real) < 0)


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
    t_end: float = DEFAULT_T_END
    unstable: np.ndarray = None

    @property
    def design(self):
        """(x, y) of the set's own place on the map (see design_point)."""
        return design_point(self.params, self.x, self.y)

    def reached(self):
        """{limit: boolean grid of the cells that reach it} (a share of steps at it, or
        a signal's peak use of FULL_USE or more), with 'unstable' for the cells whose
        full loop is unstable; limits no cell reaches are left out."""
        out = {}
        for name, share in self.limits.items():
            at = share > 0
            for signal in LIMIT_SIGNALS.get(name, ()):
                if f"{signal}_use" in self.uses:
                    at = at | (self.uses[f"{signal}_use"] >= FULL_USE)
            if at.any():
                out[name] = at
        if self.unstable is not None and self.unstable.any():
            out["unstable"] = self.unstable
        return out

    def to_dict(self):
        """The grid (axes in SI), errors, limits, the boundary in words and the design
        point, for --json."""
        reached = self.reached()
        return {"model": self.params.MODEL, "t_end": self.t_end,
                "x": {"name": self.x.name, "unit": self.x.unit, "values": self.x.values.tolist()},
                "y": {"name": self.y.name, "unit": self.y.unit, "values": self.y.values.tolist()},
                "design_point": dict(zip((self.x.name, self.y.name), self.design)),
                "max_rel_diff": self.error.tolist(),
                "limits_reached": {k: v.tolist() for k, v in reached.items()},
                "boundary": {f"{t:.0%}": boundary_text(self, t) for t in THRESHOLDS}}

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

    def plot(self, path=None, name=None):
        return plot_map(self, path, name)


def validity_map(p, x=None, y=None, t_end=None, n=40):
    """The map of `p` (a full model) over axes x and y (Axis); an axis not given is
    the model's default one (n points) that the other is not. t_end [s] defaults to
    run_length(p)."""
    if type(p) not in FULL_MODELS:
        raise ParameterError(f"validity: {p.MODEL!r} is not a full model; use one of "
                             f"{', '.join(c.MODEL for c in FULL_MODELS)}")
    if not (isinstance(n, int) and n >= 2):  # before any default axis is made of it
        raise ParameterError(f"n = {n!r} is not allowed; use a whole number >= 2")
    if x is None or y is None:
        given = {a.name for a in (x, y) if a is not None}
        spare = [a for a in default_axes(p, n) if a.name not in given]
        x, y = x or spare.pop(0), y or spare.pop(0)
    if x.name == y.name:
        raise ParameterError(f"validity: both axes are {x.name!r}; choose two different ones")
    refuse_inactive(p, [a.name for a in (x, y) if a.name not in SCENARIO_AXES], "axis")
    t_end = run_length(p) if t_end is None else t_end
    cache = {}  # unit runs of the equivalent, shared by all rows
    with slips.named(p):
        rows = [_row(p, x, y, yv, t_end, cache) for yv in _bar(y.values, x, y)]
    error = np.array([r[0] for r in rows])
    unstable = np.array([r[3] for r in rows])
    limits, uses = ({name: np.array([[cell.get(name, 0.0) for cell in r[k]] for r in rows])
                     for name in _keys(rows, k)} for k in (1, 2))
    return ValidityMap(p, x, y, error, limits, uses, t_end, unstable)


def _keys(rows, k):
    """The names of the limits (k = 1) or uses (k = 2) any cell of the rows has."""
    return list(dict.fromkeys(name for r in rows for cell in r[k] for name in cell))


def _bar(values, x, y):
    """The rows, with a progress bar on a terminal."""
    import sys

    from tqdm import tqdm

    return tqdm(values, desc=f"validity {x.name} x {y.name}", unit="row", file=sys.stderr,
                disable=not sys.stderr.isatty())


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
    at it, or a signal's peak use of FULL_USE or more), an unstable loop, or none."""
    bad = ~valid
    total = int(bad.sum())
    limited = np.zeros_like(bad)
    reached = []
    for name, at in m.reached().items():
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


def plot_map(m, path=None, name=None):
    """Heat map of max_rel_diff [%] (log colour scale, plain-number colour bar) with the
    1 % and 5 % contours, the regions where each limit is reached hatched and named,
    and the design point marked. `name` says which actuator."""
    from matplotlib.colors import LogNorm

    from ..base.plots import finish, heatmap, plt

    fig, ax = plt.subplots(figsize=(8, 6.4))
    (factor_x, unit_x), (factor_y, unit_y) = m.x.display, m.y.display
    xs, ys = m.x.values * factor_x, m.y.values * factor_y
    finite = np.where(np.isfinite(m.error), m.error, np.nan)
    pct = np.maximum(finite * 100.0, 1e-4)
    top = max(np.nanmax(pct) if np.isfinite(pct).any() else 10.0, 10.0)
    low = np.nanmin(pct) if np.isfinite(pct).any() else 1e-4
    heatmap(ax, fig, xs, ys, pct, f"{m.x.name} [{unit_x}]", f"{m.y.name} [{unit_y}]",
            "max |XJ - x| / max |x|  [%]", (m.x.log, m.y.log),
            LogNorm(vmin=min(low, top / 10), vmax=top))
    levels = [100 * t for t in THRESHOLDS if np.nanmin(pct) < 100 * t < np.nanmax(pct)]
    if levels:
        lines = ax.contour(xs, ys, np.nan_to_num(pct, nan=1e6), levels=levels,
                           colors=["w", "r"][:len(levels)])
        ax.clabel(lines, fmt="%g %%", fontsize=8)
    _limit_regions(ax, m, xs, ys)
    dx, dy = m.design
    if dx is not None and dy is not None:
        ax.plot(dx * factor_x, dy * factor_y, marker="*", ms=16, color="gold", mec="k",
                ls="none", label="design point")
        ax.legend(loc="lower right", fontsize=8, framealpha=0.8)
    who = f"{m.params.MODEL.upper()}{' ' + name if name else ''}"
    ax.set_title(f"{who}: validity of the equivalent MSD (runs of {m.t_end * 1e3:.4g} ms)",
                 fontsize=10)
    words = "\n".join(boundary_text(m, t) for t in THRESHOLDS)
    fig.text(0.02, 0.01, words, fontsize=7, va="bottom", wrap=True)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return finish(fig, path, layout=False)


HATCHES = ("//", "\\\\", "xx", "..", "++", "--")


def _limit_regions(ax, m, xs, ys):
    """Each limit's cells hatched, outlined and named inside them, the k-th name of n at
    (k + 1)/(n + 1) of its rows so that names of overlapping regions do not overlap."""
    regions = m.reached()
    for k, (name, at) in enumerate(regions.items()):
        grid = at.astype(float)
        ax.contourf(xs, ys, grid, levels=[0.5, 1.5], colors="none",
                    hatches=[HATCHES[k % len(HATCHES)]])
        if 0 < grid.sum() < grid.size:
            ax.contour(xs, ys, grid, levels=[0.5], colors="k", linewidths=0.8)
        rows = np.flatnonzero(at.any(axis=1))
        j = rows[int((k + 1) / (len(regions) + 1) * (len(rows) - 1) + 0.5)]
        cols = np.flatnonzero(at[j])
        i = cols[len(cols) // 2]
        ax.annotate(name.replace("_", " "), (xs[i], ys[j]), fontsize=8, ha="center",
                    va="center", bbox={"boxstyle": "round", "fc": "w", "alpha": 0.8})


def write(m, out, name=None):
    """validity.png, validity.csv and boundary.txt into the folder `out`."""
    from ..base.files import atomic_folder, write_table, write_text

    text = "\n".join(boundary_text(m, t) for t in THRESHOLDS) + "\n"
    with atomic_folder(out) as folder:  # whole or not at all
        m.plot(os.path.join(folder, "validity.png"), name)
        write_table(m.to_pandas(), os.path.join(folder, "validity.csv"))
        write_text(text, os.path.join(folder, "boundary.txt"))
    return text
