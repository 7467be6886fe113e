"""Frequency response: the second-order laws, the linearisation against stepped sines on
the nonlinear model, and the rate limit GQ·XSM/AJ at large amplitude."""

import json
import math

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis import freqresp, linear
from servotwin.cli.commands import main
from servotwin.equivalence.derive import rate_limit
from servotwin.params import EMA

MODELS = [st.EHSA, EMA]


def second_order_bandwidth(wn, zeta):
    """-3 dB frequency of wn²/(s² + 2 zeta wn s + wn²)."""
    a = 1 - 2 * zeta**2
    return wn * math.sqrt(a + math.sqrt(a * a + 1))


@pytest.mark.parametrize("zeta_target", [0.3, 0.707, 1.6])
def test_msd_bandwidths_are_the_second_order_ones(zeta_target):
    wn = 500.0
    p = st.MSD(M=200.0, Krel=200.0 * wn**2, Cass=2 * zeta_target * wn * 200.0)
    curve = freqresp.linear_curves(p, np.geomspace(1.0, 1e4, 4000))[0]
    assert curve.bandwidth_90 == pytest.approx(wn, rel=1e-4)
    assert curve.bandwidth_3db == pytest.approx(second_order_bandwidth(wn, zeta_target),
                                                rel=1e-4)


def test_crossing_never_reached_is_nan():
    assert math.isnan(freqresp.crossing(np.array([1.0, 2.0]), np.array([0.0, -1.0]), -3.0))
    # Below the level from the first sample: not bracketed, so not a bandwidth either.
    assert math.isnan(freqresp.crossing(np.array([1.0, 2.0]), np.array([-4.0, -5.0]), -3.0))


def test_heavily_damped_bandwidth_is_inside_the_default_band():
    """zeta = 50: the -3 dB point, near Krel/Cass, lies far below wn/50; the default
    band must reach down to it and the bandwidth be the second-order one."""
    wn, zeta = 500.0, 50.0
    p = st.MSD(M=200.0, Krel=200.0 * wn**2, Cass=2 * zeta * wn * 200.0)
    curve = freqresp.linear_curves(p, np.geomspace(*freqresp.default_band(p), 4000))[0]
    assert curve.bandwidth_3db == pytest.approx(second_order_bandwidth(wn, zeta), rel=1e-3)


def _linear(p, w):
    return freqresp.linear_curves(p, w)[1]


@pytest.mark.parametrize("model", MODELS)
def test_small_sines_follow_the_linearised_model_up_to_minus_90_degrees(model):
    p = model.default()
    lin = _linear(p, np.geomspace(10.0, 1e4, 400))
    w = np.geomspace(30.0, lin.bandwidth_90, 6)
    measured = freqresp.measure(p, 1e-5, w)
    expected = _linear(p, w)
    assert np.max(np.abs(measured.mag_db - expected.mag_db)) < 0.5
    assert np.max(np.abs(measured.phase_deg - expected.phase_deg)) < 3.0


def _rate_limited_amplitude(p, w):
    """The sine amplitude whose linear response at w needs the model's rate limit."""
    return rate_limit(p) / (w * abs(linear.frequency_response(linear.linearise(p), [w])[0]))


def test_ehsa_rate_limit_is_the_valve_flow_over_the_area():
    p = st.EHSA.default()
    assert rate_limit(p) == pytest.approx(0.625 * 5e-4 / 2e-3, rel=1e-12)


def test_below_the_rate_limit_the_response_stays_linear():
    p = st.EHSA.default()
    w = np.geomspace(20.0, 400.0, 4)
    amp = 0.5 * min(_rate_limited_amplitude(p, wi) for wi in w)
    measured = freqresp.measure(p, amp, w)
    assert np.max(np.abs(measured.mag_db - _linear(p, w).mag_db)) < 0.1


@pytest.mark.parametrize("model", MODELS)
def test_large_sines_lose_bandwidth_as_the_rate_limit_predicts(model):
    """Held at its rate limit vmax (EHSA: GQ·XSM/AJ), the surface follows a triangle wave
    whose fundamental is (4/pi)·vmax/w: a sine of amplitude A falls to -3 dB at
    wb(A) = 4·sqrt(2)·vmax/(pi·A), which falls as 1/A, far below the linear bandwidth."""
    p = model.default()
    vmax = rate_limit(p)
    small = _linear(p, np.geomspace(10.0, 1e4, 400)).bandwidth_3db
    for share in (3.0, 6.0):
        amp = share * _rate_limited_amplitude(p, small)
        predicted = 4 * math.sqrt(2) * vmax / (math.pi * amp)
        w = np.geomspace(predicted / 3, 2 * predicted, 8)
        big = freqresp.measure(p, amp, w)
        assert big.bandwidth_3db == pytest.approx(predicted, rel=0.02)
        assert big.bandwidth_3db < 0.5 * small
        assert np.all(np.abs(big.h) * amp <= 4 / math.pi * vmax / w * (1 + 1e-3))
    run = st.simulate(p, st.sine(amp, w[-1] / (2 * math.pi)), t_end=0.1)
    assert 0.95 * vmax < np.max(np.abs(run["DXJ"])) <= vmax * (1 + 1e-3)


def test_analyse_overlays_every_curve(tmp_path):
    fr = freqresp.analyse(st.EHSA.default(), amplitudes=["0.01 mm"],
                          measured_w=np.geomspace(20.0, 500.0, 4))
    labels = [row["curve"] for row in fr.table()]
    assert labels == ["MSD (eqs. 4-10)", "linearised full model", "measured, A = 0.01 mm"]
    assert fr.table()[2]["amplitude"] == pytest.approx(1e-5)
    path = fr.plot(tmp_path / "bode.png")
    assert path.stat().st_size > 10_000


def test_amplitude_must_be_positive():
    with pytest.raises(st.SignalError, match="positive"):
        freqresp.amplitude("-1 mm")


def test_default_amplitudes_straddle_the_rate_limit():
    p = st.EHSA.default()
    lin = _linear(p, np.geomspace(10.0, 1e4, 400))
    amps = freqresp.default_amplitudes(p, lin)
    limit = _rate_limited_amplitude(p, lin.bandwidth_3db)
    assert amps == pytest.approx([0.01 * limit, limit, 3 * limit], rel=0.05)
    # On the full model itself: a sine at the bandwidth of the smallest amplitude stays
    # far from the spool's rate limit; the larger ones reach it.
    wb = lin.bandwidth_3db
    uses = []
    for a in amps:
        r = st.simulate(p, st.sine(a, wb / (2 * math.pi)), t_end=6 * 2 * math.pi / wb)
        uses.append(st.metrics_of(r)["peak_rate_use"])
    assert uses[0] < 0.05 and uses[1] > 0.99 and uses[2] > 0.99


def test_cli_prints_bandwidths_and_writes_the_figure(tmp_path, capsys):
    out = tmp_path / "bode.svg"
    assert main(["freqresp", "ehsa", "--amplitudes", "0.01mm", "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split("  ")[0] for line in lines] == ["MSD (eqs. 4-10)",
                                                      "linearised full model",
                                                      "measured, A = 0.01 mm"]
    assert out.stat().st_size > 10_000
    assert main(["freqresp", "msd", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    wn = st.equivalent(st.MSD()).wn
    assert rows[0]["bandwidth_90"] == pytest.approx(wn, rel=1e-6)
    assert rows[0]["amplitude"] is None


@pytest.mark.parametrize("argv, match", [
    (["freqresp", "ehsa", "--amplitudes=-1mm"], "positive"),
    (["freqresp", "ehsa", "--amplitudes", "2 kN"], "wrong unit"),
    (["freqresp", "ehsa", "--out", "bode.txt"], "--out"),
    (["freqresp", "msd", "--amplitudes", "1mm"], "full model"),
    (["freqresp", "ehsa", "--amplitudes", ","], "at least one"),
])
def test_cli_bad_input_exits_2_with_one_line(argv, match, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err
