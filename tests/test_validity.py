"""The validity map: the paper's cases inside it, its loss where the spool saturates."""

import numpy as np
import pandas as pd
import pytest

import servotwin as st
from servotwin import validity
from servotwin.cli import main
from servotwin.params import EMA
from servotwin.validity import Axis, ValidityMap


def test_default_ehsa_is_valid_at_the_paper_step_and_not_past_spool_saturation():
    """A step of A starts with Err = A: past CorM/GAP the current limit holds the spool
    target at GM/KSF·CorM = XSM, the spool saturates and the equivalent no longer holds."""
    p = st.EHSA.default()
    saturating = p.CorM / p.GAP  # 1 mm
    amps = np.array([0.09e-3, 0.9e-3, 1.5 * saturating, 3 * saturating])
    m = validity.validity_map(p, Axis("amplitude", amps, "m"),
                              Axis("TSV", np.array([p.TSV, 10 * p.TSV]), "s"), workers=2)
    paper = m.error[0, :2]
    assert np.all(paper < 0.01)
    assert np.all(m.error[:, 2:] > 0.05)
    assert np.all(m.limits["current"][:, 2:] > 0) and np.all(m.limits["current"][:, :2] == 0)
    run = st.simulate(p, st.step(amps[2]))
    assert np.max(np.abs(run["XS"])) == pytest.approx(p.XSM, rel=1e-9)
    assert m.boundary(0.01).startswith("max_rel_diff < 1% (valid) for amplitude <= 0.9 mm "
                                       "while TSV <= 0.05 ms")


def test_paper_load_case_is_valid():
    p = st.EHSA.default()
    m = validity.validity_map(p, Axis("load", np.array([8000.0]), "N"),
                              Axis("TSV", np.array([p.TSV]), "s"), workers=1)
    assert m.error[0, 0] < 0.01


def test_stiff_case_error_falls_with_the_valve_lag():
    """The stiff case's crossover Krel/Cass = 1562 rad/s makes TSV = 50 us a lag of
    0.08 rad: the equivalent needs a faster valve there."""
    p = st.EHSA.default().replace(GAP="1e5 mA/m", Kaer="2e8 N/m")
    tsv = np.array([2e-6, 1e-5, 5e-5])
    m = validity.validity_map(p, Axis("amplitude", np.array([9e-5]), "m"),
                              Axis("TSV", tsv, "s"), workers=1)
    err = m.error[:, 0]
    assert np.all(np.diff(err) > 0)
    assert err[0] < 0.01 and err[-1] < 0.05


def synthetic(error):
    ny, nx = error.shape
    x = Axis("amplitude", np.geomspace(1e-4, 1e-2, nx), "m")
    y = Axis("TSV", np.geomspace(1e-5, 1e-3, ny), "s")
    return ValidityMap(st.EHSA.default(), x, y, np.asarray(error, float),
                       {"spool": np.asarray(error) > 0.01})


def test_boundary_words_for_a_corner_region():
    err = np.full((3, 3), 0.5)
    err[:2, :2] = 0.001
    text = synthetic(err).boundary(0.01)
    assert text.startswith("max_rel_diff < 1% (valid) for amplitude <= 1 mm while TSV <= 0.1 ms")
    assert "reaches spool (5 of 5 cells)" in text and "reach no limit" not in text
    m = synthetic(err)
    m.limits["spool"][0, 2] = False  # an invalid cell at no limit
    assert "spool (4 of 5 cells); 1 of 5 invalid cells reach no limit" in m.boundary(0.01)


def test_boundary_words_when_valid_above_a_threshold():
    err = np.full((3, 3), 0.5)
    err[:, 1:] = 0.001  # the friction-like map: valid for the large amplitudes
    text = synthetic(err).boundary(0.01)
    assert "amplitude >= 1 mm" in text and "any TSV in 0.01 ms .. 1 ms" in text
    assert synthetic(np.zeros((2, 2))).boundary() == "max_rel_diff < 1% everywhere on the map"
    assert synthetic(np.ones((2, 2))).boundary() == "max_rel_diff < 1% nowhere on the map"


def test_write_gives_figure_table_and_words(tmp_path):
    err = np.array([[0.001, 0.03], [0.02, 0.2]])
    text = validity.write(synthetic(err), tmp_path)
    frame = pd.read_csv(tmp_path / "validity.csv")
    assert list(frame.columns) == ["amplitude", "TSV", "max_rel_diff", "at_spool"]
    assert frame["max_rel_diff"].tolist() == pytest.approx(err.ravel().tolist())
    assert (tmp_path / "validity.png").stat().st_size > 10_000
    assert (tmp_path / "boundary.txt").read_text() == text


def test_axis_text():
    p = st.EHSA.default()
    ax = validity.parse_axis(p, "TSV:0.01ms:1ms:5")
    assert ax.values == pytest.approx(np.geomspace(1e-5, 1e-3, 5))
    lin = validity.parse_axis(p, "FSJ:0:500N:6:lin")
    assert lin.values == pytest.approx(np.linspace(0, 500, 6))
    assert [a.name for a in validity.default_axes(p, 3)] == ["amplitude", "TSV"]


@pytest.mark.parametrize("text, match", [("TSV:1ms", "expected NAME:LOW:HIGH"),
                                         ("FOO:1:2", "not allowed"),
                                         ("TSV:1ms:0.1ms", "range"),
                                         ("TSV:0:1ms", "range"),
                                         ("XSM:0:1mm:3:lin", "outside the allowed range"),
                                         ("TSV:0:1ms:x", "not a whole number")])
def test_bad_axes_are_refused(text, match):
    with pytest.raises(st.ParameterError, match=match):
        validity.parse_axis(st.EHSA.default(), text)


def test_map_refuses_the_msd_and_equal_axes():
    with pytest.raises(st.ParameterError, match="not a full model"):
        validity.validity_map(st.MSD())
    p = st.EHSA.default()
    ax = validity.axis(p, "TSV", 1e-5, 1e-4, 2)
    with pytest.raises(st.ParameterError, match="both axes"):
        validity.validity_map(p, ax, ax)


def test_ema_is_valid_at_the_paper_step_and_not_past_its_current_limit():
    """The stalled motor draws GAP·A/R at t = 0: past ISAT·R/GAP (1.2 mm) the current
    limit caps the force and the equivalent no longer holds."""
    p = EMA.default()
    limit = p.ISAT * p.R / p.GAP
    amps = np.array([0.09e-3, 0.9e-3, 5 * limit])
    m = validity.validity_map(p, Axis("amplitude", amps, "m"),
                              Axis("L", np.array([p.L]), "H"), workers=1)
    assert np.all(m.error[0, :2] < 0.01)
    assert m.error[0, 2] > 0.05 and m.limits["current"][0, 2] > 0
    assert m.limits["current"][0, 0] == 0
    assert [a.name for a in validity.default_axes(p, 2)] == ["amplitude", "L"]


def test_cli_writes_the_map(tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["validity", "ehsa", "--x", "amplitude:0.1mm:3mm:3", "--y",
                 "TSV:0.02ms:0.2ms:2", "--workers", "1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("max_rel_diff < 1%") and "max_rel_diff < 5%" in text
    assert len(pd.read_csv(out / "validity.csv")) == 6
    assert (out / "validity.png").exists()


@pytest.mark.parametrize("argv, match", [
    (["validity", "msd"], "not a full model"),
    (["validity", "ehsa", "--x", "TSV:1:2:3:4"], "expected NAME"),
    (["validity", "ehsa", "--workers", "0"], "--workers"),
])
def test_cli_bad_input_exits_2_with_one_line(argv, match, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err
