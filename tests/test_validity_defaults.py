"""Validity maps sized to the actuator: the axes of the parameters that act, spanning
the set's own values, runs long enough to settle, the design point and the limits."""

import json
import math

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis import validity
from servotwin.cli.commands import main
from servotwin.params import EMA


def aileron(**changes):
    """The examples' aileron EHSA: 100 Hz second-order valve, 5 Hz loop, ±40 mm."""
    return st.EHSA.default().replace(
        GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7,
        XSM=0.38e-3, GQ=2.866, GP=5.45e10, PSR=207e5, compressible=True, BE=1.5e9,
        VJ=150e-6, AJ=30e-4, MJ=150.0, CJ=50.0, XJM=0.04).replace(**changes)


def aileron_ema():
    """The examples' aileron EMA: L = 3.5 mH, 1.2 ohm, 5 mm/rev over 4:1, 270 V, 20 A."""
    return EMA.default().replace(GAP=6e4, R=1.2, L=3.5e-3, KE=40 * 60 / (2 * math.pi * 1e3),
                                 GM=0.62, ISAT=20.0, JM=2.2e-4, TG=5e-3 / (2 * math.pi * 4),
                                 MJ=150.0, CJ=50.0, XJM=0.04)


def spans(ax, value):
    return ax.values[0] < value < ax.values[-1]


def test_second_order_valve_maps_wsv_over_its_value():
    p = aileron()
    x, y = validity.default_axes(p, 5)
    assert (x.name, y.name) == ("amplitude", "WSV") and spans(y, p.WSV)
    assert spans(x, validity.design_step(p)) and x.values[-1] <= p.XJM


def test_first_order_valve_maps_tsv_and_an_ema_maps_l_over_its_value():
    p = aileron(valve_order=1, TSV=2.2e-3)
    assert validity.default_axes(p, 5)[1].name == "TSV"
    assert spans(validity.default_axes(p, 5)[1], p.TSV)
    q = aileron_ema()
    x, y = validity.default_axes(q, 5)
    assert (x.name, y.name) == ("amplitude", "L") and spans(y, 3.5e-3)


def test_orifice_law_maps_the_load_as_share_of_stall():
    p = aileron(valve_law="orifice")
    x, _ = validity.default_axes(p, 5)
    assert x.name == "load_share" and x.values[0] == 0 and x.values[-1] > 1
    _, drive, _ = validity.point(p, x, validity.default_axes(p, 5)[1], 0.5, p.WSV)
    assert drive["load"] == pytest.approx(0.5 * p.AJ * p.PSR)
    assert drive["amplitude"] == pytest.approx(validity.design_step(p))


def test_run_length_lets_the_slow_loop_settle():
    """The 5 Hz loop (crossover Krel/Cass = 31 rad/s) needs about 4/31 s to settle to
    2 %: the map's runs last longer; the paper's fast servo keeps its 0.05 s."""
    p = aileron()
    m = st.equivalent(p).msd
    assert validity.run_length(p) > 4 * m.Cass / m.Krel
    assert validity.run_length(st.EHSA.default()) == 0.05
    r = st.simulate(p, st.step(1e-3), t_end=validity.run_length(p))
    assert r.position[-1] == pytest.approx(1e-3, rel=0.001)


def test_map_marks_the_design_point_and_names_the_limits(tmp_path, capsys):
    """The default map of the aileron: the current limit is reached past CorM/GAP =
    11.6 mm, which the JSON's limit grid shows; the design point is the set's WSV and
    its design step."""
    path = tmp_path / "aileron.toml"
    path.write_text(aileron().to_toml())
    out = tmp_path / "map"
    assert main(["validity", "ehsa", "--params", str(path), "--n", "4", "--out", str(out),
                 "--json", "--t-end", "0.2"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["t_end"] == 0.2 and d["y"]["name"] == "WSV"
    assert d["design_point"] == {"amplitude": pytest.approx(8e-4), "WSV": 628.0}
    amps = np.array(d["x"]["values"])
    current = np.array(d["limits_reached"]["current"])
    assert np.all(current[:, amps > 1.2 * 0.01 / 0.865]) and not current[:, amps < 0.01].any()
    assert set(d["boundary"]) == {"1%", "5%"}
    assert (out / "validity.png").stat().st_size > 10_000


def test_an_unstable_corner_is_named():
    """A 100 Hz valve under a 60 Hz loop: the full loop is unstable, the map says so
    instead of refusing the whole map."""
    p = aileron(GAP=0.865 * 12)
    m = validity.validity_map(p, validity.axis(p, "amplitude", 1e-4, 2e-4, 2),
                              validity.axis(p, "WSV", 100.0, 6000.0, 3))
    assert m.unstable[0].all() and not m.unstable[-1].any()
    assert np.isinf(m.error[0]).all()
    assert "unstable" in m.reached() and m.to_dict()["limits_reached"]["unstable"][0] == [True, True]
