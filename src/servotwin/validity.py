"""The validity map of the equivalence: where the mass-spring-damper of eqs. 4-10 may
stand in for the full model.

Over a grid of two axes, each point runs the full model and its equivalent on the same
scenario (servotwin.compare) and keeps the equivalence error max_rel_diff =
max|XJ - x| / max|x| and the share of steps the full model spent at each limit. An axis
is `amplitude` (the command step [m]), `load` (a step of FR [N]) or any parameter of the
model (TSV, FSJ, GAP, Kaer, L ...). Without an amplitude axis the command is the paper's
step case (ComC step 0.9 mm), or none on a load map (the paper's load case). Each point steps at the default dt or finer, as its fastest
mode asks. Rows of the grid run in a pool of processes, each with one BLAS thread.

The boundary in words is the largest rectangle of the grid, anchored at one of its
corners, inside which the error stays below the threshold.
"""

import contextlib
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from . import signals
from .compare import compare
from .errors import OutputFileError, ParameterError
from .linear import accurate_dt
from .simulate import DEFAULT_T_END, FULL_MODELS
from .units import to_si

SCENARIO_AXES = {"amplitude": "m", "load": "N"}
DEFAULT_COMMAND = 9e-4  # [m] the paper's step case
THRESHOLDS = (0.01, 0.05)
# Default axes per model: (name, low, high) on a log scale.
DEFAULT_AXES = {"ehsa": (("amplitude", 5e-5, 5e-3), ("TSV", 2e-5, 2e-3)),
                "ema": (("amplitude", 5e-5, 2e-2), ("L", 5e-6, 1e-3))}
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
SHOWN = {"m": (1e3, "mm"), "s": (1e3, "ms"), "N": (1e-3, "kN"), "H": (1e3, "mH")}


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
        raise ParameterError(f"axis {name!r} is not allowed; use amplitude, load or a "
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
    return tuple(axis(p, name, lo, hi, n) for name, lo, hi in spec)


def scenario(p, x, y, xv, yv):
    """(params, command, load, dt) of one grid point."""
    values = {x.name: xv, y.name: yv}
    q = p.replace(**{k: float(v) for k, v in values.items() if k not in SCENARIO_AXES})
    if "amplitude" in values:
        command = signals.Step(values["amplitude"])
    else:  # a load map is the paper's load case: no command
        command = signals.Zero() if "load" in values else signals.Step(DEFAULT_COMMAND)
    load = signals.Step(values["load"]) if "load" in values else signals.Zero()
    return q, command, load, accurate_dt(q)


def _row(job):
    p, x, y, j, t_end = job
    errors, limits = [], []
    for xv in x.values:
        q, command, load, dt = scenario(p, x, y, xv, y.values[j])
        cmp = compare(q, command, load, t_end=t_end, dt=dt)
        errors.append(cmp.max_rel_diff)
        limits.append(cmp.full.limits)
    return errors, limits


@contextlib.contextmanager
def _single_threaded_blas():
    """Start the workers with one BLAS thread each: a point's small matrix exponential
    (the equivalent's exact discretisation) runs many times slower when each process's
    BLAS threads fight for the same cores. Workers are spawned, so that they read this
    environment when they load numpy."""
    saved = {k: os.environ.get(k) for k in BLAS_THREADS}
    os.environ.update(dict.fromkeys(BLAS_THREADS, "1"))
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@dataclass(frozen=True, eq=False)
class ValidityMap:
    """error[j, i]: max_rel_diff at (x.values[i], y.values[j]); limits[name][j, i]: share
    of steps the full model spent at that limit."""

    params: object
    x: Axis
    y: Axis
    error: np.ndarray
    limits: dict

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
        return frame

    def plot(self, path=None):
        return plot_map(self, path)


def validity_map(p, x=None, y=None, t_end=DEFAULT_T_END, workers=None, n=40):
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
    jobs = [(p, x, y, j, t_end) for j in range(len(y.values))]
    workers = workers or os.cpu_count() or 1
    if workers == 1:
        rows = [_row(job) for job in jobs]
    else:
        with _single_threaded_blas(), ProcessPoolExecutor(
                max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            rows = list(pool.map(_row, jobs))
    error = np.array([r[0] for r in rows])
    names = rows[0][1][0].keys()
    limits = {n: np.array([[cell[n] for cell in r[1]] for r in rows]) for n in names}
    return ValidityMap(p, x, y, error, limits)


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
    """What the invalid cells have in common: the limits they reach, or none."""
    bad = ~valid
    total = int(bad.sum())
    limited = np.zeros_like(bad)
    reached = []
    for name, share in m.limits.items():
        hit = bad & (share > 0)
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

    from .plots import _finish, plt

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
    return _finish(fig, path)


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
