"""The compiled EHSA against an independent adaptive solve, and against the MSD."""

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis.paper import cases
from servotwin.reference import ehsa as reference

CASES = {c.name: c for c in cases()}


def _peak_error(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


@pytest.mark.parametrize("name", CASES)
def test_default_dt_matches_adaptive_reference(name):
    case = CASES[name]
    p = case.params("ehsa")
    r = st.simulate(p, case.command, case.load, case.t_end)
    _, xj, _ = reference.solve(p, case.command, case.load, r.t[::10], case.t_end, rtol=1e-10)
    assert _peak_error(r["XJ"][::10], xj) <= 1e-4


VARIANTS = {
    "second-order valve": {"valve_order": 2, "WSV": 1e4, "ZSV": 0.5},
    "compressible with leakage": {"compressible": True, "CLK": 2e-12},
    "spool and current limits reached": {"GAP": "1e5 mA/m"},
    "karnopp friction": {"friction": "karnopp", "FSJ": 500.0, "FDJ": 400.0, "DV": 1e-4},
}


@pytest.mark.parametrize("name", VARIANTS)
def test_options_match_adaptive_reference(name):
    p = st.EHSA.default().replace(**VARIANTS[name])
    command = st.step(2e-3) if "limits" in name else st.step(9e-4)
    r = st.simulate(p, command, t_end=0.03)
    _, xj, _ = reference.solve(p, command, None, r.t[::10], 0.03, rtol=1e-10)
    assert _peak_error(r["XJ"][::10], xj) <= 1e-3


@pytest.mark.parametrize("name", CASES)
def test_ideal_mode_is_the_msd(name):
    case = CASES[name]
    p = case.params("ehsa").ideal()
    full = st.simulate(p, case.command, case.load, case.t_end)
    msd = st.simulate(st.equivalent(p).msd, case.command, case.load, case.t_end)
    assert _peak_error(full["XJ"], msd["x"]) <= 1e-6


@pytest.mark.parametrize("name,bound", [("step", 0.01), ("load", 0.01), ("ramp", 0.01),
                                        ("stiff", 0.05)])
def test_default_ehsa_agrees_with_its_equivalent(name, bound):
    cmp = CASES[name].run("ehsa")
    assert cmp.max_rel_diff <= bound
    assert cmp.full.limits_reached == []


def test_reference_refuses_a_run_that_reaches_a_stop():
    # It has no ideal stops: reaching one must not give a wrong reference.
    p = st.EHSA.default().replace(XJM=1e-3)
    with pytest.raises(st.ParameterError, match="stop"):
        reference.solve(p, st.step(5e-3), None, None, 0.02, rtol=1e-8)
