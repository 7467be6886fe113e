"""The ProgPy adapter, run by ProgPy itself: its unscented Kalman filter follows a valve
gain loss in Krel on a record of the full model, and its Monte Carlo predictor returns
the threshold event at the time the degradation rate gives (linear drift: analytic).
On two actuators with second-order valves: the aileron EHSA (100 Hz, secant GP) and
the elevator EHSA built from its datasheet (140 Hz, orifice law)."""

import os

import numpy as np
import pytest

progpy = pytest.importorskip("progpy")

from progpy.predictors import MonteCarlo

from servotwin import EHSA, faults
from servotwin.monitoring import evaluate
from servotwin.monitoring.calibrate import calibrate
from servotwin.monitoring.prognostics import follow, krel_filter

AILERON = EHSA.default().replace(  # ../shared/examples/aileron.toml, inlined
    GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7, XSM=3.8e-4,
    GQ=2.866, GP=5.45e10, PSR=207e5, compressible=True, BE=1.5e9, VJ=150e-6, AJ=30e-4,
    MJ=150.0, CJ=50.0, XJM=0.04)
ELEVATOR = EHSA.from_datasheet(os.path.join(os.path.dirname(__file__), "..", "benchmarks",
                                             "datasheets", "elevator_ehsa.toml"))
LOSS = 0.15


@pytest.fixture(scope="module", params=["aileron", "elevator"])
def filtered(request):
    """A UKF run over a 1 s record at 1 kHz with a 15 % valve gain loss, from the
    nominal calibration (Krel known to 30 %; the noise, prognostics.krel_filter)."""
    p = {"aileron": AILERON, "elevator": ELEVATOR}[request.param]
    size = evaluate.sizing(p)
    cal = calibrate(evaluate.nominal_runs(p, 4, None, 10_000), p)
    fault = faults.sized_for(p)["valve_gain"].at(severity=LOSS, onset=0.0, law="step")
    rec = faults.run(p, fault, evaluate.random_command(np.random.default_rng(3), 1.0, size),
                     t_end=1.0, every=100)
    model, m0, ukf = krel_filter(cal, 1e-3)
    return model, m0, follow(ukf, rec)


def test_ukf_tracks_krel_within_its_interval(filtered):
    """The truth within 2 sd (95 %): the filter is told the bare equivalent's misfit.
    Told the calibrated monitor's (1 um after its model-error filter, not this model's)
    it took a valve's lag for Krel, 2.8 sd off on the aileron."""
    _, m0, ukf = filtered
    mean, sd = ukf.x.mean, np.sqrt(np.diag(ukf.x.cov))
    truth = m0.Krel * (1 - LOSS)  # Krel = GAP (GM/KSF) GP AJ: GP lost 15 %
    assert abs(mean["Krel"] - truth) <= 2 * sd[2]
    assert 2 * sd[2] < 0.05 * truth  # an interval that says something
    assert abs(mean["Krel"] - m0.Krel) > 4 * sd[2]  # and the loss was seen


def test_a_calibration_without_the_equivalent_s_misfit_is_refused():
    from servotwin import ParameterError
    from servotwin.monitoring.calibrate import Calibration

    msd = {"M": 200.0, "Kass": 0.0, "Krel": 5e7, "Crel": 0.0, "Cass": 3.2e5}
    cal = Calibration(model="ehsa", dt=1e-3, msd=msd,
                      sigma=1e-6, bound0=0.0, bound_v=0.0, bound_j=0.0, decay_time=0.01,
                      margin=1.5, false_alarm_rate=1e-4, k=1.0, rate_limit=1.0,
                      records={"rms_residual": [1e-6]})
    with pytest.raises(ParameterError, match="rms_equivalent"):
        krel_filter(cal, 1e-3)


def test_prediction_returns_the_threshold_event(filtered):
    model, m0, ukf = filtered
    rate = -0.002 * m0.Krel  # per second of running
    model.parameters["rate"] = {"Krel": rate, "Cass": 0.0}
    hold = model.InputContainer({"ComC": 0.0, "FR": 0.0})
    result = MonteCarlo(model).predict(ukf.x, lambda t, x=None: hold, dt=0.05, horizon=400,
                                       n_samples=30, events=["Krel_threshold"])
    times = np.array([t["Krel_threshold"] for t in result.time_of_event])
    expected = (ukf.x.mean["Krel"] - 0.8 * m0.Krel) / -rate
    assert np.all(np.isfinite(times))
    assert np.median(times) == pytest.approx(expected, abs=0.05 + 0.1 * expected)
    assert model.threshold_met({"Krel": 0.79 * m0.Krel})["Krel_threshold"]
    assert model.event_state({"Krel": m0.Krel})["Krel_threshold"] == 1.0
