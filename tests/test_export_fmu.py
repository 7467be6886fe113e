"""FMUs of the models, run in FMPy (the real client) against st.simulate (co-simulation)
and the independent adaptive references (model exchange)."""

import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis.paper import cases
from servotwin.reference import ehsa as ref_ehsa
from servotwin.reference import ema as ref_ema

fmpy = pytest.importorskip("fmpy")
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

pytestmark = pytest.mark.skipif(not any(shutil.which(c) for c in ("cc", "gcc", "clang")),
                                reason="no C compiler to build the FMU's binary")

CASES = {c.name: c for c in cases()}
INPUT = [("time", float), ("ComC", float), ("dComC", float), ("FR", float)]
REFERENCE = {"ehsa": ref_ehsa, "ema": ref_ema}
# The examples' aileron (../shared/examples/aileron.toml, derived by hand, inlined):
# second-order 100 Hz valve, linear law, compressible.
AILERON = st.EHSA.default().replace(
    GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7, XSM=3.8e-4,
    GQ=2.866, GP=5.45e10, PSR=207e5, compressible=True, BE=1.5e9, VJ=150e-6, AJ=30e-4,
    MJ=150.0, CJ=50.0, XJM=0.04)


def _aileron(model):
    """The aileron actuator built from the shipped datasheet (second-order valve, orifice
    law, compressible; the EMA's mH coil and current limit)."""
    from importlib import resources

    cls = st.EHSA if model == "ehsa" else st.EMA
    sheet = resources.files("servotwin") / "data" / f"aileron_{model}_datasheet.toml"
    return cls.from_datasheet(str(sheet))


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """One FMU per kind: (model, equivalent, fmi) -> path; the cases' changes are set as
    start values (the parameters are tunable)."""
    folder = tmp_path_factory.mktemp("fmu")
    out = {}
    for model, cls in (("ehsa", st.EHSA), ("ema", st.EMA)):
        for eq in (False, True):
            for fmi in (2, 3):
                name = f"{model}{'_eq' if eq else ''}_{fmi}.fmu"
                out[model, eq, fmi] = str(st.export_fmu(cls.default(), folder / name, fmi=fmi,
                                                        equivalent=eq))
    return out


def _table(rows):
    return np.array(rows, dtype=INPUT)


def _case_input(case, params):
    """The case's inputs as FMPy's input table: steps at t = 0, the ramp's rate."""
    T = case.t_end
    if case.name == "ramp":
        return _table([(0, 0, 0.1, 0), (T, 0.1 * T, 0.1, 0)])
    if case.name == "load":
        return _table([(0, 0, 0, 8000.0), (T, 0, 0, 8000.0)])
    amp = 9e-4 if case.name == "step" else 9e-5
    return _table([(0, amp, 0, 0), (T, amp, 0, 0)])


def _changes(case, model, eq):
    """The case's parameter changes as FMU start values (of the equivalent when eq)."""
    p = case.params(model)
    if not eq:
        base = type(p).default()
        return p, {k: v for k, v in p.as_dict().items() if v != getattr(base, k)}
    msd = st.equivalent(p).msd
    return msd, msd.as_dict()


def _peak_error(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("fmi", (2, 3))
def test_every_kind_validates(fmus, fmi):
    for (model, eq, version), path in fmus.items():
        if version == fmi:
            assert validate_fmu(path) == [], (model, eq)


@pytest.fixture(scope="module")
def others(tmp_path_factory):
    """Every FMU kind of actuators other than the paper's: the datasheet aileron EHSA
    (second-order valve, orifice law, compressible), the hand-derived one (linear law)
    and the datasheet EMA (3.5 mH coil, current limit)."""
    folder = tmp_path_factory.mktemp("others")
    sets = {"ehsa_sheet": _aileron("ehsa"), "ehsa_hand": AILERON, "ema_sheet": _aileron("ema")}
    return {(name, eq, fmi): str(st.export_fmu(p, folder / f"{name}_{int(eq)}_{fmi}.fmu",
                                               fmi=fmi, equivalent=eq))
            for name, p in sets.items() for eq in (False, True) for fmi in (2, 3)}


def test_other_actuators_validate(others):
    assert {k: validate_fmu(path) for k, path in others.items()} == \
        {k: [] for k in others}


def test_binary_needs_no_python(fmus, others):
    if not shutil.which("ldd"):
        pytest.skip("no ldd")
    for path in [*fmus.values(), *others.values()]:
        with zipfile.ZipFile(path) as z:
            binary = next(n for n in z.namelist() if n.startswith("binaries/"))
            data = z.read(binary)
        so = f"{path}.so"
        with open(so, "wb") as f:
            f.write(data)
        libs = subprocess.run(["ldd", so], capture_output=True, text=True, check=True).stdout
        assert "libm" in libs or "libc" in libs
        assert "python" not in libs.lower()


def test_archive_holds_sources_that_rebuild(fmus, tmp_path):
    """`fmpy compile` (CMake) rebuilds the binary from sources/ alone; the rebuilt FMU
    runs as the exported one."""
    if not shutil.which("cmake"):
        pytest.skip("no cmake for fmpy compile")
    copy = tmp_path / "rebuilt.fmu"
    with zipfile.ZipFile(fmus["ehsa", False, 2]) as src, zipfile.ZipFile(copy, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item))
    subprocess.run([sys.executable, "-m", "fmpy", "compile", str(copy)], check=True,
                   capture_output=True)
    case = CASES["step"]
    res = simulate_fmu(str(copy), input=_case_input(case, None), output_interval=1e-5,
                       stop_time=case.t_end, output=["XJ"], fmi_type="CoSimulation")
    r = st.simulate(st.EHSA.default(), case.command, case.load, case.t_end)
    assert _peak_error(res["XJ"], r["XJ"]) <= 1e-9


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("eq", (False, True), ids=("full", "equivalent"))
@pytest.mark.parametrize("model", ("ehsa", "ema"))
@pytest.mark.parametrize("name", CASES)
def test_cosimulation_equals_simulate(fmus, name, model, eq, fmi):
    case = CASES[name]
    p, start = _changes(case, model, eq)
    r = st.simulate(p, case.command, case.load, case.t_end)
    res = simulate_fmu(fmus[model, eq, fmi], input=_case_input(case, p), output_interval=1e-5,
                       stop_time=case.t_end, output=["XJ", "DXJ"], start_values=start,
                       fmi_type="CoSimulation")
    xj, dxj = (r["XJ"], r["DXJ"]) if not eq else (r["x"], r["v"])
    assert len(res) == len(xj)
    assert _peak_error(res["XJ"], xj) <= 1e-9
    assert _peak_error(res["DXJ"], dxj) <= 1e-9


def _held_out():
    """Not one of the paper's: a command ramp of -20 mm/s from 0.02 s and a load step of
    2 kN at 0.1 s, 0.2 s long (both directions of motion and load)."""
    T = 0.2
    table = _table([(0, 0, 0, 0), (0.02, 0, 0, 0), (0.02, 0, -0.02, 0),
                    (0.1, -0.0016, -0.02, 0), (0.1, -0.0016, -0.02, 2000.0),
                    (T, -0.02 * (T - 0.02), -0.02, 2000.0)])
    return st.ramp(-0.02, t0=0.02), st.step(2000.0, t0=0.1), T, table


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", ("ehsa", "ema"))
def test_held_out_scenario_on_a_datasheet_actuator(tmp_path, model, fmi):
    """The aileron actuators (second-order valve, orifice law, compressible; mH coil):
    co-simulation of the full model and of its equivalent equals st.simulate, model
    exchange (CVode) matches the adaptive reference."""
    p = _aileron(model)
    command, load, T, table = _held_out()
    path = str(st.export_fmu(p, tmp_path / "aileron.fmu", fmi=fmi))
    r = st.simulate(p, command, load, t_end=T)
    cs = simulate_fmu(path, input=table, output_interval=1e-5, stop_time=T, output=["XJ"],
                      fmi_type="CoSimulation")
    assert _peak_error(cs["XJ"], r["XJ"]) <= 1e-9
    eq = str(st.export_fmu(p, tmp_path / "aileron_eq.fmu", fmi=fmi, equivalent=True))
    msd = st.simulate(st.equivalent(p).msd, command, load, t_end=T)
    cs = simulate_fmu(eq, input=table, output_interval=1e-5, stop_time=T, output=["XJ"],
                      fmi_type="CoSimulation")
    assert _peak_error(cs["XJ"], msd["x"]) <= 1e-9
    me = simulate_fmu(path, input=table, output_interval=1e-4, stop_time=T, output=["XJ"],
                      fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8)
    _, xj, _ = REFERENCE[model].solve(p, command, load, me["time"], T, rtol=1e-10)
    assert _peak_error(me["XJ"], xj) <= 1e-4


SPOOL_PAST_TRAVEL = {
    # a servo-amplifier that drives the valve to twice its travel: the spool strikes its
    # stop, rests there while the loop saturates, leaves it as the surface nears ComC
    "aileron, CorM 20 mA": (AILERON.replace(CorM=0.02), 0.02, 0.2),
    # a 3000 rad/s valve on the paper's actuator with its travel cut to 0.2 mm
    "paper, 3000 rad/s valve, XSM 0.2 mm": (
        st.EHSA.default().replace(valve_order=2, WSV=3000.0, XSM=2e-4), 9e-4, 0.05),
}


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("name", SPOOL_PAST_TRAVEL)
def test_model_exchange_spool_leaves_its_stop_on_time(tmp_path, name, fmi):
    """A second-order spool held on its stop, both ways (a command step, then one back
    past the start): model exchange stays within 1e-4 of the peak of the adaptive
    reference (which holds the spool until the valve's target comes back inside the
    travel), and co-simulation equals st.simulate."""
    p, amp, T = SPOOL_PAST_TRAVEL[name]
    command = st.step(amp) + st.step(-2 * amp, t0=T / 2)
    table = _table([(0, amp, 0, 0), (T / 2, amp, 0, 0), (T / 2, -amp, 0, 0), (T, -amp, 0, 0)])
    path = str(st.export_fmu(p, tmp_path / "spool.fmu", fmi=fmi))
    me = simulate_fmu(path, input=table, output_interval=1e-4, stop_time=T,
                      output=["XJ", "XS"], fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-8)
    on = np.abs(me["XS"]) == p.XSM
    # the scenario holds the spool on each stop and frees it from the first
    assert np.any(on & (me["XS"] > 0)) and np.any(on & (me["XS"] < 0))
    first = np.flatnonzero(on & (me["XS"] > 0))
    assert np.any(~on[first[0]:np.flatnonzero(me["time"] >= T / 2)[0]])
    _, xj, _ = ref_ehsa.solve(p, command, None, me["time"], T, rtol=1e-10)
    assert _peak_error(me["XJ"], xj) <= 1e-4
    r = st.simulate(p, command, t_end=T)
    cs = simulate_fmu(path, input=table, output_interval=1e-5, stop_time=T, output=["XJ"],
                      fmi_type="CoSimulation")
    assert _peak_error(cs["XJ"], r["XJ"]) <= 1e-9


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", ("ehsa", "ema"))
@pytest.mark.parametrize("name", CASES)
def test_model_exchange_matches_adaptive_reference(fmus, name, model, fmi):
    case = CASES[name]
    p, start = _changes(case, model, False)
    res = simulate_fmu(fmus[model, False, fmi], input=_case_input(case, p),
                       output_interval=1e-4, stop_time=case.t_end, output=["XJ"],
                       start_values=start, fmi_type="ModelExchange", solver="CVode",
                       relative_tolerance=1e-8)
    _, xj, _ = REFERENCE[model].solve(p, case.command, case.load, res["time"], case.t_end,
                                      rtol=1e-10)
    assert _peak_error(res["XJ"], xj) <= 1e-4


def test_equivalent_model_exchange_is_the_msd_solution(fmus):
    """The MSD's model exchange against the closed-form step response of the stiff case
    (underdamped: zeta = 0.428), to the integrator's tolerance."""
    msd = st.equivalent(CASES["stiff"].params("ehsa")).msd
    res = simulate_fmu(fmus["ehsa", True, 2], input=_table([(0, 9e-5, 0, 0), (0.05, 9e-5, 0, 0)]),
                       output_interval=1e-4, stop_time=0.05, output=["XJ"],
                       start_values=msd.as_dict(), fmi_type="ModelExchange", solver="CVode",
                       relative_tolerance=1e-10)
    k, m, c = msd.Kass + msd.Krel, msd.M, msd.Cass + msd.Crel
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd, t = wn * np.sqrt(1 - zeta**2), res["time"]
    final = msd.Krel * 9e-5 / k
    exact = final * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t)
                                                   + zeta * wn / wd * np.sin(wd * t)))
    assert _peak_error(res["XJ"], exact) <= 1e-6


def test_parameters_are_described_with_units(fmus):
    from fmpy import read_model_description

    md = read_model_description(fmus["ehsa", False, 2])
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["GAP"].causality == "parameter" and by_name["GAP"].variability == "tunable"
    assert by_name["GAP"].unit == "A/m" and by_name["GAP"].description
    assert by_name["valve_order"].variability == "fixed"
    for name, unit in (("ComC", "m"), ("dComC", "m/s"), ("FR", "N")):
        assert by_name[name].causality == "input" and by_name[name].unit == unit
    for name in ("XJ", "DXJ", "Err", "Cor", "XS", "PJ"):
        assert by_name[name].causality == "output"
    assert md.numberOfEventIndicators == 5
    assert len(md.derivatives) == 5


@pytest.mark.parametrize("model", ("ehsa", "ema"))
def test_model_exchange_rests_on_the_end_stop(tmp_path, model):
    """A command past the stroke: up to the impact the surface follows the adaptive
    reference; from it the end-stop events hold it on XJM at rest, the ideal stop's law
    (the reference models impacts only; the fixed-step core at 1e-5 s, which holds it
    too, is a yardstick of the whole run)."""
    p = (st.EHSA if model == "ehsa" else st.EMA).default().replace(XJM=5e-4)
    path = str(st.export_fmu(p, tmp_path / "stop.fmu"))
    table = _table([(0, 9e-4, 0, 0), (0.03, 9e-4, 0, 0)])
    me = simulate_fmu(path, input=table, output_interval=1e-4, stop_time=0.03,
                      output=["XJ", "DXJ"], fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-8)
    held = me["XJ"] == p.XJM
    hit = np.flatnonzero(held)[0]
    # (FMPy records an event's instant before and after it: the impact's rate, then 0)
    assert held[hit:].all() and np.all(me["DXJ"][-10:] == 0.0)
    before = me["time"][:hit]
    _, xj, _ = REFERENCE[model].solve(p, st.step(9e-4), None, before, before[-1], rtol=1e-10)
    assert _peak_error(me["XJ"][:hit], xj) <= 1e-4
    r = st.simulate(p, st.step(9e-4), t_end=0.03)
    assert _peak_error(me["XJ"], np.interp(me["time"], r.t, r["XJ"])) <= 1e-3


@pytest.mark.parametrize("law", ("borello", "karnopp"))
@pytest.mark.parametrize("model", ("ehsa", "ema"))
def test_model_exchange_end_stop_with_friction_and_load(tmp_path, model, law):
    """Stick-slip friction on the end stop: the surface strikes XJM, a load then presses it
    there (both events at once: the stop holds what friction lets go), and a command back
    past the start takes it off. On the stop it rests exactly on XJM; over the run model
    exchange follows the fixed-step core (which has the same ideal stop) to its own step
    error."""
    p = (st.EHSA if model == "ehsa" else st.EMA).default().replace(
        XJM=5e-4, FSJ=500.0, FDJ=300.0, friction=law)
    T = 0.06
    table = _table([(0, 9e-4, 0, 0), (0.02, 9e-4, 0, 0), (0.02, 9e-4, 0, -4000.0),
                    (0.04, 9e-4, 0, -4000.0), (0.04, -9e-4, 0, -4000.0), (T, -9e-4, 0, -4000.0)])
    path = str(st.export_fmu(p, tmp_path / "stop.fmu"))
    me = simulate_fmu(path, input=table, output_interval=1e-4, stop_time=T,
                      output=["XJ", "DXJ"], fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-8)
    pressed = (me["time"] > 0.021) & (me["time"] < 0.04)
    assert np.all(me["XJ"][pressed] == p.XJM) and np.all(me["DXJ"][pressed] == 0.0)
    assert me["XJ"][-1] < 0.0 and np.max(me["XJ"]) <= p.XJM * (1 + 1e-12)
    command, load = st.step(9e-4) + st.step(-1.8e-3, t0=0.04), st.step(-4000.0, t0=0.02)
    r = st.simulate(p, command, load, t_end=T, dt=1e-6)
    assert _peak_error(me["XJ"], np.interp(me["time"], r.t, r["XJ"])) <= 1e-4
