"""Figures in the manner of the paper's: time histories in mm, mm/s, mA and MPa, each
signal on an axis of its own scale, legends beside the data, titles that name the
actuator and the scenario, tick labels in engineering notation in display units.

The backend is the user's: a notebook's inline one, a desktop window, or Agg, which
matplotlib falls back to with no display. The command line, which only writes files,
runs on Agg unless MPLBACKEND names another (cli.commands.main)."""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import EngFormatter, FuncFormatter, NullFormatter

from .files import atomic_path

# How each SI unit is shown: (factor, label)
SHOWN = {"m": (1e3, "mm"), "m/s": (1e3, "mm/s"), "A": (1e3, "mA"), "Pa": (1e-6, "MPa"),
         "N": (1e-3, "kN"), "V": (1.0, "V"), "rad/s": (1.0, "rad/s")}


# A motor current is tens of amperes, a servovalve current tens of milliamperes.
SHOWN_CHANNEL = {"I": (1.0, "A")}
# Units whose parameters are usually small: shown scaled when every value is below 1
SMALL = {"s": (1e3, "ms"), "H": (1e3, "mH"), "m": (1e3, "mm")}
SCALE_SHARE = 5.0  # signals of one unit share a panel when their peaks are within this


def _shown(unit, name=None):
    return SHOWN_CHANNEL.get(name) or SHOWN.get(unit, (1.0, unit))


def plain(value, _=None):
    """A tick or colour-bar label as a plain number: 0.5, 20, 3000 (no 10^x)."""
    return f"{value:.6g}" if abs(value) < 1e6 else f"{value:,.0f}"


_ENG = EngFormatter(sep="")


def tick(value, _=None):
    """A tick label in the axis's display unit: a plain number from 0.001 to 10,000
    (0.05, 2, 350), engineering notation beyond (20k, 1.5M; 500µ)."""
    if value == 0 or 1e-3 <= abs(value) < 1e4:
        return f"{value:.6g}"
    return _ENG.format_data(value)


def engineering(ax, which="both"):
    """Tick labels by `tick` on the x and/or y axis of `ax`, minor ones hidden on a log
    axis so that labels never overlap."""
    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y")):
        if which not in ("both", name):
            continue
        axis.set_major_formatter(FuncFormatter(tick))
        if axis.get_scale() == "log":
            axis.set_minor_formatter(NullFormatter())


def hz_axis(ax):
    """Plain-number labels on a log frequency axis (0.5, 1, 10, 100, 1000)."""
    ax.xaxis.set_major_formatter(FuncFormatter(plain))
    ax.xaxis.set_minor_formatter(NullFormatter())


def plain_colorbar(bar):
    """A colour bar labelled in plain numbers (9.2, not 9.2×10⁰), minor labels off; a
    log bar that spans less than two decades gets ticks at 1, 2 and 5 of each."""
    from matplotlib.colors import LogNorm
    from matplotlib.ticker import LogLocator

    norm = bar.mappable.norm
    if isinstance(norm, LogNorm) and norm.vmax / norm.vmin < 100:
        bar.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    bar.ax.yaxis.set_major_formatter(FuncFormatter(plain))
    bar.ax.yaxis.set_minor_formatter(NullFormatter())


def groups(result, names):
    """Panels of channels: one unit per panel, and within a unit only signals whose
    peaks are within SCALE_SHARE of each other (a 0.2 mm spool is not drawn in a 10 mm
    position panel)."""
    out = []
    for name in names:
        unit = result.units[name]
        peak = float(np.max(np.abs(result.channels[name])))
        if peak == 0 and name in ("FR", "F", "ComC", "y") and len(names) > 1:
            continue  # an input that is off: no panel of zeros
        peak = peak or 1e-300
        for group in out:
            if group["unit"] == unit and group["name"] == _shown(unit, name)[1] \
                    and 1 / SCALE_SHARE <= peak / group["peak"] <= SCALE_SHARE:
                group["names"].append(name)
                break
        else:
            out.append({"unit": unit, "name": _shown(unit, name)[1], "peak": peak,
                        "names": [name]})
    return [g["names"] for g in out]


def scenario_text(result):
    """The scenario in words from the run's inputs: the command's and the load's peak."""
    cmd = result["ComC" if "ComC" in result.channels else "y"]
    load = result["FR" if "FR" in result.channels else "F"]
    parts = [f"command to {plain(float(cmd[np.argmax(np.abs(cmd))]) * 1e3)} mm"
             if np.any(cmd != 0) else "no command"]
    if np.any(load != 0):
        parts.append(f"load {plain(float(load[np.argmax(np.abs(load))]) * 1e-3)} kN")
    return ", ".join(parts) + f", {plain(result.t[-1] * 1e3)} ms"


def plot_result(result, path=None, channels=None, title=None):
    """One panel per unit and scale (see groups), every channel of it on it."""
    panels = groups(result, channels or list(result.channels))
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False,
                             figsize=(8, 1.7 * len(panels) + 1.0))
    for ax, group in zip(axes[:, 0], panels):
        factor, label = _shown(result.units[group[0]], group[0])
        for name in group:
            ax.plot(result.t * 1e3, result.channels[name] * factor, label=name)
        ax.set_ylabel(f"{', '.join(group)} [{label}]")
        _side_legend(ax)
    _time_axis(axes[-1, 0])
    fig.suptitle(title or f"{result.model.upper()} response: {scenario_text(result)}",
                 fontsize=10)
    return finish(fig, path)


def plot_comparison(cmp, path=None, title=None, panels=None):
    """XJ of both models with ComC; then Err, XS, PJ (EHSA) or U, I (EMA) and DXJ of the
    full model (or the full model's `panels`), each on its own axis, as the paper's
    figures show them."""
    full, eq = cmp.full, cmp.equivalent
    t = full.t * 1e3
    panels = panels or [name for name in ("Err", "Cor", "XS", "PJ", "U", "I", "DXJ")
                        if name in full.channels]
    fig, axes = plt.subplots(1 + len(panels), 1, sharex=True,
                             figsize=(8, 1.45 * len(panels) + 2.6))
    ax = axes[0]
    ax.plot(t, full.channels["ComC"] * 1e3, "k:", lw=1, label="ComC")
    ax.plot(t, full.position * 1e3, lw=2, label=f"XJ ({full.model.upper()} full)")
    ax.plot(t, eq.position * 1e3, "--", lw=1.5, label="x (equivalent MSD)")
    ax.set_ylabel("position [mm]")
    _side_legend(ax)
    ax.set_title(f"max|XJ - x| / max|x| = {cmp.max_rel_diff:.2%}", fontsize=9)
    for ax, name in zip(axes[1:], panels):
        factor, label = _shown(full.units[name], name)
        ax.plot(t, full.channels[name] * factor, lw=1.2, label=name)
        if name == "DXJ":
            ax.plot(t, eq.channels["v"] * factor, "--", lw=1, label="v (MSD)")
        ax.set_ylabel(f"{name} [{label}]")
        _side_legend(ax)
    _time_axis(axes[-1])
    fig.suptitle(title or f"{full.model.upper()} against its equivalent mass-spring-damper: "
                 f"{scenario_text(full)}", fontsize=10)
    return finish(fig, path)


def _side_legend(ax):
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def _time_axis(ax):
    ax.set_xlabel("t [ms]")
    ax.xaxis.set_major_formatter(FuncFormatter(plain))


def heatmap(ax, fig, xs, ys, values, xlabel, ylabel, label, log=(False, False), norm=None):
    """A heat map of values[j, i] at (xs[i], ys[j]) in display units, engineering tick
    labels on log axes, a plain-number colour bar labelled `label`."""
    mesh = ax.pcolormesh(xs, ys, values, shading="nearest", cmap="viridis", norm=norm)
    bar = fig.colorbar(mesh, ax=ax, label=label)
    plain_colorbar(bar)
    ax.set_xscale("log" if log[0] else "linear")
    ax.set_yscale("log" if log[1] else "linear")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    engineering(ax)
    return mesh


def display(cls, name, values):
    """(values in the display unit of parameter `name` of the set class `cls`, that
    unit); SI and its unit when `name` is not a parameter."""
    from ..errors import ParameterError
    from .units import from_si

    try:
        spec = cls.spec(name)
    except ParameterError:  # a scenario axis or a coordinate that is no parameter
        return np.asarray(values, float), ""
    values = np.asarray(values, float)
    if not spec.display or spec.display == spec.unit:
        factor, unit = SMALL.get(spec.unit, (1.0, spec.unit))
        return (values * factor, unit) if np.max(np.abs(values)) < 1 else (values, spec.unit)
    return np.array([from_si(v, spec.unit, spec.display) for v in values]), spec.display


def finish(fig, path, layout=True):
    """Lay out `fig`; with a path, write it whole or not at all and close it."""
    if layout:
        fig.tight_layout()
    if path is None:
        return fig
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format=str(path).rsplit(".", 1)[-1])
    plt.close(fig)
    return path


__all__ = ["display", "engineering", "finish", "groups", "heatmap", "hz_axis", "plain",
           "plain_colorbar", "plot_comparison", "plot_result", "plt", "tick"]
