"""Prognosis across records: the trend and its crossing against analytic degradation
laws, the tracked Krel against the valve-gain loss that made it (Krel = GAP (GM/KSF) GP
AJ falls with GP), and the command's files."""

import json
import os

import numpy as np
import pandas as pd
import pytest

from servotwin import EHSA, ParameterError, faults
from servotwin.cli.commands import main
from servotwin.monitoring import evaluate
from servotwin.monitoring.health import Threshold, prognose, track

K0 = 5e6


def _table(y, x=None):
    x = np.arange(1, len(y) + 1.0) if x is None else x
    return pd.DataFrame({"x": x, "Krel": y, "Krel_lo": y, "Krel_hi": y,
                         "Krel_fixed": False})


@pytest.mark.parametrize("text, name, below, value, relative",
                         [("Krel<80%", "Krel", True, 0.8, True),
                          ("Cass > 2e5", "Cass", False, 2e5, False)])
def test_thresholds_are_read(text, name, below, value, relative):
    assert Threshold.parse(text) == Threshold(name, below, value, relative)


@pytest.mark.parametrize("text", ["Krel<", "K<80%", "Krel=80%", "Krel<-5%", "Krel<nan"])
def test_bad_thresholds_are_refused(text):
    with pytest.raises(ParameterError, match="threshold"):
        Threshold.parse(text)


def test_a_linear_loss_crosses_where_the_line_does():
    """K = K0 (1 - 0.01 x) with 0.2 % scatter crosses 80 % at x = 20."""
    rng = np.random.default_rng(0)
    x = np.arange(1, 13.0)
    y = K0 * (1 - 0.01 * x) * (1 + 0.002 * rng.standard_normal(len(x)))
    p = prognose(_table(y), "Krel<80%", baseline=K0)
    assert p.degree == 1 and p.interval[0] <= 20.0 <= p.interval[1]
    assert p.crossing == pytest.approx(20.0, abs=1.0)
    assert p.interval[1] - p.interval[0] < 6.0 and not p.crossed


def test_an_accelerating_loss_is_fitted_with_its_curve():
    x = np.arange(1, 31.0)
    y = K0 * (1 - 2e-4 * x**2)  # 80 % at x = sqrt(1000) = 31.6
    p = prognose(_table(y * (1 + 1e-4 * np.sin(x))), "Krel<80%", baseline=K0)
    assert p.degree == 2 and p.crossing == pytest.approx(np.sqrt(1000.0), rel=0.01)


def test_no_trend_no_crossing():
    y = K0 * (1 + 0.001 * np.random.default_rng(1).standard_normal(20))
    p = prognose(_table(y), "Krel<80%", baseline=K0)
    assert np.isinf(p.crossing) or p.crossing > 20 * 10


def test_a_held_coefficient_cannot_be_tracked():
    table = _table(np.full(5, K0)).rename(columns=lambda c: c.replace("Krel", "M"))
    table["M_fixed"] = True
    with pytest.raises(ParameterError, match="held"):
        prognose(table, "M<80%")


AILERON = EHSA.default().replace(
    GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7, XSM=3.8e-4,
    GQ=2.866, GP=5.45e10, PSR=207e5, compressible=True, BE=1.5e9, VJ=150e-6, AJ=30e-4,
    MJ=150.0, CJ=50.0, XJM=0.04)


@pytest.fixture(scope="module")
def flights():
    size = evaluate.sizing(AILERON)
    wear = faults.sized_for(AILERON)["valve_gain"]
    out = []
    for n, loss in enumerate((0.0, 0.05, 0.1, 0.15, 0.2)):
        command = evaluate.random_command(np.random.default_rng(40 + n), 0.6, size)
        out.append(faults.run(AILERON, wear.at(severity=loss, onset=0.0, law="step")
                              if loss else None, command, t_end=0.6, seed=n))
    return out


def test_tracked_krel_follows_the_gain_loss(flights):
    table = track(flights, AILERON)
    ratio = table["Krel"] / table["Krel"][0]
    assert np.allclose(ratio, [1.0, 0.95, 0.9, 0.85, 0.8], atol=0.01)
    assert (table["Krel_lo"] < table["Krel"]).all() and (table["Krel"] < table["Krel_hi"]).all()
    assert table["M_fixed"].all()  # no load: M held at the apparent mass


def test_cli_health_writes_table_plot_and_prognosis(flights, tmp_path, capsys):
    paths = []
    for i, rec in enumerate(flights):
        paths.append(str(tmp_path / f"f{i}.csv"))
        rec.write(paths[-1])
    params = tmp_path / "a.toml"
    params.write_text(AILERON.to_toml())
    out = tmp_path / "health"
    assert main(["health", *paths, "--params", str(params), "--out", str(out)]) == 0
    assert sorted(os.listdir(out)) == ["summary.json", "table.csv", "table.md", "trend.png"]
    summary = json.loads((out / "summary.json").read_text())
    # baseline: the first three flights, 0.95 K0; 80 % of it is a 24 % loss, at 5 % a
    # flight reached at flight 1 + 0.24 / 0.05 = 5.8
    lo, hi = summary["crossing_interval"]
    assert not summary["crossed"] and summary["trend"] == "line"
    assert summary["crossing"] == pytest.approx(5.8, abs=0.2) and lo <= 5.8 <= hi
    assert "Threshold Krel < 0.8 x baseline" in capsys.readouterr().out
    assert main(["health", *paths, "--threshold", "Krel<<3", "--out",
                 str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()


def test_health_outputs_interrupted_while_plotting_leave_no_folder(tmp_path, monkeypatch):
    """An interrupt after three of the four files: no folder, no temporary beside it."""
    import signal

    from servotwin.base import interrupt
    from servotwin.monitoring import health

    x = np.arange(1, 13.0)
    p = prognose(_table(K0 * (1 - 0.01 * x)), "Krel<80%", baseline=K0)

    def interrupted(table, prognosis, path):
        raise interrupt.Interrupted(signal.SIGTERM)

    monkeypatch.setattr(health, "plot", interrupted)
    with pytest.raises(interrupt.Interrupted):
        health.write(_table(K0 * (1 - 0.01 * x)).assign(record="r", rms_residual=0.0), p,
                     tmp_path / "health")
    assert os.listdir(tmp_path) == []
