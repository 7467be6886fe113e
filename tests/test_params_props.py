"""Properties of parameter files, units and signal specifications (hypothesis).

- A parameter set written as TOML and read back is the same set, and writing it again
  gives the same text.
- A value given with a unit equals its SI value given bare; the conversion factors
  here are the units' definitions, not the library's.
- An invalid value (NaN, an infinity where none is allowed, below the range) always
  raises ParameterError naming the field, whether given as a number, as text or in a
  file; any text the library accepts is a value in range.
- A signal specification with units parses to the right SI values; garbage raises
  SignalError and nothing else.
"""

import dataclasses
import math
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from servotwin import ParameterError, SignalError, UnitError
from servotwin.cli.commands import main
from servotwin.models import signals
from servotwin.params import EHSA, EMA, MSD

MODELS = [EHSA, EMA, MSD]
FEW = settings(max_examples=60, deadline=None)


def _fields(cls, numeric):
    return [f.name for f in dataclasses.fields(cls)
            if (cls.spec(f.name).choices is None) == numeric]


def valid_value(spec):
    if spec.choices is not None:
        return st.sampled_from(spec.choices)
    finite = st.floats(min_value=spec.lo, max_value=spec.hi, exclude_min=spec.lo_open,
                       allow_nan=False, allow_infinity=False)
    return finite | st.just(math.inf) if spec.allow_inf else finite


@st.composite
def param_sets(draw, cls):
    values = {name: draw(valid_value(cls.spec(name))) for name in cls.names()}
    _respect_relations(values)
    try:
        return cls(**values)
    except ParameterError:
        assume(False)  # each value is in range, but a cross-parameter rule refuses them


def _respect_relations(values):
    """Bend independently drawn values toward the cross-parameter rules (FDJ <= FSJ,
    backlash only with a finite KT, a finite KT only with a rotor inertia), so that few
    draws are refused and the round trip sees many valid sets."""
    if "FDJ" in values:
        values["FDJ"] = min(values["FDJ"], values["FSJ"])
    if "KT" in values:
        if math.isinf(values["KT"]):
            values["BL"] = 0.0
        elif values["JM"] == 0.0:
            values["JM"] = 1e-5


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("params")


# ---- TOML round trip ----------------------------------------------------------------

@pytest.mark.parametrize("cls", MODELS, ids=lambda c: c.MODEL)
@FEW
@given(data=st.data())
def test_toml_write_read_is_identical(cls, folder, data):
    p = data.draw(param_sets(cls))
    path = folder / f"{cls.MODEL}.toml"
    text = p.to_toml()
    path.write_text(text)
    back = cls.read(path)
    assert back == p
    assert back.to_toml() == text


@pytest.mark.parametrize("cls", MODELS, ids=lambda c: c.MODEL)
def test_default_file_reads_back_as_the_defaults(cls, folder):
    path = folder / f"default-{cls.MODEL}.toml"
    path.write_text(cls.default().to_toml())
    assert cls.read(path) == cls.default()


@pytest.mark.parametrize("cls", MODELS, ids=lambda c: c.MODEL)
def test_params_command_prints_every_parameter_with_its_description(cls, capsys):
    assert main(["params", cls.MODEL]) == 0
    text = capsys.readouterr().out
    lines = {line.split(" = ")[0]: line for line in text.splitlines() if " = " in line}
    assert set(lines) == {"model", *cls.names()}
    for name in cls.names():
        spec = cls.spec(name)
        value, _, doc = lines[name].partition("  # ")
        assert doc.strip() == spec.doc
        if spec.display and math.isfinite(getattr(cls.default(), name)):
            # In its usual unit, or in SI where that would not read back to the bit.
            assert value.endswith((f' {spec.display}"', f' {spec.unit}"')), value
    assert tomllib.loads(text)["model"] == cls.MODEL


# ---- units ----------------------------------------------------------------------------

# (model, field, unit, SI value of one unit): factors from the units' definitions.
LBF = 0.45359237 * 9.80665
CONVERSIONS = [
    (EHSA, "GAP", "mA/m", 1e-3), (EHSA, "GAP", "A/mm", 1e3), (EHSA, "GAD", "mA*s/m", 1e-3),
    (EHSA, "CorM", "mA", 1e-3), (EHSA, "GM", "N*m/mA", 1e3), (EHSA, "KSF", "N*mm/mm", 1.0),
    (EHSA, "TSV", "ms", 1e-3), (EHSA, "TSV", "us", 1e-6), (EHSA, "WSV", "rpm", math.pi / 30),
    (EHSA, "XSM", "mm", 1e-3), (EHSA, "XSM", "um", 1e-6), (EHSA, "GQ", "cm^2/s", 1e-4),
    (EHSA, "GP", "MPa/mm", 1e9), (EHSA, "PSR", "MPa", 1e6), (EHSA, "PSR", "bar", 1e5),
    (EHSA, "PSR", "psi", LBF / 0.0254**2), (EHSA, "CLK", "L/(min*bar)", 1e-3 / 60 / 1e5),
    (EHSA, "BE", "GPa", 1e9), (EHSA, "VJ", "cm^3", 1e-6), (EHSA, "VJ", "L", 1e-3),
    (EHSA, "AJ", "cm^2", 1e-4), (EHSA, "AJ", "mm^2", 1e-6), (EHSA, "MJ", "g", 1e-3),
    (EHSA, "MJ", "lb", 0.45359237), (EHSA, "MJ", "t", 1e3), (EHSA, "CJ", "kN*s/m", 1e3),
    (EHSA, "Kaer", "kN/mm", 1e6), (EHSA, "XJM", "in", 0.0254), (EHSA, "FSJ", "kN", 1e3),
    (EHSA, "FSJ", "lbf", LBF), (EHSA, "DV", "mm/s", 1e-3), (EHSA, "ZSV", "%", 1e-2),
    (EMA, "GAP", "V/mm", 1e3), (EMA, "L", "uH", 1e-6), (EMA, "L", "mH", 1e-3),
    (EMA, "R", "mohm", 1e-3), (EMA, "KE", "V/rpm", 30 / math.pi), (EMA, "JM", "g*cm^2", 1e-7),
    (EMA, "TG", "mm/rad", 1e-3), (EMA, "ISAT", "kA", 1e3),
    (MSD, "M", "t", 1e3), (MSD, "Krel", "kN/mm", 1e6), (MSD, "Cass", "kN*s/m", 1e3),
]
magnitudes = st.floats(min_value=1e-6, max_value=1e6, allow_nan=False, allow_subnormal=False)


@FEW
@given(case=st.sampled_from(CONVERSIONS), x=magnitudes, space=st.sampled_from(["", " "]))
def test_value_with_unit_equals_si_value_bare(case, x, space):
    cls, name, unit, factor = case
    with_unit = cls.default().replace(**{name: f"{x!r}{space}{unit}"})
    bare = cls.default().replace(**{name: repr(x * factor)})
    assert getattr(with_unit, name) == pytest.approx(x * factor, rel=1e-12)
    assert getattr(bare, name) == x * factor


def test_gap_in_ma_per_m_is_the_paper_default():
    # The paper's GAP = 1e4 mA/m is 10 A/m; 1e4 as a bare number would be 1e4 A/m.
    assert EHSA.default().replace(GAP="1e4 mA/m").GAP == pytest.approx(10.0, rel=1e-15)
    assert EHSA.default().replace(GAP="1e4").GAP == 1e4


# ---- invalid values -------------------------------------------------------------------

def _numeric_fields():
    return [(cls, name) for cls in MODELS for name in _fields(cls, numeric=True)]


@st.composite
def invalid_values(draw, spec):
    """A value outside what `spec` allows: NaN, a forbidden infinity, or below range."""
    options = [math.nan, -math.inf]
    if not spec.allow_inf:
        options.append(math.inf)
    if spec.lo_open:
        options.append(spec.lo)
    below = draw(st.floats(min_value=1e-9, max_value=1e9, allow_subnormal=False))
    options.append(spec.lo - below * max(1.0, abs(spec.lo)))
    return draw(st.sampled_from(options))


def _names_field(message, name):
    return message.startswith((f"{name} ", f"{name}:")) or f"': {name} " in message \
        or f"': {name}:" in message


@FEW
@given(case=st.sampled_from(_numeric_fields()), data=st.data(),
       form=st.sampled_from(["number", "text", "text with unit"]))
def test_invalid_value_raises_parameter_error_naming_the_field(case, data, form):
    cls, name = case
    spec = cls.spec(name)
    bad = data.draw(invalid_values(spec))
    value = {"number": bad, "text": repr(bad),
             "text with unit": f"{bad!r} {spec.unit}".strip()}[form]
    with pytest.raises(ParameterError) as info:
        cls.default().replace(**{name: value})
    assert _names_field(str(info.value), name), str(info.value)
    with pytest.raises(ParameterError) as info:
        cls(**{name: value})
    assert _names_field(str(info.value), name), str(info.value)


@FEW
@given(case=st.sampled_from(_numeric_fields()), data=st.data())
def test_invalid_value_in_a_file_raises_parameter_error_naming_field_and_file(
        folder, case, data):
    cls, name = case
    bad = data.draw(invalid_values(cls.spec(name)))
    path = folder / "bad.toml"
    path.write_text(f'model = "{cls.MODEL}"\n{name} = {bad!r}\n')  # nan, inf are TOML
    with pytest.raises(ParameterError) as info:
        cls.read(path)
    assert "bad.toml" in str(info.value) and _names_field(str(info.value), name)


@FEW
@given(case=st.sampled_from([(c, n) for c in MODELS for n in _fields(c, numeric=False)]),
       text=st.text(max_size=12))
def test_a_switch_takes_only_its_choices(case, text):
    cls, name = case
    spec = cls.spec(name)
    assume(text.strip().lower() not in {str(c).lower() for c in spec.choices})
    assume(not any(_same_number(text, c) for c in spec.choices))
    with pytest.raises(ParameterError) as info:
        cls.default().replace(**{name: text})
    assert str(info.value).startswith(f"{name}:")


def _same_number(text, choice):
    try:
        return not isinstance(choice, str) and float(text) == choice
    except ValueError:
        return False


UNIT_WORDS = ["mm", "m", "kg", "mA/m", "A/m", "Hz", "rad", "rad/s", "s", "%", "N", "kN/mm",
              "MPa", "cm^2", "blorp", "**", "^2", "*", "/", ",", "e", "inf", "nan", "-", "(", ")"]
texts = st.lists(st.sampled_from(UNIT_WORDS) | st.floats(allow_subnormal=False).map(repr),
                 min_size=1, max_size=5).map(" ".join) | st.text(max_size=15)


@FEW
@given(case=st.sampled_from(_numeric_fields()), text=texts)
def test_any_accepted_text_is_a_value_in_range(case, text):
    cls, name = case
    spec = cls.spec(name)
    try:
        value = getattr(cls.default().replace(**{name: text}), name)
    except (ParameterError, UnitError) as exc:
        assert "\n" not in str(exc) and name in str(exc)
        return
    assert not math.isnan(value)
    assert (value > spec.lo if spec.lo_open else value >= spec.lo)
    assert value <= spec.hi and (math.isfinite(value) or spec.allow_inf)


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # capsys: read each time
@given(name=st.sampled_from(EHSA.names()), text=texts)
def test_cli_set_never_gives_a_traceback(name, text, capsys):
    code = main(["equivalent", "ehsa", "--set", f"{name}={text}"])
    err = capsys.readouterr().err
    assert code in (0, 2)
    if code == 2:
        assert len(err.splitlines()) == 1 and err.startswith("servotwin: error: ")


# ---- signal specifications ------------------------------------------------------------

POSITION = [("", 1.0), ("m", 1.0), ("mm", 1e-3), ("um", 1e-6), ("cm", 1e-2), ("in", 0.0254)]
FORCE = [("", 1.0), ("N", 1.0), ("kN", 1e3), ("daN", 10.0), ("lbf", LBF)]
TIME = [("", 1.0), ("s", 1.0), ("ms", 1e-3), ("us", 1e-6)]
FREQUENCY = [("", 1.0), ("Hz", 1.0), ("kHz", 1e3)]
amounts = st.floats(min_value=-1e6, max_value=1e6, allow_subnormal=False)
positive = st.floats(min_value=1e-6, max_value=1e6, allow_subnormal=False)


def _text(x, unit, space):
    return f"{x!r}{space if unit else ''}{unit}"


def _close(a, b):
    return a == pytest.approx(b, rel=1e-12, abs=1e-300)


@FEW
@given(role=st.sampled_from([("command", POSITION), ("load", FORCE)]), data=st.data(),
       amp=amounts, t0=positive, space=st.sampled_from(["", " "]))
def test_step_spec_parses_to_si(role, data, amp, t0, space):
    name, units = role
    unit, factor = data.draw(st.sampled_from(units))
    tunit, tfactor = data.draw(st.sampled_from(TIME))
    s = signals.parse(f"step:{_text(amp, unit, space)}@{_text(t0, tunit, space)}", name)
    assert _close(s.amp, amp * factor) and _close(s.t0, t0 * tfactor)


@FEW
@given(unit=st.sampled_from(POSITION), slope=amounts, space=st.sampled_from(["", " "]))
def test_ramp_spec_parses_to_si(unit, slope, space):
    name, factor = unit
    text = f"{slope!r}{space}{name}/s" if name else repr(slope)
    assert _close(signals.parse(f"ramp:{text}").slope, slope * factor)


@FEW
@given(unit=st.sampled_from(POSITION), freq=st.sampled_from(FREQUENCY), amp=amounts,
       f=positive, space=st.sampled_from(["", " "]))
def test_sine_spec_parses_to_si(unit, freq, amp, f, space):
    s = signals.parse(f"sine:{_text(amp, unit[0], space)},{_text(f, freq[0], space)}")
    assert _close(s.amp, amp * unit[1]) and _close(s.freq, f * freq[1])


SPEC_CHARS = "0123456789.,@+-eE mMkNsHzu:/*^()%"
garbage = (st.tuples(st.sampled_from(["step", "ramp", "sine", "chirp", "pulse", ""]),
                     st.text(alphabet=SPEC_CHARS, max_size=20)).map(":".join)
           | st.text(max_size=25))


@settings(max_examples=100, deadline=None)
@given(spec=garbage, role=st.sampled_from(["command", "load"]))
def test_garbage_spec_raises_signal_error_only(spec, role):
    assume("csv:" not in spec)  # a file name: its errors are InputFileError
    try:
        s = signals.parse(spec, role)
    except SignalError as exc:  # any other exception fails the test
        assert "\n" not in str(exc)
        return
    t = np.linspace(0.0, 1.0, 11)
    assert np.all(np.isfinite(s.value(t))) and np.all(np.isfinite(s.rate(t)))
