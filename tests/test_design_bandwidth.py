"""Design for a bandwidth on the full model: the -3 dB point of the real loop (valve or
coil lag, oil column) measured by stepped sines on the nonlinear model, the margins
against the loop's own stability limit, and what cannot be reached."""

import json
import math

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis import design, freqresp, linear
from servotwin.cli.commands import main
from servotwin.params import EMA


def aileron(name="aileron"):
    """The examples' aileron EHSA (100 Hz second-order valve, compressible), written out
    here so the test runs on a clean clone: DESIGN §7.1 from the examples' datasheet."""
    rated, travel = 0.01, 0.38e-3
    psr, drop, flow = 207e5, 70e5, 38e-3 / 60
    gp = {"aileron": psr / travel, "nullgain": 621e5 / 1e-3 / (travel / rated)}[name]
    return st.EHSA.default().replace(
        GAP=0.865, CorM=rated, KSF=50.0, GM=50.0 * travel / rated, valve_order=2,
        WSV=2 * math.pi * 100, ZSV=0.7, XSM=travel, GQ=flow * math.sqrt(psr / drop) / travel,
        GP=gp, PSR=psr, compressible=True, BE=1.5e9, VJ=150e-6, AJ=30e-4, MJ=150.0, CJ=50.0,
        XJM=0.04)


def aileron_ema():
    """The examples' aileron EMA: 3.5 mH, 1.2 ohm, 5 mm/rev over 4:1, 270 V, 20 A, no
    current loop (KI = 0)."""
    return EMA.default().replace(GAP=6e4, KI=0.0, R=1.2, L=3.5e-3,
                                 KE=40 * 60 / (2 * math.pi * 1e3), GM=0.62, ISAT=20.0,
                                 JM=2.2e-4, CM=2e-5, TG=1.25e-3 / (2 * math.pi), MJ=150.0,
                                 CJ=50.0, XJM=0.04)


def measured_bandwidth(p, target):
    """The -3 dB point of the nonlinear model driven by small sines (stepped, 0.01 % of
    the stroke, far from every limit), on a grid that brackets the target closely."""
    w = target * np.array([0.05, 0.9, 0.97, 1.0, 1.03, 1.1])
    curve = freqresp.measure(p, 1e-6, np.sort(w))
    return curve.bandwidth_3db


CASES = [(st.EHSA.default(), 2 * math.pi * 5), (st.EHSA.default(), 150.0),
         (aileron(), 2 * math.pi * 5), (aileron("nullgain"), 2 * math.pi * 5),
         (aileron("nullgain"), 2 * math.pi * 12)]


@pytest.mark.parametrize("p, target", CASES)
def test_bandwidth_is_met_on_the_full_model(p, target):
    d = design.design(p, bandwidth=target)
    assert d.bandwidth["full"] == pytest.approx(target, rel=1e-3)
    assert measured_bandwidth(d.params, target) == pytest.approx(target, rel=0.02)


def test_the_equivalent_alone_misses_the_aileron_by_its_valve_lag():
    """The 100 Hz valve lag (2 ZSV/WSV = 2.2 ms at a 31 rad/s crossover) speeds the real
    loop up: the equivalent's design is more than 5 % off on the full model."""
    p, target = aileron(), 2 * math.pi * 5
    d = design.design(p, bandwidth=target, fit="equivalent")
    assert abs(measured_bandwidth(d.params, target) / target - 1) > 0.05


def test_gain_margin_is_the_gain_factor_to_instability():
    """With GAS = GAD = 0 the loop gain is proportional to GAP: GAP times the gain
    margin puts a pole of the linearised loop on the imaginary axis."""
    for p in (aileron(), aileron("nullgain"), st.EHSA.default()):
        d = design.design(p, bandwidth=2 * math.pi * 5)
        factor = 10 ** (d.margins["gain_margin_db"] / 20)

        def growth(f, d=d):
            q = d.params.replace(GAP=d.gains["GAP"] * f)
            return np.max(np.linalg.eigvals(linear.linearise(q).A).real)

        assert growth(0.98 * factor) < 0 < growth(1.02 * factor)
        assert 0 < d.margins["phase_margin_deg"] < 180


def test_overshoot_beyond_passive_damping_is_not_refused_but_named():
    """The EHSA at 5 Hz is overdamped by its valve alone (zeta >> 1): 2 % cannot be
    reached, the bandwidth still is, and the bandwidth from which 2 % is reachable is
    named; there the design reaches it with GAS >= 0."""
    p = aileron()
    d = design.design(p, bandwidth=2 * math.pi * 5, overshoot=0.02)
    assert d.bandwidth["full"] == pytest.approx(2 * math.pi * 5, rel=1e-3)
    assert d.gains["GAS"] == 0.0 and d.full_metrics["overshoot"] < 0.02
    (text,) = d.unreachable
    low = float(text.split("bandwidth >= ")[1].split(" rad/s")[0])
    _k, cass0, m, _ = design.affine_map(p)
    zeta = design.zeta_from_overshoot(0.02)
    assert low == pytest.approx(cass0 / (2 * zeta * m) * design.bandwidth_ratio(zeta),
                                rel=1e-3)
    above = design.gains(p, 1.01 * low / design.bandwidth_ratio(zeta), zeta)
    assert above["GAS"] > 0
    # ... which this 100 Hz valve cannot follow: the full loop would be unstable.
    with pytest.raises(st.ParameterError, match="unstable"):
        design.design(p, bandwidth=1.5 * low, overshoot=0.02, fit="equivalent")


def test_no_overshoot_is_critical_damping_or_more():
    d = design.design(aileron(), bandwidth=2 * math.pi * 5, overshoot=0.0)
    assert not d.unreachable and d.full_metrics["overshoot"] < 1e-3


def test_ema_current_loop_bandwidth_and_overshoot():
    p = EMA.default().replace(KI=20.0)
    d = design.design(p, bandwidth=300.0, overshoot=0.05, step=1e-5)
    assert not d.unreachable
    assert measured_bandwidth(d.params, 300.0) == pytest.approx(300.0, rel=0.02)


def test_an_overshoot_the_faster_full_loop_cannot_have_is_named_not_refused():
    """The aileron EMA's coil lag (L/R = 2.9 ms) makes its full loop faster than the
    equivalent near 100 Hz: the full model meets 100 Hz at a wn where the passive
    damping (the back-emf's GM·KE/(R·TG²) through 5558 kg of reflected rotor) alone
    gives more than the zeta of a 2 % overshoot. Not refused: GAS = 0, the bandwidth
    met (measured), the overshoot named with the one these gains give the equivalent
    (the full loop, its damping taken by the lag, overshoots more: the check says so)."""
    p, target = aileron_ema(), 2 * math.pi * 100
    d = design.design(p, bandwidth=target, overshoot=0.02, step=1e-5)
    assert d.gains["GAS"] == 0.0 and d.gains["GAD"] == 0.0
    assert d.bandwidth["full"] == pytest.approx(target, rel=1e-3)
    assert measured_bandwidth(d.params, target) == pytest.approx(target, rel=0.02)
    k, cass0, m, kass = design.affine_map(p)
    zeta = cass0 / (2 * math.sqrt(m * (kass + k * d.gains["GAP"])))
    assert zeta > design.zeta_from_overshoot(0.02) and d.zeta == pytest.approx(zeta, rel=1e-9)
    (text,) = d.unreachable
    assert text.startswith("overshoot 0.02") and f"{design.overshoot_of_zeta(zeta):.3g}" in text
    assert d.msd_metrics["overshoot"] < 1e-3 < d.full_metrics["overshoot"]
    assert any("lag" in note for note in d.notes)


def test_a_phase_margin_the_design_lacks_names_the_nearest_bandwidth():
    p = aileron("nullgain")
    d = design.design(p, bandwidth=2 * math.pi * 12, phase_margin=89.0)
    assert any("phase margin 89" in text for text in d.unreachable)
    assert not any("--" in text for text in d.unreachable)  # Python's words, no flags
    b = d.nearest["bandwidth"]
    assert b < 2 * math.pi * 12
    q = p.replace(**d.nearest["gains"])
    assert freqresp.loop_margins(q)["phase_margin_deg"] == pytest.approx(89.0, abs=0.05)


def test_cli_names_the_nearest_design_with_the_margin_by_its_flags(capsys, tmp_path):
    path = tmp_path / "nullgain.toml"
    path.write_text(aileron("nullgain").to_toml())
    assert main(["design", "ehsa", "--params", str(path), "--bandwidth", "12Hz",
                 "--phase-margin", "89"]) == 0
    out = capsys.readouterr().out
    assert "cannot reach: phase margin 89 deg" in out
    assert "the nearest with the phase margin: --set GAP=" in out


def test_cli_bandwidth_with_overshoot_on_the_aileron(capsys, tmp_path):
    path = tmp_path / "aileron.toml"
    path.write_text(aileron().to_toml())
    assert main(["design", "ehsa", "--params", str(path), "--bandwidth", "5Hz",
                 "--overshoot", "2%", "--phase-margin", "45"]) == 0
    out = capsys.readouterr().out
    assert "cannot reach: overshoot 0.02" in out and "phase" in out and "gain" in out
    assert main(["design", "ehsa", "--params", str(path), "--bandwidth", "5Hz",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bandwidth"]["full"] == pytest.approx(2 * math.pi * 5, rel=1e-3)
    assert main(["design", "ehsa", "--params", str(path), "--bandwidth", "5Hz"]) == 0
    gap = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("GAP"))
    assert gap.endswith(" mA/m")  # the display unit, and the value in it
    assert float(gap.split()[2]) == pytest.approx(out["GAP"] * 1e3, rel=1e-5)
    assert out["margins"]["phase_margin_deg"] > 45
    assert out["unreachable"] == []
