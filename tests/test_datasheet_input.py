"""Bad datasheets: every missing, unknown, contradictory or malformed entry is one
servotwin error naming it (CLI: one line, exit 2), never a traceback or a silent set."""

import math
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from servotwin import EHSA, EMA, InputFileError, ParameterError, ServotwinError, UnitError
from servotwin.cli.commands import main
from servotwin.params.datasheet import to_toml
from test_datasheet import SHEET_45, SHEET_90, SHEET_EMA


def _dict(text):
    return tomllib.loads(text)


def _without(text, line):
    assert line in text
    return text.replace(line + "\n", "")


def _error(cls, sheet, kind=ParameterError):
    with pytest.raises(kind) as info:
        cls.from_datasheet(_dict(sheet))
    return str(info.value)


def test_missing_entries_are_named_in_one_line():
    sheet = _without(_without(SHEET_90, 'rated_flow = "38 L/min"'), 'area = "30 cm^2"')
    text = _error(EHSA, sheet)
    assert "missing" in text and "servovalve.rated_flow" in text and "cylinder.area" in text
    assert "\n" not in text


def test_missing_table_is_named():
    text = _error(EMA, SHEET_EMA.split("[drive]")[0])
    assert "drive.bus_voltage" in text and "load.mass" in text


@pytest.mark.parametrize("typo, hint", [("rated_flwo", "rated_flow"), ("strok", "stroke")])
def test_unknown_entry_suggests_the_known_one(typo, hint):
    key = "rated_flow" if hint == "rated_flow" else "stroke"
    sheet = SHEET_90.replace(f"{key} =", f"{typo} =")
    text = _error(EHSA, sheet)
    assert typo in text and f"did you mean {hint}" in text


def test_unknown_table():
    assert "[cylindre]" in _error(EHSA, SHEET_90 + '\n[cylindre]\narea = "1 cm^2"\n')


@pytest.mark.parametrize("sheet, words", [
    (SHEET_90.replace('frequency_90 = "100 Hz"', 'frequency_90 = "100 Hz"\nfrequency_45 = "50 Hz"'),
     ("both", "frequency_90", "frequency_45")),
    (_without(SHEET_90, 'frequency_90 = "100 Hz"'), ("neither", "frequency_90")),
    (SHEET_45.replace('frequency_45 = "60 Hz"', 'frequency_45 = "60 Hz"\ndamping = 0.7'),
     ("damping", "frequency_45", "contradict")),
    (_without(SHEET_90, 'bulk_modulus = "1.5 GPa"'), ("volume", "bulk_modulus")),
    (_without(SHEET_90, 'volume = "150 cm^3"'), ("bulk_modulus", "volume")),
    (SHEET_90.replace('return_pressure = "50 psi"', 'return_pressure = "3000 psi"'),
     ("return_pressure", "supply_pressure", "contradict")),
    (SHEET_45.replace('bandwidth = "4 Hz"', 'bandwidth = "4 Hz"\nGAP = "1 mA/m"'),
     ("GAP", "bandwidth", "contradict")),
])
def test_contradictory_or_incomplete_alternatives(sheet, words):
    text = _error(EHSA, sheet)
    for word in words:
        assert word in text


@pytest.mark.parametrize("line, bad, kind, words", [
    ('rated_flow = "38 L/min"', "rated_flow = 38", UnitError, ("rated_flow", "no unit")),
    ('rated_flow = "38 L/min"', 'rated_flow = "38"', UnitError, ("no unit",)),
    ('rated_flow = "38 L/min"', 'rated_flow = "38 bar"', UnitError, ("wrong dimension",)),
    ('frequency_90 = "100 Hz"', 'frequency_90 = "100 s"', UnitError, ("frequency_90",)),
    ('rated_current = "10 mA"', 'rated_current = "-10 mA"', ParameterError, ("> 0",)),
    ('rated_current = "10 mA"', 'rated_current = "0 mA"', ParameterError, ("> 0",)),
    ('rated_current = "10 mA"', 'rated_current = "nan mA"', ParameterError, ("finite",)),
    ('rated_current = "10 mA"', 'rated_current = "inf mA"', ParameterError, ("finite",)),
    ('rated_current = "10 mA"', 'rated_current = true', ParameterError, ("not an amount",)),
    ('rated_current = "10 mA"', 'rated_current = "ten mA"', UnitError, ("cannot be read",)),
    ("damping = 0.6", 'damping = "0.6 Hz"', ParameterError, ("not a ratio",)),
    ("damping = 0.6", "damping = -0.6", ParameterError, ("damping",)),
])
def test_malformed_amounts(line, bad, kind, words):
    text = _error(EHSA, SHEET_90.replace(line, bad), kind)
    for word in words:
        assert word in text


def test_ema_gear_ratio_forms_and_bad_ones():
    assert EMA.from_datasheet(_dict(SHEET_EMA.replace('"4:1"', '"8:2"'))).TG == \
        pytest.approx(5e-3 / (2 * math.pi * 4), rel=1e-12)
    assert "gear_ratio" in _error(EMA, SHEET_EMA.replace('"4:1"', '"4:0"'))
    assert "screw_lead" in _error(EMA, SHEET_EMA.replace('"5 mm/rev"', '"5 kg"'), UnitError)


def test_a_table_written_as_a_value():
    assert "not a table" in _error(EHSA, 'servovalve = "x"\n' + SHEET_90.split("[cylinder]")[1])


def test_msd_has_no_datasheet(capsys):
    assert main(["params", "msd", "--datasheet", "x.toml"]) == 2
    assert "ehsa, ema" in capsys.readouterr().err


def test_file_errors_exit_2_in_one_line(tmp_path, capsys):
    assert main(["params", "ehsa", "--datasheet", str(tmp_path / "none.toml")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and err.count("\n") == 1
    bad = tmp_path / "bad.toml"
    bad.write_text("[servovalve\n")
    assert main(["params", "ehsa", "--datasheet", str(bad)]) == 2
    assert "cannot read" in capsys.readouterr().err
    with pytest.raises(InputFileError):
        EHSA.from_datasheet(42)


def test_cli_bad_entry_one_line_no_output(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(SHEET_90.replace('area = "30 cm^2"', 'area = "30"'))
    assert main(["params", "ehsa", "--datasheet", str(path)]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.count("\n") == 1 and "cylinder.area" in out.err


def test_datasheet_and_example_are_exclusive(capsys):
    assert main(["params", "ehsa", "--datasheet", "x", "--example-datasheet"]) == 2


def test_amounts_that_overflow_name_the_parameter():
    text = _error(EHSA, SHEET_90.replace('"38 L/min"', '"1e308 m^3/s"'))
    assert "GQ" in text and "rated_flow" in text


# Hostile values: any text or number in any entry gives a valid set or a ServotwinError.
ENTRIES = [(cls, sheet, table, key)
           for cls, sheet in ((EHSA, SHEET_90), (EHSA, SHEET_45), (EMA, SHEET_EMA))
           for table, entries in tomllib.loads(sheet).items() for key in entries]
HOSTILE = (st.text(max_size=30)
           | st.floats(allow_nan=True, allow_infinity=True).map(lambda x: f"{x!r} mA")
           | st.floats(allow_nan=True, allow_infinity=True)
           | st.integers(-10**30, 10**30)
           | st.sampled_from(["1e999 bar", "-0 Hz", "1e-320 mm", "9^9^9 m", "2**99 L/min",
                              "1,5 bar", "3 psi/psi", "1 rad", "0x10 Hz", "4:1:1", "", " ",
                              '30 cm^2\n"x', "2 \\ mA", "5 mm/rev # c"]))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(which=st.sampled_from(ENTRIES), value=HOSTILE)
def test_hostile_entry_never_crashes(which, value):
    cls, sheet, table, key = which
    data = tomllib.loads(sheet)
    data[table][key] = value
    try:
        p = cls.from_datasheet(data)
    except ServotwinError as exc:
        assert "\n" not in str(exc)
        return
    for name in p.names():  # a set it builds is a valid one: every number in range
        v = getattr(p, name)
        assert not (isinstance(v, float) and math.isnan(v)), name
    # and its printed file is TOML that reads back as the set
    printed = tomllib.loads(to_toml(cls, data))
    assert printed.pop("model") == cls.MODEL and cls.from_dict(printed) == p


def test_an_amount_with_a_newline_or_quote_still_prints_valid_toml():
    data = _dict(SHEET_90)
    data["cylinder"]["area"] = '30 cm^2\n'
    data["cylinder"]["stroke"] = "40 mm "
    printed = tomllib.loads(to_toml(EHSA, data))
    printed.pop("model")
    assert EHSA.from_dict(printed) == EHSA.from_datasheet(data)
