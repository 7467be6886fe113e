"""Both directions: negative steps, loads, ramps and residuals, and travel toward the
negative limits, for every metric, detector, limit and stop.

Each model is odd when its limits are symmetric and it starts from rest at zero: the
response to -u is minus the response to u. That law is checked on the full models with
every limit active, and the metrics are checked against closed forms on negative inputs
(a metric or a detector that forgets the sign reads a negative step as no response)."""

import math

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis.metrics import of_result, step_metrics
from servotwin.models import ehsa, ema, signals
from servotwin.monitoring.monitor import Monitor
from servotwin.simulation.batch import simulate_batch
from servotwin.simulation.simulate import inputs

STIFF = st.EHSA.default().replace(GAP="1e5 mA/m", Kaer="2e8 N/m")
STIFF_EMA = st.EMA.default().replace(GAP="6.25e5 V/m", Kaer="2e8 N/m")


def second_order_overshoot(zeta):
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2))


# ---- metrics.py ---------------------------------------------------------------------

@pytest.mark.parametrize("amp", [9e-5, -9e-5])
def test_paper_stiff_step_overshoots_22_6_percent_either_way(amp):
    # DESIGN §3, the stiff case: zeta = 0.428, overshoot 22.6 %, final Krel/(Krel + Kass)
    # of the command. A -0.09 mm step overshoots downward by the same share.
    eq = st.equivalent(STIFF)
    m = of_result(st.simulate(eq.msd, f"step:{amp}"))
    assert m["overshoot"] == pytest.approx(0.226, rel=0.01)
    assert m["overshoot"] == pytest.approx(second_order_overshoot(eq.zeta), rel=1e-3)
    assert m["final"] == pytest.approx(amp * 5e8 / 7e8, rel=1e-4)
    assert m["steady_state_error"] == pytest.approx(amp * 2e8 / 7e8, rel=1e-3)


@pytest.mark.parametrize("zeta", [0.3, 0.7, 1.6])
def test_step_times_of_a_negative_step_are_those_of_the_positive_one(zeta):
    # The MSD is linear: x(-y) = -x(y), so rise and settling times, measured on the
    # change, do not depend on the step's sign; the overshoot is the closed form's.
    wn, M = 500.0, 200.0
    p = st.MSD(M=M, Krel=M * wn**2, Cass=2 * zeta * wn * M)
    slowest = wn * (zeta if zeta < 1.0 else zeta - math.sqrt(zeta**2 - 1.0))  # [1/s]
    t_end = 25.0 / slowest  # settled to e^-25
    up = of_result(st.simulate(p, "step:1 mm", t_end=t_end))
    down = of_result(st.simulate(p, "step:-1 mm", t_end=t_end))
    for key in ("rise_time", "settling_time_2", "settling_time_5", "overshoot"):
        assert down[key] == pytest.approx(up[key], rel=1e-9, abs=1e-15)
    assert down["rise_time"] > 0.0 and down["settling_time_2"] > down["settling_time_5"] > 0.0
    expected = second_order_overshoot(zeta) if zeta < 1.0 else 0.0
    assert down["overshoot"] == pytest.approx(expected, rel=0.01, abs=1e-12)
    assert down["final"] == pytest.approx(-1e-3, rel=1e-6)


def test_step_metrics_of_a_falling_record_are_read_on_its_change():
    # A record falling from 2 to 0 and dipping to -0.5: 25 % overshoot of its change of -2;
    # 10 % and 90 % of the change are crossed at 1.8 and 0.2, i.e. at t = 0.1 and 0.9.
    t = np.linspace(0.0, 3.0, 3001)
    x = np.interp(t, [0.0, 1.0, 1.25, 2.0, 3.0], [2.0, 0.0, -0.5, 0.0, 0.0])
    m = step_metrics(t, x)
    assert m["overshoot"] == pytest.approx(0.25, rel=1e-12)
    assert m["rise_time"] == pytest.approx(0.8, rel=1e-9)
    # |x - 0| <= 2 % of 2 from t = 2 - 0.04/0.5*0.75 on
    assert m["settling_time_2"] == pytest.approx(2.0 - 0.04 / 0.5 * 0.75, rel=1e-9)
    assert m["settling_time_5"] == pytest.approx(2.0 - 0.1 / 0.5 * 0.75, rel=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_load_step_either_way_settles_at_minus_fr_over_krel(sign):
    m = of_result(st.simulate(st.EHSA.default(), load=f"step:{sign * 8} kN"))
    assert m["final"] == pytest.approx(-sign * 8000.0 / 5e7, rel=1e-3)
    assert m["steady_state_error"] == pytest.approx(sign * 8000.0 / 5e7, rel=1e-3)
    assert m["overshoot"] == 0.0  # zeta = 1.6
    assert m["rise_time"] > 0.0


@pytest.mark.parametrize("p", [st.EHSA.default().replace(GAP="1e5 mA/m"),
                               st.EMA.default().replace(GAP="6.25e5 V/m")])
def test_negative_ramp_lags_behind_by_the_same_time(p):
    """A ramp at -0.1 m/s: the position lags above the command, -6.401e-5 m, and the
    lag time Cass/Krel = 6.401e-4 s stays positive (DESIGN §3)."""
    m = of_result(st.simulate(p, "ramp:-0.1 m/s"))
    assert m["ramp_lag"] == pytest.approx(-6.401e-5, rel=0.01)
    assert m["ramp_lag_time"] == pytest.approx(6.401e-4, rel=0.01)
    assert math.isnan(m["overshoot"])


def test_a_large_negative_step_uses_the_whole_spool_and_the_rate_limit():
    p = st.EHSA.default()
    r = st.simulate(p, "step:-3 mm")
    m = of_result(r)
    assert np.min(r["XS"]) == pytest.approx(-p.XSM, rel=1e-9)
    assert m["Cor_use"] == pytest.approx(1.0, rel=1e-12)
    assert m["XS_use"] == pytest.approx(1.0, rel=1e-9)
    assert m["peak_XS"] == pytest.approx(p.XSM, rel=1e-9)
    assert m["peak_rate"] == pytest.approx(np.max(-r["DXJ"]))
    assert m["peak_rate"] <= p.GQ * p.XSM / p.AJ * (1 + 1e-9)
    assert m["peak_rate_use"] > 0.99


def test_ema_large_negative_step_runs_at_minus_its_no_load_speed():
    p = st.EMA.default()
    vmax = p.GM * p.VSAT / (p.R * p.TG) / (p.CJ + p.CM / p.TG**2 + p.GM * p.KE / (p.R * p.TG**2))
    r = st.simulate(p, "step:-10 mm", t_end=0.1)
    m = of_result(r)
    assert np.min(r["DXJ"]) == pytest.approx(-vmax, rel=1e-3)
    assert m["peak_rate"] == pytest.approx(vmax, rel=1e-3)
    assert m["U_use"] == pytest.approx(1.0, rel=1e-12)
    assert np.min(r["U"]) == -p.VSAT and np.min(r["I"]) == pytest.approx(-p.ISAT, rel=1e-12)
    assert m["final"] == pytest.approx(-0.01, rel=1e-4)


# ---- the full models are odd --------------------------------------------------------

EHSA_SETS = {
    "limits": st.EHSA.default().replace(XJM=2e-3),
    "borello": st.EHSA.default().replace(FSJ=2000.0, FDJ=1500.0, XJM=2e-3),
    "karnopp": st.EHSA.default().replace(FSJ=2000.0, FDJ=1500.0, friction="karnopp", DV=1e-4),
    "second-order": st.EHSA.default().replace(valve_order=2, WSV=1e4, XJM=2e-3),
    "compressible": st.EHSA.default().replace(compressible=True, CLK=2e-12, XJM=2e-3),
}
EMA_SETS = {
    "limits": st.EMA.default().replace(XJM=2e-3),
    "friction": st.EMA.default().replace(FSJ=500.0, FDJ=400.0, XJM=2e-3),
    "backlash": st.EMA.default().replace(KT=5e7, BL=2e-5, XJM=2e-3),
    "current-loop": st.EMA.default().replace(KI=2.0, XJM=2e-3),
}


def _odd(p, command=None, load=None, t_end=0.03, dt=1e-5):
    up = st.simulate(p, command and f"step:{command}", load and f"step:{load}", t_end=t_end,
                     dt=dt)
    down = st.simulate(p, command and f"step:-{command}", load and f"step:-{load}",
                       t_end=t_end, dt=dt)
    for name, values in up.channels.items():
        scale = max(np.max(np.abs(values)), 1e-300)
        assert np.max(np.abs(down[name] + values)) <= 1e-12 * scale, name
    assert down.limits == up.limits
    return up, down


@pytest.mark.parametrize("name", list(EHSA_SETS))
def test_ehsa_is_odd_through_its_limits(name):
    # 5 mm asks 50 mA of a 10 mA servovalve: the current limit holds, the spool runs to
    # (GM/KSF)·CorM = XSM, and the surface runs into its 2 mm stop, on either side.
    p = EHSA_SETS[name]
    up, down = _odd(p, "5 mm", "3 kN")
    assert "current" in up.limits_reached
    assert np.min(down["Cor"]) == pytest.approx(-p.CorM, rel=1e-12)
    assert np.min(down["XS"]) >= -p.XSM * (1 + 1e-12)
    if math.isfinite(p.XJM) and name != "karnopp":
        assert np.min(down["XJ"]) == -p.XJM


@pytest.mark.parametrize("name", list(EMA_SETS))
def test_ema_is_odd_through_its_limits(name):
    p = EMA_SETS[name]
    up, down = _odd(p, "10 mm", "3 kN", dt=5e-6 if name == "current-loop" else 1e-5)
    assert "voltage" in up.limits_reached
    assert np.min(down["U"]) == -p.VSAT
    assert np.min(down["XJ"]) == pytest.approx(-p.XJM, rel=1e-12)


def test_a_load_either_way_backdrives_through_the_valve_resistance():
    # PSR·AJ = 40 kN: a 50 kN load of either sign beats the actuator. The spool rests on
    # its stop against the load; the supply bounds the valve's source at PSR, and the
    # surface is driven back through the valve's resistance GP/GQ: the force balance
    # AJ·(PSR + (GP/GQ)·AJ·v) + CJ·v = FR gives the back-drive rate v and PJ beyond PSR.
    p = st.EHSA.default()
    up, down = _odd(p, load="50 kN", t_end=0.02)
    assert "pressure" in down.limits_reached
    rate = (50e3 - p.AJ * p.PSR) / (p.GP / p.GQ * p.AJ ** 2 + p.CJ)
    assert down["DXJ"][-1] == pytest.approx(rate, rel=1e-6)
    assert up["DXJ"][-1] == pytest.approx(-rate, rel=1e-6)
    assert down["PJ"][-1] == pytest.approx(-(p.PSR + p.GP / p.GQ * p.AJ * rate), rel=1e-6)
    assert down["XJ"][-1] > 1e-3 and up["XJ"][-1] < -1e-3


@pytest.mark.parametrize("model", ["ehsa", "ema"])
def test_negative_end_stop_holds_the_surface_at_minus_XJM(model):
    p = (st.EHSA if model == "ehsa" else st.EMA).default().replace(XJM=2e-3)
    r = st.simulate(p, "step:-5 mm", t_end=0.1)
    assert np.min(r["XJ"]) == -p.XJM
    assert r["XJ"][-1] == -p.XJM and r["DXJ"][-1] == 0.0
    assert "end_stop" in r.limits_reached
    # on the stop its rate into it is lost: it never moves further down from there
    at = np.flatnonzero(r["XJ"] == -p.XJM)
    assert at.size > 0.5 * r.t.size and np.all(r["DXJ"][at] >= 0.0)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_static_friction_holds_against_a_small_load_either_way(sign):
    p = st.EHSA.default().replace(FSJ=5000.0, FDJ=4000.0, GAP=0.0)
    r = st.simulate(p, load=st.step(sign * 4000.0), t_end=0.01)
    assert np.all(r["XJ"] == 0.0)
    r = st.simulate(p, load=st.step(sign * 6000.0), t_end=0.01)
    assert sign * r["XJ"][-1] < 0.0  # breaks away, pushed back by the load


# ---- the batches' in-kernel metrics -------------------------------------------------

def test_msd_batch_metrics_of_a_negative_stiff_step():
    m = st.MSD(Kass=2e8, Krel=5e8)
    ds = simulate_batch([m, m], command=["step:0.09mm", "step:-0.09mm"], t_end=0.05, dt=1e-6,
                        keep="metrics")
    z, wn = m.zeta, m.wn
    final = 9e-5 * 5e8 / 7e8
    assert ds.overshoot.values == pytest.approx([second_order_overshoot(z)] * 2, rel=1e-4)
    assert ds.final.values == pytest.approx([final, -final], rel=1e-9)
    peak = final * (1 + second_order_overshoot(z))
    assert ds.peak.values == pytest.approx([peak, -peak], rel=1e-4)
    t_peak = math.pi / (wn * math.sqrt(1 - z * z))
    assert ds.t_peak.values == pytest.approx([t_peak] * 2, abs=1e-6)


def test_msd_batch_overshoot_of_a_negative_load_step():
    # FR = -8 kN pushes the MSD up: final +FR/(Kass + Krel) as magnitude, no overshoot
    # when overdamped, the closed form when not.
    over, under = st.MSD(), st.MSD(Kass=2e8, Krel=5e8)
    ds = simulate_batch([over, under], load="step:-8 kN", t_end=0.2, dt=1e-6, keep="metrics")
    assert ds.final.values == pytest.approx([8000.0 / 5e7, 8000.0 / 7e8], rel=1e-6)
    assert ds.overshoot.values == pytest.approx([0.0, second_order_overshoot(under.zeta)],
                                                rel=1e-4, abs=1e-12)


@pytest.mark.parametrize("p", [STIFF, STIFF_EMA], ids=["ehsa", "ema"])
def test_full_batch_metrics_of_a_negative_step(p):
    ds = simulate_batch([p, p], command=["step:0.09mm", "step:-0.09mm"], t_end=0.05,
                        keep="metrics")
    traj = simulate_batch([p, p], command=["step:0.09mm", "step:-0.09mm"], t_end=0.05)
    XJ = traj.XJ.values
    final = XJ[:, -1]
    # the metrics' definitions, read off the trajectories: past the final value, as a
    # fraction of it, on the side the step went
    overshoot = [(XJ[0].max() - final[0]) / final[0], (final[1] - XJ[1].min()) / -final[1]]
    assert ds.overshoot.values == pytest.approx(overshoot, rel=1e-9)
    assert overshoot[0] == pytest.approx(overshoot[1], rel=1e-12) and overshoot[0] > 0.2
    assert ds.final.values == pytest.approx([9e-5 * 5e8 / 7e8, -9e-5 * 5e8 / 7e8], rel=1e-3)
    assert ds.peak.values == pytest.approx([XJ[0].max(), XJ[1].min()], rel=1e-12)
    k = np.argmax(np.abs(XJ), axis=1)
    assert ds.t_peak.values == pytest.approx(traj.time.values[k], abs=1e-12)
    assert ds.max_diff.values[0] == pytest.approx(ds.max_diff.values[1], rel=1e-9)


# ---- monitor.py: threshold and CUSUM ------------------------------------------------

def _monitor():
    return Monitor.for_model(st.EHSA.default(), 1e-4, sigma=1e-6)


def _feed(mon, path, z):
    y = np.zeros_like(z)
    if path == "replay":
        _, flags = mon.replay(y, z)
        return [int(f) for f in flags]
    return [mon.update(0.0, float(zk))[1] for zk in z]


@pytest.mark.parametrize("path", ["update", "replay"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_7_sigma_bias_of_either_sign_fires_the_threshold_at_once(path, sign):
    mon = _monitor()
    z = np.where(np.arange(100) >= 50, sign * 7e-6, 0.0)  # 7 sigma from sample 50
    flags = _feed(mon, path, z)
    assert mon.first_alarm == 50 and "threshold" in mon.alarm
    assert flags[50] & 1 and not any(flags[:50])


@pytest.mark.parametrize("path", ["update", "replay"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_bias_below_the_threshold_never_fires_it(path, sign):
    mon = _monitor()
    c = mon.detector()["c"]
    z = np.full(20, sign * 0.999 * c * 1e-6)
    flags = _feed(mon, path, z)
    assert not any(f & 1 for f in flags)


@pytest.mark.parametrize("path", ["update", "replay"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_cusum_of_a_constant_offset_grows_by_offset_minus_k(path, sign):
    # A residual of a constant d sigmas (k < d < c): the CUSUM on its side grows by
    # d - k a sample and alarms on the first sample n with n (d - k) > h; the other
    # side stays at zero.
    mon = _monitor()
    d, k, h = 2.0, 1.0, mon.detector()["h"]
    n = math.floor(h / (d - k)) + 1
    flags = _feed(mon, path, np.full(n + 5, sign * d * 1e-6))
    side, other = ("cusum_high", "cusum_low") if sign > 0 else ("cusum_low", "cusum_high")
    bit = 2 if sign > 0 else 4
    assert mon.first_alarm == n - 1  # samples count from 0
    assert mon.alarm == [side]
    assert [bool(f & bit) for f in flags] == [j >= n - 1 for j in range(n + 5)]
    state = mon.detector()
    assert state[side] == pytest.approx((n + 5) * (d - k), rel=1e-9)
    assert state[other] == 0.0


@pytest.mark.parametrize("path", ["update", "replay"])
def test_cusum_forgets_an_offset_that_reverses(path):
    # +2 sigma for 5 samples, then -2 sigma for 3 (k = 1): the high side climbs to 5, then
    # falls by 3 a sample (5, 2, 0, 0); the low side climbs by 1 a sample only then.
    mon = _monitor()
    z = np.r_[np.full(5, 2e-6), np.full(3, -2e-6)]
    _feed(mon, path, z)
    state = mon.detector()
    assert state["cusum_high"] == 0.0
    assert state["cusum_low"] == pytest.approx(3.0, rel=1e-9)


# ---- the kernels carry every state across segments (faults.py runs them so) ---------

@pytest.mark.parametrize("model", ["ehsa", "ema"])
def test_a_run_in_two_segments_is_the_run_in_one(model):
    module = ehsa if model == "ehsa" else ema
    base = st.EHSA.default() if model == "ehsa" else st.EMA.default().replace(KT=5e7, L=2e-5)
    p = base.replace(compressible=True, CLK=2e-12, valve_order=2, WSV=2e4) \
        if model == "ehsa" else base
    n, m = 2000, 700
    t = np.arange(n + 1) * 1e-5
    ur, um, ul = inputs(signals.sine("0.3mm", "50Hz"), signals.step("-3kN", 0.004), t)
    P = p.to_array()
    width = len(module.CHANNELS)

    def run(x0, a, b):
        out = np.empty((b - a + 1, width))
        module.run(P, x0, 1e-5, ur[a:b + 1], um[a:b], ul[a:b + 1], 1, out,
                   np.zeros(len(module.LIMITS), dtype=np.int64))
        return out

    whole = run(module.initial_state(p).astype(float), 0, n)
    x0 = module.initial_state(p).astype(float)
    first = run(x0, 0, m)
    second = run(x0, m, n)  # x0 now holds the state at step m
    assert np.array_equal(first, whole[:m + 1])
    assert np.array_equal(second, whole[m:])


def test_no_static_friction_never_sticks():
    # FSJ = FDJ = 0: nothing holds the surface, so no step counts as sticking, even at rest
    # with no active force (Karnopp's band is entered at v = 0).
    for law in ("karnopp", "borello"):
        p = st.EHSA.default().replace(friction=law, FSJ=0.0, FDJ=0.0, DV=1e-4)
        assert st.simulate(p, t_end=0.005).limits["sticking"] == 0.0


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("model", ["ehsa", "ema"])
def test_static_friction_alone_holds_a_small_load(model, sign):
    # FSJ > 0 with no dynamic friction (FDJ = 0) still holds a load below FSJ, either way
    p = (st.EHSA if model == "ehsa" else st.EMA).default().replace(FSJ=500.0, FDJ=0.0,
                                                                   GAP=0.0)
    r = st.simulate(p, load=st.step(sign * 400.0), t_end=0.01)
    assert np.all(r["XJ"] == 0.0)
    r = st.simulate(p, load=st.step(sign * 600.0), t_end=0.01)
    assert sign * r["XJ"][-1] < 0.0
