"""The paper's four cases (DESIGN §3) on the EMA: against its equivalent, against the
adaptive reference, and through `servotwin paper`."""

import json

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis import paper
from servotwin.reference import ema as reference

CASES = {case.name: case for case in paper.cases()}
# The default EMA's equivalent is the default EHSA's, and its electrical lag L/R equals
# the servovalve's TSV: the same agreement as the EHSA's is expected, the stiff case
# (ζ = 0.43, crossover 1562 rad/s) the loosest.
AGREEMENT = {"step": 0.01, "load": 0.01, "ramp": 0.01, "stiff": 0.05}


@pytest.mark.parametrize("name", CASES)
def test_ideal_ema_reproduces_the_msd(name):
    case = CASES[name]
    p = case.params("ema").ideal()
    full = st.simulate(p, case.command, case.load, case.t_end)
    msd = st.simulate(st.equivalent(p).msd, case.command, case.load, case.t_end)
    peak = np.max(np.abs(msd.position))
    assert np.max(np.abs(full.position - msd.position)) <= 1e-6 * peak


@pytest.mark.parametrize("name", CASES)
def test_default_ema_agrees_with_its_equivalent(name):
    cmp = CASES[name].run("ema")
    assert cmp.max_rel_diff <= AGREEMENT[name]
    # The defaults reach no limit in the paper's cases, so the equivalence holds.
    assert cmp.full.limits_reached == []
    assert np.max(np.abs(cmp.full["U"])) < cmp.full.params.VSAT
    assert np.max(np.abs(cmp.full["I"])) < cmp.full.params.ISAT


@pytest.mark.parametrize("name", CASES)
def test_kernel_at_the_default_step_matches_the_adaptive_reference(name):
    case = CASES[name]
    p = case.params("ema")
    t, XJ, DXJ = reference.solve(p, case.command, case.load, t_end=case.t_end)
    r = st.simulate(p, case.command, case.load, case.t_end)
    rows = np.round(t / 1e-5).astype(int)
    assert np.max(np.abs(r["XJ"][rows] - XJ)) <= 1e-4 * np.max(np.abs(XJ))
    assert np.max(np.abs(r["DXJ"][rows] - DXJ)) <= 1e-4 * np.max(np.abs(DXJ))


def test_paper_writes_the_ema_rows(tmp_path):
    rows = paper.run(tmp_path, models=("ema",))
    assert [r["case"] for r in rows] == list(CASES)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {r["model"] for r in summary["cases"]} == {"ema"}
    for name in CASES:
        assert (tmp_path / f"ema_{name}.png").stat().st_size > 0
        frame = (tmp_path / f"ema_{name}.csv").read_text().splitlines()[0].split(",")
        assert {"t", "ComC", "U", "I", "XJ", "DXJ", "x_eq"} <= set(frame)
    assert "| ema | stiff |" in (tmp_path / "summary.md").read_text()
