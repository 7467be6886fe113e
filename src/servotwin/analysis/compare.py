"""compare(): a full model against its equivalent mass-spring-damper on one scenario."""

import os
from dataclasses import dataclass

import numpy as np

from ..base import memory
from ..equivalence.derive import equivalent
from ..errors import ParameterError, ResultError
from ..models import signals
from ..simulation.simulate import DEFAULT_DT, FULL_MODELS, every_of, grid, simulate, sized
from .metrics import of_result


@dataclass(eq=False)
class Comparison:
    """The full run, the equivalent's run on the same inputs, and their agreement.

    max_rel_diff = max|XJ_full - x_eq| / max|x_eq|;
    nrmse        = rms(XJ_full - x_eq) / max|x_eq|.
    """

    full: object
    equivalent: object
    eq: object
    command: object = None
    load: object = None
    dt: float = DEFAULT_DT

    @property
    def difference(self):
        return self.full.position - self.equivalent.position

    @property
    def scale(self):
        peak = float(np.max(np.abs(self.equivalent.position)))
        return peak if peak > 0 else 1.0

    @property
    def max_rel_diff(self):
        return float(np.max(np.abs(self.difference))) / self.scale

    @property
    def nrmse(self):
        return float(np.sqrt(np.mean(self.difference**2))) / self.scale

    def causes(self):
        """The equivalence checks on this scenario (servotwin.analysis.checks), one per mechanism
        of the full model, each with its number and its effect alone."""
        from .checks import explain

        return explain(self)

    def summary(self):
        """The agreement in numbers: coefficients, zeta, wn, finals, errors, and the
        validity report (limits reached with the share of steps at each, the checks of
        the equivalence with the mechanisms that explain a disagreement, notes in
        words)."""
        causes = self.causes()
        out = self.eq.msd.as_dict()
        out.update(zeta=self.eq.zeta, wn=self.eq.wn,
                   final_full=float(self.full.position[-1]),
                   final_equivalent=float(self.equivalent.position[-1]),
                   max_rel_diff=self.max_rel_diff, nrmse=self.nrmse,
                   limits_reached=self.full.limits_reached,
                   limit_share=dict(self.full.limits), checks=dict(self.eq.checks),
                   causes=[c.to_dict() for c in causes],
                   notes=[*self.eq.notes, *self.limit_notes(),
                          *(c.text for c in causes if c.flagged)],
                   metrics_full=of_result(self.full, command=self.command),
                   metrics_equivalent=of_result(self.equivalent, command=self.command))
        return out

    def report(self, summary=None):
        """The summary as text lines: the agreement, positions in mm, the metrics of
        both runs side by side, the checks and the notes."""
        from .metrics import table

        s = self.summary() if summary is None else summary
        lines = [(f"final XJ {s['final_full'] * 1e3:.6g} mm (full), "
                 f"{s['final_equivalent'] * 1e3:.6g} mm (equivalent); max rel diff "
                 f"{s['max_rel_diff']:.3%}, NRMSE {s['nrmse']:.3%}; limits reached: "
                 f"{', '.join(s['limits_reached']) or 'none'}")]
        lines += table({"full": s["metrics_full"], "equivalent": s["metrics_equivalent"]},
                       self.full.params)
        return lines

    def limit_notes(self):
        """One sentence per limit the full run reached: the equivalent knows none."""
        return [f"the {name} limit held for {share:.1%} of the steps: the equivalent, "
                "which has no limits, does not follow the full model there"
                for name, share in self.full.limits.items() if share > 0]

    def to_pandas(self):
        frame = self.full.to_pandas()
        frame["x_eq"] = self.equivalent.position
        frame["v_eq"] = self.equivalent.channels["v"]
        return frame

    def plot(self, ax=None, signals=None, path=None, *, title=None):
        """A figure of both runs; returns the matplotlib Figure.

        Without `ax`: the positions of both models with the command, then the full
        model's `signals` (default Err, Cor, XS, PJ or U, I, and DXJ), each on its own
        axis. With `ax` (an Axes of your own figure): the command and both positions on
        it. path: also write the figure (.png, .svg, .pdf) whole or not at all; a path
        given first (``cmp.plot("cmp.png")``) is taken as `path`.
        """
        from ..simulation.results import check_signals, draw_on, save

        if isinstance(ax, (str, os.PathLike)):
            ax, path = None, ax
        panels = check_signals(self.full, signals)
        if ax is None:
            from ..base.plots import plot_comparison

            return save(plot_comparison(self, None, title, panels), path, close=True)
        series = {"ComC": self.full.channels["ComC"], f"XJ ({self.full.model.upper()} full)":
                  self.full.position, "x (equivalent MSD)": self.equivalent.position}
        units = dict.fromkeys(series, "m")
        return save(draw_on(ax, self.full.t, series, units, self.full.model), path, close=False)

    def _summary_rows(self):
        from ..base.summary import peak, quantity

        full, eq = self.full, self.equivalent
        return [("model", f"{full.model.upper()} against its equivalent mass-spring-damper"),
                ("duration", f"{quantity(full.t[-1] - full.t[0], 's')} ({len(full.t)} samples)"),
                ("final XJ / x", (f"{quantity(float(full.position[-1]), 'm')} / "
                                 f"{quantity(float(eq.position[-1]), 'm')}")),
                ("peak XJ / x", (f"{quantity(peak(full.position), 'm')} / "
                                f"{quantity(peak(eq.position), 'm')}")),
                ("max rel diff", f"{self.max_rel_diff:.3%}"), ("NRMSE", f"{self.nrmse:.3%}"),
                ("limits met", full._limits_text())]

    def __repr__(self):
        rows = dict(self._summary_rows())
        return (f"<Comparison {self.full.model.upper()} / equivalent: {rows['duration']}; "
                f"final XJ / x {rows['final XJ / x']}, peak {rows['peak XJ / x']}; max rel "
                f"diff {rows['max rel diff']}, NRMSE {rows['NRMSE']}; limits met: "
                f"{rows['limits met']}>")

    def _repr_html_(self):
        from ..base.summary import block

        return block("Comparison", self._summary_rows())


def compare(params, command=None, load=None, t_end=None, dt=DEFAULT_DT, every=1,
            x0=None):
    """Run the full model `params` and its equivalent MSD on the same command and load
    (as `simulate` takes them), for `t_end` [s] (None: the run the full model's
    equivalent settles in, simulate.sized_t_end). x0: the full model's initial state as
    `simulate` takes it; the equivalent starts at the same position XJ and rate DXJ (or
    in its own trim with "trim")."""
    if type(params) not in FULL_MODELS:
        raise ParameterError(f"compare: {type(params).__name__} is not a full model (an MSD is "
                             "its own equivalent: nothing to compare); give an EHSA or EMA set")
    command = signals.parse(command if command is not None else signals.Zero(), "command")
    load = signals.parse(load if load is not None else signals.Zero(), "load")
    eq = equivalent(params)
    t_end = sized(params, t_end, dt)
    check_memory(params, t_end, dt, every)
    full = simulate(params, command, load, t_end, dt, every, x0)
    start = x0 if x0 is None or isinstance(x0, str) else \
        {"x": full.position[0], "v": full.channels["DXJ"][0]}
    msd = simulate(eq.msd, command, load, t_end, dt, every, start)
    return check_finite(Comparison(full, msd, eq, command, load, dt))


def check_memory(params, t_end, dt, every):
    """Both runs are held at once, with their table: refuse them together, before the
    first one is made, when they would not fit."""
    n, _ = grid(t_end, dt)
    every = every_of(every, n)
    channels = len(FULL_MODELS[type(params)].CHANNELS) if type(params) in FULL_MODELS else 4
    kept = n // every + 1
    need = memory.estimate(n, kept, channels + 4 + 2) + memory.estimate(n, 0, 0)
    memory.check(need, f"compare: two runs of {n} steps keeping every {every}",
                 "raise dt, shorten t_end or keep fewer samples with every")


def check_finite(cmp):
    """Refuse an agreement that is not a number (two finite runs whose difference
    overflows): it is never printed or written as one."""
    with np.errstate(over="ignore", invalid="ignore"):
        errors = {"max_rel_diff": cmp.max_rel_diff, "nrmse": cmp.nrmse}
    for name, value in errors.items():
        if not np.isfinite(value):
            raise ResultError(f"{cmp.full.model}: the {name} of the full model and its "
                              f"equivalent is {value}: the runs reach "
                              f"{np.max(np.abs(cmp.full.position)):.3g} m, beyond what can "
                              "be compared; look at the command, the load and the parameters")
    return cmp
