"""The command line as a user runs it (positive paths; bad input is in test_bad_input)."""

import json

import pandas as pd
import pytest

from servotwin import EHSA
from servotwin.cli.commands import UNBOUNDED, main


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_equivalent_json_on_the_defaults(capsys):
    out = _json(capsys, ["equivalent", "ehsa", "--json"])
    assert out["Krel"] == pytest.approx(5e7, rel=1e-12)
    assert out["Cass"] == pytest.approx(320050.0, rel=1e-12)
    assert out["Crel"] == 0.0 and out["Kass"] == 0.0 and out["M"] == 200.0


def test_set_with_units_changes_krel(capsys):
    out = _json(capsys, ["equivalent", "ehsa", "--set", "GAP=1e5 mA/m", "--json"])
    assert out["Krel"] == pytest.approx(5e8, rel=1e-12)
    out = _json(capsys, ["equivalent", "ehsa", "--set", "GAP=100", "--json"])  # bare is SI
    assert out["Krel"] == pytest.approx(5e8, rel=1e-12)


def test_params_file_round_trip(capsys, tmp_path):
    assert main(["params", "ehsa"]) == 0
    text = capsys.readouterr().out
    assert 'GAP = "1e4 mA/m"' in text
    path = tmp_path / "ehsa.toml"
    path.write_text(text.replace('GAP = "1e4 mA/m"', 'GAP = "2e4 mA/m"'))
    assert EHSA.read(path).to_toml() == text.replace('"1e4 mA/m"', '"2e4 mA/m"')
    out = _json(capsys, ["equivalent", "ehsa", "--params", str(path), "--json"])
    assert out["Krel"] == pytest.approx(1e8)


def test_every_parameter_is_described(capsys):
    assert main(["params", "ehsa"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if "=" in ln and "model" not in ln]
    assert len(lines) == len(EHSA.names())
    assert all("  # " in ln for ln in lines)


@pytest.mark.parametrize("ext", ["csv", "parquet"])
def test_simulate_writes_the_papers_signal_names(tmp_path, ext, capsys):
    out = tmp_path / f"run.{ext}"
    assert main(["simulate", "ehsa", "--command", "step:0.9mm", "--t-end", "20 ms",
                 "--out", str(out), "--plot", str(tmp_path / "run.png")]) == 0
    frame = pd.read_csv(out) if ext == "csv" else pd.read_parquet(out)
    assert list(frame.columns) == ["t", "ComC", "Err", "Cor", "XS", "PJ", "XJ", "DXJ", "FR"]
    assert frame["ComC"].iloc[-1] == pytest.approx(9e-4)
    assert (tmp_path / "run.png").stat().st_size > 1000
    assert "limits reached: none" in capsys.readouterr().out


def test_simulate_msd_columns_and_load_sign(tmp_path):
    out = tmp_path / "msd.csv"
    assert main(["simulate", "msd", "--load", "step:8kN", "--t-end", "0.1", "--out",
                 str(out)]) == 0
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["t", "y", "F", "x", "v"]
    assert frame["F"].iloc[-1] == -8000.0
    assert frame["x"].iloc[-1] == pytest.approx(-8000.0 / 5e7, rel=1e-3)


def test_compare_json(capsys):
    out = _json(capsys, ["compare", "ehsa", "--command", "step:0.9mm", "--json"])
    assert out["max_rel_diff"] <= 0.01
    assert out["limits_reached"] == []


def test_compare_reports_spool_saturation(capsys):
    out = _json(capsys, ["compare", "ehsa", "--command", "step:5mm", "--set", "CorM=inf",
                         "--json"])
    assert "spool" in out["limits_reached"]
    assert out["max_rel_diff"] > 0.05  # the equivalent cannot follow a rate-limited servo
    assert 0 < out["limit_share"]["spool"] < 1
    assert any("spool limit" in note for note in out["notes"])
    # The saturated surface moves at the spool's rate GQ·XSM/AJ, which the metrics show.
    p = EHSA.default()
    rate = out["metrics_full"]["peak_rate"]
    assert rate == pytest.approx(p.GQ * p.XSM / p.AJ, rel=0.01)
    assert out["metrics_full"]["peak_rate_use"] == pytest.approx(1.0, rel=0.01)


def test_compare_validity_checks_are_the_lag_and_stiffness_ratios(capsys):
    p = EHSA.default().replace(Kaer=2e7)
    out = _json(capsys, ["compare", "ehsa", "--set", "Kaer=2e7", "--set", "TSV=2ms",
                         "--command", "step:0.1mm", "--t-end", "0.01", "--json"])
    crossover = p.GAP * p.GM / p.KSF * p.GP * p.AJ / (p.CJ + p.GP / p.GQ * p.AJ**2)
    assert out["checks"]["lag_x_crossover"] == pytest.approx(2e-3 * crossover, rel=1e-12)
    assert out["checks"]["Kass_over_Krel"] == pytest.approx(2e7 / 5e7, rel=1e-12)
    assert any("TSV" in note for note in out["notes"])
    assert any("Kass/Krel" in note for note in out["notes"])
    # Metrics that do not apply are null: strict JSON, no NaN.
    assert out["metrics_full"]["ramp_lag"] is None


def test_paper_writes_figures_csvs_and_summary(tmp_path, capsys):
    out = tmp_path / "paper"
    assert main(["paper", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    rows = {(r["model"], r["case"]): r for r in summary["cases"]}
    assert {case for _, case in rows} == {"step", "load", "ramp", "stiff"}
    keys = {"model", "case", "M", "Kass", "Krel", "Crel", "Cass", "zeta", "wn", "final_full",
            "final_equivalent", "max_rel_diff", "nrmse", "limits_reached"}
    for (model, case), row in rows.items():
        assert keys <= set(row)
        assert (out / f"{model}_{case}.png").stat().st_size > 1000
        frame = pd.read_csv(out / f"{model}_{case}.csv")
        assert {"t", "XJ", "x_eq"} <= set(frame.columns)
    assert rows[("ehsa", "stiff")]["max_rel_diff"] <= 0.05
    assert "| ehsa | step |" in (out / "summary.md").read_text()


def test_top_level_names_load_on_first_use():
    import subprocess
    import sys

    code = ("import sys, servotwin as st; assert 'xarray' not in sys.modules; "
            "assert callable(st.simulate_batch) and callable(st.linearise); "
            "assert st.Monitor.__name__ == 'Monitor'; print(sorted(st.LAZY) == "
            "sorted(n for n in st.LAZY if hasattr(st, n)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "True"


@pytest.mark.parametrize("changes, name", [
    (["AJ=2.21e-70", "XSM=1.79e+256"], "rate_limit"),  # GQ·XSM/AJ overflows
    (["GAP=0"], "Kass_over_Krel"),  # no position feedback: Krel = 0
    (["GAP=0"], "linear_step"),  # and no step that saturates anything
])
def test_an_unbounded_check_is_said_in_words_not_as_inf(capsys, changes, name):
    argv = ["equivalent", "ehsa"] + [a for c in changes for a in ("--set", c)]
    assert main(argv) == 0
    line = next(x for x in capsys.readouterr().out.splitlines()
                if x.startswith(f"check: {name} = "))
    assert line == f"check: {name} = {UNBOUNDED[name]}"


def test_no_position_feedback_is_said_and_no_nan_share_is_printed(capsys):
    assert main(["equivalent", "ehsa", "--set", "GAP=0"]) == 0
    out = capsys.readouterr().out
    assert "no position feedback" in out
    assert "nan" not in out.lower()


@pytest.mark.parametrize("command", ["simulate", "compare"])
def test_a_run_with_nothing_to_move_it_says_so(capsys, command):
    assert main([command, "ehsa", "--t-end", "0.005"]) == 0
    assert "rests at zero" in capsys.readouterr().err
    assert main([command, "ehsa", "--t-end", "0.005", "--command", "step:0.1mm"]) == 0
    assert "rests at zero" not in capsys.readouterr().err


def test_a_negative_steps_peak_keeps_its_sign(capsys):
    assert main(["simulate", "msd", "--command", "step:-1mm", "--t-end", "0.01"]) == 0
    peak = float(capsys.readouterr().out.split("peak ")[1].split(" m")[0])
    assert -1.1e-3 < peak < -0.5e-3  # below zero, near the step (it was printed as |peak|)
