"""Frequency response of a real actuator: amplitudes from the stroke and the rate limit,
limits flagged, phases unwrapped, the grid refined at the oil column's resonance."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.analysis import freqresp
from servotwin.cli.commands import main


def nullgain(**changes):
    """The examples' aileron EHSA with GP from the null pressure gain: a lightly damped
    174 Hz oil column, a 100 Hz second-order valve, ±40 mm."""
    return st.EHSA.default().replace(
        GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7,
        XSM=0.38e-3, GQ=2.866, GP=1.634e12, PSR=207e5, compressible=True, BE=1.5e9,
        VJ=150e-6, AJ=30e-4, MJ=150.0, CJ=50.0, XJM=0.04).replace(**changes)


@settings(max_examples=200, deadline=None)
@given(start=hs.floats(-720, 720), steps=hs.lists(hs.floats(-170, 170), min_size=1,
                                                    max_size=30),
       offsets=hs.data())
def test_unwrap_along_recovers_a_phase_near_its_guide(start, steps, offsets):
    """A true phase whose change between points stays within 90 degrees of its
    guide's change, however far each jumps, is recovered from its wrapped values."""
    guide = start + np.concatenate([[0.0], np.cumsum(steps)])
    drift = offsets.draw(hs.lists(hs.floats(-80, 80), min_size=len(guide),
                                  max_size=len(guide)))
    true = guide + np.cumsum(np.diff(np.concatenate([[0.0], drift])) / 2.0)
    wrapped = np.degrees(np.angle(np.exp(1j * np.radians(true))))
    assert freqresp.unwrap_along(wrapped, guide) == pytest.approx(true, abs=1e-6)


def test_resonance_peak_is_found_on_the_measured_curve():
    """The measured small-sine curve peaks within 1 % of the linearised model's peak;
    the linearised peak sits at the lightly damped pole pair's |p| (a peak of a pole
    pair of damping z lies within z² of it)."""
    p = nullgain()
    (wr, z), = [r for r in freqresp.resonances(p) if r[0] > 500]
    assert z < 0.05
    assert wr == pytest.approx(math.sqrt(2 * p.BE * p.AJ**2 / (p.VJ * p.MJ)), rel=0.02)
    mw = freqresp.refined(np.geomspace(0.3 * wr, 2 * wr, 4), p, freqresp.RES_MEASURED)
    fr = freqresp.analyse(p, amplitudes=[1e-5], measured_w=mw)
    lin, measured = fr.curves[1], fr.curves[2]
    peak_lin = lin.peak(wr, z)
    assert peak_lin == pytest.approx(wr, rel=2 * z**2 + 1e-3)
    assert measured.peak(wr, z) == pytest.approx(peak_lin, rel=0.01)
    for c in fr.curves:
        assert np.max(np.abs(np.diff(c.phase_deg))) < 90.0


def test_grid_resolves_the_resonance():
    p = nullgain()
    (wr, z), = [r for r in freqresp.resonances(p) if r[0] > 500]
    w = freqresp.refined(np.geomspace(1.0, 1e4, 50), p)
    near = w[np.abs(w / wr - 1) < z]
    assert near.size >= 5 and np.max(np.diff(near)) < 0.5 * z * wr


def test_default_amplitudes_stay_off_the_stops():
    """The aileron's rate-limited amplitude at its bandwidth is ~15 mm; three times it
    would rest on the ±40 mm stops, so the largest keeps the peak within 80 % of XJM."""
    p = nullgain()
    w = freqresp.refined(np.geomspace(*freqresp.default_band(p), 200), p)
    lin = freqresp.linear_curves(p, w)[1]
    amps = freqresp.default_amplitudes(p, lin)
    assert len(amps) == 3 and amps[0] < amps[1] < amps[2]
    assert max(amps) * np.max(np.abs(lin.h)) <= 0.8 * p.XJM * 1.01


def test_a_large_sine_is_refined_where_its_saturated_column_swings():
    """A 45 mm sine saturates the current and holds PJ at ±PSR each half period: the oil
    column is then a saturating spring, softer than its linearisation, and the curve's
    phase falls fastest well below the linearised resonance wr (at ~0.74 wr), outside
    the points refined for wr. Measured from 0.4 wr to 0.95 wr on three points, the
    curve is refined on itself until no neighbours differ by more than STEP_DEG, and its
    steepest descent lies below 0.85 wr, where the small sine's phase is still slow."""
    p = nullgain()
    (wr, _z), = [r for r in freqresp.resonances(p) if r[0] > 500]
    w = np.geomspace(0.4 * wr, 0.95 * wr, 3)
    big = freqresp.measure(p, 0.045, w)
    assert "pressure" in big.limits_reached and big.w.size > w.size
    assert np.max(np.abs(np.diff(big.phase_deg))) <= freqresp.STEP_DEG
    slope = np.diff(big.phase_deg) / np.diff(np.log(big.w))
    k = int(np.argmin(slope))
    assert big.w[k + 1] < 0.85 * wr
    small = freqresp.measure(p, 1e-5, big.w[k:k + 2])
    assert np.diff(small.phase_deg)[0] / np.diff(np.log(small.w))[0] > 0.5 * slope[k]


def test_the_refinement_is_bounded(monkeypatch):
    """However steep the phase is judged, a measured curve gains at most REFINE_SHARE
    points per given point (a phase that never settles cannot multiply the runs), and
    keeps every given point."""
    monkeypatch.setattr(freqresp, "STEP_DEG", 1e-6)
    w = np.geomspace(10.0, 1000.0, 4)
    c = freqresp.measure(st.EHSA.default(), 1e-5, w)
    assert c.w.size == w.size + int(freqresp.REFINE_SHARE * w.size)
    assert set(w) <= set(c.w) and np.all(np.diff(c.w) > 0)


def test_a_curve_on_the_stop_is_flagged(tmp_path, capsys):
    """A 45 mm sine on a ±40 mm stroke at low frequency rests on the stop: flagged."""
    p = nullgain()
    fr = freqresp.analyse(p, amplitudes=[0.045], measured_w=[1.0, 3.0])
    assert "end_stop" in fr.curves[2].limits_reached
    assert all("end_stop" in names for names in fr.curves[2].at_limit)
    path = tmp_path / "p.toml"
    path.write_text(p.to_toml())
    assert main(["freqresp", "ehsa", "--params", str(path), "--amplitudes", "45mm,0.01mm",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["curve"] for r in rows][2:] == ["measured, A = 45 mm", "measured, A = 0.01 mm"]
    assert "end_stop" in rows[2]["limits_reached"] and rows[3]["limits_reached"] == []
    for r in rows:
        assert len(r["w"]) == len(r["gain_db"]) == len(r["phase_deg"])
        assert np.max(np.abs(np.diff(r["phase_deg"]))) < 90.0
        assert {"gain_margin_db", "phase_margin_deg"} <= r["margins"].keys()
        assert r["bandwidth_3db"] > 0
