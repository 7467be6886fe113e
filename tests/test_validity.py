"""The validity map: the paper's cases inside it, its loss where the spool saturates."""

import control
import numpy as np
import pandas as pd
import pytest

import servotwin as st
from servotwin.analysis import linear, validity
from servotwin.analysis.compare import compare
from servotwin.analysis.validity import Axis, ValidityMap
from servotwin.cli.commands import main
from servotwin.params import EMA


def test_default_ehsa_is_valid_at_the_paper_step_and_not_past_spool_saturation():
    """A step of A starts with Err = A: past CorM/GAP the current limit holds the spool
    target at GM/KSF·CorM = XSM, the spool saturates and the equivalent no longer holds."""
    p = st.EHSA.default()
    saturating = p.CorM / p.GAP  # 1 mm
    amps = np.array([0.09e-3, 0.9e-3, 1.5 * saturating, 3 * saturating])
    m = validity.validity_map(p, Axis("amplitude", amps, "m"),
                              Axis("TSV", np.array([p.TSV, 10 * p.TSV]), "s"))
    paper = m.error[0, :2]
    assert np.all(paper < 0.01)
    assert np.all(m.error[:, 2:] > 0.05)
    assert np.all(m.limits["current"][:, 2:] > 0) and np.all(m.limits["current"][:, :2] == 0)
    # the spool: XS/XSM = GAP·GM/KSF·A/XSM below, XSM itself past saturation
    assert m.uses["XS_use"][0, :2] == pytest.approx(amps[:2] * p.GAP * p.GM / p.KSF / p.XSM,
                                                    rel=0.02)
    assert m.uses["XS_use"][0, 2:] == pytest.approx(1.0, rel=1e-6)
    # at 10·TSV the valve lag alone spoils the small steps: 2 invalid cells at no limit
    assert m.boundary(0.01).startswith(
        "max_rel_diff < 1% (valid) for amplitude <= 0.9 mm while TSV <= 0.05 ms; outside it "
        "the full model reaches current (4 of 6 cells), spool (4 of 6 cells)")
    assert "; 2 of 6 invalid cells reach no limit" in m.boundary(0.01)


def test_paper_load_and_ramp_cases_are_valid_and_ramps_past_the_rate_limit_are_not():
    """The ramp case follows 0.1 m/s with the spool open as far as the linearised model
    says (0.85 XSM at most, 0.64 XSM once steady); at twice the rate
    limit GQ·XSM/AJ = 0.156 m/s no spool opening can pass the flow, the spool saturates
    and the equivalent does not hold."""
    p = st.EHSA.default()
    tsv = Axis("TSV", np.array([p.TSV]), "s")
    load = validity.validity_map(p, Axis("load", np.array([8000.0]), "N"), tsv)
    assert load.error[0, 0] < 0.01
    q = p.replace(GAP="1e5 mA/m")
    vmax = q.GQ * q.XSM / q.AJ
    ramp = validity.validity_map(q, Axis("slope", np.array([0.1, 2 * vmax]), "m/s"), tsv)
    assert ramp.error[0, 0] < 0.01
    t = np.linspace(0.0, 0.05, 5001)
    spool = control.forced_response(linear.command_system(linear.linearise(q), "XS"), t,
                                    0.1 * t).outputs
    assert ramp.uses["XS_use"][0, 0] == pytest.approx(np.max(spool) / q.XSM, rel=1e-3)
    assert ramp.error[0, 1] > 0.05 and ramp.uses["XS_use"][0, 1] == pytest.approx(1.0)


@pytest.mark.parametrize("model, changes, lag, fast_limits", [
    (st.EHSA, {"GAP": "1e5 mA/m", "Kaer": "2e8 N/m"}, "TSV", ["pressure"]),
    (EMA, {"GAP": "6.25e5 V/m", "Kaer": "2e8 N/m"}, "L", [])])
def test_stiff_case_error_is_the_valve_or_coil_lag(model, changes, lag, fast_limits):
    """The paper's stiff case: its crossover Krel/Cass = 1562 rad/s makes the default
    TSV = 50 us (or L/R) a lag of 0.08 rad. No limit is reached, so the equivalence error
    is that of the linearised full model against the MSD (python-control): above 1 %.
    Ten times faster the error falls below 1 %; the EHSA's spool then opens at once to
    GM/KSF·GAP·0.09 mm = 0.45 mm, and GP·XS = 2.25e7 Pa tops PSR for a moment."""
    p = model.default().replace(**changes)
    t = np.linspace(0.0, 0.05, 20001)
    msd = control.step_response(linear.command_system(linear.msd_statespace(p)), t).outputs
    values = np.array([getattr(p, lag) / 10, getattr(p, lag)])
    m = validity.validity_map(p, Axis("amplitude", np.array([9e-5]), "m"),
                              Axis(lag, values, "s" if lag == "TSV" else "H"))
    reached = [[name for name in m.limits if m.limits[name][j, 0] > 0] for j in range(2)]
    assert reached == [fast_limits, []]
    for j, value in enumerate(values):
        if reached[j]:
            continue
        full = control.step_response(
            linear.command_system(linear.linearise(p.replace(**{lag: value}))), t).outputs
        expected = np.max(np.abs(full - msd)) / np.max(np.abs(msd))
        assert m.error[j, 0] == pytest.approx(expected, rel=1e-3)
    assert m.error[0, 0] < 0.01 < m.error[1, 0] < 0.05


def test_summed_equivalent_is_the_direct_one():
    """The equivalent's run on a step, a ramp and a load at once, summed from its unit
    runs, gives the error compare() measures on the same inputs."""
    p = st.EHSA.default()
    m = validity.validity_map(p, Axis("amplitude", np.array([2e-4, 5e-4]), "m"),
                              Axis("load", np.array([4000.0, 2e4]), "N"))
    for j, load in enumerate(m.y.values):
        for i, amp in enumerate(m.x.values):
            cmp = compare(p, st.step(amp), st.step(load), dt=linear.accurate_dt(p))
            assert m.error[j, i] == pytest.approx(cmp.max_rel_diff, rel=1e-9)
    _, drive, _ = validity.point(p, Axis("slope", np.array([0.05]), "m/s"), m.x, 0.05, 3e-4)
    command, _ = validity.inputs_of(drive)
    assert command.value(np.array([0.01])) == pytest.approx(3e-4 + 0.05 * 0.01)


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
    m = validity.validity_map(p, Axis("amplitude", amps, "m"), Axis("L", np.array([p.L]), "H"))
    assert np.all(m.error[0, :2] < 0.01)
    assert m.error[0, 2] > 0.05 and m.limits["current"][0, 2] > 0
    assert m.limits["current"][0, 0] == 0
    assert [a.name for a in validity.default_axes(p, 2)] == ["amplitude", "L"]


def test_cli_writes_the_map(tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["validity", "ehsa", "--x", "amplitude:0.1mm:3mm:3", "--y",
                 "TSV:0.02ms:0.2ms:2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("max_rel_diff < 1%") and "max_rel_diff < 5%" in text
    frame = pd.read_csv(out / "validity.csv")
    assert len(frame) == 6 and "XS_use" in frame.columns
    assert (out / "validity.png").exists()


@pytest.mark.parametrize("argv, match", [
    (["validity", "msd"], "not a full model"),
    (["validity", "ehsa", "--x", "TSV:1:2:3:4"], "expected NAME"),
    (["validity", "ehsa", "--x", "slope:1:0.1"], "range"),
])
def test_cli_bad_input_exits_2_with_one_line(argv, match, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err
