"""The monitor's start, its edge cases and the CUSUM threshold against published run
lengths: what the detector does beside the threshold and CUSUM laws of
test_directions.py."""

import math

import numpy as np
import pytest

from servotwin import EHSA, ParameterError
from servotwin.monitoring.monitor import Monitor, cusum_threshold

P = EHSA.default()
DT = 1e-4


def _monitor(**kw):
    return Monitor.for_model(P, DT, sigma=1e-6, **kw)


@pytest.mark.parametrize("path", ["update", "replay"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_it_starts_at_the_static_equilibrium_of_the_first_command_and_load(path, sign):
    # Kass = 0: at rest the servo sits where Krel·(ComC - XJ) = FR, XJ = ComC - FR/Krel.
    # A surface held there under constant inputs leaves a residual of zero throughout.
    mon = _monitor()
    y, fr = sign * 1e-3, -sign * 4000.0
    z = y - fr / 5e7
    n = 50
    if path == "replay":
        r, flags = mon.replay(np.full(n, y), np.full(n, z), np.full(n, fr))
    else:
        r, flags = np.array([mon.update(y, z, fr) for _ in range(n)]).T
    assert np.max(np.abs(r)) <= 1e-12 * abs(z)
    assert not np.any(flags) and mon.first_alarm is None


def test_a_one_sample_replay_reads_its_load():
    mon = _monitor()
    r, _ = mon.replay(np.array([1e-3]), np.array([1e-3]), np.array([5000.0]))
    assert r[0] == pytest.approx(5000.0 / 5e7, rel=1e-12)


def test_an_empty_replay_changes_nothing():
    mon = _monitor()
    before = mon.state()
    r, flags = mon.replay(np.zeros(0), np.zeros(0))
    assert r.size == 0 and flags.size == 0
    assert mon.state() == before


def test_no_load_is_a_zero_load_bit_for_bit():
    t = np.arange(400) * DT
    y = np.where(t >= 0.005, 5e-4, 0.0) + 2e-4 * np.sin(2 * math.pi * 30 * t)
    z = y + 1e-6 * np.cos(2 * math.pi * 70 * t)
    r0, f0 = _monitor().replay(y, z)
    r1, f1 = _monitor().replay(y, z, np.zeros_like(y))
    assert np.array_equal(r0, r1) and np.array_equal(f0, f1)


def test_a_threshold_alarm_is_dated_at_its_sample():
    # Only the threshold fires at sample 30 (one sample of 7 sigma cannot lift the CUSUM
    # over h): the first alarm is sample 30, on either path.
    z = np.zeros(60)
    z[30] = -7e-6
    for path in ("update", "replay"):
        mon = _monitor()
        if path == "replay":
            _, flags = mon.replay(np.zeros(60), z)
        else:
            flags = [mon.update(0.0, float(v))[1] for v in z]
        assert flags[30] == 1 and mon.alarm == ["threshold"]
        assert mon.first_alarm == 30


def test_tune_takes_a_reference_value_of_one_sigma_by_default():
    mon = _monitor(k=0.5)
    mon.tune(2e-6, 1e-3)
    assert mon.state()["k"] == 1.0
    assert mon.state()["inv_sigma"] == pytest.approx(1.0 / 2e-6, rel=1e-15)
    assert mon.detector()["h"] == pytest.approx(cusum_threshold(1.0, 3.0 / (1e-3 * DT)))


@pytest.mark.parametrize("h, arl", [(4.0, 336.0), (5.0, 930.0)])
def test_cusum_threshold_against_the_published_run_lengths(h, arl):
    # One-sided CUSUM, k = 0.5: in-control ARL 336 at h = 4 and 930 at h = 5 (the exact
    # values; Siegmund's approximation gives 338 and 938, within 0.01 of h).
    assert cusum_threshold(0.5, arl) == pytest.approx(h, abs=0.01)


@pytest.mark.parametrize("k, arl", [(0.1, 1e5), (0.25, 1e7), (2.0, 1e9)])
def test_cusum_threshold_for_small_and_large_reference_values(k, arl):
    # Siegmund: ARL = (exp(2kb) - 2kb - 1)/(2k²), b = h + 1.166; for a small k the
    # threshold is large (about ln(2k²·ARL)/(2k) - 1.166).
    h = cusum_threshold(k, arl)
    b = h + 1.166
    assert (math.exp(2 * k * b) - 2 * k * b - 1) / (2 * k * k) == pytest.approx(arl, rel=1e-9)
    assert h > 0.0


def test_cusum_threshold_just_above_the_run_length_at_h_0():
    # k = 1: h = 0 gives (e^2.332 - 3.332)/2 = 3.48 samples; 5 samples need a small h > 0.
    h = cusum_threshold(1.0, 5.0)
    assert 0.0 < h < 0.5
    with pytest.raises(ParameterError, match=r"at h = 0 \(3.48\)"):
        cusum_threshold(1.0, 3.0)
