"""The equivalent MSD as a ProgPy model (NASA's prognostics framework): the optional
extra `servotwin[prognostics]`.

    M x'' + (Cass + Crel) x' + (Kass + Krel) x = Krel y + Crel y' + F,  F = -FR

States:  x [m] position, v [m/s] velocity, and the degradation parameters as states,
         Krel [N/m] and Cass [N*s/m], each drifting at its `rate` parameter (per second
         of the model's time; 0 by default) plus the process noise, a random walk that
         lets a state estimator follow a change.
Inputs:  ComC [m] the command y (its rate taken as 0 within a step: zero-order hold),
         FR [N] the external load.
Output:  XJ [m] the measured position.
Event:   Krel_threshold, met when Krel falls below `threshold` x Krel0 (Krel0 the
         nominal value); its event state goes from 1 (nominal) to 0 (at the threshold).

Each step is the exact zero-order-hold discretisation of the MSD at the state's Krel and
Cass, stable at any dt, so that a predictor can step far ahead in long steps.
ProgPy's state estimators (UnscentedKalmanFilter, ParticleFilter) and predictors
(MonteCarlo, UnscentedTransformPredictor) run on it unchanged.
"""

from typing import ClassVar

import numpy as np

try:
    from progpy import PrognosticsModel
    from progpy.state_estimators import UnscentedKalmanFilter
    from progpy.uncertain_data import MultivariateNormalDist
except ImportError as exc:  # the extra is not installed
    raise ImportError("servotwin.monitoring.prognostics needs ProgPy: pip install "
                      "'servotwin[prognostics]'") from exc

from ..equivalence.derive import crossover
from ..errors import ParameterError
from ..models.expm import expm
from ..params import MSD


def _step(m, kass, krel, crel, cass, x, v, y, f, dt):
    """(x, v) after dt with y and f held (exact)."""
    a = np.array([[0.0, 1.0], [-(kass + krel) / m, -(cass + crel) / m]])
    block = np.zeros((3, 3))
    block[:2, :2] = a * dt
    block[1, 2] = dt / m
    e = expm(block)
    force = krel * y + f
    return e[0, 0] * x + e[0, 1] * v + e[0, 2] * force, e[1, 0] * x + e[1, 1] * v + e[1, 2] * force


class EquivalentModel(PrognosticsModel):
    """The equivalent MSD with Krel and Cass as degradation states (see the module)."""

    inputs: ClassVar[list[str]] = ["ComC", "FR"]
    states: ClassVar[list[str]] = ["x", "v", "Krel", "Cass"]
    outputs: ClassVar[list[str]] = ["XJ"]
    events: ClassVar[list[str]] = ["Krel_threshold"]

    default_parameters: ClassVar[dict] = {
        "M": 200.0, "Kass": 0.0, "Crel": 0.0, "Krel0": 5e7, "Cass0": 3.2005e5,
        "rate": {"Krel": 0.0, "Cass": 0.0}, "threshold": 0.8,
        "x0": {"x": 0.0, "v": 0.0, "Krel": 5e7, "Cass": 3.2005e5},
        "process_noise": {"x": 0.0, "v": 0.0, "Krel": 0.0, "Cass": 0.0},
        "measurement_noise": {"XJ": 0.0},
    }

    @classmethod
    def from_msd(cls, msd, **kwargs):
        """The model of an MSD (servotwin.MSD, e.g. a calibration's or identify's);
        kwargs are ProgPy parameters (rate, threshold, process_noise, ...)."""
        params = {"M": msd.M, "Kass": msd.Kass, "Crel": msd.Crel, "Krel0": msd.Krel,
                  "Cass0": msd.Cass,
                  "x0": {"x": 0.0, "v": 0.0, "Krel": msd.Krel, "Cass": msd.Cass}}
        params.update(kwargs)
        return cls(**params)

    def initialize(self, u=None, z=None):
        x0 = dict(self.parameters["x0"])
        if z is not None:
            x0["x"] = float(np.asarray(z["XJ"]).ravel()[0])
        return self.StateContainer(x0)

    def next_state(self, x, u, dt):
        p = self.parameters
        xn, vn = _step(p["M"], p["Kass"], float(x["Krel"]), p["Crel"], float(x["Cass"]),
                       float(x["x"]), float(x["v"]), float(u["ComC"]), -float(u["FR"]), dt)
        return self.StateContainer({"x": xn, "v": vn,
                                    "Krel": float(x["Krel"]) + p["rate"]["Krel"] * dt,
                                    "Cass": float(x["Cass"]) + p["rate"]["Cass"] * dt})

    def output(self, x):
        return self.OutputContainer({"XJ": float(x["x"])})

    def event_state(self, x):
        p = self.parameters
        floor = p["threshold"] * p["Krel0"]
        share = (float(x["Krel"]) - floor) / (p["Krel0"] - floor)
        return {"Krel_threshold": float(np.clip(share, 0.0, 1.0))}

    def threshold_met(self, x):
        p = self.parameters
        return {"Krel_threshold": bool(float(x["Krel"]) < p["threshold"] * p["Krel0"])}


def krel_filter(calibration, dt, krel_spread=0.3):
    """ProgPy's unscented Kalman filter on the equivalent of `calibration`
    (servotwin.monitoring.calibrate.Calibration), for a record sampled every `dt` [s]: (model, its
    nominal MSD, the filter). Krel starts at the calibration's value, known to
    `krel_spread` (a fraction, one sd); Cass to 1 %. The measurement noise is the
    model error of the equivalent this model runs, not the transducer's: the largest
    rms residual of the bare fitted equivalent on the calibration's records
    (`rms_equivalent`; on a real valve 6-8 um on the aileron EHSA, against 1 um of
    noise). Not the residual the calibrated monitor leaves after its model-error
    filter (`rms_residual`, 1 um there): this model has no such filter, and a filter
    told its misfit is 1 um takes 7 um of a valve's lag for a change of Krel (the
    aileron's 15 % loss read 16.3 %, 2.8 sd off). The error is correlated over about
    a loop time constant 1/crossover, so its variance is counted once per loop time
    constant (x 1/(crossover dt)), not once per sample."""
    m0 = MSD(**calibration.msd)
    model = EquivalentModel.from_msd(m0)
    if "rms_equivalent" not in calibration.records:
        raise ParameterError("calibration: its [records] lack rms_equivalent, the bare "
                             "equivalent's misfit the filter needs; calibrate again with "
                             "this version (`servotwin monitor calibrate`)")
    spread = max(calibration.records["rms_equivalent"])
    correlated = max(1.0, 1.0 / (crossover(m0) * dt))
    x0 = MultivariateNormalDist(model.states, [0.0, 0.0, m0.Krel, m0.Cass],
                                np.diag([1e-12, 1e-8, (krel_spread * m0.Krel) ** 2,
                                         (0.01 * m0.Cass) ** 2]))
    ukf = UnscentedKalmanFilter(model, x0, dt=dt, R=np.diag([spread**2 * correlated]),
                                Q=np.diag([1e-16, 1e-12, (1e-3 * m0.Krel) ** 2,
                                           (1e-5 * m0.Cass) ** 2]))
    return model, m0, ukf


def follow(ukf, record):
    """Run `ukf` over a record (ComC, XJ at its times t; no load known), one estimate
    per sample (ProgPy's estimator takes one sample a call); returns the filter."""
    for k in range(1, len(record.t)):
        # dt above the step: one exact ProgPy step per sample (its loop adds dt's)
        ukf.estimate(record.t[k], {"ComC": 0.5 * (record.ComC[k - 1] + record.ComC[k]),
                                   "FR": 0.0}, {"XJ": record.XJ[k]}, dt=1.0)
    return ukf
