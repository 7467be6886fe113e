"""Each nonlinearity of the EHSA against the law it should obey."""

import math

import numpy as np
import pytest

import servotwin as st

P = st.EHSA.default()


def test_spool_saturation_caps_the_unloaded_rate():
    # No current limit, so the limit switch is what saturates: the spool stays at XSM and
    # the surface runs at the valve's no-load rate GQ·XSM/AJ, less the viscous share CJ.
    p = P.replace(CorM=math.inf)
    r = st.simulate(p, st.step(5e-3), t_end=0.03)
    assert "spool" in r.limits_reached
    assert np.max(np.abs(r["XS"])) == pytest.approx(p.XSM, rel=1e-12)
    valve = p.GP / p.GQ * p.AJ**2
    rate = p.GQ * p.XSM / p.AJ * valve / (valve + p.CJ)
    assert np.max(r["DXJ"]) == pytest.approx(rate, rel=1e-6)
    assert rate == pytest.approx(0.15625, rel=1e-3)


def test_current_limit_bounds_the_servovalve_current():
    r = st.simulate(P, st.step(5e-3), t_end=0.01)
    assert "current" in r.limits_reached
    assert np.max(np.abs(r["Cor"])) == pytest.approx(P.CorM, rel=1e-12)


@pytest.mark.parametrize("law", ["borello", "karnopp"])
@pytest.mark.parametrize("gap", ["1e4 mA/m", "1e5 mA/m"])
def test_coulomb_friction_leaves_a_bounded_position_error(law, gap):
    # At rest the active force (Krel·Err) is at most FSJ, so |Err| <= FSJ/Krel. The paper's
    # overdamped loop (GAP = 1e4) creeps up to where Krel·Err = FDJ; the underdamped one
    # (GAP = 1e5, ζ = 0.51) overshoots, reverses and sticks.
    p = P.replace(FSJ=2000.0, FDJ=1500.0, friction=law, DV=1e-5, GAP=gap)
    r = st.simulate(p, st.step(9e-4), t_end=0.1)
    krel = st.equivalent(p).msd.Krel
    error = abs(r["Err"][-1])
    assert error <= p.FSJ / krel * (1 + 1e-9)
    assert error >= p.FDJ / krel * (1 - 1e-3) or np.all(np.abs(r["DXJ"][-100:]) < p.DV)
    if gap == "1e5 mA/m":
        assert r.limits["sticking"] > 0.5  # stuck for most of the run
        if law == "borello":
            assert np.all(r["DXJ"][-100:] == 0.0)  # stuck exactly
        else:
            assert np.all(np.abs(r["DXJ"][-100:]) < p.DV)  # Karnopp's band: at most a creep


def test_static_friction_holds_against_a_small_load():
    p = P.replace(FSJ=5000.0, FDJ=4000.0, GAP=0.0)
    r = st.simulate(p, load=st.step(4000.0), t_end=0.01)
    assert np.all(r["XJ"] == 0.0)
    r = st.simulate(p, load=st.step(6000.0), t_end=0.01)
    assert r["XJ"][-1] < 0.0  # breaks away, pushed back by the load


def test_compressibility_gives_the_hydraulic_natural_frequency():
    # Valve closed (GAP = 0) and nearly leak-free (GP large): a load step rings at
    # wh = sqrt(2·BE·AJ²/(VJ·MJ)), the textbook formula for a centred piston.
    p = P.replace(GAP=0.0, compressible=True, GP=5e14, CJ=0.0)
    wh = math.sqrt(2 * p.BE * p.AJ**2 / (p.VJ * p.MJ))
    r = st.simulate(p, load=st.step(1000.0), t_end=0.1, dt=1e-5)
    v = r["DXJ"]
    ups = np.flatnonzero((v[:-1] < 0) & (v[1:] >= 0))
    times = r.t[ups] - v[ups] * (r.t[ups + 1] - r.t[ups]) / (v[ups + 1] - v[ups])
    period = np.mean(np.diff(times))
    assert 2 * math.pi / period == pytest.approx(wh, rel=1e-3)
    assert st.equivalent(p).checks["hydraulic_wn"] == pytest.approx(wh)


def test_leakage_matches_the_corrected_coefficients():
    p = P.ideal().replace(CLK=2e-12)
    lam = 1 + p.GP * p.CLK / p.GQ
    eq = st.equivalent(p).msd
    assert eq.Krel == pytest.approx(5e7 / lam)
    assert eq.Cass == pytest.approx(p.CJ + 320000 / lam)
    for command, load in ((st.step(9e-4), None), (None, st.step(8000.0))):
        full = st.simulate(p, command, load, t_end=0.05)
        msd = st.simulate(eq, command, load, t_end=0.05)
        scale = np.max(np.abs(msd["x"]))
        assert np.max(np.abs(full["XJ"] - msd["x"])) <= 1e-6 * scale
    # without the correction the load case would settle at -FR/Krel instead
    full = st.simulate(p, load=st.step(8000.0), t_end=0.2)
    assert full["XJ"][-1] == pytest.approx(-8000.0 * lam / 5e7, rel=1e-4)


def test_end_stop_holds_the_surface_at_XJM():
    p = P.replace(XJM=2e-3)
    r = st.simulate(p, st.step(5e-3), t_end=0.1)
    assert np.max(r["XJ"]) == pytest.approx(p.XJM, rel=1e-12)
    assert r["XJ"][-1] == p.XJM and r["DXJ"][-1] == 0.0
    assert "end_stop" in r.limits_reached


def test_pressure_limit_lets_a_large_load_backdrive_the_surface():
    # PSR·AJ = 40 kN: a 50 kN load beats the actuator. With the spool wide open the
    # valve's own pressure is held at PSR, and the load pushes the fluid back through
    # the valve's resistance GP/GQ: AJ·(PSR + (GP/GQ)·AJ·v) = FR - CJ·v at rate -v.
    r = st.simulate(P, load=st.step(50e3), t_end=0.02)
    assert "pressure" in r.limits_reached
    rate = -(50e3 - P.AJ * P.PSR) / (P.CJ + P.GP / P.GQ * P.AJ**2)
    assert r["DXJ"][-1] == pytest.approx(rate, rel=1e-6)
    assert r["PJ"][-1] == pytest.approx((50e3 + P.CJ * rate) / P.AJ, rel=1e-6)
    assert r["XJ"][-1] < -1e-4


def test_each_limit_can_be_switched_off():
    p = P.replace(CorM=math.inf, XSM=math.inf, PSR=math.inf)
    r = st.simulate(p, st.step(5e-3), t_end=0.02)
    assert r.limits_reached == []
    assert np.max(r["Cor"]) == pytest.approx(p.GAP * 5e-3)


def test_unstable_step_is_refused_and_coarse_step_warned():
    with pytest.raises(st.StepSizeError, match="dt <="):
        st.simulate(P, st.step(9e-4), dt=2e-4)
    with pytest.warns(st.StepSizeWarning, match="keeps it accurate"):
        st.simulate(P, st.step(9e-4), dt=6e-5)
