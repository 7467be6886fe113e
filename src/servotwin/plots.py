"""Figures in the manner of the paper's: time histories in mm, mm/s, mA and MPa."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from .files import atomic_path

# How each SI unit is shown: (factor, label)
SHOWN = {"m": (1e3, "mm"), "m/s": (1e3, "mm/s"), "A": (1e3, "mA"), "Pa": (1e-6, "MPa"),
         "N": (1e-3, "kN"), "V": (1.0, "V"), "rad/s": (1.0, "rad/s")}


# A motor current is tens of amperes, a servovalve current tens of milliamperes.
SHOWN_CHANNEL = {"I": (1.0, "A")}


def _shown(unit, name=None):
    return SHOWN_CHANNEL.get(name) or SHOWN.get(unit, (1.0, unit))


def plot_result(result, path=None, channels=None):
    """One panel per unit: every channel of that unit on it."""
    names = channels or list(result.channels)
    by_unit = {}
    for name in names:
        by_unit.setdefault(result.units[name], []).append(name)
    fig, axes = plt.subplots(len(by_unit), 1, sharex=True, squeeze=False,
                             figsize=(7, 1.9 * len(by_unit) + 0.8))
    for ax, (unit, group) in zip(axes[:, 0], by_unit.items()):
        factor, label = _shown(unit, group[0])
        for name in group:
            ax.plot(result.t * 1e3, result.channels[name] * factor, label=name)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel("t [ms]")
    fig.suptitle(f"{result.model.upper()} response")
    return finish(fig, path)


def plot_comparison(cmp, path=None, title=None):
    """XJ of both models with ComC; then Err, XS and DXJ of the full model
    (or the EMA's current and rate), as the paper's figures show them."""
    full, eq = cmp.full, cmp.equivalent
    t = full.t * 1e3
    panels = [name for name in ("Err", "XS", "I", "DXJ") if name in full.channels]
    fig, axes = plt.subplots(1 + len(panels), 1, sharex=True, figsize=(7, 2.0 * len(panels) + 3))
    ax = axes[0]
    ax.plot(t, full.channels["ComC"] * 1e3, "k:", lw=1, label="ComC")
    ax.plot(t, full.position * 1e3, lw=2, label=f"XJ ({full.model.upper()} full)")
    ax.plot(t, eq.position * 1e3, "--", lw=1.5, label="x (equivalent MSD)")
    ax.set_ylabel("mm")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"max|XJ - x| / max|x| = {cmp.max_rel_diff:.2%}", fontsize=9)
    for ax, name in zip(axes[1:], panels):
        factor, label = _shown(full.units[name], name)
        ax.plot(t, full.channels[name] * factor, lw=1.2, label=name)
        if name == "DXJ":
            ax.plot(t, eq.channels["v"] * factor, "--", lw=1, label="v (MSD)")
        ax.set_ylabel(f"{name} [{label}]")
        ax.legend(loc="best", fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [ms]")
    fig.suptitle(title or f"{full.model.upper()} against its equivalent mass-spring-damper",
                 fontsize=11)
    return finish(fig, path)


def finish(fig, path):
    """Lay out `fig`; with a path, write it whole or not at all and close it."""
    fig.tight_layout()
    if path is None:
        return fig
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format=str(path).rsplit(".", 1)[-1])
    plt.close(fig)
    return path
