"""EMA parameters in and out: units, files, the command line, and bad input."""

import json
import math

import pandas as pd
import pytest

import servotwin as st
from servotwin.cli.commands import main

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
    # The EHSA's other kinds of bad input (tests/test_bad_input.py), on EMA parameters.
    ({"GAP": "6.25e4 kg"}, st.UnitError, ["GAP", "'6.25e4 kg'", "dimension", "V/m"]),
    ({"GAP": "1e4 blorp/m"}, st.UnitError, ["GAP", "'1e4 blorp/m'", "cannot read"]),
    ({"GAP": "6,25e4 V/m"}, st.UnitError, ["GAP", "comma"]),
    ({"GAP": ""}, st.UnitError, ["GAP", "''", "cannot read"]),
    ({"KE": "0.1 V/Hz"}, st.UnitError, ["KE", "'0.1 V/Hz'", "radians"]),  # cycles for radians
    ({"R": math.inf}, st.ParameterError, ["R", "inf", "not allowed", "(0, inf) ohm"]),
    ({"MJ": -40.0}, st.ParameterError, ["MJ", "-40 kg", "outside", "(0, inf) kg"]),
    ({"Kaer": "-2 kN/mm"}, st.ParameterError, ["Kaer", "-2e+06 N/m"]),
    ({"TG": "0 mm/rad"}, st.ParameterError, ["TG", "= 0 mm/rad", "(0, inf) mm/rad"]),
    ({"JM": "-1 kg*cm^2"}, st.ParameterError, ["JM", "-1 kg*cm^2", "[0, inf) kg*cm^2"]),
    ({"VSAT": 0.0}, st.ParameterError, ["VSAT", "0 V", "(0, inf] V"]),
    ({"friction": "true"}, st.ParameterError, ["friction", "'true'"]),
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


@pytest.mark.parametrize("values, words", [
    ({"GAP": None}, ["GAP", "None", "not a number"]),
    ({"MJ": True}, ["MJ", "True"]),
    ({"R": [0.5]}, ["R", "[0.5]"]),
])
def test_values_that_are_not_numbers(values, words):
    with pytest.raises(st.UnitError) as info:
        P.replace(**values)
    for word in words:
        assert word in str(info.value)


def test_constructor_checks_like_replace():
    with pytest.raises(st.ParameterError, match="MJ = -1 kg"):
        st.EMA(MJ=-1.0)
    with pytest.raises(st.ParameterError, match="FDJ = 2 N is larger than FSJ = 1 N"):
        st.EMA(FSJ=1.0, FDJ=2.0)


def test_unstable_dt_is_refused_with_the_bound(capsys):
    # The fastest mode of the default EMA is its electrical pole near R/L = 2e4 rad/s.
    with pytest.raises(st.StepSizeError, match="unstable for the ema model"):
        st.simulate(P, "step:0.9 mm", dt=2e-4)
    assert main(["simulate", "ema", "--dt", "2e-4"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--dt 0.0002 s" in err[0] and "use dt <=" in err[0]


def test_bad_switch_in_a_parameter_file(tmp_path, capsys):
    path = tmp_path / "ema.toml"
    path.write_text('model = "ema"\nfriction = 3\n')
    assert main(["simulate", "ema", "--params", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "friction" in err[0] and "3" in err[0]
    path.write_text('model = "ehsa"\nGAP = "1e4 mA/m"\n')
    with pytest.raises(st.ParameterError, match="model 'ehsa', expected 'ema'"):
        st.EMA.read(path)
    path.write_text('model = "ema"\nGAP = "1e4 mA/m"\n')  # the EHSA's unit in an EMA file
    with pytest.raises(st.UnitError, match="ema.toml.*GAP.*V/m"):
        st.EMA.read(path)
    path.write_text('model = "ema"\nKTT = "1e8 N/m"\n')
    with pytest.raises(st.ParameterError, match="ema.toml.*'KTT'.*KT"):
        st.EMA.read(path)


def test_units_are_read_into_si():
    p = P.replace(L="25 uH", TG="1 mm/rad", JM="1.6 kg*cm^2", KE="0.4 V/(rad/s)",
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
