"""Equivalence checks that predict the disagreement: wherever compare finds more than
5 %, a check names the cause; each mechanism's number is the physics it stands for."""

import math

import numpy as np
import pytest

import random_sets
import servotwin as st
from servotwin.analysis import checks
from servotwin.analysis.linear import accurate_dt
from servotwin.params import EMA


def nullgain():
    """The examples' aileron with GP from the null pressure gain: stiff, lightly damped
    oil column (174 Hz)."""
    return st.EHSA.default().replace(
        GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7,
        XSM=0.38e-3, GQ=2.866, GP=1.634e12, PSR=207e5, compressible=True, BE=1.5e9,
        VJ=150e-6, AJ=30e-4, MJ=150.0, CJ=50.0, XJM=0.04)


def flagged(cmp):
    return {c.name: c for c in cmp.causes() if c.flagged}


def test_the_rule_on_random_actuators():
    """40 random actuators and scenarios (random_sets): every one the equivalent misses
    by more than 5 % has a flagged check; the set is broad enough that many do."""
    rng = np.random.default_rng(10)
    over = 0
    for _ in range(40):
        p, command, load, t_end = random_sets.case(rng)
        cmp = st.compare(p, command, load, t_end=t_end, dt=accurate_dt(p))
        if cmp.max_rel_diff > 0.05:
            over += 1
            assert flagged(cmp), (p, command, load, cmp.max_rel_diff)
    assert over >= 10


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_load_step_on_a_lightly_damped_oil_column_names_the_resonance(sign):
    """30 kN on the null-gain aileron rings the oil column: the full model is far off
    its equivalent, and the resonance is named with its frequency near the oil spring
    on the mass, sqrt(2·BE·AJ²/(VJ·MJ)), and its damping ratio well below 0.1."""
    p = nullgain()
    cmp = st.compare(p, load=f"step:{sign * 30e3}", t_end=0.3)
    assert cmp.max_rel_diff > 1.0
    res = flagged(cmp)["resonance"]
    assert res.effect > 1.0 and res.number < 0.1
    wh = math.sqrt(2 * p.BE * p.AJ**2 / (p.VJ * p.MJ))
    hz = float(res.text.split("hydraulic resonance ")[1].split(" Hz")[0])
    assert 2 * math.pi * hz == pytest.approx(wh, rel=0.02)
    assert any("hydraulic resonance" in note for note in cmp.summary()["notes"])


def test_the_linear_core_is_the_equivalent_and_flags_nothing():
    for p in (st.EHSA.default(), EMA.default(), nullgain()):
        q = checks.core(p)
        cmp = st.compare(q, "step:0.1mm", "step:1kN", t_end=0.05, dt=accurate_dt(q))
        assert cmp.max_rel_diff < 1e-3
        assert not flagged(cmp)


def test_orifice_law_share_is_the_load_over_stall():
    """A load of 60 % of stall AJ·PSR on the orifice law: the flow gain falls as
    sqrt(1 - PJ/PSR), the check's number is at least the load's share."""
    p = st.EHSA.default().replace(valve_law="orifice", TSV=0.0)
    stall = p.AJ * p.PSR
    cmp = st.compare(p, "step:1mm", f"step:{-0.6 * stall}", t_end=0.05)
    (orifice,) = [c for c in cmp.causes() if c.name == "orifice"]
    assert orifice.number >= 0.6 - 1e-9
    assert "0.6 of stall" in orifice.text


@pytest.mark.parametrize("amp, named", [(5e-3, True), (1e-5, False)])
def test_limits_are_named_when_the_demand_passes_them(amp, named):
    """The default EHSA passes CorM/GAP = 1 mm linearly: 5 mm saturates the current
    (demand 5x CorM), 0.01 mm does not. With an instant valve the worst demand is the
    blocked pressure at the start, GP·(GM/KSF)·GAP·step against PSR (6.25 PSR at 5 mm)."""
    p = st.EHSA.default().replace(TSV=0.0)
    cmp = st.compare(p, f"step:{-amp}", t_end=0.05)
    (limits,) = [c for c in cmp.causes() if c.name == "limits"]
    assert limits.number == pytest.approx(amp * p.GAP * p.GM / p.KSF * p.GP / p.PSR, rel=0.01)
    assert f"Cor {amp * p.GAP / p.CorM:.3g}" in limits.text
    assert limits.flagged == named


def test_friction_dead_band_is_fsj_over_krel():
    p = st.EHSA.default().replace(TSV=0.0, FSJ=2000.0, FDJ=1500.0)
    cmp = st.compare(p, "step:0.05mm", t_end=0.05)
    (fr,) = [c for c in cmp.causes() if c.name == "friction"]
    krel = st.equivalent(p).msd.Krel
    assert fr.number == pytest.approx(2000.0 / krel / 5e-5, rel=0.02)
    assert fr.flagged


def test_backlash_against_the_motion():
    p = EMA.default().replace(L=0.0, KT=5e7, BL=2e-5)
    cmp = st.compare(p, "step:0.05mm", t_end=0.05, dt=accurate_dt(p))
    names = {c.name for c in cmp.causes()}
    assert {"transmission", "backlash"} <= names
    (bl,) = [c for c in cmp.causes() if c.name == "backlash"]
    assert bl.number == pytest.approx(2e-5 / 5e-5, rel=0.05)
