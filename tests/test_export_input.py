"""Bad input to the exporters: a specific error naming what was wrong, exit 2 on the
command line, nothing written."""

import shutil

import pytest

import servotwin as st
from servotwin.cli.commands import main
from servotwin.export import compiler


@pytest.mark.parametrize("kwargs, match", [
    ({"fmi": 1}, "fmi = 1"),
    ({"fmi": "3"}, "fmi = '3'"),
    ({"dt": -1e-5}, "dt = -1e-05"),
    ({"dt": 1e-2}, "unstable"),
])
def test_bad_options_refused_before_any_file(tmp_path, kwargs, match):
    with pytest.raises(st.ServotwinError, match=match):
        st.export_fmu(st.EHSA.default(), tmp_path / "x.fmu", **kwargs)
    assert list(tmp_path.iterdir()) == []


def test_bad_paths_and_sets(tmp_path):
    with pytest.raises(st.OutputFileError, match=r"ends in \.fmu"):
        st.export_fmu(st.EHSA.default(), tmp_path / "x.zip")
    with pytest.raises(st.OutputFileError, match="does not exist"):
        st.export_fmu(st.EHSA.default(), tmp_path / "no" / "x.fmu")
    with pytest.raises(st.ParameterError, match="not dict"):
        st.export_fmu({"GAP": 1.0}, tmp_path / "x.fmu")
    with pytest.raises(st.ParameterError, match="not int"):
        st.export_monitor(3, tmp_path / "mon")


def test_no_compiler_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    with pytest.raises(compiler.CompilerError, match="no C compiler"):
        st.export_fmu(st.MSD.default(), tmp_path / "x.fmu")
    assert not (tmp_path / "x.fmu").exists()


def test_cli_errors_exit_2(tmp_path, capsys):
    assert main(["export", "fmu", "ehsa", "--fmi", "4"]) == 2
    assert main(["export", "fmu", "msd", "--equivalent", "--out",
                 str(tmp_path / "m.fmu")]) == 2
    assert main(["export", "fmu", "ehsa", "--set", "GAP=-1", "--out",
                 str(tmp_path / "e.fmu")]) == 2
    assert main(["export", "monitor", "--out", str(tmp_path / "m"), "--calibration",
                 str(tmp_path / "none.toml"), "--set", "GAP=1"]) == 2
    err = capsys.readouterr().err
    assert err.count("servotwin: error:") == 4 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == []


@pytest.mark.skipif(not any(shutil.which(c) for c in ("cc", "gcc", "clang")),
                    reason="no C compiler")
def test_cli_writes_the_fmu(tmp_path, capsys):
    out = tmp_path / "ema_eq.fmu"
    assert main(["export", "fmu", "ema", "--equivalent", "--fmi", "3", "--out", str(out)]) == 0
    assert "FMI 3.0" in capsys.readouterr().out
    assert out.stat().st_size > 1000
    assert [p.name for p in tmp_path.iterdir()] == ["ema_eq.fmu"]  # no staging file left
