"""The ProgPy adapter, run by ProgPy itself: its unscented Kalman filter follows a valve
gain loss in Krel on a record of the full model, and its Monte Carlo predictor returns
the threshold event at the time the degradation rate gives (linear drift: analytic)."""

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
LOSS = 0.15


@pytest.fixture(scope="module")
def filtered():
    """A UKF run over a 1 s record at 1 kHz of the aileron with a 15 % valve gain loss,
    from the nominal calibration (Krel known to 30 %; the noise, prognostics.krel_filter)."""
    size = evaluate.sizing(AILERON)
    cal = calibrate(evaluate.nominal_runs(AILERON, 4, None, 10_000), AILERON)
    fault = faults.sized_for(AILERON)["valve_gain"].at(severity=LOSS, onset=0.0, law="step")
    rec = faults.run(AILERON, fault, evaluate.random_command(np.random.default_rng(3), 1.0,
                                                             size), t_end=1.0, every=100)
    model, m0, ukf = krel_filter(cal, 1e-3)
    return model, m0, follow(ukf, rec)


def test_ukf_tracks_krel_within_its_interval(filtered):
    _, m0, ukf = filtered
    mean, sd = ukf.x.mean, np.sqrt(np.diag(ukf.x.cov))
    truth = m0.Krel * (1 - LOSS)  # Krel = GAP (GM/KSF) GP AJ: GP lost 15 %
    assert abs(mean["Krel"] - truth) <= 3 * sd[2]
    assert 3 * sd[2] < 0.05 * truth  # an interval that says something
    assert abs(mean["Krel"] - m0.Krel) > 6 * sd[2]  # and the loss was seen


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
