"""Isolation tells a play from a noisy transducer by the misfit's spectrum: sensor noise
is white, the load hunting in a backlash is motion within the loop's band, which no
model run can replay (it depends on the noise the loop feeds back). The share of the
misfit's power that is white against analytic signals, then both faults on the
default EMA's harness, named right."""

import numpy as np
import pytest

from servotwin import EMA, faults
from servotwin.monitoring import evaluate
from servotwin.monitoring.evaluate import DT, EVERY, NOISE, _until, detect, random_command
from servotwin.monitoring.identify import WHITE, isolate, white_share
from servotwin.monitoring.monitor import Monitor

DT_REC = 1e-4


@pytest.mark.parametrize("f", [10.0, 100.0])
def test_a_sine_within_the_loop_band_is_not_white(f):
    t = np.arange(20_000) * DT_REC
    share = white_share(3e-5 * np.sin(2 * np.pi * f * t + 0.3))
    # MAD of a sine's difference: 1.4826 * sin(pi/4) of its amplitude
    expected = (1.4826 * np.sqrt(0.5)) ** 2 * 4 * np.sin(np.pi * f * DT_REC) ** 2
    assert share == pytest.approx(expected, rel=0.05) and share < WHITE / 50


@pytest.mark.parametrize("seed", [0, 1])
def test_white_noise_is_white_and_a_motion_on_it_is_not(seed):
    noise = 1e-5 * np.random.default_rng(seed).standard_normal(20_000)
    assert white_share(noise) == pytest.approx(1.0, abs=0.05)
    t = np.arange(20_000) * DT_REC
    assert white_share(noise + 1e-4 * np.sin(2 * np.pi * 5.0 * t)) < WHITE


@pytest.fixture(scope="module")
def harness():
    p = EMA.default()
    size = evaluate.sizing(p)
    cal = evaluate.calibration_for(p, size=size)
    return p, size, Monitor.from_calibration(cal, DT * EVERY), max(cal.records["rms_residual"])


@pytest.mark.parametrize("name", ["backlash", "sensor_noise"])
def test_backlash_and_sensor_noise_are_told_apart(harness, name):
    p, size, mon, spread = harness
    catalogue = faults.sized_for(p)
    fault = catalogue[name].at(onset=size.onset)
    named = []
    for i in range(6):
        command = random_command(np.random.default_rng(777 + i), size.t_fault, size)
        rec = faults.run(p, fault, command, None, t_end=size.t_fault, dt=DT, every=EVERY,
                         noise=NOISE, seed=999 + i)
        found, delay, _ = detect(mon, rec, fault.onset)
        assert found
        alarm = fault.onset + delay
        named.append(isolate(_until(rec, alarm + 8 * size.lead), p, alarm, spread, DT,
                             lead=size.lead, candidates=catalogue)[0])
    assert named.count(name) >= 5, named
