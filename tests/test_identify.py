"""Identification: the MSD coefficients and chosen physical parameters from records,
their intervals, the fault a fitted change points to, and where the calibrated
equivalent beats the formula (and where it does not)."""

import json

import numpy as np
import pytest

from servotwin import EHSA, ParameterError, equivalent, faults, simulate
from servotwin.base.records import Record
from servotwin.cli.commands import main
from servotwin.models import signals
from servotwin.monitoring import evaluate, identify
from servotwin.monitoring.monitor import Monitor, apparent

P = EHSA.default()
FORMULA = equivalent(P).msd  # eqs. 4-8: the truth for the full model's data


def _record(p, seed, t_end=0.2, noise=1e-6, fault=None, load=None):
    command = evaluate.random_command(np.random.default_rng(seed), t_end)
    return faults.run(p, fault, command, load, t_end=t_end, noise=noise, seed=seed)


@pytest.mark.parametrize("noise, tol", [(0.0, 0.01), (1e-6, 0.05)])
def test_krel_and_cass_from_full_model_data(noise, tol):
    rec = _record(P, 3, noise=noise)
    assert all(share == 0 for share in rec.limits.values())  # inside the validity region
    fit = identify.fit_msd(rec, prior=P)
    for name in ("Krel", "Cass"):
        assert fit.values[name] == pytest.approx(getattr(FORMULA, name), rel=tol)


def test_with_a_known_load_the_mass_is_the_apparent_one():
    """A lagged servo's inertia is M + C0*TSV (monitor.apparent), and the fit finds it."""
    load = signals.step(3000.0, 0.05) + signals.sine(2000.0, 15.0)
    fit = identify.fit_msd(_record(P, 4, noise=0.0, load=load), prior=P)
    assert "M" in fit.values
    assert fit.values["M"] == pytest.approx(apparent(P).M, rel=0.02)
    assert fit.values["Krel"] == pytest.approx(FORMULA.Krel, rel=0.01)


def test_intervals_cover_the_truth():
    """50 noisy records made by the MSD itself with the formula coefficients, so the
    truth is exact: the 95 % intervals of Krel and Cass hold it in >= 90 % of them."""
    hits = {"Krel": 0, "Cass": 0}
    for i in range(50):
        command = evaluate.random_command(np.random.default_rng(100 + i), 0.1)
        run = simulate(FORMULA, command=command, t_end=0.1, dt=1e-5, every=10)
        noisy = run["x"] + 1e-6 * np.random.default_rng(i).standard_normal(len(run.t))
        fit = identify.fit_msd(Record(run.t, run["y"], noisy), prior=FORMULA)
        for name in hits:
            lo, hi = fit.interval(name)
            hits[name] += lo <= getattr(FORMULA, name) <= hi
    assert min(hits.values()) >= 45


@pytest.mark.parametrize("fault, names, param", [("leakage", ("CLK", "GQ"), "CLK"),
                                                 ("friction", ("FDJ", "GQ"), "FDJ")])
def test_physical_fit_names_the_fault(fault, names, param):
    f = faults.get("ehsa", fault)
    aged = f.apply(P, 1.0)
    rec = _record(aged, 5, t_end=0.15)
    fit = identify.fit_physical(rec, P, names)
    assert fit.values[param] == pytest.approx(getattr(aged, param), rel=0.1)
    assert identify.diagnose(fit, P)[0] == fault


def test_a_leak_and_a_pressure_gain_cannot_both_be_fitted():
    with pytest.raises(ParameterError, match="CLK and GP"):
        identify.fit_physical(_record(P, 5, t_end=0.01), P, ("CLK", "GP"))


def _rms(msd, rec):
    r, _ = Monitor.for_model(msd, rec.dt, msd=msd).replay(rec.ComC, rec.XJ, rec.FR)
    return float(np.sqrt(np.mean(r**2)))


def test_calibrated_beats_the_formula_on_an_aged_actuator():
    """The formula knows nothing of a leak that has grown; a fit to a record does."""
    aged = P.replace(CLK=faults.get("ehsa", "leakage").severity)
    fit = identify.fit_msd(_record(aged, 6), prior=P)
    held_out = _record(aged, 7, noise=0.0)
    assert _rms(fit.msd, held_out) < 0.2 * _rms(apparent(P), held_out)


def test_formula_beats_a_poorly_excited_calibration():
    """A slow small sine barely tells Krel and Cass apart: the fit's intervals are wide
    and it predicts a step-rich record worse than the formula does."""
    train = faults.run(P, None, signals.sine(1e-4, 1.0), t_end=0.1, seed=1)
    fit = identify.fit_msd(train, prior=P)
    lo, hi = fit.interval("Krel")
    assert hi - lo > 0.2 * FORMULA.Krel
    held_out = _record(P, 8, noise=0.0)
    assert _rms(apparent(P), held_out) < 0.5 * _rms(fit.msd, held_out)


def test_cli_identify_json(tmp_path, capsys):
    path = tmp_path / "rec.csv"
    _record(P, 9, t_end=0.1).write(path)
    assert main(["identify", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for name in ("M", "Kass", "Krel", "Crel", "Cass"):
        lo, hi = out[f"{name}_interval"]
        assert lo <= out[name] <= hi
    assert out["M_fixed"] is True  # no load in the record: M is held
    assert out["Krel"] == pytest.approx(FORMULA.Krel, rel=0.05)


def test_krel_from_a_record_of_instant_steps():
    """A digital command's steps, on the samples: the fit runs the predictor the monitor
    runs (a step is a jump at its sample), so it recovers the formula's Krel and Cass.
    Read as one-sample ramps the same record gives Krel 7 % low."""
    rec = simulate(P, "step:0.3mm@0.01+step:-0.3mm@0.05", t_end=0.1, every=10)
    record = Record(rec.t, rec["ComC"], rec["XJ"])
    fit = identify.fit_msd(record, prior=P)
    for name in ("Krel", "Cass"):
        assert fit.values[name] == pytest.approx(getattr(FORMULA, name), rel=0.01)


def test_a_record_that_excites_nothing_is_refused():
    t = np.arange(200) * 1e-4
    with pytest.raises(ParameterError, match="excites nothing"):
        identify.fit_msd(Record(t, np.zeros_like(t), np.zeros_like(t)), prior=P)
    with pytest.raises(ParameterError, match="samples for"):
        identify.fit_msd(Record(t[:3], np.array([0.0, 1e-4, 1e-4]), np.zeros(3)), prior=P)


def test_an_ema_change_points_to_an_ema_fault():
    """diagnose reads the fault catalogue of the model at hand: a fall of the EMA's
    torque constant is a winding short, not the EHSA's torque-motor fault."""
    from servotwin import EMA

    nominal = EMA.default()
    fit = identify.Fit({"GM": 0.8 * nominal.GM}, {"GM": 0.01 * nominal.GM}, {}, 1e-7, 1000,
                       999)
    assert identify.diagnose(fit, nominal)[0] == "winding_short"
    assert set(identify.signatures(nominal).values()) <= {
        (name, s) for name in faults.faults_for("ema") for s in (-1, 1)}


def test_isolation_does_not_depend_on_where_the_record_clock_starts():
    """The same faulty record, its clock started 5 s later, names the same fault: the
    model runs on the record's time from its first sample, onsets shifted alike."""
    fault = faults.get("ehsa", "valve_gain")
    rec = _record(P, 7, t_end=0.15, fault=fault)
    alarm = fault.onset + 0.01
    name, _ = identify.isolate(rec, P, alarm, 1.5e-6)
    later = Record(rec.t + 5.0, rec.ComC, rec.XJ, rec.FR)
    assert identify.isolate(later, P, alarm + 5.0, 1.5e-6)[0] == name
    assert "valve_gain" in name.split("|")
