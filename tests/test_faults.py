"""Faults in the full models: growth laws, and each fault's physical effect checked
against a law it must obey (static stiffness, closed-loop sensor law, a frozen spool)."""

import math

import numpy as np
import pytest

from servotwin import EHSA, EMA, ParameterError, equivalent, faults, simulate
from servotwin.models import signals

P = EHSA.default()


@pytest.mark.parametrize("law, mid, end", [("step", 1.0, 1.0), ("ramp", 0.5, 1.0),
                                           ("exponential", math.expm1(0.5) / math.expm1(1.0),
                                            1.0)])
def test_growth_laws(law, mid, end):
    lev = faults.level(law, [0.099, 0.1 + 0.005, 0.111, 0.2], 0.1, 0.01)
    assert lev[0] == 0.0
    assert lev[1] == pytest.approx(mid, rel=1e-12)
    assert lev[2] == end and lev[3] == 1.0


def test_segments_carry_the_state():
    """A fault that changes nothing, applied over many segments, must give the one-shot
    run: the state crosses each segment boundary intact."""
    idle = faults.get("ehsa", "leakage").at(severity=0.0, onset=0.0, duration=0.05)
    command = signals.step(4e-4, 0.002) + signals.sine(1e-4, 20.0)
    rec = faults.run(P, idle, command, t_end=0.05, noise=0.0)
    ref = simulate(P, command=command, t_end=0.05, every=10)
    assert np.max(np.abs(rec.truth["XJ_true"] - ref["XJ"])) < 1e-12


def test_leakage_softens_the_static_stiffness():
    """Under a constant load the surface settles at -FR/Krel with the leaky Krel
    (the piston's force balance AJ*PJ = FR with PJ = GP*XS/lam)."""
    fault = faults.get("ehsa", "leakage").at(law="step", onset=0.02)
    rec = faults.run(P, fault, None, signals.step(8000.0), t_end=0.12, noise=0.0)
    leaky = equivalent(fault.apply(P, 1.0)).msd.Krel
    lam = 1 + P.GP * fault.severity / P.GQ
    assert leaky == pytest.approx(5e7 / lam, rel=1e-12)
    assert rec.truth["XJ_true"][-1] == pytest.approx(-8000.0 / leaky, rel=1e-4)


def test_sensor_bias_moves_the_surface_not_the_reading():
    """In closed loop the reading XJ + e follows ComC, so the surface settles at ComC - e."""
    fault = faults.get("ehsa", "sensor_bias").at(onset=0.02)
    rec = faults.run(P, fault, signals.step(3e-4), t_end=0.1, noise=0.0)
    assert rec.XJ[-1] == pytest.approx(3e-4, rel=1e-6)
    assert rec.truth["XJ_true"][-1] == pytest.approx(3e-4 - fault.severity, rel=1e-5)


def test_sensor_drift_is_a_ramp_in_the_reading():
    fault = faults.get("ehsa", "sensor_drift").at(onset=0.01)
    rec = faults.run(P, fault, None, t_end=0.03, noise=0.0)
    error = rec.XJ - rec.truth["XJ_true"]
    expected = fault.severity * np.maximum(rec.t - 0.01, 0.0)
    assert np.max(np.abs(error - expected)) < 1e-15


def test_jammed_spool_at_null_holds_the_surface():
    """A spool jammed at null gives no flow: the surface ignores a later command."""
    fault = faults.get("ehsa", "spool_jam").at(onset=0.01)
    rec = faults.run(P, fault, signals.step(4e-4, 0.02), t_end=0.05, noise=0.0)
    after = rec.t >= 0.01
    assert np.max(np.abs(rec.truth["XJ_true"][after])) < 1e-15
    assert np.max(np.abs(rec.truth["XS"][after])) < 1e-15


def test_supply_drop_scales_the_valve():
    p = faults.get("ehsa", "supply").apply(P, 1.0)
    assert p.PSR == pytest.approx(0.7 * P.PSR) and p.GP == pytest.approx(0.7 * P.GP)
    assert p.GQ == pytest.approx(math.sqrt(0.7) * P.GQ)


def test_winding_short_keeps_krel_and_cuts_back_emf_damping():
    """GM/R is unchanged by shorted turns, GM*KE/R falls with them (eqs. of DESIGN 2.4)."""
    e = EMA.default()
    fault = faults.get("ema", "winding_short")
    before, after = equivalent(e).msd, equivalent(fault.apply(e, 1.0)).msd
    assert after.Krel == pytest.approx(before.Krel, rel=1e-12)
    emf = e.GM * e.KE / (e.R * e.TG**2)
    assert before.Cass - after.Cass == pytest.approx(fault.severity * emf, rel=1e-12)


def test_ema_backlash_fault_runs_and_opens_the_play():
    fault = faults.get("ema", "backlash").at(onset=0.01, law="step")
    rec = faults.run(EMA.default(), fault, signals.sine(2e-4, 10.0), t_end=0.05, noise=0.0)
    assert rec.limits["backlash"] > 0


@pytest.mark.parametrize("changes", [{"law": "linear"}, {"onset": -1.0}, {"severity": 1.0},
                                     {"duration": math.nan}])
def test_bad_fault_settings_are_refused(changes):
    name = "valve_gain"
    with pytest.raises(ParameterError, match=name):
        faults.get("ehsa", name).at(**changes)


def test_unknown_fault_names_the_choices():
    with pytest.raises(ParameterError, match="leakage"):
        faults.get("ehsa", "leak")


def test_a_fault_of_another_model_is_refused():
    with pytest.raises(ParameterError, match="backlash.*ema.*ehsa"):
        faults.run(P, faults.get("ema", "backlash"), t_end=0.01)
    with pytest.raises(ParameterError, match="EHSA or EMA"):
        faults.run(equivalent(P).msd, None, t_end=0.01)


@pytest.mark.parametrize("model", ["ehsa", "ema"])
def test_severities_sized_to_the_paper_servo_are_the_catalogue_defaults(model):
    p = EHSA.default() if model == "ehsa" else EMA.default()
    sized = faults.sized_for(p)
    for name, fault in faults.faults_for(model).items():
        assert sized[name].severity == pytest.approx(fault.severity, rel=1e-12), name


def test_a_sized_leak_is_measured_against_the_valve_flow_not_its_null_coefficient():
    """With a datasheet's null pressure gain, GQ/GP is a valve's null leakage, some
    thousandths of its flow; the sized leak passes 40 % of the full no-load flow GQ*XSM
    at supply pressure, as the catalogue's does on the paper's valve (7.5 of 18.75 L/min
    at 200 bar)."""
    p = EHSA.default()
    stiff = p.replace(GP=30.0 * p.GP)  # a null pressure gain: 30x the paper's
    for q in (p, stiff):
        leak = faults.sized_for(q)["leakage"].severity
        assert leak * q.PSR == pytest.approx(0.4 * q.GQ * q.XSM, rel=1e-12)
    assert faults.sized_for(stiff)["leakage"].severity * stiff.GP / stiff.GQ > 10.0


def test_a_table_command_changed_in_place_is_run_anew():
    """Runs reuse a command's samples and their unfaulted start; a table whose values
    are changed in place between runs is a new command, not the one kept."""
    t = np.linspace(0.0, 0.05, 51)
    command = signals.Table(t, np.zeros_like(t))
    still = faults.run(EHSA.default(), None, command, t_end=0.05, noise=0.0)
    command.v[:] = 1e-4
    moved = faults.run(EHSA.default(), None, command, t_end=0.05, noise=0.0)
    assert np.max(np.abs(still.truth["XJ_true"])) < 1e-12
    assert moved.truth["XJ_true"][-1] == pytest.approx(1e-4, rel=0.05)
