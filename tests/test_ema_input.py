"""EMA parameters in and out: units, files, the command line, and bad input."""

import json
import math

import pandas as pd
import pytest

import servotwin as st
from servotwin.cli import main

P = st.EMA.default()

BAD = [
    ({"GAPP": 1.0}, st.ParameterError, ["GAPP", "GAP"]),  # unknown key, with a suggestion
    ({"GAP": "1e4 mA/m"}, st.UnitError, ["GAP", "1e4 mA/m", "V/m"]),  # the EHSA's unit
    ({"KE": "0.1 V*s"}, st.UnitError, ["KE", "V*s/rad"]),  # a speed constant without rad
    ({"R": -0.5}, st.ParameterError, ["R", "-0.5", "(0, inf)"]),
    ({"R": 0.0}, st.ParameterError, ["R", "(0, inf)"]),
    ({"L": "-1 uH"}, st.ParameterError, ["L", "[0, inf)"]),
    ({"TG": math.nan}, st.ParameterError, ["TG", "nan"]),
    ({"ISAT": "nan A"}, st.ParameterError, ["ISAT"]),
    ({"VSAT": -math.inf}, st.ParameterError, ["VSAT"]),
    ({"friction": "coulomb"}, st.ParameterError, ["friction", "'coulomb'", "'borello'"]),
    ({"FSJ": 100.0, "FDJ": 200.0}, st.ParameterError, ["FDJ", "FSJ"]),
    ({"BL": "0.1 mm"}, st.ParameterError, ["BL", "KT"]),  # play needs a compliant drive
    ({"KT": 1e8, "JM": 0.0}, st.ParameterError, ["KT", "JM"]),
]


@pytest.mark.parametrize("values, error, words", BAD)
def test_bad_values_raise_a_specific_error(values, error, words):
    with pytest.raises(error) as info:
        P.replace(**values)
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message


@pytest.mark.parametrize("values, error, words", BAD)
def test_cli_prints_one_line_and_exits_2(values, error, words, capsys):
    argv = ["equivalent", "ema"]
    for key, value in values.items():
        argv += ["--set", f"{key}={value}"]
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("servotwin: error:")
    for word in words:
        assert word in lines[0]


def test_bad_switch_in_a_parameter_file(tmp_path, capsys):
    path = tmp_path / "ema.toml"
    path.write_text('model = "ema"\nfriction = 3\n')
    assert main(["simulate", "ema", "--params", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "friction" in err[0] and "3" in err[0]
    path.write_text('model = "ehsa"\nGAP = "1e4 mA/m"\n')
    with pytest.raises(st.ParameterError, match="model 'ehsa', expected 'ema'"):
        st.EMA.read(path)


def test_units_are_read_into_si():
    p = P.replace(L="25 uH", TG="0.25 mm/rad", JM="0.1 kg*cm^2", KE="0.1 V/(rad/s)",
                  GAP="62.5 V/mm")
    for name in ("L", "TG", "JM", "KE", "GAP"):
        assert getattr(p, name) == pytest.approx(getattr(P, name), rel=1e-12)


def test_params_file_round_trip(capsys, tmp_path):
    assert main(["params", "ema"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("# servotwin parameters, model ema")
    path = tmp_path / "ema.toml"
    path.write_text(text)
    assert st.EMA.read(path) == P
    changed = P.replace(KT="2e8 N/m", BL="0.05 mm", friction="karnopp", XJM=math.inf)
    path.write_text(changed.to_toml())
    assert st.EMA.read(path) == changed


def test_ideal_switches_every_nonlinearity_off():
    p = P.replace(KT=1e8, BL=1e-4, FSJ=100.0, FDJ=50.0).ideal()
    assert (p.L, p.VSAT, p.ISAT, p.XJM, p.KT, p.BL, p.FSJ, p.FDJ) == (
        0.0, math.inf, math.inf, math.inf, math.inf, 0.0, 0.0, 0.0)


def test_cli_simulate_and_compare_the_ema(capsys, tmp_path):
    out = tmp_path / "run.csv"
    assert main(["simulate", "ema", "--command", "step:0.9mm", "--out", str(out)]) == 0
    assert "ema:" in capsys.readouterr().out
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["t", "ComC", "Err", "U", "I", "wM", "XM", "XJ", "DXJ", "FR"]
    assert frame["XJ"].iloc[-1] == pytest.approx(9e-4, rel=1e-3)
    assert main(["compare", "ema", "--load", "step:8kN", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["final_equivalent"] == pytest.approx(-8000.0 / 5e7, rel=1e-3)
    assert summary["max_rel_diff"] <= 0.01
    assert main(["simulate", "ema", "--ideal", "--command", "step:1mm", "--t-end", "0.01"]) == 0
