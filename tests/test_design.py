"""Gains from targets: the inverse of eqs. 4-10, checked on the MSD and the full model."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.analysis import design, freqresp
from servotwin.cli.commands import main
from servotwin.params import EMA


def ehsa_gains(p, wn, zeta):
    """Eqs. 4-8 solved by hand for GAP and GAS (GAD = 0)."""
    k = p.GM / p.KSF * p.GP * p.AJ
    return (p.MJ * wn**2 - p.Kaer) / k, (2 * zeta * wn * p.MJ - p.CJ - p.GP / p.GQ * p.AJ**2) / k


def ema_gains(p, wn, zeta):
    """The EMA's relations solved by hand: Krel = GAP·GM/(R·TG), Cass = CJ + CM/TG² +
    GM·KE/(R·TG²) + GAS·GM/(R·TG), M = MJ + JM/TG²."""
    k = p.GM / (p.R * p.TG)
    m = p.MJ + p.JM / p.TG**2
    cass0 = p.CJ + p.CM / p.TG**2 + p.GM * p.KE / (p.R * p.TG**2)
    return (m * wn**2 - p.Kaer) / k, (2 * zeta * wn * m - cass0) / k


@pytest.mark.parametrize("p, by_hand", [(st.EHSA.default(), ehsa_gains),
                                        (st.EHSA.default().replace(Kaer=2e7), ehsa_gains),
                                        (EMA.default(), ema_gains),
                                        (EMA.default().replace(Kaer=2e7), ema_gains)])
@pytest.mark.parametrize("wn, zeta", [(1500.0, 0.7), (2500.0, 0.4), (1200.0, 1.2)])
def test_gains_are_the_inverse_of_the_equivalence(p, by_hand, wn, zeta):
    g = design.gains(p, wn, zeta)
    gap, gas = by_hand(p, wn, zeta)
    assert g["GAP"] == pytest.approx(gap, rel=1e-9)
    assert g["GAS"] == pytest.approx(gas, rel=1e-9)
    assert g["GAD"] == 0.0
    eq = st.equivalent(p.replace(**g))
    assert eq.wn == pytest.approx(wn, rel=0.01)
    assert eq.zeta == pytest.approx(zeta, rel=0.01)


@settings(max_examples=60, deadline=None)
@given(model=hs.sampled_from([st.EHSA, EMA]), damping=hs.sampled_from(["GAS", "GAD"]),
       wn=hs.floats(1200.0, 2e4), excess=hs.floats(1.0, 5.0), kaer=hs.floats(0.0, 1e8))
def test_any_reachable_target_round_trips(model, damping, wn, excess, kaer):
    """zeta from `excess` times the passive zeta Cass0/(2·wn·M), always reachable."""
    p = model.default().replace(Kaer=kaer)
    passive = st.equivalent(p.replace(GAP=0.0, GAS=0.0, GAD=0.0)).msd
    zeta = excess * passive.Cass / (2 * wn * passive.M)
    eq = st.equivalent(p.replace(**design.gains(p, wn, zeta, damping)))
    assert eq.wn == pytest.approx(wn, rel=1e-9)
    assert eq.zeta == pytest.approx(zeta, rel=1e-9)


@pytest.mark.parametrize("model", [st.EHSA, EMA])
def test_derivative_damping_gives_the_same_wn_and_zeta(model):
    g = design.gains(model.default(), 1800.0, 0.6, damping="GAD")
    assert g["GAS"] == 0.0 and g["GAD"] > 0
    eq = st.equivalent(model.default().replace(**g))
    assert eq.wn == pytest.approx(1800.0, rel=0.01)
    assert eq.zeta == pytest.approx(0.6, rel=0.01)


@pytest.mark.parametrize("model", [st.EHSA, EMA])
def test_bandwidth_and_overshoot_targets_are_met_on_the_msd(model):
    # fit="equivalent": the gains for the equivalent alone, the only design before
    # issue 10 (its full model is 7 % faster: test_bandwidth_is_met_on_the_full_model).
    d = design.design(model.default(), bandwidth=2000.0, overshoot=0.05, step=1e-5,
                      fit="equivalent")
    assert d.msd_metrics["overshoot"] == pytest.approx(0.05, rel=0.01)
    curve = freqresp.linear_curves(d.equivalent.msd, np.geomspace(10.0, 1e5, 400))[0]
    assert curve.bandwidth_3db == pytest.approx(2000.0, rel=0.01)


@pytest.mark.parametrize("model", [st.EHSA, EMA])
@pytest.mark.parametrize("wn, zeta", [(1500.0, 0.7), (3000.0, 0.4)])
def test_designed_msd_step_gives_back_wn_and_zeta(model, wn, zeta):
    """The designed equivalent's simulated step overshoots by exp(-pi·zeta/sqrt(1 -
    zeta²)) and peaks at pi/(wn·sqrt(1 - zeta²)): read back, both meet the targets."""
    d = design.design(model.default(), wn=wn, zeta=zeta, step=1e-5)
    overshoot = d.msd_metrics["overshoot"]
    assert overshoot == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)),
                                      rel=0.01)
    log = math.log(overshoot)
    zeta_back = -log / math.sqrt(math.pi**2 + log**2)
    run = d.comparison.equivalent
    t_peak = run.t[np.argmax(run.position)]
    assert zeta_back == pytest.approx(zeta, rel=0.01)
    assert math.pi / (t_peak * math.sqrt(1 - zeta_back**2)) == pytest.approx(wn, rel=0.01)


def test_check_says_when_the_valve_lag_spoils_the_design():
    """No limit on a 0.01 mm step, yet the 50 us valve lag at a 1071 rad/s crossover
    puts the full model 2.5 % off the design; a 1 us valve keeps it within 1 %."""
    p = st.EHSA.default()
    slow = design.design(p, wn=1500.0, zeta=0.7, step=1e-5)
    assert slow.follows and slow.comparison.max_rel_diff > 0.01
    assert any("no limit reached" in note and "5e-05 s" in note for note in slow.notes)
    fast = design.design(p.replace(TSV=1e-6), wn=1500.0, zeta=0.7, step=1e-5)
    assert fast.comparison.max_rel_diff < 0.01
    assert not any("no limit reached" in note for note in fast.notes)


@pytest.mark.parametrize("model", [st.EHSA, EMA])
def test_full_model_cannot_follow_a_fast_design_on_a_large_step(model):
    """wn = 1500 rad/s on 0.9 mm asks for more than the limits give (EHSA: CorM, and the
    rate GQ·XSM/AJ; EMA: VSAT, ISAT): the check says so."""
    d = design.design(model.default(), wn=1500.0, zeta=0.7)
    assert not d.follows and d.limits_reached
    assert any("cannot follow" in note for note in d.notes)
    small = design.design(model.default(), wn=1500.0, zeta=0.7, step=1e-5)
    assert small.follows and not any("cannot follow" in note for note in small.notes)


def test_ehsa_fast_design_is_rate_limited():
    p = st.EHSA.default()
    d = design.design(p, wn=1500.0, zeta=0.7)
    vmax = p.GQ * p.XSM / p.AJ
    assert d.full_metrics["peak_rate"] == pytest.approx(vmax, rel=0.01)
    assert d.msd_metrics["peak_rate"] > 2 * vmax  # what the design would need
    assert any("rate limit" in note for note in d.notes)


def test_unreachable_damping_is_refused_with_the_way_out():
    """The valve's own damping GP/GQ·AJ² + CJ = 320050 N·s/m gives zeta = 0.7 only
    from wn = 320050/(2·0.7·200) = 1143 rad/s."""
    with pytest.raises(st.ParameterError, match=r"wn >= 1143 rad/s"):
        design.gains(st.EHSA.default(), 500.0, 0.7)


@pytest.mark.parametrize("kwargs, match", [
    ({"wn": 1500.0}, "either wn and zeta"),
    ({"wn": 1500.0, "zeta": 0.7, "overshoot": 0.1}, "either wn and zeta"),
    ({"bandwidth": 100.0, "overshoot": 1.5}, "overshoot"),
    ({"wn": -1.0, "zeta": 0.7}, "wn"),
    ({"wn": 1500.0, "zeta": 0.7, "damping": "GAX"}, "damping"),
    ({"bandwidth": 2000.0, "overshoot": 0.05, "damping": "GAD"}, "GAS"),
])
def test_bad_targets_are_refused(kwargs, match):
    with pytest.raises(st.ParameterError, match=match):
        design.design(st.EHSA.default(), **kwargs)


def test_stiffness_alone_above_the_wanted_wn_is_refused():
    p = st.EHSA.default().replace(Kaer=2e8)  # sqrt(Kaer/MJ) = 1000 rad/s
    with pytest.raises(st.ParameterError, match="load stiffness"):
        design.gains(p, 900.0, 0.7)


def test_msd_has_no_gains():
    with pytest.raises(st.ParameterError, match="no gains"):
        design.gains(st.MSD(), 1500.0, 0.7)


def test_cli_json_gains_pass_back_with_set(capsys):
    assert main(["design", "ehsa", "--wn", "1500", "--zeta", "0.7", "--step", "0.01mm",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"GAP", "GAD", "GAS"} <= out.keys() and out["follows"] is True
    argv = ["equivalent", "ehsa", "--json"]
    for item in out["set"]:
        argv += ["--set", item]
    assert main(argv) == 0
    eq = json.loads(capsys.readouterr().out)
    assert eq["wn"] == pytest.approx(1500.0, rel=1e-9)
    assert eq["zeta"] == pytest.approx(0.7, rel=1e-9)


def test_cli_text_names_the_limits(capsys):
    assert main(["design", "ema", "--bandwidth", "300 Hz", "--overshoot", "5%"]) == 0
    out = capsys.readouterr().out
    assert "GAP =" in out and "limits reached: " in out and "--set GAP=" in out


def test_cli_bad_targets_exit_2_with_one_line(capsys):
    assert main(["design", "ehsa", "--wn", "500", "--zeta", "0.7"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("servotwin: error: --zeta 0.7 at")
    assert main(["design", "msd", "--wn", "1500", "--zeta", "0.7"]) == 2
    assert main(["design", "ehsa", "--wn", "fast", "--zeta", "0.7"]) == 2
    assert "--wn" in capsys.readouterr().err


def test_a_damping_whose_check_run_would_not_fit_is_refused():
    # zeta = 1e4 at 500 rad/s: the slow pole is ~0.025 rad/s, a check run of minutes.
    with pytest.raises(st.ParameterError, match="less damping"):
        design.design(st.EHSA.default(), wn=500.0, zeta=1e4)
