"""EMA -> mass-spring-damper (DESIGN §2.4, paper eqs. 9-10): coefficients and validity."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.cli.commands import main

P = st.EMA.default()


def test_default_equivalent_is_the_default_ehsas(capsys):
    # The EMA defaults are chosen to give the EHSA's M, Krel and Cass (DESIGN §3).
    assert main(["equivalent", "ema", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["Krel"] == pytest.approx(5e7, rel=1e-9)
    assert out["Cass"] == pytest.approx(320050.0, rel=1e-9)
    assert out["M"] == pytest.approx(200.0, rel=1e-9)
    assert out["Crel"] == 0.0 and out["Kass"] == 0.0
    ehsa = st.equivalent(st.EHSA.default())
    assert out["zeta"] == pytest.approx(ehsa.zeta, rel=1e-9)
    assert out["wn"] == pytest.approx(ehsa.wn, rel=1e-9)


def test_default_back_emf_term_is_most_of_cass():
    # The equivalent's Cass less the back-EMF damping is the passive 50 N*s/m; without
    # the winding's resistance in the loop (KE = 0) only that passive part is left.
    cass = st.equivalent(P).msd.Cass
    assert cass - P.GM * P.KE / (P.R * P.TG**2) == pytest.approx(50.0, rel=1e-9)
    assert st.equivalent(P.replace(KE=0.0)).msd.Cass == pytest.approx(50.0, rel=1e-12)
    assert P.GM * P.KE / (P.R * P.TG**2) == pytest.approx(320000.0, rel=1e-12)


@settings(max_examples=50, deadline=None)
@given(GAP=hs.floats(1e2, 1e6), GAD=hs.floats(0, 1e3), GAS=hs.floats(0, 1e3),
       GM=hs.floats(0.01, 1.0), KE=hs.floats(0.01, 1.0), R=hs.floats(0.05, 5.0),
       MJ=hs.floats(1.0, 500.0), CJ=hs.floats(0, 1e3), CM=hs.floats(0, 1e-2),
       Kaer=hs.floats(0, 1e8))
def test_reduces_to_the_papers_relations_with_no_rotor_and_unit_ratio(GAP, GAD, GAS, GM, KE,
                                                                       R, MJ, CJ, CM, Kaer):
    # JM = 0 and TG = 1 m/rad: the paper's eqs. 9-10, M = MJ, Kass = Kaer, Crel = GAD·GM/R,
    # and the motor's other terms as the voltage loop adds them up: Krel = GAP·GM/R,
    # Cass = CJ + CM + GM·KE/R + GAS·GM/R.
    p = st.EMA(GAP=GAP, GAD=GAD, GAS=GAS, GM=GM, KE=KE, R=R, MJ=MJ, CJ=CJ, CM=CM, Kaer=Kaer,
               JM=0.0, TG=1.0)
    m = st.equivalent(p).msd
    assert m.M == pytest.approx(MJ, rel=1e-12)
    assert m.Kass == Kaer
    assert m.Crel == pytest.approx(GAD * GM / R, rel=1e-12)
    assert m.Krel == pytest.approx(GAP * GM / R, rel=1e-12)
    assert m.Cass == pytest.approx(CJ + CM + GM * KE / R + GAS * GM / R, rel=1e-12)


@pytest.mark.parametrize("changes", [
    {"GAD": 20.0, "GAS": 5.0, "Kaer": 1e7},
    {"KI": 2.0},  # current loop: back-EMF damping GM·KE/((R + KI)·TG²)
    {"KI": 2.0, "GAD": 10.0, "CM": 1e-4, "JM": 3e-5, "TG": 5e-4},
])
def test_ideal_ema_is_its_equivalent(changes):
    # In the linear limit the full model and the equivalent are the same equation: a ramp
    # command and a load step give the same position to integration accuracy. (A step
    # command would give the MSD's damper Crel an impulse the full model's dErr/dt omits.)
    p = P.replace(**changes).ideal()
    eq = st.equivalent(p)
    if "KI" in changes:
        assert eq.msd.Cass == pytest.approx(
            p.CJ + p.CM / p.TG**2 + p.GM * p.KE / ((p.R + p.KI) * p.TG**2)
            + p.GAS * p.GM / (p.R * p.TG), rel=1e-12)
    for command, load in (("ramp:0.02 m/s", None), (None, "step:8 kN")):
        full = st.simulate(p, command, load, t_end=0.05)
        msd = st.simulate(eq.msd, command, load, t_end=0.05)
        peak = np.max(np.abs(msd.position))
        assert np.max(np.abs(full.position - msd.position)) <= 1e-6 * peak


def test_lag_is_the_electrical_time_constant():
    eq = st.equivalent(P)
    assert eq.checks["lag"] == pytest.approx(P.L / P.R)
    assert P.L / P.R <= 5e-5
    assert eq.checks["lag_x_crossover"] == pytest.approx(P.L / P.R * 5e7 / 320050.0)
    assert eq.notes == ()
    slow = st.equivalent(P.replace(L="5 mH"))
    assert any(note.startswith("L/R = 0.01 s") for note in slow.notes)
    loop = st.equivalent(P.replace(L="5 mH", KI=9.5))
    assert loop.checks["lag"] == pytest.approx(5e-3 / 10.0)
    assert any(note.startswith("L/(R+KI)") for note in loop.notes)


def test_transmission_and_backlash_are_reported():
    p = P.replace(KT=1e6, BL="0.1 mm")
    eq = st.equivalent(p)
    rotor = p.JM / p.TG**2
    wt = math.sqrt(p.KT * (1 / rotor + 1 / p.MJ))
    assert eq.checks["transmission_wn"] == pytest.approx(wt)
    assert any("transmission natural frequency" in note for note in eq.notes)
    assert any(note.startswith("backlash BL = 0.0001 m") for note in eq.notes)
    assert "transmission_wn" not in st.equivalent(P).checks


@pytest.mark.parametrize("limit, changes, threshold", [
    # From rest the demand is largest at t = 0, U = GAP·ComC (the error only falls on an
    # overdamped loop): the voltage limit is reached by steps above VSAT/GAP.
    ("voltage", {"ISAT": math.inf}, P.VSAT / P.GAP),
    # With L = 0 the current at t = 0 is U/R into the stalled motor: the current limit is
    # reached by steps above ISAT·R/GAP.
    ("current", {"L": 0.0, "VSAT": math.inf}, P.ISAT * P.R / P.GAP),
])
def test_report_names_a_limit_exactly_when_a_step_reaches_it(limit, changes, threshold):
    p = P.replace(**changes)
    below = st.compare(p, st.step(0.99 * threshold), t_end=0.01).summary()
    above = st.compare(p, st.step(1.01 * threshold), t_end=0.01).summary()
    assert below["limits_reached"] == []
    assert above["limits_reached"] == [limit]
