"""`servotwin paper`: the paper's four cases on each full model and its equivalent.

Writes, for each model and case, a figure and a CSV of both runs, then summary.md and
summary.json (the agreement table).
"""

import math
import os
import tomllib
from dataclasses import dataclass
from importlib import resources

from ..base.files import atomic_folder, json_text, write_table, write_text
from ..errors import OutputFileError
from ..params import EHSA, EMA
from .compare import compare

MODELS = {"ehsa": EHSA, "ema": EMA}
FIGURE_FORMATS = ("png", "svg", "pdf")


@dataclass(frozen=True)
class Case:
    name: str
    title: str
    figures: str
    command: str | None
    load: str | None
    t_end: float
    changes: dict

    def params(self, model):
        return MODELS[model].default().replace(**self.changes.get(model, {}))

    def run(self, model, dt=None):
        extra = {} if dt is None else {"dt": dt}
        return compare(self.params(model), self.command, self.load, self.t_end, **extra)


def cases():
    """The four cases, in the paper's order."""
    text = resources.files("servotwin").joinpath("data/cases.toml").read_text()
    return [Case(name, c["title"], c["figures"], c.get("command"), c.get("load"),
                 c["t_end"], c.get("set", {}))
            for name, c in tomllib.loads(text).items()]


def run(out, fmt="png", models=tuple(MODELS), progress=None):
    """Run every case on every model, write the files into `out`; return the rows."""
    if fmt not in FIGURE_FORMATS:
        raise OutputFileError(f"fmt {fmt!r} is not allowed; use one of "
                              f"{', '.join(FIGURE_FORMATS)}")
    jobs = [(model, case) for model in models for case in cases()]
    rows = []
    # Whole or not at all: an error or an interrupt leaves no figure without its CSV.
    with atomic_folder(out) as folder:
        for model, case in (progress(jobs) if progress else jobs):
            cmp = case.run(model)
            stem = os.path.join(folder, f"{model}_{case.name}")
            cmp.plot(f"{stem}.{fmt}", title=f"{model.upper()}: {case.title}\n(paper figs. "
                                            f"{case.figures})")
            write_table(cmp.to_pandas(), f"{stem}.csv")
            rows.append({"model": model, "case": case.name, **cmp.summary()})
        write_text(json_text({"cases": rows}) + "\n", os.path.join(folder, "summary.json"))
        write_text(table(rows), os.path.join(folder, "summary.md"))
    return rows


def table(rows):
    """The agreement table in Markdown."""
    head = ("| model | case | Krel [N/m] | Cass [N·s/m] | Kass [N/m] | ζ | ωn [rad/s] | "
            "final full [mm] | final equivalent [mm] | max rel diff | NRMSE | limits reached |")
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        lines.append(
            f"| {r['model']} | {r['case']} | {r['Krel']:.4g} | {r['Cass']:.6g} | "
            f"{r['Kass']:.4g} | {r['zeta']:.3f} | {r['wn']:.1f} | {r['final_full'] * 1e3:.5f} | "
            f"{r['final_equivalent'] * 1e3:.5f} | {r['max_rel_diff']:.3%} | {r['nrmse']:.3%} | "
            f"{', '.join(r['limits_reached']) or 'none'} |")
    return "\n".join(lines) + "\n\n" + metrics_table(rows)


# (column head, metric key, scale to the shown unit); "full / equivalent" in each cell.
METRIC_COLUMNS = (("rise time [ms]", "rise_time", 1e3),
                  ("settling 2 % [ms]", "settling_time_2", 1e3),
                  ("overshoot [%]", "overshoot", 1e2),
                  ("ramp lag [ms]", "ramp_lag_time", 1e3),
                  ("peak rate [mm/s]", "peak_rate", 1e3))


def metrics_table(rows):
    """The response metrics of both models, full / equivalent, and the full model's
    peak use of its limits, in Markdown ('-' where a metric does not apply)."""
    head = "| model | case | " + " | ".join(c[0] for c in METRIC_COLUMNS) + " | peak limit use |"
    lines = [head, "|" + "---|" * (len(METRIC_COLUMNS) + 3)]
    for r in rows:
        full, eq = r["metrics_full"], r["metrics_equivalent"]
        cells = [f"{_num(full[k], s)} / {_num(eq[k], s)}" for _, k, s in METRIC_COLUMNS]
        lines.append(f"| {r['model']} | {r['case']} | " + " | ".join(cells)
                     + f" | {_limit_use(full)} |")
    return "\n".join(lines) + "\n"


def _num(value, scale):
    return "-" if value is None or not math.isfinite(value) else f"{value * scale:.4g}"


def _limit_use(metrics):
    """The signal nearest its limit, as 'XS 89 %'."""
    uses = {k[:-4]: v for k, v in metrics.items() if k.endswith("_use") and k != "peak_rate_use"}
    if not uses:
        return "-"
    name = max(uses, key=uses.get)
    return f"{name} {uses[name]:.0%}"
