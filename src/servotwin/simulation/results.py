"""A simulation result: the time grid, named signals in SI, and what limits it met.

Shaped as python-control's time responses: `time`, and `inputs`, `states`, `outputs`
as arrays of signal × time with their `*_labels` and `*_units`.
"""

import importlib
import os
from dataclasses import dataclass, field

import numpy as np

from ..base import summary
from ..base.files import atomic_path, write_table
from ..errors import ParameterError

# The inputs each model's run records: the command and the load as it sees them.
INPUTS = {"ehsa": ("ComC", "FR"), "ema": ("ComC", "FR"), "msd": ("y", "F")}
MSD_STATES = ("x", "v")


@dataclass(eq=False)
class Result:
    """One run of one model.

    `channels` maps the paper's signal names to arrays on `t` [s]; `units` gives each
    one's SI unit. `limits` holds, per limit the model can reach, the fraction of steps
    spent at it (empty for the linear mass-spring-damper).

    As in python-control: `inputs` are the command and the load (ComC [m], FR [N]; the
    mass-spring-damper's wall y [m] and force F [N]); `states` the model's states the
    run records (EHSA XS, PJ, XJ, DXJ; EMA I, XM, XJ, DXJ; MSD x, v); `outputs` every
    recorded signal that is not an input. Each is an array of signal × time.
    """

    model: str
    params: object
    t: np.ndarray
    channels: dict
    units: dict
    limits: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.t if name == "t" else self.channels[name]

    # python-control's shape ---------------------------------------------------------
    @property
    def time(self):
        """The sample times [s]."""
        return self.t

    @property
    def input_labels(self):
        """The names of the rows of `inputs`: ComC, FR (MSD: y, F)."""
        return [name for name in INPUTS[self.model] if name in self.channels]

    @property
    def state_labels(self):
        """The names of the rows of `states`."""
        states = MSD_STATES if self.model == "msd" else \
            importlib.import_module(f"..models.{self.model}", __package__).STATES
        return [name for name in states if name in self.channels]

    @property
    def output_labels(self):
        """The names of the rows of `outputs`."""
        return [name for name in self.channels if name not in INPUTS[self.model]]

    @property
    def inputs(self):
        """The command and the load, signal × time [SI]."""
        return self._stack(self.input_labels)

    @property
    def states(self):
        """The recorded states, signal × time [SI]."""
        return self._stack(self.state_labels)

    @property
    def outputs(self):
        """Every recorded signal but the inputs, signal × time [SI]."""
        return self._stack(self.output_labels)

    @property
    def input_units(self):
        """The SI unit of each row of `inputs`."""
        return [self.units[name] for name in self.input_labels]

    @property
    def state_units(self):
        """The SI unit of each row of `states`."""
        return [self.units[name] for name in self.state_labels]

    @property
    def output_units(self):
        """The SI unit of each row of `outputs`."""
        return [self.units[name] for name in self.output_labels]

    def _stack(self, names):
        return np.vstack([self.channels[n] for n in names]) if names else \
            np.empty((0, len(self.t)))

    # the position and the limits ----------------------------------------------------
    @property
    def position_name(self):
        """The name of the position: XJ, or x for the mass-spring-damper."""
        return "x" if self.model == "msd" else "XJ"

    @property
    def position(self):
        """The output position [m]: XJ for the full models, x for the mass-spring-damper."""
        return self.channels[self.position_name]

    @property
    def limits_reached(self):
        """The names of the limits the run met (a share of its steps at each: `limits`)."""
        return [name for name, share in self.limits.items() if share > 0]

    # tables -------------------------------------------------------------------------
    def to_pandas(self):
        """A DataFrame of t and every signal, SI, with the units in its attrs."""
        import pandas as pd

        frame = pd.DataFrame({"t": self.t, **self.channels})
        frame.attrs["units"] = {"t": "s", **self.units}
        frame.attrs["model"] = self.model
        return frame

    def to_xarray(self):
        """An xarray.Dataset: one variable per signal on the coordinate `time` [s], each
        with its unit (and role: input, state or output) in its attrs; the model, the
        parameter set (TOML) and the share of steps at each limit in the Dataset's."""
        import xarray as xr

        from .. import __version__

        roles = {**dict.fromkeys(self.output_labels, "output"),
                 **dict.fromkeys(self.state_labels, "state"),
                 **dict.fromkeys(self.input_labels, "input")}
        data = {name: ("time", values, {"units": self.units[name], "role": roles[name]})
                for name, values in self.channels.items()}
        attrs = {"model": self.model, "servotwin_version": __version__,
                 "params": self.params.to_toml(),
                 **{f"limit_{name}": float(share) for name, share in self.limits.items()}}
        return xr.Dataset(data, coords={"time": ("time", self.t, {"units": "s"})},
                          attrs=attrs)

    def write(self, path):
        """Write CSV or Parquet with the paper's column names, in SI."""
        write_table(self.to_pandas(), path)

    # figures ------------------------------------------------------------------------
    def plot(self, ax=None, signals=None, path=None, *, title=None, channels=None):
        """A figure of the run; returns the matplotlib Figure.

        ax: draw into this Axes of your own figure (the `signals` must share one unit;
        by default the command and the position); without it, a new figure with one
        panel per unit and scale. signals: the signal names to draw (default all; the
        older keyword `channels` is the same). path: also write the figure (.png, .svg,
        .pdf) whole or not at all; `fig.savefig` does the same on the returned Figure.
        A path given first (``r.plot("run.png")``) is taken as `path`.
        """
        if isinstance(ax, (str, os.PathLike)):
            ax, path = None, ax
        names = check_signals(self, signals if signals is not None else channels)
        if ax is None:
            from ..base.plots import plot_result

            return save(plot_result(self, None, names, title), path, close=True)
        return save(draw_on(ax, self.t, {n: self.channels[n] for n in
                                         names or [*self.input_labels[:1], self.position_name]},
                            self.units, self.model), path, close=False)

    # summaries ----------------------------------------------------------------------
    def _summary_rows(self):
        pos, unit = self.position, self.units[self.position_name]
        return [("model", self.model.upper()),
                ("duration", (f"{summary.quantity(self.t[-1] - self.t[0], 's')} "
                             f"({len(self.t)} samples)")),
                (f"final {self.position_name}", summary.quantity(float(pos[-1]), unit)),
                (f"peak {self.position_name}", summary.quantity(summary.peak(pos), unit)),
                ("limits met", self._limits_text())]

    def _limits_text(self):
        return ", ".join(f"{name} ({share:.1%} of steps)" for name, share in self.limits.items()
                         if share > 0) or "none"

    def __repr__(self):
        rows = dict(self._summary_rows())
        return (f"<Result {rows['model']}: {rows['duration']}; "
                f"final {self.position_name} {rows[f'final {self.position_name}']}, "
                f"peak {rows[f'peak {self.position_name}']}; limits met: {rows['limits met']}>")

    def _repr_html_(self):
        return summary.block(f"{self.model.upper()} run", self._summary_rows())


def check_signals(result, names):
    """`names` as a list, each a signal of `result` (None: every signal)."""
    if names is None:
        return None
    names = [names] if isinstance(names, str) else list(names)
    unknown = [n for n in names if n not in result.channels]
    if unknown:
        raise ParameterError(f"signals: {unknown[0]!r} is not a signal of this "
                             f"{result.model} run; it has {', '.join(result.channels)}")
    return names


def draw_on(ax, t, series, units, model):
    """Lines of `series` ({name: SI array on t}) on the user's `ax`, in the display unit
    they share; returns ax's Figure."""
    from ..base.plots import _shown, _side_legend, _time_axis

    shown = {_shown(units[n], n) for n in series}
    if len(shown) > 1:
        raise ParameterError(f"plot: {', '.join(f'{n} [{units[n]}]' for n in series)} are "
                             "not in one unit, and one ax shows one; give signals of one unit "
                             "or no ax (a panel per unit)")
    ((factor, label),) = shown
    for name, values in series.items():
        ax.plot(t * 1e3, values * factor, label=name)
    ax.set_ylabel(f"{', '.join(series)} [{label}]")
    _side_legend(ax)
    spec = ax.get_subplotspec()
    if spec is None or spec.is_last_row():  # a shared time axis is labelled once, below
        _time_axis(ax)
    return ax.figure


def save(fig, path, close):
    """Write `fig` to `path` (when given) whole or not at all; a figure servotwin made
    is then closed (pyplot keeps no reference), a user's is left open."""
    if path is not None:
        from ..base.files import check_output
        from ..base.plots import plt

        ext = check_output(path, {".png", ".svg", ".pdf"}, "path")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110, format=ext[1:])
        if close:
            plt.close(fig)
    return fig
