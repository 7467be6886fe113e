"""Each part of the EMA against the law it should obey."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.reference import ema as reference

P = st.EMA.default()
FAR = "step:1 m"  # a command so far away that the drive sits on its voltage limit


def _steady_rate(p, load=None, t_end=0.1):
    r = st.simulate(p.replace(XJM=math.inf), FAR, load, t_end=t_end)
    assert "voltage" in r.limits_reached
    tail = r["DXJ"][-500:]
    assert np.ptp(tail) <= 1e-9 * np.abs(tail).max()  # steady
    return tail[-1]


def test_voltage_limit_caps_the_no_load_rate():
    # Steady at U = VSAT with no load: R·I = VSAT - KE·wM and GM·I = (CM + CJ·TG²)·wM.
    # Without viscous losses the motor runs at the no-load speed VSAT/KE.
    lossless = P.replace(CJ=0.0, CM=0.0)
    assert _steady_rate(lossless) == pytest.approx(P.VSAT * P.TG / P.KE, rel=1e-9)
    emf = P.GM * P.KE / (P.R * P.TG**2)
    rate = P.VSAT * P.TG / P.KE * emf / (emf + P.CM / P.TG**2 + P.CJ)
    assert _steady_rate(P) == pytest.approx(rate, rel=1e-9)


@settings(max_examples=8, deadline=None)
@given(ke=hs.floats(0.5, 2.0), R=hs.floats(0.3, 1.0), FR=hs.floats(500.0, 4000.0))
def test_back_emf_damping_is_GM_KE_over_R_TG2(ke, R, FR):
    # At constant voltage a load FR slows the lossless motor by FR/Cemf: the back-EMF acts
    # on the surface as a viscous damper Cemf = GM·KE/(R·TG²). KE is drawn about the
    # default (ke times it) so that the run settles within its 0.1 s.
    KE = ke * P.KE
    p = P.replace(KE=KE, R=R, L=P.L * R / P.R, CJ=0.0, CM=0.0)
    drop = _steady_rate(p) - _steady_rate(p, load=st.step(FR))
    assert FR / drop == pytest.approx(p.GM * KE / (R * p.TG**2), rel=1e-7)


def test_current_limit_bounds_the_motor_current():
    r = st.simulate(P, "step:5 mm", t_end=0.01)
    assert "current" in r.limits_reached
    assert np.max(np.abs(r["I"])) == pytest.approx(P.ISAT, rel=1e-12)
    r = st.simulate(P.replace(L=0.0), "step:5 mm", t_end=0.01)
    assert np.max(np.abs(r["I"])) == pytest.approx(P.ISAT, rel=1e-12)


def test_end_stop_holds_the_surface():
    r = st.simulate(P, "step:0.1 m", t_end=0.2)
    assert "end_stop" in r.limits_reached
    assert np.max(r["XJ"]) == P.XJM
    assert r["XJ"][-1] == P.XJM and r["DXJ"][-1] == 0.0


@pytest.mark.parametrize("changes", [
    # algebraic current (L = 0) on the voltage limit, with and without the current loop
    {"L": 0.0, "VSAT": 100.0, "KI": 2.0, "ISAT": math.inf},
    {"L": 0.0, "VSAT": 100.0, "ISAT": 120.0},
    {"KI": 0.5},  # current loop with L: both limits
    {},
])
def test_limits_and_current_loop_match_the_reference(changes):
    p = P.replace(**changes)
    t, XJ, _ = reference.solve(p, "step:5 mm", t_end=0.03)
    r = st.simulate(p, "step:5 mm", t_end=0.03)
    assert {"voltage", "current"} & set(r.limits_reached)
    assert np.max(np.abs(r["XJ"][np.round(t / 1e-5).astype(int)] - XJ)) <= 1e-4 * np.max(XJ)


def test_current_loop_divides_the_back_emf_damping():
    # With L = 0: I = Uc/R - KE·wM/(R + KI). With no position loop (GAP = 0, Uc = 0) a load
    # FR drives the surface back at FR/Cemf, Cemf = GM·KE/((R + KI)·TG²).
    p = P.replace(L=0.0, VSAT=math.inf, ISAT=math.inf, CJ=0.0, CM=0.0, GAP=0.0, KI=4.5)
    r = st.simulate(p, load=st.step(1000.0), t_end=0.2)
    rate = -1000.0 * (p.R + p.KI) * p.TG**2 / (p.GM * p.KE)
    assert r["DXJ"][-1] == pytest.approx(rate, rel=1e-9)


BL = 2e-4
# Hinge friction stops the surface when the play opens (a free surface would coast and
# hunt across the play); a 4 mm/s triangle reverses at t = 0.25 s.
PLAY = P.replace(KT=1e8, BL=BL, FSJ=500.0, FDJ=400.0)
RATE = 4e-3
TRIANGLE = st.table([0.0, 0.25, 0.75], [0.0, 1e-3, -1e-3])


@pytest.fixture(scope="module")
def play_run():
    return st.simulate(PLAY, TRIANGLE, t_end=0.5)


def test_backlash_the_motor_leads_by_half_the_play_and_the_spring(play_run):
    # Steady tracking (once the contact's ringing has died away): the rotor pushes the
    # surface against FDJ + CJ·v through the spring, on the far side of the play.
    r = play_run
    lead = r["XM"] - r["XJ"]
    push = BL / 2 + (PLAY.FDJ + PLAY.CJ * RATE) / PLAY.KT
    assert lead[(r.t > 0.2) & (r.t < 0.25)] == pytest.approx(push, rel=1e-6)
    assert lead[(r.t > 0.45) & (r.t < 0.5)] == pytest.approx(-push, rel=1e-6)
    assert "backlash" in r.limits_reached


def test_backlash_reversal_gives_a_dead_band_no_larger_than_the_play(play_run):
    r = play_run
    t, XJ, XM, C = r.t, r["XJ"], r["XM"], r["ComC"]
    still = np.flatnonzero((t > 0.25) & (t < 0.4) & (r["DXJ"] == 0.0))
    gaps = np.flatnonzero(np.diff(still) > 1)
    first, last = still[0], still[gaps[0]] if gaps.size else still[-1]
    dead_band = C[np.searchsorted(t, 0.25)] - C[last]
    assert 0.0 < dead_band <= BL
    # While the surface stands, the rotor crosses the whole play, from pushing one side
    # to pushing the other: BL plus the spring's give on either side.
    crossed = XM[first] - XM[last]
    assert BL <= crossed <= BL + 2 * PLAY.FSJ / PLAY.KT * 1.01
    assert np.all(XJ[first:last + 1] == XJ[first])


def test_no_play_no_lead():
    r = st.simulate(PLAY.replace(BL=0.0, KT=math.inf), TRIANGLE, t_end=0.5)
    assert np.all(r["XM"] == r["XJ"])
    assert "backlash" not in r.limits_reached


@pytest.mark.parametrize("BL", [0.0, 1e-4])
def test_compliant_transmission_matches_the_reference(BL):
    # The two-mass model with and without play against the independent adaptive solve;
    # the surface is damped (CJ) so that it does not hunt across the play.
    p = P.replace(KT=1e8, BL=BL, CJ=2e4)
    t, XJ, _ = reference.solve(p, "sine:1 mm,20 Hz", t_end=0.1)
    errors = []
    for dt in (1e-5, 2.5e-6):
        r = st.simulate(p, "sine:1 mm,20 Hz", t_end=0.1, dt=dt)
        errors.append(np.max(np.abs(r["XJ"][np.round(t / dt).astype(int)] - XJ))
                      / np.max(np.abs(XJ)))
    assert errors[0] <= 1e-4
    assert errors[1] <= errors[0] / 2  # converges with the step


@pytest.mark.parametrize("law", ["borello", "karnopp"])
def test_static_friction_holds_against_a_small_load(law):
    # No position loop (GAP = 0): only the motor's back-EMF resists. Below FSJ the
    # surface stays; above it breaks away, pushed back by the load.
    p = P.replace(FSJ=5000.0, FDJ=4000.0, GAP=0.0, friction=law)
    r = st.simulate(p, load=st.step(4000.0), t_end=0.01)
    assert np.max(np.abs(r["XJ"])) <= (0.0 if law == "borello" else p.DV * 0.01)
    r = st.simulate(p, load=st.step(6000.0), t_end=0.01)
    assert r["XJ"][-1] < -p.DV * 0.001


@pytest.mark.parametrize("law", ["borello", "karnopp"])
def test_coulomb_friction_leaves_a_bounded_position_error(law):
    # At rest the motor's force is Krel·Err and static friction holds it: |Err| <= FSJ/Krel.
    p = P.replace(FSJ=2000.0, FDJ=1500.0, friction=law, GAP="6.25e5 V/m")
    r = st.simulate(p, "step:0.9 mm", t_end=0.1)
    krel = st.equivalent(p).msd.Krel
    assert abs(r["Err"][-1]) <= p.FSJ / krel * (1 + 1e-9)
    assert r.limits["sticking"] > 0.5
