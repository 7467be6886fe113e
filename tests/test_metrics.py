"""Response metrics against the closed-form second-order values and the paper's cases."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import servotwin as st
from analytic import step_y
from servotwin.analysis.metrics import of_result
from servotwin.params import EMA


def msd(zeta, wn=500.0, M=200.0, Kass=0.0):
    k = M * wn**2
    return st.MSD(M=M, Kass=Kass, Krel=k - Kass, Cass=2 * zeta * wn * M)


def analytic_times(p, amp, t_end):
    """Rise time 10-90 % and settling times 2 %, 5 % of the exact step response."""
    final = amp * p.Krel / (p.Kass + p.Krel)
    T = np.linspace(0.0, t_end, 500_001)  # dense grid to bracket the crossings [s]

    def u(t):
        return step_y(p, amp, np.asarray(t)) / final

    x = u(T)

    def first(level):
        k = int(np.argmax(x >= level))
        return brentq(lambda t: u(t) - level, T[k - 1], T[k])

    def settle(band):
        k = int(np.flatnonzero(np.abs(x - 1) > band)[-1])
        return brentq(lambda t: abs(u(t) - 1) - band, T[k], T[k + 1])

    return first(0.9) - first(0.1), settle(0.02), settle(0.05)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.8])
def test_step_metrics_are_the_second_order_ones(zeta):
    p = msd(zeta)
    t_end = 20.0 / (zeta * 500.0)  # the final sample is settled to e^-20
    m = of_result(st.simulate(p, st.step(1e-3), t_end=t_end))
    assert m["overshoot"] == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)),
                                           rel=0.01)
    rise, s2, s5 = analytic_times(p, 1e-3, t_end)
    assert m["rise_time"] == pytest.approx(rise, rel=0.01)
    assert m["settling_time_2"] == pytest.approx(s2, rel=0.01)
    assert m["settling_time_5"] == pytest.approx(s5, rel=0.01)
    assert m["steady_state_error"] == pytest.approx(0.0, abs=1e-3 * 1e-3)
    assert math.isnan(m["ramp_lag"])


def test_paper_stiff_case_overshoots_22_6_percent_with_its_residual_error():
    p = st.EHSA.default().replace(GAP="1e5 mA/m", Kaer="2e8 N/m")
    eq = st.equivalent(p).msd
    m = of_result(st.simulate(eq, "step:0.09 mm"))
    assert m["overshoot"] == pytest.approx(0.226, rel=0.01)
    # Kass takes Kass/(Kass + Krel) of the command as a residual error (paper §3)
    assert m["steady_state_error"] == pytest.approx(9e-5 * 2e8 / 7e8, rel=1e-3)
    assert m["final"] == pytest.approx(6.4286e-5, rel=1e-4)


@pytest.mark.parametrize("crel", [0.0, 2e4])
def test_ramp_lag_is_cass_slope_over_krel(crel):
    """At a steady ramp x' = y', so Crel drops out: Krel·lag = Cass·slope."""
    p = st.MSD(Krel=5e8, Crel=crel)
    m = of_result(st.simulate(p, "ramp:0.1"), command=st.ramp(0.1))
    assert m["ramp_lag"] == pytest.approx(p.Cass * 0.1 / p.Krel, rel=0.01)
    assert m["ramp_lag_time"] == pytest.approx(p.Cass / p.Krel, rel=0.01)
    assert math.isnan(m["overshoot"]) and math.isnan(m["settling_time_2"])


@pytest.mark.parametrize("p", [st.EHSA.default().replace(GAP="1e5 mA/m"),
                               EMA.default().replace(GAP="6.25e5 V/m")])
def test_full_ramp_case_lags_as_the_paper_prints(p):
    """Both servos' ramp case: Cass·0.1/Krel = 320050·0.1/5e8 = 6.401e-5 m (DESIGN §3)."""
    m = of_result(st.simulate(p, "ramp:0.1 m/s"))  # slope read from ComC
    assert m["ramp_lag"] == pytest.approx(6.401e-5, rel=0.01)
    assert m["ramp_lag_time"] == pytest.approx(6.401e-4, rel=0.01)


def test_load_case_settles_at_minus_fr_over_krel():
    m = of_result(st.simulate(st.EHSA.default(), load="step:8 kN"))
    assert m["final"] == pytest.approx(-8000.0 / 5e7, rel=1e-3)
    assert m["steady_state_error"] == pytest.approx(8000.0 / 5e7, rel=1e-3)
    assert m["overshoot"] == 0.0  # zeta = 1.6: no overshoot


def test_a_large_step_uses_the_whole_spool_and_the_rate_limit():
    p = st.EHSA.default()
    m = of_result(st.simulate(p, "step:3 mm"))
    assert m["Cor_use"] == pytest.approx(1.0, rel=1e-12)
    assert m["XS_use"] == pytest.approx(1.0, rel=1e-9)
    assert m["peak_rate"] <= p.GQ * p.XSM / p.AJ * (1 + 1e-9)
    assert m["peak_rate_use"] > 0.99
    small = of_result(st.simulate(p, "step:0.09 mm"))
    assert small["XS_use"] == pytest.approx(0.09e-3 * p.GAP * p.GM / p.KSF / p.XSM, rel=0.02)


def test_metrics_are_plain_floats():
    for r in (st.simulate(st.EHSA.default(), "step:0.9mm"), st.simulate(st.MSD(), "step:0.9mm")):
        m = of_result(r)
        assert all(type(v) is float for v in m.values())
    assert "XS_use" not in of_result(st.simulate(st.MSD(), "step:0.9mm"))


def test_ema_large_step_runs_at_its_no_load_speed():
    """At VSAT the steady speed balances GM·(VSAT - KE·w)/R against the losses:
    DXJ = GM·VSAT/(R·TG) / (CJ + CM/TG² + GM·KE/(R·TG²)) = 0.675 m/s by default."""
    p = EMA.default()
    vmax = p.GM * p.VSAT / (p.R * p.TG) / (p.CJ + p.CM / p.TG**2 + p.GM * p.KE / (p.R * p.TG**2))
    m = of_result(st.simulate(p, "step:10 mm", t_end=0.1))
    assert m["peak_rate"] == pytest.approx(vmax, rel=1e-3)
    assert m["peak_rate_use"] == pytest.approx(1.0, rel=1e-3)
    assert m["U_use"] == pytest.approx(1.0, rel=1e-12)
    assert m["I_use"] == pytest.approx(1.0, rel=1e-12)
    assert m["final"] == pytest.approx(0.01, rel=1e-4)


def test_ema_paper_step_stays_inside_its_limits():
    """0.9 mm asks GAP·ComC = 56.25 V at t = 0 (params/ema.py): 21 % of VSAT."""
    p = EMA.default()
    m = of_result(st.simulate(p, "step:0.9 mm"))
    assert m["U_use"] == pytest.approx(p.GAP * 0.9e-3 / p.VSAT, rel=1e-9)
    assert m["I_use"] < 1.0


def test_kind_chooses_the_metrics_and_every_key_is_there():
    """A step read as a ramp gives its end error as lag but no slope; a ramp read as a step
    measures its change; the keys are the same whatever the kind."""
    step = st.simulate(st.MSD(), "step:0.9mm")
    auto, as_step = of_result(step), of_result(step, kind="step")
    assert auto.keys() == as_step.keys() == of_result(step, kind="ramp").keys()
    assert auto["overshoot"] == as_step["overshoot"] and math.isnan(auto["ramp_lag"])
    ramp = of_result(step, kind="ramp")
    assert math.isnan(ramp["overshoot"]) and math.isnan(ramp["ramp_lag_time"])
    assert ramp["ramp_lag"] == pytest.approx(auto["steady_state_error"])


def test_unknown_kind_is_refused():
    with pytest.raises(st.ParameterError, match="kind = 'sine' is not allowed; use one of step, ramp"):
        of_result(st.simulate(st.MSD(), "step:0.9mm"), kind="sine")
