"""A user's slips caught where they happen.

- A bare number is SI: every error or warning that a bare-number parameter leads to names
  the SI unit it was read in and the usual unit (`GAP = 865 A/m (a bare number is SI;
  '865 mA/m'?)`), from --set, a parameter file or replace(), in range errors, step-size
  errors, the equivalence's notes and batches.
- A parameter with no effect in the chosen configuration is refused when varied (batch,
  sweep, validity map, Monte Carlo) and warned about when set; one that acts is not.
"""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st_

import servotwin as st
from servotwin import EHSA, EMA, ParameterError, StepSizeError
from servotwin.cli.commands import main
from servotwin.params import slips
from servotwin.params.effect import IneffectiveParameterWarning

GAP_HINT = "GAP = 865 A/m (a bare number is SI; '865 mA/m'?)"


def _cli(capsys, argv):
    code = main(argv)
    return code, capsys.readouterr()


# bare numbers ------------------------------------------------------------------------
def test_a_set_remembers_its_bare_numbers():
    p = EHSA.default().replace(GAP=865)
    assert p.slips() == {"GAP": GAP_HINT}
    assert p.replace(GAP="865 mA/m").slips() == {}  # given with a unit: no slip
    assert p.replace(MJ=100).slips() == {"GAP": GAP_HINT}  # kept; MJ's usual unit is SI
    assert EHSA.default().replace(GAP="865").slips() == {"GAP": GAP_HINT}  # --set's text
    assert EHSA(GAP=865.0).slips() == {}  # the constructor takes SI by contract


def test_range_error_names_the_bare_number():
    with pytest.raises(ParameterError, match=r"XSM = -0\.5 m \(a bare number is SI; "
                                             r"'-0\.5 mm'\?\)"):
        EHSA.default().replace(XSM=-0.5)
    with pytest.raises(ParameterError) as info:
        EHSA.default().replace(XSM="-0.5 mm")
    assert "bare" not in str(info.value)  # with a unit, no hint


def test_cli_set_error_names_the_bare_number(capsys):
    code, out = _cli(capsys, ["simulate", "ehsa", "--set", "AJ=-20"])
    assert code == 2 and "AJ = -20 m^2 (a bare number is SI; '-20 cm^2'?)" in out.err
    assert out.err.count("\n") == 1


def test_cli_unstable_step_names_the_bare_gain(capsys):
    """A step the integrator cannot take (dt x the valve's mode beyond RK4's reach): the
    error names the bare GAP too, since the loop's modes depend on it."""
    argv = ["simulate", "ehsa", "--command", "step:1mm", "--dt", "2e-4", "--t-end", "4e-3"]
    code, out = _cli(capsys, argv + ["--set", "GAP=865"])
    assert code == 2 and "unstable" in out.err and GAP_HINT in out.err
    code, out = _cli(capsys, argv + ["--set", "GAP=865 mA/m"])
    assert code == 2 and "unstable" in out.err and "bare" not in out.err  # unit given


def test_params_file_bare_number_named(tmp_path, capsys):
    path = tmp_path / "p.toml"
    path.write_text('model = "ehsa"\nGAP = 865\nTSV = 1e-3\n')
    code, out = _cli(capsys, ["equivalent", "ehsa", "--params", str(path)])
    assert code == 0
    notes = [line for line in out.out.splitlines() if line.startswith("note:")]
    assert notes and all(GAP_HINT in line for line in notes)


def test_equivalence_note_carries_the_hint_only_with_a_bare_number(capsys):
    code, out = _cli(capsys, ["equivalent", "ehsa", "--set", "GAP=865 mA/m", "--set",
                              "TSV=1ms"])
    assert code == 0 and "note:" in out.out and "bare" not in out.out


def test_named_wraps_errors_and_warnings():
    p = EHSA.default().replace(GAP=865)
    with pytest.raises(StepSizeError, match=r"use dt <= 1 s; GAP = 865 A/m"), slips.named(p):
        raise StepSizeError("dt = 2 s is unstable: use dt <= 1 s")
    with pytest.warns(UserWarning, match=r"coarse; GAP = 865 A/m"), slips.named(p):
        warnings.warn("coarse", UserWarning)
    # names another parameter: no GAP hint
    with pytest.raises(ParameterError) as info, slips.named(p):
        raise ParameterError("MJ = -1 kg is not allowed")
    assert "GAP" not in str(info.value)


def test_batch_vary_bare_numbers_named():
    with pytest.raises(ParameterError, match=r"XSM = -1 m \(a bare number is SI; '-1 mm'\?\)"):
        st.simulate_batch(EHSA.default(), vary={"XSM": [-1.0, 1e-3]}, t_end=1e-3)


def test_batch_step_error_names_the_base_sets_bare_number():
    p = EHSA.default().replace(GAP=865)
    with pytest.raises(StepSizeError, match=r"GAP = 865 A/m \(a bare number is SI"):
        st.simulate_batch(p, vary={"MJ": [100.0, 200.0]}, command="step:1mm", t_end=4e-3,
                          dt=2e-4)


# parameters with no effect -----------------------------------------------------------
SECOND = EHSA.default().replace(valve_order=2)
INCOMPRESSIBLE = EHSA.default()


@pytest.mark.parametrize("p, name, values", [
    (SECOND, "TSV", [1e-4, 2e-4]),
    (INCOMPRESSIBLE, "WSV", [1e3, 2e3]),
    (INCOMPRESSIBLE, "ZSV", [0.5, 0.9]),
    (INCOMPRESSIBLE, "BE", [1e9, 2e9]),
    (INCOMPRESSIBLE, "VJ", [1e-4, 2e-4]),
    (INCOMPRESSIBLE, "DV", [1e-5, 1e-4]),  # borello friction (and none at all)
    (EMA.default(), "CT", [1e3, 1e4]),  # rigid transmission
    (EMA.default(), "DV", [1e-5, 1e-4]),
])
def test_batch_refuses_a_varied_parameter_without_effect(p, name, values):
    with pytest.raises(ParameterError, match=rf"{name} has no effect"):
        st.simulate_batch(p, vary={name: values}, t_end=1e-3)


@pytest.mark.parametrize("p, vary", [
    (SECOND, {"WSV": [1e4, 2e4]}),
    (INCOMPRESSIBLE, {"TSV": [5e-5, 1e-4]}),
    (INCOMPRESSIBLE.replace(compressible=True), {"BE": [1e9, 2e9]}),
    (EMA.default().replace(friction="karnopp"), {"DV": [1e-5, 1e-4], "FSJ": [0.0, 100.0]}),
    (EMA.default(), {"CT": [1e3, 1e4], "KT": [1e8, 2e8]}),  # KT varied too: CT may act
])
def test_batch_takes_a_varied_parameter_that_acts(p, vary):
    ds = st.simulate_batch(p, vary=vary, command="step:0.1mm", t_end=1e-3, keep="final")
    assert ds.sizes["run"] == 2


def test_batch_of_sets_refuses_a_difference_without_effect():
    sets = [SECOND, dataclass_copy(SECOND, TSV=1e-3)]
    with pytest.raises(ParameterError, match="TSV differs between the sets but has no effect"):
        st.simulate_batch(sets, t_end=1e-3)


def dataclass_copy(p, **changes):
    import dataclasses

    return dataclasses.replace(p, **changes)


def test_sweep_and_monte_carlo_refuse(capsys):
    code, out = _cli(capsys, ["sweep", "ehsa", "--set", "valve_order=2", "--vary",
                              "TSV=1e-5:1e-3:log:3", "--t-end", "1e-3"])
    assert code == 2 and "TSV has no effect with valve_order = 2" in out.err
    code, out = _cli(capsys, ["sweep", "ehsa", "--tolerance", "VJ=2%", "--samples", "4",
                              "--t-end", "1e-3"])
    assert code == 2 and "VJ has no effect with compressible = false" in out.err


def test_validity_refuses_an_axis_without_effect_and_defaults_to_one_that_acts():
    from servotwin.analysis import validity

    y = validity.axis(SECOND, "TSV", 1e-5, 1e-3, n=2)
    with pytest.raises(ParameterError, match="TSV has no effect"):
        validity.validity_map(SECOND, validity.axis(SECOND, "amplitude", 1e-4, 1e-3, n=2), y)
    names = [a.name for a in validity.default_axes(SECOND, n=2)]
    assert names == ["amplitude", "WSV"]
    assert [a.name for a in validity.default_axes(EHSA.default(), n=2)] == ["amplitude", "TSV"]


@pytest.mark.parametrize("p, changes, name", [
    (SECOND, {"TSV": "2 ms"}, "TSV"),
    (EHSA.default(), {"WSV": 1e3}, "WSV"),
    (EHSA.default(), {"BE": "1 GPa"}, "BE"),
    (EHSA.default(), {"DV": "1 mm/s"}, "DV"),
    (EHSA.default(), {"friction": "karnopp"}, "friction"),
    (EMA.default(), {"CT": 1e4}, "CT"),
])
def test_setting_a_parameter_without_effect_warns(p, changes, name):
    with pytest.warns(IneffectiveParameterWarning, match=rf"^{name} = .* has no effect"):
        p.replace(**changes)


@pytest.mark.parametrize("p, changes", [
    (SECOND, {"WSV": 1e3, "ZSV": 0.5}),
    (EHSA.default(), {"compressible": True, "BE": "1 GPa", "VJ": "50 cm^3"}),
    (EHSA.default(), {"TSV": 5e-5}),  # its default: the printed file carries it
    (SECOND, {"valve_order": 1}),  # a switch that makes others idle is not itself idle
    (EHSA.default(), {"friction": "karnopp", "FSJ": 100, "FDJ": 50, "DV": 1e-4}),
    (EMA.default(), {"KT": 1e8, "CT": 1e4}),
])
def test_setting_a_parameter_that_acts_is_quiet(p, changes):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p.replace(**changes)


def test_cli_set_and_file_warn(tmp_path, capsys):
    code, out = _cli(capsys, ["equivalent", "ehsa", "--set", "BE=2GPa"])
    assert code == 0 and "warning: BE = 2 GPa has no effect with compressible = false" in out.err
    path = tmp_path / "p.toml"
    path.write_text('model = "ehsa"\nvalve_order = 2\nTSV = "2.2 ms"\n')
    code, out = _cli(capsys, ["equivalent", "ehsa", "--params", str(path)])
    assert code == 0 and "TSV = 0.0022 s has no effect with valve_order = 2" in out.err


def test_printed_datasheet_file_reads_back_without_warnings(tmp_path, capsys):
    """Every idle parameter of a datasheet-built set keeps its default: no warning."""
    for model in ("ehsa", "ema"):
        assert main(["params", model, "--example-datasheet"]) == 0
        sheet = tmp_path / f"{model}_sheet.toml"
        sheet.write_text(capsys.readouterr().out)
        assert main(["params", model, "--datasheet", str(sheet)]) == 0
        path = tmp_path / f"{model}.toml"
        path.write_text(capsys.readouterr().out)
        cls = EHSA if model == "ehsa" else EMA
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert cls.read(path) == cls.from_datasheet(sheet)
    assert np.isfinite(st.equivalent(EHSA.from_datasheet(sheet.with_name("ehsa_sheet.toml")))
                       .wn)


SLIPPABLE = [(cls, name) for cls in (EHSA, EMA) for name in cls.names()
             if cls.spec(name).choices is None and cls.spec(name).display != cls.spec(name).unit
             and cls.spec(name).lo == 0]


@settings(max_examples=80, deadline=None)
@given(which=st_.sampled_from(SLIPPABLE),
       value=st_.floats(max_value=-1e-300, allow_nan=False, allow_infinity=False),
       as_text=st_.booleans())
def test_any_bare_out_of_range_value_is_named_with_both_units(which, value, as_text):
    """Below the range (every such parameter is >= 0): the error names the value in SI
    and the usual unit, given as a number (Python) or as text (--set, a file)."""
    cls, name = which
    spec = cls.spec(name)
    with pytest.raises(ParameterError) as info:
        cls.default().replace(**{name: repr(value) if as_text else value})
    text = str(info.value)
    assert f" {spec.unit} (a bare number is SI; '" in text and f" {spec.display}'?)" in text
    assert text.count("a bare number is SI") == 1
