"""The metrics' table, keys and batch path (issue 17, the mutation run's survivors in
metrics.py, docs/mutation.md): each against a units library or a closed form."""

import math
import re

import numpy as np
import pint
import pytest

import servotwin as st
from servotwin.analysis.metrics import keys, of_batch, of_result, table, unit_of

UREG = pint.UnitRegistry()


@pytest.mark.parametrize("p", [st.EHSA.default(), st.EMA.default(), st.MSD()],
                         ids=["ehsa", "ema", "msd"])
def test_the_table_shows_each_metric_in_the_unit_it_names(p):
    m = of_result(st.simulate(p, st.step(-1e-3), t_end=0.05))
    lines = table({"run": m}, p)
    assert len(lines) > 5
    for line in lines[1:]:
        key, unit, cell = re.fullmatch(r"(\S+) \[([^]]*)\]\s+(\S+)", line).groups()
        si = unit_of(key)
        shown = UREG.Quantity(m[key], "" if si == "-" else si).to(
            "percent" if unit == "%" else unit).magnitude
        assert float(cell) == pytest.approx(shown, rel=1e-4, abs=1e-9)


@pytest.mark.parametrize("p", [st.EHSA.default(), st.EMA.default(), st.MSD()],
                         ids=["ehsa", "ema", "msd"])
def test_keys_are_what_of_result_gives_each_limited_signal_included(p):
    m = of_result(st.simulate(p, st.step(1e-3), t_end=0.01))
    assert keys(p) == list(m)
    limited = {"ehsa": {"XS", "Cor", "PJ", "XJ"}, "ema": {"U", "I", "XJ"}, "msd": set()}
    assert {k[5:] for k in m if k.startswith("peak_") and "rate" not in k} == limited[p.MODEL]


def _second_order(zeta, wn=500.0, M=200.0):
    return st.MSD(M=M, Kass=0.0, Krel=M * wn**2, Cass=2 * zeta * wn * M)


def test_batch_metrics_are_each_runs_second_order_ones():
    zetas = np.array([0.2, 0.4, 0.6])
    vary = {"Cass": 2 * zetas * 500.0 * 200.0}
    out = of_batch(_second_order(0.2), vary, st.step(-1e-3), None, 0.2, 1e-5,
                   ["overshoot", "final"])
    overshoot = np.exp(-math.pi * zetas / np.sqrt(1 - zetas**2))
    assert out["overshoot"][1] == pytest.approx(overshoot, rel=0.01)
    assert out["final"][1] == pytest.approx(-1e-3, rel=1e-6)


@pytest.mark.parametrize("fr", [2e4, -2e4])
def test_batch_metrics_of_a_load_alone_settle_at_minus_fr_over_the_stiffness(fr):
    krel = np.array([1e7, 5e7])
    out = of_batch(_second_order(0.5), {"Krel": krel}, None, st.step(fr), 0.2, 1e-5,
                   ["final", "steady_state_error"])
    assert out["final"][1] == pytest.approx(-fr / krel, rel=1e-6)
    assert out["steady_state_error"][1] == pytest.approx(fr / krel, rel=1e-6)
