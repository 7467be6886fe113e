"""The figures show what they say: their axes, labels and units, and the data plotted,
read back from the matplotlib lines and checked against the run and against physics
(the step settles at its command in mm; the MSD's Bode curve is its transfer function)."""

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest

import servotwin as st
from servotwin.analysis.compare import compare
from servotwin.analysis.freqresp import analyse, plot_bode

# The units the figures promise (plots.py's docstring): the test's own table.
SHOWN = {"m": (1e3, "mm"), "m/s": (1e3, "mm/s"), "A": (1e3, "mA"), "Pa": (1e-6, "MPa"),
         "N": (1e-3, "kN")}


def _lines(ax):
    return {line.get_label(): line for line in ax.get_lines()}


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_result_figure_shows_each_channel_in_its_unit_on_a_panel_of_that_unit():
    r = st.simulate(st.EHSA.default(), "step:-0.9mm", "step:2kN@0.02")
    fig = r.plot()
    axes = fig.axes
    assert axes[-1].get_xlabel() == "t [ms]"
    assert fig._suptitle.get_text().startswith("EHSA response")
    units = []
    for ax in axes:
        names, _, shown = ax.get_ylabel().rpartition(" [")
        (unit,) = {u for u, (_, text) in SHOWN.items() if text + "]" == shown}
        assert names.split(", ") == list(_lines(ax))  # the label names what is drawn
        units.append(unit)
    plotted = {}
    for ax, unit in zip(axes, units):
        factor = SHOWN[unit][0]
        for name, line in _lines(ax).items():
            assert r.units[name] == unit
            assert np.array_equal(line.get_xdata(), r.t * 1e3)
            assert np.allclose(line.get_ydata(), r[name] * factor, rtol=1e-12, atol=0)
            plotted[name] = line.get_ydata()
    assert set(plotted) == set(r.channels)
    # the position panel ends near the command, -0.9 mm less the load's 2 kN/Krel
    assert plotted["XJ"][-1] == pytest.approx(-0.9 - 2000.0 / 5e7 * 1e3, rel=1e-3)
    assert plotted["Cor"].min() >= -10.0 - 1e-9  # mA, within CorM


def test_ema_result_figure_shows_the_motor_current_in_amperes():
    r = st.simulate(st.EMA.default(), "step:0.9mm", t_end=0.01)
    fig = r.plot(channels=["I", "U", "XJ"])
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["I [A]", "U [V]", "XJ [mm]"]
    current = _lines(fig.axes[0])["I"]
    assert np.allclose(current.get_ydata(), r["I"], rtol=1e-12, atol=0)


def test_comparison_figure_plots_both_models_and_the_command():
    cmp = compare(st.EHSA.default(), "step:0.9mm", t_end=0.02)
    fig = cmp.plot()
    top = _lines(fig.axes[0])
    assert set(top) == {"ComC", "XJ (EHSA full)", "x (equivalent MSD)"}
    t = cmp.full.t * 1e3
    assert np.array_equal(top["XJ (EHSA full)"].get_xdata(), t)
    assert np.allclose(top["ComC"].get_ydata(), 0.9)
    assert np.allclose(top["XJ (EHSA full)"].get_ydata(), cmp.full["XJ"] * 1e3, rtol=1e-12)
    assert np.allclose(top["x (equivalent MSD)"].get_ydata(), cmp.equivalent["x"] * 1e3,
                       rtol=1e-12)
    assert fig.axes[0].get_ylabel() == "position [mm]"
    assert f"{cmp.max_rel_diff:.2%}" in fig.axes[0].get_title()
    assert [ax.get_ylabel() for ax in fig.axes[1:]] == ["Err [mm]", "Cor [mA]", "XS [mm]",
                                                        "PJ [MPa]", "DXJ [mm/s]"]
    rate = _lines(fig.axes[-1])
    assert np.allclose(rate["v (MSD)"].get_ydata(), cmp.equivalent["v"] * 1e3, rtol=1e-12)
    assert fig.axes[-1].get_xlabel() == "t [ms]"


def test_bode_figure_plots_the_msd_transfer_function():
    # G(jw) = (Krel + Crel jw) / (Kass + Krel - M w² + (Cass + Crel) jw), in dB and
    # degrees against w/2π on a log axis.
    p = st.MSD(Kass=2e8, Krel=5e8, Crel=1e4)
    w = np.geomspace(10.0, 1e5, 50)
    fig = plot_bode(analyse(p, w=w))
    mag, pha = fig.axes[:2]
    assert mag.get_xscale() == "log" and pha.get_xscale() == "log"
    assert mag.get_ylabel() == "XJ/ComC [dB]" and pha.get_ylabel() == "phase [deg]"
    assert pha.get_xlabel() == "frequency [Hz]"
    (gain,) = [line for line in mag.get_lines() if line.get_label().startswith("MSD")]
    (phase,) = [line for line in pha.get_lines() if len(line.get_xdata()) == len(w)]
    s = 1j * w
    g = (p.Krel + p.Crel * s) / (p.M * s**2 + (p.Cass + p.Crel) * s + p.Kass + p.Krel)
    assert np.allclose(gain.get_xdata(), w / (2 * math.pi), rtol=1e-12)
    assert np.allclose(gain.get_ydata(), 20 * np.log10(np.abs(g)), rtol=0, atol=1e-9)
    assert np.allclose(phase.get_ydata(), np.degrees(np.unwrap(np.angle(g))), rtol=0,
                       atol=1e-7)
    # the static gain Krel/(Kass + Krel) is the low-frequency end of the curve
    assert gain.get_ydata()[0] == pytest.approx(20 * math.log10(5 / 7), abs=1e-3)
