"""The numbers the paper and DESIGN §3 print, from the equivalent and the MSD runs."""

import math

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis.paper import cases

CASES = {c.name: c for c in cases()}


def _msd_run(name, t_end=None):
    case = CASES[name]
    eq = st.equivalent(case.params("ehsa"))
    return eq, st.simulate(eq.msd, case.command, case.load, t_end or case.t_end)


def test_default_coefficients():
    m = st.equivalent(st.EHSA.default()).msd
    assert m.Krel == pytest.approx(5e7, rel=1e-12)
    assert m.Cass == pytest.approx(320050.0, rel=1e-12)
    assert m.Crel == 0.0 and m.Kass == 0.0 and m.M == 200.0


def test_step_case():
    eq, r = _msd_run("step", t_end=0.1)
    assert r["x"][-1] == pytest.approx(9e-4, rel=1e-3)
    assert eq.zeta == pytest.approx(1.60, rel=1e-3)
    full = st.simulate(CASES["step"].params("ehsa"), CASES["step"].command)
    # The spool aims at (GM/KSF)·GAP·ComC = 4.5e-4 m at t = 0; its lag TSV lets the
    # surface move first, so it peaks a little below that, well inside XSM = 5e-4 m.
    assert 0.99 * 4.5e-4 < np.max(full["XS"]) <= 4.5e-4 < full.params.XSM


def test_load_case():
    _, r = _msd_run("load", t_end=0.1)
    assert r["x"][-1] == pytest.approx(-8000.0 / 5e7, rel=1e-3)


def test_ramp_case_lag():
    eq, r = _msd_run("ramp")
    assert eq.msd.Krel == pytest.approx(5e8)
    lag = r["y"][-1] - r["x"][-1]
    assert lag == pytest.approx(6.401e-5, rel=1e-3)


def test_stiff_case():
    eq, r = _msd_run("stiff")
    # the equivalent's own static gain Krel/(Krel + Kass) leaves the residual error
    assert eq.msd.Krel == pytest.approx(5e8, rel=1e-12) and eq.msd.Kass == 2e8
    final = 9e-5 * eq.msd.Krel / (eq.msd.Krel + eq.msd.Kass)
    assert final == pytest.approx(6.4286e-5, rel=1e-4)
    assert r["x"][-1] == pytest.approx(6.4286e-5, rel=1e-3)
    assert eq.zeta == pytest.approx(0.428, rel=1e-3)
    overshoot = (np.max(r["x"]) - final) / final
    zeta = eq.zeta
    assert overshoot == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)),
                                      rel=1e-3)
    assert overshoot == pytest.approx(0.226, abs=1e-3)
