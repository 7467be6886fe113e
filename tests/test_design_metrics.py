"""Design-study metrics: every key of metrics.of_result is a sweep --metric, and compare
prints its metrics table in display units."""

import math

import numpy as np
import pytest

import servotwin as st
from servotwin import sweep
from servotwin.analysis import metrics
from servotwin.cli.commands import main


def test_every_of_result_key_is_a_sweep_metric(capsys):
    for model in ("ehsa", "ema", "msd"):
        p = {"ehsa": st.EHSA, "ema": st.EMA, "msd": st.MSD}[model].default()
        r = st.simulate(p, "step:0.1mm", t_end=0.01)
        assert list(st.metrics_of(r)) == metrics.keys(p)
    for name in metrics.keys(st.EHSA.default()):
        assert main(["sweep", "ehsa", "--vary", "GAP=5e3 mA/m,1e4 mA/m", "--command",
                     "step:0.1mm", "--t-end", "0.01", "--metric", name]) == 0
        assert capsys.readouterr().out.splitlines()[1].startswith(f"{name}: ")


def test_rise_time_of_a_first_order_loop():
    """GAP = 1e3 mA/m: Krel = 5e6 N/m against Cass = 320050 N·s/m and M = 200 kg, a
    first-order loop at its slow pole s1 (the fast one is 100 times faster): the 10-90 %
    rise time is ln(9)/|s1|, the peak rate step·|s1| at the start of the slow decay."""
    p = st.EHSA.default()
    gaps = np.array([1.0, 2.0])  # [A/m] = 1e3, 2e3 mA/m
    ds = sweep.run(p, {"GAP": gaps}, "step:0.1mm", t_end=0.6, extra=("rise_time",
                                                                      "peak_rate"))
    for gap, rise in zip(gaps, ds["rise_time"].values):
        m = st.equivalent(p.replace(GAP=gap)).msd
        slow = min(abs(np.roots([m.M, m.Cass, m.Krel])))
        assert rise == pytest.approx(math.log(9) / slow, rel=0.01)
    assert ds["rise_time"].attrs["units"] == "s"


def test_compare_prints_its_metrics_in_mm(capsys):
    assert main(["compare", "ehsa", "--command", "step:0.9mm"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("final XJ 0.89")
    assert " mm (full)" in out
    for row in ("rise_time [ms]", "settling_time_2 [ms]", "overshoot [%]", "peak_XS [mm]",
                "peak_PJ [MPa]", "peak_Cor [mA]"):
        assert row in out
    rise = next(line for line in out.splitlines() if line.startswith("rise_time")).split()
    # The paper's step: zeta = 1.6, wn = 500 rad/s; its rise time is a few ms.
    assert 1.0 < float(rise[2]) < 20.0 and float(rise[3]) == pytest.approx(float(rise[2]),
                                                                            rel=0.05)
