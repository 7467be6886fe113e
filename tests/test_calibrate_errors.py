"""The calibration's own errors name its Python arguments (the command line's name its
flags), and the parameter file's equivalent it keeps for `health`: the paper's formula
Krel = GAP (GM/KSF) GP AJ, absent when no parameter file was given."""

import pytest

from servotwin import ParameterError
from servotwin.cli import main
from servotwin.monitoring.calibrate import Calibration, calibrate
from test_calibrate import AILERON, cal, nominal  # noqa: F401 (fixtures)


def test_write_names_its_argument_and_the_cli_its_flag(cal, nominal, tmp_path,  # noqa: F811
                                                       capsys):
    with pytest.raises(ParameterError) as err:
        cal.write(tmp_path / "monitor.txt")
    assert str(err.value).startswith("path: ") and "--out" not in str(err.value)
    record = tmp_path / "n.csv"
    nominal[0].write(record)
    assert main(["monitor", "calibrate", str(record), "--out", str(tmp_path / "m.txt")]) == 2
    assert "--out" in capsys.readouterr().err
    assert not (tmp_path / "monitor.txt").exists() and not (tmp_path / "m.txt").exists()


def test_the_formula_is_the_paper_s_and_reads_back(cal, tmp_path):  # noqa: F811
    p = AILERON
    assert cal.formula["Krel"] == pytest.approx(p.GAP * p.GM / p.KSF * p.GP * p.AJ, rel=1e-9)
    path = tmp_path / "monitor.toml"
    cal.write(path)
    assert "[formula]" in path.read_text()
    assert Calibration.read(path).formula == cal.formula


def test_without_a_parameter_file_there_is_no_formula(nominal, tmp_path):  # noqa: F811
    bare = calibrate(nominal, None)
    assert bare.formula == {}
    path = tmp_path / "monitor.toml"
    bare.write(path)
    assert "[formula]" not in path.read_text()
    assert Calibration.read(path).formula == {}
