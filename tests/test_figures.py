"""Figures fit for a report: signals of different scale on their own axes, the EHSA's
pressure panel, plain-number colour bars, display units and titles that say what ran."""

import pytest

import servotwin as st
from servotwin import sweep
from servotwin.analysis import validity
from servotwin.base import plots
from servotwin.params import EMA


def labels(axis):
    return [t.get_text() for t in axis.get_ticklabels() if t.get_text()]


def aileron():
    return st.EHSA.default().replace(GAP=0.865, GM=1.9, valve_order=2, WSV=628.0, XSM=0.38e-3,
                                     GQ=2.866, GP=5.45e10, PSR=207e5, AJ=30e-4, MJ=150.0,
                                     XJM=0.04)


def test_a_small_spool_trace_gets_its_own_panel():
    """10 mm of surface travel opens the spool by tenths of a millimetre: two panels."""
    r = st.simulate(aileron(), "step:10mm", t_end=0.2)
    panels = plots.groups(r, list(r.channels))
    assert ["XS"] in panels and any("XJ" in g and "ComC" in g for g in panels)
    assert not any("FR" in g for g in panels)  # no load: no panel of zeros
    fig = plots.plot_result(r)
    assert "10 mm" in fig._suptitle.get_text()


@pytest.mark.parametrize("model, panels", [
    (st.EHSA, ["position [mm]", "Err [mm]", "Cor [mA]", "XS [mm]", "PJ [MPa]", "DXJ [mm/s]"]),
    (EMA, ["position [mm]", "Err [mm]", "U [V]", "I [A]", "DXJ [mm/s]"])])
def test_compare_figure_has_the_pressure_panel_and_the_scenario(model, panels):
    cmp = st.compare(model.default(), "step:0.5mm", "step:2kN", t_end=0.02)
    fig = cmp.plot()
    assert [ax.get_ylabel() for ax in fig.axes] == panels
    title = fig._suptitle.get_text()
    assert "0.5 mm" in title and "2 kN" in title


def test_colour_bars_and_ticks_are_plain_numbers():
    p = st.EHSA.default()
    m = validity.validity_map(p, validity.axis(p, "amplitude", 1e-4, 3e-3, 4),
                              validity.axis(p, "TSV", 2e-5, 2e-4, 3))
    fig = m.plot()
    heat, bar = fig.axes[0], fig.axes[1]
    ticks = labels(bar.yaxis) + labels(heat.xaxis) + labels(heat.yaxis)
    assert ticks and not any("10^" in t or "times" in t or "$" in t for t in ticks)
    assert heat.get_xlabel() == "amplitude [mm]" and heat.get_ylabel() == "TSV [ms]"
    assert any(line.get_marker() == "*" for line in heat.lines)  # the design point


def test_sweep_heat_map_in_display_units(tmp_path):
    p = st.EHSA.default()
    axes = {"GAP": sweep.axis("GAP", "1e3 mA/m:1e5 mA/m:log:4", st.EHSA),
            "TSV": sweep.axis("TSV", "1e-5:1e-3:log:3", st.EHSA)}
    ds = sweep.run(p, sweep.grid(axes), "step:0.1mm", t_end=0.01)
    path = tmp_path / "s.png"
    sweep.figure(ds, "max_rel_diff", axes, path, "command step:0.1mm")
    values, unit = plots.display(st.EHSA, "GAP", axes["GAP"])
    assert unit == "mA/m" and values[[0, -1]] == pytest.approx([1e3, 1e5])
    assert plots.tick(1e4) == "10k" and plots.tick(0.05) == "0.05" and plots.tick(350) == "350"
    assert path.stat().st_size > 10_000
