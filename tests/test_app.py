"""The explorer's logic without a browser: fields in display units, the sized scenario,
runs, checks in words, files in and out. Messages are compared with what the command
line prints for the same input; numbers with the paper's relations (eqs. 4-10) and with
independent computations, never with the app's own output."""

import io
import math

import control
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st_

from servotwin import EHSA, EMA, MSD, compare, equivalent, metrics_of, simulate
from servotwin.analysis.freqresp import HALF_POWER_DB
from servotwin.app import checks, fields, scenario, traces
from servotwin.app.explorer import Explorer, bandwidth, read_datasheet, read_params
from servotwin.cli.commands import main
from servotwin.equivalence.derive import linear_step
from servotwin.errors import InputFileError, ParameterError


def _cli_error(capsys, argv):
    """The one line the command line prints for bad input, without its prefix."""
    assert main(argv) == 2
    line = capsys.readouterr().err.strip()
    assert line.startswith("servotwin: error: ")
    return line.removeprefix("servotwin: error: ")


def _sheet_table(model):
    """The shipped example datasheet of `model` (an aileron actuator) as a dict."""
    import tomllib

    from servotwin.params.datasheet import example

    return tomllib.loads(example(model).read_text())


def _first_order_linear_ehsa():
    """The aileron EHSA with a first-order valve (-45 deg at 60 Hz), the paper's linear
    valve law and the secant pressure gain PSR/XSM."""
    sheet = _sheet_table("ehsa")
    del sheet["servovalve"]["frequency_90"], sheet["servovalve"]["damping"]
    sheet["servovalve"]["frequency_45"] = "60 Hz"
    p = EHSA.from_datasheet(sheet)
    return p.replace(valve_law="linear", GP=p.PSR / p.XSM)


ACTUATORS = {"ehsa": EHSA.default, "ema": EMA.default,
             "ehsa datasheet": lambda: EHSA.from_datasheet(_sheet_table("ehsa")),
             "ema datasheet": lambda: EMA.from_datasheet(_sheet_table("ema")),
             "ehsa first order, linear law": _first_order_linear_ehsa}


# fields ------------------------------------------------------------------------------
@pytest.mark.parametrize("cls", [EHSA, EMA])
def test_every_parameter_is_in_one_of_the_papers_groups(cls):
    grouped = [f.name for _, group in fields.groups(cls) for f in group]
    assert sorted(grouped) == sorted(cls.names())
    titles = [title for title, _ in fields.groups(cls)]
    assert fields.OTHER not in titles
    assert titles[0] == "controller" and titles[-1] == "load"
    assert titles[1] == ("servovalve" if cls is EHSA else "drive")


@pytest.mark.parametrize("cls", [EHSA, EMA])
def test_field_texts_read_back_in_their_display_units(cls):
    p = cls.default()
    for name in p.names():
        text = fields.text_of(p, name)
        back = p.replace(**{name: fields.value_of(cls, name, text)})
        if p.spec(name).choices is None:
            assert getattr(back, name) == pytest.approx(getattr(p, name), rel=1e-5)
        else:
            assert getattr(back, name) == getattr(p, name)


def test_a_bare_number_is_in_the_unit_beside_the_field():
    assert fields.field(EHSA, "GAP").unit == "mA/m"
    assert fields.value_of(EHSA, "GAP", "2e4") == pytest.approx(20.0)  # 2e4 mA/m = 20 A/m
    assert fields.value_of(EHSA, "GAP", "20 A/m") == pytest.approx(20.0)  # a unit as written
    assert fields.value_of(EHSA, "XSM", "0.5") == pytest.approx(5e-4)  # mm
    assert fields.value_of(EHSA, "CorM", "inf") == math.inf
    assert fields.value_of(EMA, "L", "25") == pytest.approx(2.5e-5)  # uH


@pytest.mark.parametrize("model, name, text, cli", [
    ("ehsa", "GAP", "-5", "GAP=-5 mA/m"),
    ("ehsa", "TSV", "-1", "TSV=-1 s"),
    ("ehsa", "GAP", "5 kg", "GAP=5 kg"),
    ("ehsa", "valve_order", "3", "valve_order=3"),
    ("ehsa", "FDJ", "10", "FDJ=10 N"),
    ("ema", "R", "0", "R=0 ohm"),
    ("ema", "ISAT", "nan", "ISAT=nan"),
])
def test_a_refused_value_gets_the_command_lines_message(capsys, model, name, text, cli):
    ex = Explorer(EHSA.default() if model == "ehsa" else EMA.default())
    before = ex.params
    assert not ex.set(name, text)
    assert ex.errors[name] == _cli_error(capsys, ["compare", model, "--set", cli])
    assert ex.params is before  # the last good set stays


@settings(max_examples=40, deadline=None)
@given(name=st_.sampled_from(["GAP", "TSV", "XSM", "PSR", "MJ", "CorM", "friction"]),
       text=st_.text(alphabet="0123456789.-+eE kmgAsNnif/*^", max_size=12))
def test_any_text_in_a_field_is_taken_or_refused_never_raised(name, text):
    ex = Explorer()
    taken = ex.set(name, text)
    assert taken == (name not in ex.errors)
    assert np.all(np.isfinite(ex.comparison.full.position))


# the run ---------------------------------------------------------------------------
def test_gap_moves_krel_and_zeta_as_eqs_4_to_8_say():
    ex = Explorer()
    assert ex.set("GAP", "2e4")  # mA/m
    p = ex.params
    krel = p.GAP * p.GM / p.KSF * p.GP * p.AJ  # eq. 6
    cass = p.CJ + p.GP / p.GQ * p.AJ**2  # eq. 8, GAS = 0
    shown = dict(ex.coefficients())
    assert shown["Krel"] == f"{krel:.6g} N/m" == "1e+08 N/m"
    assert shown["ζ"] == f"{cass / (2 * math.sqrt(p.MJ * krel)):.4g}"


def test_a_field_refused_for_a_relation_is_taken_once_the_relation_holds():
    ex = Explorer()
    assert not ex.set("FDJ", "10")  # N, above FSJ = 0
    assert ex.set("FSJ", "20")
    assert "FDJ" not in ex.errors and ex.params.FDJ == 10.0 and ex.params.FSJ == 20.0


def test_a_bad_scenario_gets_the_command_lines_message(capsys):
    ex = Explorer()
    assert not ex.set("command", "stp:1mm")
    # the field's name where the command line names its flag
    assert "--" + ex.errors["command"] == _cli_error(capsys, ["compare", "ehsa", "--command",
                                                              "stp:1mm"])
    assert not ex.set("load", "step:1mm")  # a position as a load
    assert "--" + ex.errors["load"] == _cli_error(capsys, ["compare", "ehsa", "--load",
                                                           "step:1mm"])
    assert ex.set("command", "ramp:0.1m/s") and "command" not in ex.errors


def test_an_unstable_time_step_is_refused_not_run():
    ex = Explorer()
    assert not ex.set("dt", "1 ms")
    assert "unstable" in ex.errors["dt"]
    assert ex.set("dt", "auto")


def test_the_runs_agree_with_compare_on_the_same_scenario():
    ex = Explorer()
    ex.set("load", "step:8kN@20ms")
    ref = compare(EHSA.default(), "step:0.9mm", "step:8kN@20ms", 0.05)
    np.testing.assert_array_equal(ex.comparison.full.position, ref.full.position)
    # the load case of the paper: the surface gives way by FR/Krel = 8000/5e7 m
    assert ex.comparison.full.position[-1] == pytest.approx(9e-4 - 1.6e-4, rel=2e-3)


# sized defaults ----------------------------------------------------------------------
def test_the_default_scenario_is_the_papers_step_case_for_its_ehsa():
    s = scenario.sized(EHSA.default())
    assert (s.command, s.load, s.t_end, s.dt) == ("step:0.9mm", "", "0.05 s", "auto")


@pytest.mark.parametrize("source", list(ACTUATORS))
def test_the_sized_scenario_settles_and_stays_linear(source):
    p = ACTUATORS[source]()
    s = scenario.sized(p)
    step = float(s.command.removeprefix("step:").removesuffix("mm")) * 1e-3
    assert 0.5 * 0.9 * linear_step(p) < step <= 0.9 * min(linear_step(p), p.XJM)
    t_end = s.t_end_s()
    eq = equivalent(p).msd
    r = simulate(eq, f"step:{step}", t_end=t_end, dt=t_end / 20000)
    final = step * eq.Krel / (eq.Kass + eq.Krel)  # the spring balance of eq. 1
    metrics = metrics_of(r)
    assert metrics["settling_time_2"] < 0.6 * t_end
    assert abs(r.position[-1] - final) < 2e-3 * step
    cmp = Explorer(p).comparison
    assert cmp.full.limits_reached == []


def test_round_down_and_nice():
    assert scenario.round_down(1.0799) == pytest.approx(1.0)
    assert scenario.round_down(0.9) == pytest.approx(0.9)
    assert scenario.nice(0.048) == pytest.approx(0.05)
    assert scenario.nice(0.05) == pytest.approx(0.05)
    assert scenario.nice(0.16) == pytest.approx(0.2)
    assert scenario.nice(5.01) == pytest.approx(10.0)


def test_a_servo_without_limits_or_spring_gets_the_papers_step_and_length():
    s = scenario.sized(EHSA.default().ideal().replace(GAP=0.0))
    assert (s.command, s.t_end) == ("step:0.9mm", "0.05 s")


# the equivalent's numbers ------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(M=st_.floats(1.0, 1e3), Krel=st_.floats(1e4, 1e9),
       Crel=st_.one_of(st_.just(0.0), st_.floats(1e-3, 1e5)),
       Cass=st_.floats(1.0, 1e6), Kass=st_.floats(0.0, 1e9))
def test_bandwidth_halves_the_power_of_the_command_response(M, Krel, Crel, Cass, Kass):
    m = MSD(M=M, Krel=Krel, Crel=Crel, Cass=Cass, Kass=Kass)
    w = bandwidth(m)
    k = Kass + Krel

    def gain(w):
        s = 1j * w
        return abs((Crel * s + Krel) / (M * s * s + (Cass + Crel) * s + k))

    assert gain(w) == pytest.approx(gain(0.0) / math.sqrt(2.0), rel=1e-7)
    below = np.geomspace(w * 1e-4, w, 400)[:-1]
    assert all(gain(x) > gain(0.0) / math.sqrt(2.0) for x in below)  # the first crossing
    ref = control.bandwidth(control.tf([Crel, Krel], [M, Cass + Crel, k]), dbdrop=HALF_POWER_DB)
    if math.isfinite(ref):  # python-control looks in a band of its own, and may miss it
        assert w == pytest.approx(ref, rel=1e-6)


def test_bandwidth_of_a_servo_that_does_not_follow_is_nan():
    assert math.isnan(bandwidth(MSD(M=1.0, Krel=0.0, Cass=1.0, Kass=1.0)))


# checks in words -------------------------------------------------------------------
def test_each_check_of_the_equivalence_has_a_row_with_words():
    ex = Explorer()
    rows = {c.name: c for c in ex.checks()}
    assert set(rows) == set(ex.comparison.eq.checks)
    assert all(c.words for c in rows.values())
    assert rows["lag_x_crossover"].ok and rows["Kass_over_Krel"].ok
    assert rows["linear_step"].value == "1 mm"  # min(CorM, XSM·KSF/GM)/GAP = 10 mA / 1e4 mA/m
    assert rows["rate_limit"].value == "156.2 mm/s"  # GQ·XSM/AJ
    assert ex.notes() == []


def test_an_ema_at_its_current_limit_says_so():
    ex = Explorer(EMA.default())
    assert ex.set("ISAT", "40")  # A; the step's stall current is GAP·step/R = 125 A
    rows = {c.name: c for c in ex.checks()}
    assert rows["linear_step"].ok is False  # ISAT·R/GAP = 0.32 mm < 1 mm
    assert rows["linear_step"].value == "0.32 mm"
    assert rows["limit: current"].ok is False
    assert any("current limit" in n for n in ex.notes())
    assert "current" in dict(ex.coefficients())["limits reached"]


def test_a_slow_valve_and_a_stiff_load_fail_their_checks():
    ex = Explorer()
    assert ex.set("TSV", "0.5 ms") and ex.set("Kaer", "2e7")
    rows = {c.name: c for c in ex.checks()}
    assert rows["lag_x_crossover"].ok is False and rows["Kass_over_Krel"].ok is False
    assert "28.57%" in rows["Kass_over_Krel"].words  # 0.4/1.4 of the command


def test_a_compressible_servo_has_its_hydraulic_mode_checked():
    ex = Explorer(ACTUATORS["ehsa datasheet"]())
    rows = {c.name: c for c in ex.checks()}
    p = ex.params
    assert p.compressible
    wh = math.sqrt(2 * p.BE * p.AJ**2 / (p.VJ * p.MJ))  # the oil springs of both chambers
    m = ex.comparison.eq.msd
    assert rows["hydraulic_wn"].value == f"{wh:.4g} rad/s"
    assert rows["hydraulic_wn"].ok is (wh >= 10 * m.Krel / m.Cass)
    assert rows["lag"].value.startswith("2 ZSV/WSV")
    assert rows["lag"].value == f"2 ZSV/WSV = {2 * p.ZSV / p.WSV * 1e3:.4g} ms"


def test_an_unknown_check_is_shown_plainly():
    cmp = Explorer().comparison
    row = checks.MAKERS.get("new_check", checks._plain)("new_check", 2.5, cmp, None, 1.0)
    assert (row.value, row.ok) == ("2.5", None)


# curves ------------------------------------------------------------------------------
def test_traces_are_in_display_units_and_thinned():
    ex = Explorer()
    tr = ex.traces()
    full = ex.comparison.full
    assert len(tr.t) <= traces.MAX_POINTS + 1
    every = round((tr.t[1] - tr.t[0]) / (full.t[1] * 1e3))
    panels = {p.name: p for p in tr.panels}
    assert list(panels) == ["position", "error", "Cor", "XS", "PJ", "DXJ"]
    np.testing.assert_allclose(panels["position"].lines["XJ (EHSA full)"],
                               full.position[::every] * 1e3)
    assert panels["Cor"].unit == "mA" and panels["Cor"].limit == pytest.approx(10.0)
    assert panels["PJ"].unit == "MPa" and panels["PJ"].limit == pytest.approx(20.0)
    assert {p.name for p in Explorer(EMA.default()).traces().panels} >= {"U", "I", "wM"}


# files -------------------------------------------------------------------------------
def test_the_downloaded_parameter_file_is_read_by_compare(tmp_path, capsys):
    ex = Explorer()
    ex.set("GAP", "2e4")
    ex.set("TSV", "0.1 ms")
    path = tmp_path / "down.toml"
    path.write_text(ex.params_toml())
    assert EHSA.read(path) == ex.params
    assert main(["compare", "ehsa", "--params", str(path), "--json"]) == 0
    assert '"Krel": 100000000.0' in capsys.readouterr().out


def test_the_csv_download_is_the_run_compare_writes(tmp_path):
    ex = Explorer()
    out = tmp_path / "cli.csv"
    assert main(["compare", "ehsa", "--command", "step:0.9mm", "--out", str(out)]) == 0
    mine = pd.read_csv(io.StringIO(ex.csv_text()))
    pd.testing.assert_frame_equal(mine, pd.read_csv(out))
    assert list(mine.columns)[-2:] == ["x_eq", "v_eq"]


def test_the_figure_download_is_a_png():
    assert Explorer().figure_png()[:8] == b"\x89PNG\r\n\x1a\n"


def test_an_uploaded_parameter_file_chooses_its_model():
    ex = Explorer()
    text = EMA.default().replace(ISAT="40 A").to_toml()
    ex.upload_params("mine.toml", text.encode())
    assert ex.model == "ema" and ex.params.ISAT == 40.0
    # sized to it: 90 % of the linear step ISAT·R/GAP = 0.32 mm
    assert ex.texts["ISAT"] == "40" and ex.texts["command"] == "step:0.28mm"


@pytest.mark.parametrize("data, kind, words", [
    (b"GAP = ", InputFileError, "cannot read 'up.toml' as TOML"),
    (b"\xff\xfe", InputFileError, "cannot read 'up.toml' as TOML"),
    (b'model = "msd"', ParameterError, "model = 'msd' is not allowed"),
    (b'GAP = "-1 mA/m"', ParameterError, "'up.toml': GAP = -1 mA/m is outside"),
    (b'GAPP = 1', ParameterError, "unknown ehsa parameter 'GAPP'; did you mean GAP"),
])
def test_a_bad_upload_is_refused_and_the_set_kept(data, kind, words):
    ex = Explorer()
    before = ex.params
    with pytest.raises(kind, match=words.replace("(", r"\(")):
        ex.upload_params("up.toml", data)
    assert ex.params is before


def test_an_example_actuator_uploads_whole(tmp_path):
    want = ACTUATORS["ehsa datasheet"]()
    path = tmp_path / "aileron.toml"
    path.write_text(want.to_toml())
    ex = Explorer()
    ex.upload_params("aileron.toml", path.read_bytes())
    assert ex.params == want == EHSA.read(path)
    assert ex.params.valve_order == 2 and ex.texts["valve_order"] == "2"
    assert ex.texts["valve_law"] == "orifice"


def test_a_datasheet_of_no_known_model_is_refused():
    with pytest.raises(InputFileError, match="cannot tell which servo"):
        Explorer().upload_datasheet("sheet.toml", b"[pump]\nflow = 1\n")


def test_read_params_takes_the_model_from_the_file(tmp_path):
    path = tmp_path / "ema.toml"
    path.write_text(EMA.default().to_toml())
    assert read_params(path) == EMA.default()
    with pytest.raises(InputFileError, match="does not exist"):
        read_params(tmp_path / "none.toml")
    with pytest.raises(InputFileError, match="does not exist"):
        read_datasheet(tmp_path / "none.toml")


# analyses on demand ------------------------------------------------------------------
def test_the_validity_map_on_demand_takes_the_command_lines_axes():
    ex = Explorer()
    m = ex.validity("amplitude:0.1mm:4mm:3", "TSV:0.02ms:0.5ms:2", n=3)
    assert m.error.shape == (2, 3)
    # a 4 mm step saturates the spool (linear step 1 mm): the error there is large
    assert m.error[0, -1] > 0.05 and m.error[0, 0] < 0.01
    with pytest.raises(ParameterError, match="axis 'GAPP' is not allowed"):
        ex.validity("GAPP:1:2")


def test_the_frequency_response_on_demand_has_the_equivalents_bandwidth():
    ex = Explorer()
    fr = ex.frequency_response()
    msd_row = fr.table()[0]
    assert msd_row["bandwidth_3db"] == pytest.approx(bandwidth(ex.comparison.eq.msd), rel=1e-6)


# the command -------------------------------------------------------------------------
def test_the_app_command_refuses_bad_input_in_one_line(capsys, tmp_path):
    assert "'0' is not allowed; use a port in 1..65535" in _cli_error(capsys, ["app", "--port", "0"])
    assert "does not exist" in _cli_error(capsys, ["app", "--params", str(tmp_path / "x.toml")])
    bad = tmp_path / "bad.toml"
    bad.write_text('model = "ehsa"\nGAP = "-1 mA/m"\n')
    assert "GAP = -1 mA/m is outside" in _cli_error(capsys, ["app", "--params", str(bad)])
    assert "not allowed with argument" in _cli_error(
        capsys, ["app", "--params", str(bad), "--datasheet", str(bad)])


def test_the_app_command_refuses_a_port_in_use(capsys):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        message = _cli_error(capsys, ["app", "--port", str(port)])
    assert message.startswith(f"--port {port}: cannot listen there")


# the page's binding, without a browser -----------------------------------------------
def test_the_page_binds_fields_slider_and_model():
    pytest.importorskip("panel")
    from servotwin.app.page import Page

    page = Page(Explorer())
    box, error = page.field_inputs["GAP"]
    box.value = "-5"
    assert error.visible and "outside the allowed range" in error.object
    box.value = "2e4"
    assert not error.visible
    assert "data-coef='Krel'>1e+08 N/m" in page.coefficients.object
    page.tune_name.value = "GAP"
    assert page.slider.value == "2e4" and len(page.slider.options) == 41
    page.slider.value = page.slider.options[page.slider.options.index("2e4") + 20]
    assert page.field_inputs["GAP"][0].value == "2e5"
    assert "data-coef='Krel'>1e+09 N/m" in page.coefficients.object
    page.model.value = "EMA"
    assert page.ex.model == "ema" and "ISAT" in page.field_inputs
    assert "GP" not in page.field_inputs


def test_the_page_slider_rests_on_a_zero_parameter():
    pytest.importorskip("panel")
    from servotwin.app.page import Page

    page = Page(Explorer())
    page.tune_name.value = "GAS"
    assert page.slider.disabled and "type a positive finite value" in page.slider.name



# datasheets --------------------------------------------------------------------------
def _sheet(model):
    from servotwin.params.datasheet import example

    return example(model)


@pytest.mark.parametrize("model, cls", [("ehsa", EHSA), ("ema", EMA)])
def test_an_uploaded_datasheet_fills_every_field(model, cls):
    path = _sheet(model)
    ex = Explorer()
    with open(path, "rb") as fh:
        ex.upload_datasheet("sheet.toml", fh.read())
    want = cls.from_datasheet(path)
    assert ex.params == want and ex.model == model
    assert all(ex.texts[n] == fields.text_of(want, n) for n in want.names())
    assert read_datasheet(path) == want  # servotwin app --datasheet FILE


def test_a_bad_datasheet_is_named_as_the_command_line_names_it(capsys, tmp_path):
    path = tmp_path / "sheet.toml"
    path.write_text('[servovalve]\nrated_current = "10 mA"\n')
    ex = Explorer()
    with pytest.raises(ParameterError) as err:
        ex.upload_datasheet("sheet.toml", path.read_bytes())
    cli = _cli_error(capsys, ["params", "ehsa", "--datasheet", str(path)])
    # the same words; the command line names its flag where the page names the datasheet
    assert "--" + str(err.value) == cli.replace(repr(str(path)), repr("sheet.toml"))


def test_idle_parameters_are_named_with_the_reason():
    ex = Explorer()
    assert "TSV" not in ex.idle() and "BE" in ex.idle()  # incompressible by default
    assert ex.set("valve_order", "2")
    assert ex.idle()["TSV"].startswith("no effect with valve_order = 2")


def test_a_limit_is_drawn_on_the_side_the_signal_comes_near():
    ex = Explorer(EMA.default())
    ex.set("ISAT", "40")
    current = {p.name: p for p in ex.traces().panels}["I"]
    assert current.limit_lines() == (40.0, None)  # driven up to +ISAT, never near -ISAT
    cor = {p.name: p for p in Explorer().traces().panels}["Cor"]
    assert cor.limit_lines() == (10.0, None)  # 9 mA of 10 mA at the step
    assert {p.name: p for p in Explorer().traces().panels}["DXJ"].limit_lines() == (None, None)
