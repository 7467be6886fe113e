"""The orifice valve law (DESIGN §7.2) against an adaptive reference and closed forms."""

import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

import servotwin as st
from servotwin.reference import ehsa as reference

P = st.EHSA.default().replace(valve_law="orifice")
STALL = P.AJ * P.PSR
AILERON = st.EHSA.read("/work/shared/examples/aileron.toml").replace(valve_law="orifice")


def _qv(p, xs, pj):
    """QV(XS, PJ) of §7.2, written here from the formula."""
    u = 1 - np.sign(xs) * pj / p.PSR
    return p.GQ * xs * np.sign(u) * np.sqrt(abs(u)) - p.GQ / p.GP * pj


def _peak_error(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


CASES = {
    "spool-saturating step": (P, st.step(5e-3), None, 0.05),
    "spool-saturating step, negative": (P, st.step(-5e-3), None, 0.05),
    "load at 80% of stall": (P, None, st.step(0.8 * STALL), 0.05),
    "load at -80% of stall": (P, None, st.step(-0.8 * STALL), 0.05),
    "overrunning load at 120% of stall": (P, None, st.step(1.2 * STALL), 0.05),
    "compressible, step": (P.replace(compressible=True), st.step(5e-3), None, 0.05),
    "compressible, overrunning -120%": (P.replace(compressible=True), None,
                                        st.step(-1.2 * STALL), 0.05),
    "second-order valve, step": (P.replace(valve_order=2, WSV=2000.0), st.step(9e-4), None, 0.05),
    "second-order valve, spool at its stop": (P.replace(valve_order=2, WSV=2000.0), None,
                                              st.step(-0.8 * STALL), 0.05),
    "aileron, step": (AILERON, st.step(-2e-3), None, 0.1),
    "aileron, load at -80% of stall": (AILERON, None,
                                       st.step(-0.8 * AILERON.AJ * AILERON.PSR), 0.1),
}


@pytest.mark.parametrize("name", CASES)
def test_kernel_at_default_dt_matches_the_reference(name):
    p, command, load, t_end = CASES[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = st.simulate(p, command, load, t_end)
    _, xj, _ = reference.solve(p, command, load, r.t, t_end, rtol=1e-10)
    assert _peak_error(r["XJ"], xj) <= 1e-4


@pytest.mark.parametrize("direction", [1, -1])
def test_no_load_rate_is_GQ_XSM_over_AJ(direction):
    p = P.replace(CJ=0.0)  # no load at all: PJ = 0 while slewing
    r = st.simulate(p, st.step(direction * 20e-3), t_end=0.03)
    assert np.max(direction * r["DXJ"]) == pytest.approx(p.GQ * p.XSM / p.AJ, rel=1e-9)


@pytest.mark.parametrize("direction", [1, -1])
@pytest.mark.parametrize("GP", [5e10, 1e12])
def test_blocked_load_pressure_tends_to_PSR_at_full_opening(direction, GP):
    # Blocked (DXJ = 0, no leakage): GQ·XS·sqrt(1 - PJ/PSR) = (GQ/GP)·PJ, so with
    # r = GP·XSM/PSR, y = PJ/PSR solves y² = r²(1 - y): y -> 1 as the opening grows.
    p = P.replace(XJM=1e-3, GP=GP)
    r = st.simulate(p, st.step(direction * 5e-3), t_end=0.05)
    assert abs(r["XS"][-1]) == pytest.approx(p.XSM, rel=1e-12)
    assert r["XJ"][-1] == direction * p.XJM
    q = p.GP * p.XSM / p.PSR
    y = (-q * q + np.sqrt(q**4 + 4 * q * q)) / 2
    assert r["PJ"][-1] == pytest.approx(direction * y * p.PSR, rel=1e-6)
    if GP == 1e12:
        assert abs(r["PJ"][-1]) > 0.998 * p.PSR


def _droop(p, fr):
    """Static droop under FR: at rest PJ = FR/AJ, and the valve passes no flow but the
    leakage: GQ·XS·sqrt(1 - PJ/PSR) = (GQ/GP + CLK)·PJ with XS = (GM/KSF)·GAP·Err."""
    pj = fr / p.AJ
    xs = (p.GQ / p.GP + p.CLK) * pj / (p.GQ * np.sqrt(1 - abs(pj) / p.PSR))
    return xs / (p.GM / p.KSF * p.GAP)  # the error: XJ = -Err with no command


# The null term (GQ/GP)·PJ takes flow as leakage does: with the paper's GP the spool
# holds at most ~74 % of stall within XSM, the aileron's secant GP ~55 %; a valve with
# a datasheet's null pressure gain (GP = 1e12 Pa/m) holds 80 % easily.
SHARP = P.replace(GP=1e12)
DROOP = [(SHARP, s) for s in (0.2, 0.5, 0.8, -0.2, -0.5, -0.8)] + \
        [(SHARP.replace(CLK=1e-13), s) for s in (0.2, 0.5, 0.8, -0.8)] + \
        [(P, s) for s in (0.2, 0.5, -0.5)] + [(AILERON, s) for s in (0.2, 0.5, -0.5)]


@pytest.mark.parametrize("p, share", DROOP)
def test_static_droop_is_the_closed_form(p, share):
    fr = share * p.AJ * p.PSR
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = st.simulate(p, load=st.step(fr), t_end=1.0)
    assert r["XJ"][-1] == pytest.approx(-_droop(p, fr), rel=1e-6)


@pytest.mark.parametrize("share", [1.2, -1.2, 1.5])
def test_overrunning_load_back_drives_at_the_orifice_rate(share):
    # Spool wide open against the motion: AJ·PJ = FR + CJ·v and QV(XSM, PJ) = AJ·v + CLK·PJ.
    fr = share * STALL
    xs = np.sign(fr) * P.XSM

    def balance(v):
        pj = (fr + P.CJ * v) / P.AJ
        return _qv(P, xs, pj) - P.AJ * v - P.CLK * pj

    rate = brentq(balance, -10.0, 10.0, xtol=1e-15)
    r = st.simulate(P, load=st.step(fr), t_end=0.05)
    assert r["DXJ"][-1] == pytest.approx(rate, rel=1e-6)
    assert -np.sign(fr) * rate < P.GQ * P.XSM * 2 / P.AJ  # a finite rate, not freewheeling


def test_linearisation_at_null_is_the_linear_law():
    lin = st.linearise(P)
    ref = st.linearise(P.replace(valve_law="linear"))
    assert np.allclose(lin.A, ref.A, rtol=1e-6, atol=1e-9)
    assert np.allclose(lin.B, ref.B, rtol=1e-6, atol=1e-9)


def test_batch_is_single_run_bit_for_bit():
    sets = [P, P.replace(compressible=True), P.replace(valve_order=2, WSV=2000.0)]
    ds = st.simulate_batch(sets, command="step:5e-3", load="step:20000", t_end=0.02,
                           keep="trajectory")
    for j, p in enumerate(sets):
        r = st.simulate(p, "step:5e-3", "step:20000", 0.02)
        assert np.array_equal(ds.XJ.values[j], r["XJ"])
