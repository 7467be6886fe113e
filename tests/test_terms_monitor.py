"""The monitor's Python side: the calibration's features and activity measures, the
lagged damping, start, tune's range and replay's refusals (issue 17, the mutation run's
survivors in monitor.py, docs/mutation.md), each against a law of what it computes."""

import math

import numpy as np
import pytest

import servotwin as st
from servotwin import ParameterError
from servotwin.monitoring.monitor import Monitor, activity, lagged_damping, model_error_features

P = st.EHSA.default()
DT = 1e-4


@pytest.mark.parametrize("slope", [0.02, -0.02])
def test_activity_of_a_ramp_is_its_rate_and_its_one_change_of_rate(slope):
    # ev: the envelope of |rate|, which a ramp holds at |slope|; ej: the sum of the rate's
    # changes, one (|slope|, at the ramp's start) then forgotten as exp(-t/decay_time).
    dt, decay_time = 1e-3, 0.05
    y = slope * np.arange(200) * dt
    ev, ej = activity(y, dt, decay_time)
    assert ev[1:] == pytest.approx(np.full(199, abs(slope)), rel=1e-9)
    k = np.arange(1, 200)
    assert ej[1:] == pytest.approx(abs(slope) * np.exp(-(k - 1) * dt / decay_time), rel=1e-9)


def test_the_laguerre_features_of_a_command_that_stops_die_out():
    # Each feature is a stable filter of the command rate (poles 50 and 200 /s): after a
    # ramp that stops, every one decays, to nothing after 95 of the slow time constants.
    dt = 1e-3
    t = np.arange(2000) * dt
    y = np.minimum(t, 0.1) * 0.01
    phi = model_error_features(y, dt, (50.0, 200.0))
    assert np.max(np.abs(phi)) > 0.0
    assert np.max(np.abs(phi[-1])) <= 1e-9 * np.max(np.abs(phi))


def test_the_ema_damping_outside_the_lag_is_all_its_damping_without_back_emf():
    # With no back-EMF (KE = 0) no damping passes through the current loop's lag: the
    # lagged damping C0 is the equivalent's whole Cass (surface and motor friction).
    p = st.EMA.default().replace(KE=0.0)
    assert lagged_damping(p) == pytest.approx(st.equivalent(p).msd.Cass, rel=1e-12)
    q = st.EMA.default()
    assert 0.0 < lagged_damping(q) < st.equivalent(q).msd.Cass


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_start_at_rest_stays_at_rest_and_one_under_load_at_its_equilibrium(sign):
    mon = Monitor.for_model(P, DT, sigma=1e-6)
    mon.start(XJ=0.0)  # no command, no load: a servo at rest stays there, exactly
    assert [mon.update(0.0, 0.0)[0] for _ in range(20)] == [0.0] * 20
    y, fr = sign * 1e-3, -sign * 4000.0
    z = y - fr / st.equivalent(P).msd.Krel
    loaded = Monitor.for_model(P, DT, sigma=1e-6)
    loaded.start(XJ=z, ComC=y, FR=fr)
    r = [loaded.update(y, z, fr)[0] for _ in range(20)]
    assert np.max(np.abs(r)) <= 1e-12 * abs(z)


@pytest.mark.parametrize("rate", [3.0 / DT, 1.5 * 3.0 / DT, 1e300])
def test_tune_refuses_an_alarm_probability_of_one_or_more_per_sample(rate):
    with pytest.raises(ParameterError, match=r"false_alarm_rate = .* per sample; allowed"):
        Monitor.for_model(P, DT, sigma=1e-6).tune(1e-6, rate)


@pytest.mark.parametrize("load", [None, 0.0])
def test_replay_refuses_a_non_finite_sample_naming_it(load):
    mon = Monitor.for_model(P, DT, sigma=1e-6)
    z = np.zeros(10)
    z[4] = math.nan
    fr = None if load is None else np.zeros(10)
    with pytest.raises(ParameterError, match=r"sample 4 \(ComC = .*XJ = .*nan") as refused:
        mon.replay(np.zeros(10), z, fr)
    assert ("FR = " in str(refused.value)) == (load is not None)
    assert mon.first_alarm is None


@pytest.mark.parametrize("path", ["update", "replay"])
@pytest.mark.parametrize("offset", [0.3, -0.3])
def test_cusum_sums_of_an_offset_below_k_stay_at_zero(path, offset):
    # S+ = max(0, S+ + u - k), S- = max(0, S- - u - k): an offset |u| < k (here 0.3
    # sigma against k = 0.5) never lifts either sum off zero, and neither goes below it.
    mon = Monitor.for_model(P, DT, sigma=1e-6, k=0.5)
    z = np.full(50, offset * 1e-6)
    for n in range(1, 51):
        if path == "update":
            mon.update(0.0, z[0])
        else:
            mon.replay(np.zeros(1), z[:1])
        d = mon.detector()
        assert (d["cusum_high"], d["cusum_low"]) == (0.0, 0.0), n


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_record_replayed_in_two_parts_with_its_model_error_is_the_whole_replay(sign):
    # replay continues from the monitor's state, the model-error filter's state included:
    # a stream cut anywhere gives the residuals the whole record gives.
    t = np.arange(600) * DT
    y = sign * (np.where(t >= 0.005, 5e-4, 0.0) + 2e-4 * np.sin(2 * math.pi * 30 * t))
    z = y + 1e-6 * np.cos(2 * math.pi * 70 * t)

    def monitor():
        mon = Monitor.for_model(P, DT, sigma=1e-6)
        mon.set_model_error((80.0, 400.0), np.linspace(-1e-6, 1e-6, 12))
        return mon

    whole, _ = monitor().replay(y, z)
    parts = monitor()
    first, _ = parts.replay(y[:250], z[:250])
    second, _ = parts.replay(y[250:], z[250:])
    assert np.concatenate([first, second]) == pytest.approx(whole, rel=1e-12, abs=1e-18)
    plain, _ = Monitor.for_model(P, DT, sigma=1e-6).replay(y, z)
    assert np.max(np.abs(whole - plain)) > 1e-9  # the model-error filter acts


@pytest.mark.parametrize("rate", [0.01, -0.01])
def test_the_laguerre_features_of_a_steady_rate_reach_its_dc_gain(rate):
    # Stage 1 is sqrt(1 - a^2)/(1 - a/z), each next one an all-pass of DC gain 1: under a
    # steady command rate every feature of pole p settles at rate sqrt((1 + a)/(1 - a)),
    # a = exp(-p dt), on every sample once settled.
    dt, poles = 1e-3, (50.0, 200.0)
    y = rate * np.arange(2000) * dt
    phi = model_error_features(y, dt, poles)
    for j, p in enumerate(poles):
        a = math.exp(-p * dt)
        settled = phi[1500:, 6 * j:6 * (j + 1)]
        assert settled == pytest.approx(np.full(settled.shape, rate * math.sqrt((1 + a) / (1 - a))),
                                        rel=1e-9)
