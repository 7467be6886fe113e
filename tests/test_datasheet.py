"""Datasheets -> parameters (DESIGN §7.1 EHSA, §7.3 EMA), through Python and the CLI.

Every expected number is computed here from the datasheet's amounts and the formulas of
DESIGN §7, with the units' definitions written out (1 psi = 0.45359237 kg * 9.80665 m/s²
per (0.0254 m)², 1 L = 1e-3 m³, 1 US gallon = 3.785411784 L, 1 rev = 2π rad, 1 krpm =
1000·2π/60 rad/s), never from the library's output. The printed parameter file must read
back (--params) as the very set the Python call gives.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st_

from servotwin import EHSA, EMA, ParameterError
from servotwin.cli.commands import main
from servotwin.params.datasheet import example

PSI = 0.45359237 * 9.80665 / 0.0254**2  # [Pa]
BAR = 1e5  # [Pa]
L_PER_MIN = 1e-3 / 60.0  # [m³/s]
GALLON = 3.785411784e-3  # [m³]
INCH = 0.0254  # [m]
KRPM = 1000.0 * 2.0 * math.pi / 60.0  # [rad/s]
REL = 1e-12

# A: second-order valve (frequency_90), supply in psi with a return pressure, compressible.
SHEET_90 = """
[servovalve]
rated_current = "10 mA"
rated_flow = "38 L/min"
rated_drop = "70 bar"
supply_pressure = "3000 psi"
return_pressure = "50 psi"
pressure_gain = "621 bar/mA"
frequency_90 = "100 Hz"
damping = 0.6
spool_travel = "0.38 mm"

[cylinder]
area = "30 cm^2"
stroke = "40 mm"
mass = "150 kg"
damping = "2000 N*s/m"
volume = "150 cm^3"
bulk_modulus = "1.5 GPa"
"""
KX_90 = 0.38e-3 / 10e-3  # GM/KSF = spool_travel / rated_current [m/A]
PSR_90 = (3000.0 - 50.0) * PSI
EXPECTED_90 = {
    "PSR": PSR_90,
    "XSM": 0.38e-3,
    "CorM": 10e-3,
    "GQ": 38.0 * L_PER_MIN * math.sqrt(PSR_90 / (70.0 * BAR)) / 0.38e-3,
    "GP": 621.0 * BAR / 1e-3 / KX_90,
    "WSV": 2.0 * math.pi * 100.0,
    "ZSV": 0.6,
    "AJ": 30e-4,
    "XJM": 40e-3,
    "MJ": 150.0,
    "CJ": 2000.0,
    "VJ": 150e-6,
    "BE": 1.5e9,
}
SWITCHES_90 = {"valve_order": 2, "compressible": True, "valve_law": "orifice"}

# B: first-order valve (frequency_45), US units, no spool travel, incompressible, a loop.
SHEET_45 = """
[servovalve]
rated_current = "15 mA"
rated_flow = "5 gal/min"
rated_drop = "1000 psi"
supply_pressure = "21 MPa"
pressure_gain = "2.5 MPa/mA"
frequency_45 = "60 Hz"

[cylinder]
area = "2.5 in^2"
stroke = "1.5 in"
mass = "80 kg"

[loop]
bandwidth = "4 Hz"
current_limit = "20 mA"
"""
TRAVEL_45 = 0.5e-3  # no spool_travel on the sheet: the documented 0.5 mm (scales XS only)
KX_45 = TRAVEL_45 / 15e-3
EXPECTED_45 = {
    "PSR": 21e6,
    "XSM": TRAVEL_45,
    "CorM": 20e-3,
    "GQ": 5.0 * GALLON / 60.0 * math.sqrt(21e6 / (1000.0 * PSI)) / TRAVEL_45,
    "GP": 2.5e6 / 1e-3 / KX_45,
    "TSV": 1.0 / (2.0 * math.pi * 60.0),
    "AJ": 2.5 * INCH**2,
    "XJM": 1.5 * INCH,
    "MJ": 80.0,
    "CJ": 0.0,
}
SWITCHES_45 = {"valve_order": 1, "compressible": False, "valve_law": "orifice"}

SHEET_EMA = """
[motor]
torque_constant = "0.62 N*m/A"
back_emf_constant = "40 V/krpm"
resistance = "1.2 ohm"
inductance = "3.5 mH"
rotor_inertia = "1.8 kg*cm^2"
viscous_friction = "2e-5 N*m*s/rad"

[drive]
bus_voltage = "270 V"
current_limit = "20 A"

[transmission]
gear_ratio = "4:1"
screw_lead = "5 mm/rev"
inertia = "0.4 kg*cm^2"

[load]
mass = "150 kg"
damping = "50 N*s/m"
stroke = "40 mm"
"""
EXPECTED_EMA = {
    "GM": 0.62,
    "KE": 40.0 / KRPM,
    "R": 1.2,
    "L": 3.5e-3,
    "CM": 2e-5,
    "VSAT": 270.0,
    "ISAT": 20.0,
    "TG": 5e-3 / (2.0 * math.pi * 4.0),
    "JM": 1.8e-4 + 0.4e-4,
    "MJ": 150.0,
    "CJ": 50.0,
    "XJM": 40e-3,
}

CASES = {
    "ehsa_90": (EHSA, SHEET_90, EXPECTED_90, SWITCHES_90, KX_90),
    "ehsa_45": (EHSA, SHEET_45, EXPECTED_45, SWITCHES_45, KX_45),
    "ema": (EMA, SHEET_EMA, EXPECTED_EMA, {}, None),
}


def _check(p, expected, switches, kx):
    for name, value in expected.items():
        assert getattr(p, name) == pytest.approx(value, rel=REL, abs=0.0), name
    for name, value in switches.items():
        assert getattr(p, name) == value, name
    if kx is not None:
        assert p.GM / p.KSF == pytest.approx(kx, rel=REL)


def _sheet(tmp_path, text):
    path = tmp_path / "sheet.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("case", sorted(CASES))
def test_python_reproduces_the_formulas(case, tmp_path):
    cls, text, expected, switches, kx = CASES[case]
    _check(cls.from_datasheet(_sheet(tmp_path, text)), expected, switches, kx)


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_dict_gives_the_same_set_as_the_file(case, tmp_path):
    import tomllib

    cls, text, *_ = CASES[case]
    assert cls.from_datasheet(tomllib.loads(text)) == cls.from_datasheet(_sheet(tmp_path, text))


@pytest.mark.parametrize("case", sorted(CASES))
def test_cli_prints_a_file_that_reads_back_as_the_set(case, tmp_path, capsys):
    cls, text, expected, switches, kx = CASES[case]
    sheet = _sheet(tmp_path, text)
    assert main(["params", cls.MODEL, "--datasheet", str(sheet)]) == 0
    printed = capsys.readouterr().out
    out = tmp_path / "my.toml"
    out.write_text(printed)
    p = cls.read(out)
    _check(p, expected, switches, kx)
    assert p == cls.from_datasheet(sheet)
    # and it runs as --params: the equivalent of the read-back file
    assert main(["equivalent", cls.MODEL, "--params", str(out), "--json"]) == 0


def test_printed_file_names_each_source(tmp_path, capsys):
    assert main(["params", "ehsa", "--datasheet", str(_sheet(tmp_path, SHEET_90))]) == 0
    text = capsys.readouterr().out
    assert '# GQ: rated_flow*sqrt(PSR/rated_drop)/spool_travel; rated_flow = "38 L/min"' in text
    assert '# AJ: cylinder: area = "30 cm^2"' in text
    assert "# TSV: servotwin default, not on a datasheet; no effect with valve_order = 2" in text
    assert "# GAP: a crossover Krel/Cass of" in text and "sized from the actuator" in text


def test_loop_bandwidth_sets_the_crossover(tmp_path):
    p = EHSA.from_datasheet(_sheet(tmp_path, SHEET_45))
    # eqs. 4-8 with CLK = 0, GAD = GAS = 0: Krel/Cass = GAP*Kx*GP*AJ / (CJ + GP/GQ*AJ²)
    e = EXPECTED_45
    crossover = p.GAP * KX_45 * e["GP"] * e["AJ"] / (e["CJ"] + e["GP"] / e["GQ"] * e["AJ"] ** 2)
    assert crossover == pytest.approx(2.0 * math.pi * 4.0, rel=5e-3)  # GAP to 3 digits


def test_loop_gap_given_is_taken(tmp_path):
    sheet = SHEET_90 + '\n[loop]\nGAP = "865 mA/m"\nGAD = "2 mA*s/m"\n'
    p = EHSA.from_datasheet(_sheet(tmp_path, sheet))
    assert p.GAP == pytest.approx(0.865, rel=REL) and p.GAD == pytest.approx(2e-3, rel=REL)


def test_ema_defaults_back_emf_to_torque_constant_and_reads_a_bare_lead(tmp_path):
    sheet = (SHEET_EMA.replace('back_emf_constant = "40 V/krpm"\n', "")
             .replace('screw_lead = "5 mm/rev"', 'screw_lead = "5 mm"')
             .replace('gear_ratio = "4:1"', "gear_ratio = 4"))
    p = EMA.from_datasheet(_sheet(tmp_path, sheet))
    assert p.KE == pytest.approx(0.62, rel=REL)  # N*m/A = V*s/rad in SI
    assert p.TG == pytest.approx(5e-3 / (2.0 * math.pi * 4.0), rel=REL)


def test_the_shipped_example_matches_the_hand_derived_aileron(capsys, tmp_path):
    """The example datasheet is the aileron of shared/examples/aileron_nullgain.toml,
    whose values a user derived by hand (to 3-4 digits)."""
    assert main(["params", "ehsa", "--example-datasheet"]) == 0
    sheet = _sheet(tmp_path, capsys.readouterr().out)
    p = EHSA.from_datasheet(sheet)
    hand = {"GQ": 2.866, "GP": 1.634e12, "WSV": 628.0, "XSM": 0.38e-3, "PSR": 207e5,
            "AJ": 30e-4, "MJ": 150.0, "XJM": 0.04, "VJ": 150e-6, "BE": 1.5e9}
    for name, value in hand.items():
        assert getattr(p, name) == pytest.approx(value, rel=1e-3), name
    assert p.GM / p.KSF == pytest.approx(0.0019 / 50.0 * 1e3, rel=1e-12)
    assert EHSA.from_datasheet(example("ehsa")) == p
    assert EMA.from_datasheet(example("ema")).TG == pytest.approx(1.25e-3 / (2 * math.pi),
                                                                  rel=1e-12)


# The default loop (no [loop]) must give a linearly stable servo. The linear models are
# written here from DESIGN §2.2/§2.3 (regulation about rest, ComC = 0; the orifice law
# linearised at null is the linear law, DESIGN §7.2), not from the kernels.
def _ehsa_matrix(p):
    kx, kc = p.GM / p.KSF, p.GQ / p.GP
    if p.valve_order == 2:  # states XS, VS, PJ, XJ, DXJ
        w, z = p.WSV, p.ZSV
        rows = [[0, 1, 0, 0, 0], [-w * w, -2 * z * w, 0, -w * w * kx * p.GAP, 0]]
    else:  # states XS, VS (unused), PJ, XJ, DXJ
        rows = [[-1 / p.TSV, 0, 0, -kx * p.GAP / p.TSV, 0], [0, -1.0, 0, 0, 0]]
    if p.compressible:
        c = p.VJ / (2 * p.BE)
        rows += [[p.GQ / c, 0, -kc / c, 0, -p.AJ / c], [0, 0, 0, 0, 1],
                 [0, 0, p.AJ / p.MJ, 0, -p.CJ / p.MJ]]
    else:  # PJ = (GQ*XS - AJ*DXJ)/Kc; its row a stable dummy
        rows += [[0, 0, -1.0, 0, 0], [0, 0, 0, 0, 1],
                 [p.AJ * p.GQ / kc / p.MJ, 0, 0, 0, -(p.CJ + p.AJ**2 / kc) / p.MJ]]
    return np.array(rows, dtype=float)


def _ema_matrix(p):
    mass = p.MJ + p.JM / p.TG**2  # states I, XJ, DXJ
    return np.array([[-p.R / p.L, -p.GAP / p.L, -p.KE / (p.TG * p.L)], [0, 0, 1],
                     [p.GM / p.TG / mass, 0, -(p.CM / p.TG**2 + p.CJ) / mass]])


@pytest.mark.parametrize("case", sorted(CASES))
def test_default_loop_is_stable(case, tmp_path):
    cls, text, *_ = CASES[case]
    text = text.split("[loop]")[0]  # the default loop, sized from the actuator
    p = cls.from_datasheet(_sheet(tmp_path, text))
    a = _ehsa_matrix(p) if cls is EHSA else _ema_matrix(p)
    assert np.linalg.eigvals(a).real.max() < 0
    assert p.GAP > 0


def test_default_loop_is_the_documented_least_crossover(tmp_path):
    """No [loop]: the crossover Krel/Cass is the least of a tenth of the valve corner,
    Cass/(1.96*MJ) (damping ratio 0.7) and half the hydraulic limit Kc/C + CJ/MJ."""
    p = EHSA.from_datasheet(_sheet(tmp_path, SHEET_90))
    kc, c = p.GQ / p.GP, p.VJ / (2 * p.BE)
    cass = p.CJ + p.AJ**2 / kc
    wanted = min(p.WSV / 10, cass / (1.96 * p.MJ), (kc / c + p.CJ / p.MJ) / 2)
    crossover = p.GAP * KX_90 * p.GP * p.AJ / cass
    assert crossover == pytest.approx(wanted, rel=5e-3)  # GAP to 3 digits


@pytest.mark.parametrize("factor, stable", [(1.9, True), (2.1, False)])  # x the default
def test_half_the_hydraulic_limit_is_a_gain_margin_of_two(factor, stable):
    """Routh on the third-order loop (instant valve, compressible, DESIGN §2.2):
    C*MJ s³ + (C*CJ + Kc*MJ) s² + (Kc*CJ + AJ²) s + AJ*GQ*Kx*GAP is stable while the
    crossover Krel/Cass stays below Kc/C + CJ/MJ; checked on the polynomial's roots."""
    e = EXPECTED_90
    kc, c = e["GQ"] / e["GP"], e["VJ"] / (2 * e["BE"])
    cass = e["CJ"] + e["AJ"] ** 2 / kc
    limit = kc / c + e["CJ"] / e["MJ"]
    gap = factor * (limit / 2) * cass / (KX_90 * e["GP"] * e["AJ"])  # factor x the default
    poly = [c * e["MJ"], c * e["CJ"] + kc * e["MJ"], kc * e["CJ"] + e["AJ"] ** 2,
            e["AJ"] * e["GQ"] * KX_90 * gap]
    assert (np.roots(poly).real.max() < 0) == stable


def test_the_readme_datasheet_builds_and_runs(tmp_path, capsys):
    """The README's datasheet (its ```toml block) is a valid one, and its loop bandwidth
    is the crossover of the set it gives."""
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    sheet = _sheet(tmp_path, re.search(r"```toml\n(.*?)```", readme, re.DOTALL).group(1))
    assert main(["params", "ehsa", "--datasheet", str(sheet)]) == 0
    p = EHSA.from_datasheet(sheet)
    assert p.PSR == pytest.approx(3000 * PSI, rel=REL)
    cass = p.CJ + p.GP / p.GQ * p.AJ**2
    assert p.GAP * p.GM / p.KSF * p.GP * p.AJ / cass == pytest.approx(2 * math.pi * 5, rel=5e-3)


def _scaled(text, factor):
    """An amount of the datasheet ('38 L/min') times `factor`, its unit kept."""
    number, _, unit = text.partition(" ")
    return f"{float(number) * factor!r} {unit}"


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(case=st_.sampled_from(sorted(CASES)), data=st_.data())
def test_any_valid_datasheet_prints_a_file_that_reads_back(case, data, tmp_path):
    """Every amount scaled by its own factor in [1e-2, 1e2]: the printed file reads back
    as the very set, bit for bit."""
    import tomllib

    cls, text, *_ = CASES[case]
    sheet = tomllib.loads(text)
    for table in sheet.values():
        for key, value in table.items():
            if isinstance(value, str) and " " in value and key != "return_pressure":
                table[key] = _scaled(value, data.draw(st_.floats(1e-2, 1e2), label=key))
    try:
        p = cls.from_datasheet(sheet)
    except ParameterError:  # e.g. a rated drop scaled past the supply: refused, named
        return
    out = tmp_path / "p.toml"
    from servotwin.params.datasheet import to_toml

    out.write_text(to_toml(cls, sheet))
    assert cls.read(out) == p
