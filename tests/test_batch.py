"""simulate_batch: many runs in one compiled call, checked against single runs, the
analytic mass-spring-damper, the equivalence formulas and scipy's matrix exponential."""

import math
import warnings

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.analysis.compare import compare
from servotwin.equivalence.derive import equivalent
from servotwin.errors import ParameterError, SignalError
from servotwin.models import msd, msd_batch
from servotwin.simulation.batch import equivalent_coefficients, simulate_batch

STEP = "step:0.9mm"
T_END = 0.01


def msd_step_response(m, y0, t):
    """x(t) of M x'' + C x' + K x = Krel y0 from rest (Crel = 0), by its eigenvalues."""
    k, c = m.Kass + m.Krel, m.Cass + m.Crel
    l1, l2 = np.roots([m.M, c, k])
    x_inf = m.Krel * y0 / k
    return np.real(x_inf * (1 - (l2 * np.exp(l1 * t) - l1 * np.exp(l2 * t)) / (l2 - l1)))


def test_msd_batch_follows_the_analytic_step_response():
    base = st.MSD()
    krel = np.array([1e7, 5e7, 2e8, 1e9])  # over-, over-, under-, under-damped
    ds = simulate_batch(base, vary={"Krel": krel}, command=STEP, t_end=T_END)
    for r, value in enumerate(krel):
        exact = msd_step_response(base.replace(Krel=value), 9e-4, ds.time.values)
        assert np.max(np.abs(ds.x.values[r] - exact)) <= 1e-10 * 9e-4
    assert list(ds.Krel.values) == list(krel)
    assert ds.x.dims == ("run", "time")


def test_msd_metrics_give_the_second_order_overshoot_and_peak_time():
    # The paper's stiff case: zeta = 0.428, overshoot exp(-pi zeta / sqrt(1 - zeta^2)).
    m = st.MSD(Kass=2e8, Krel=5e8)
    ds = simulate_batch([m], command="step:0.09mm", t_end=0.05, dt=1e-6, keep="metrics")
    z, wn = m.zeta, m.wn
    assert ds.overshoot.values[0] == pytest.approx(math.exp(-math.pi * z / math.sqrt(1 - z * z)),
                                                   rel=1e-4)
    assert ds.t_peak.values[0] == pytest.approx(math.pi / (wn * math.sqrt(1 - z * z)), abs=1e-6)
    assert ds.final.values[0] == pytest.approx(9e-5 * 5e8 / 7e8, rel=1e-9)


def test_ehsa_batch_runs_are_the_single_runs():
    base = st.EHSA.default()
    sets = [base, base.replace(GAP="1e5 mA/m"), base.replace(TSV=2e-4),
            base.replace(valve_order=2, WSV=1e4), base.replace(FSJ=300.0, FDJ=200.0),
            base.replace(friction="karnopp", FSJ=300.0, FDJ=200.0, DV=1e-4),
            base.replace(compressible=True, CLK=1e-12)]
    ds = simulate_batch(sets, command=STEP, load="step:1kN@0.005", t_end=T_END, every=5)
    for r, p in enumerate(sets):
        one = st.simulate(p, STEP, "step:1kN@0.005", T_END, every=5)
        for name in ("XJ", "DXJ", "XS", "PJ", "Cor"):
            np.testing.assert_array_equal(ds[name].values[r], one[name])
        for name, share in one.limits.items():
            assert ds[f"limit_{name}"].values[r] == share
    assert set(ds.coords) >= {"GAP", "TSV", "valve_order", "FSJ", "friction", "compressible"}


def test_ehsa_metrics_are_the_comparison_with_the_equivalent():
    base = st.EHSA.default()
    gaps = np.array([3.0, 10.0, 100.0])
    ds = simulate_batch(base, vary={"GAP": gaps}, command=STEP, t_end=T_END, keep="metrics")
    for r, gap in enumerate(gaps):
        cmp = compare(base.replace(GAP=gap), STEP, t_end=T_END)
        xj = cmp.full.position
        assert ds.final.values[r] == xj[-1]
        assert ds.peak.values[r] == xj[np.argmax(np.abs(xj))]
        # the equivalent beside each run steps as st.simulate steps the MSD alone
        assert ds.max_diff.values[r] == np.max(np.abs(cmp.difference))
        assert ds.max_rel_diff.values[r] == cmp.max_rel_diff


def test_final_keeps_the_last_sample():
    base = st.EHSA.default()
    gaps = np.array([5.0, 20.0])
    final = simulate_batch(base, vary={"GAP": gaps}, command=STEP, t_end=T_END, keep="final")
    full = simulate_batch(base, vary={"GAP": gaps}, command=STEP, t_end=T_END)
    for name in final.data_vars:
        values = full[name].values
        np.testing.assert_array_equal(final[name].values,
                                      values[:, -1] if values.ndim == 2 else values)
    assert "time" not in final.dims


def test_one_command_per_run():
    base = st.MSD()
    cmds = ["step:0.9mm", "ramp:0.1", "sine:1mm,50Hz"]
    ds = simulate_batch([base] * 3, command=cmds, t_end=T_END)
    for r, c in enumerate(cmds):
        np.testing.assert_array_equal(ds.x.values[r], st.simulate(base, c, t_end=T_END)["x"])
    e = st.EHSA.default()
    de = simulate_batch([e, e], command=cmds[:2], t_end=T_END, keep="final")
    assert de.XJ.values[1] == st.simulate(e, cmds[1], t_end=T_END)["XJ"][-1]


@pytest.mark.parametrize("command, load", [
    ("step:0.9mm", None), ("step:-0.9mm@0.003", "step:1kN@0.005"),
    ("ramp:0.1", "ramp:-1e5"), ("sine:1mm,50Hz", "step:-2kN"),
    ("step:0.5mm+sine:0.1mm,30Hz", "sine:2kN,40Hz")])
def test_msd_batch_runs_are_the_single_runs(command, load):
    # One step in both (core/msd.h st_msd_advance, the batch's vector lanes included):
    # over- and underdamped, a kick through Crel, damping to ground, both directions.
    sets = [st.MSD(), st.MSD(Kass=2e8, Krel=5e8), st.MSD(Krel=2e8, Crel=3e4),
            st.MSD(Krel=5e7, Crel=4e4, Cass=1e5)]
    ds = simulate_batch(sets, command=command, load=load, t_end=T_END, every=3)
    ends = simulate_batch(sets, command=command, load=load, t_end=T_END, keep="metrics")
    for r, p in enumerate(sets):
        one = st.simulate(p, command, load, T_END, every=3)
        for name in ("x", "v", "y", "F"):
            np.testing.assert_array_equal(ds[name].values[r], one[name])
        whole = st.simulate(p, command, load, T_END)["x"]
        assert ends.final.values[r] == whole[-1]
        assert ends.peak.values[r] == whole[np.argmax(np.abs(whole))]


def test_serial_kernel_gives_what_the_parallel_one_gives():
    base = st.EHSA.default()
    vary = {"GAP": np.linspace(5, 50, 9), "AJ": np.linspace(1.5e-3, 2.5e-3, 9)}
    a = simulate_batch(base, vary=vary, command=STEP, t_end=T_END, keep="metrics")
    b = simulate_batch(base, vary=vary, command=STEP, t_end=T_END, keep="metrics",
                       parallel=False)
    assert a.identical(b)


def test_attrs_carry_the_parameter_set_and_version():
    ds = simulate_batch(st.EHSA.default(), vary={"GAP": ["1e4 mA/m", "2e4 mA/m"]},
                        command=STEP, t_end=T_END, keep="metrics")
    assert ds.attrs["servotwin_version"] == st.__version__
    assert st.EHSA.from_dict({}).to_toml() == ds.attrs["params"]
    assert list(ds.GAP.values) == [10.0, 20.0]
    assert ds.GAP.attrs["units"] == "A/m"


@settings(max_examples=25, deadline=None)
@given(m=hs.floats(1.0, 1e3), kass=hs.floats(0.0, 1e8), krel=hs.floats(1e5, 1e9),
       crel=hs.floats(0.0, 1e4), cass=hs.floats(0.0, 1e6), dt=hs.sampled_from([1e-6, 1e-5]))
def test_compiled_discretisation_is_scipys(m, kass, krel, crel, cass, dt):
    p = st.MSD(M=m, Kass=kass, Krel=krel, Crel=crel, Cass=cass)
    a, b = msd.matrices(p)
    n = 2 + 2 * 3
    block = np.zeros((n, n))
    block[:2, :2], block[:2, 2:5], block[2:5, 5:] = a * dt, b * dt, np.eye(3)
    e = scipy.linalg.expm(block)
    b1 = e[:2, 5:] * [1, 1, -1]
    b0 = e[:2, 2:5] * [1, 1, -1] - b1
    G = msd_batch.coefficients(*(np.array([v]) for v in (m, kass, krel, crel, cass)), dt)[:, 0]
    for got, want in ((G[:4], e[:2, :2].ravel()), (G[4:10], b0.ravel()), (G[10:16], b1.ravel())):
        # Both are scaling-and-squaring approximations: up to ~2^s eps apart.
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-13 * np.max(np.abs(want)))
    # The 8 x 8 first-order hold (the monitor's and the FMU's) goes through the same expm.
    ad, b0, b1 = msd.discretise(a, b, dt)
    full = np.zeros((8, 8))
    full[:2, :2], full[:2, 2:5], full[2:5, 5:] = a * dt, b * dt, np.eye(3)
    ref = scipy.linalg.expm(full)
    for got, want in ((ad, ref[:2, :2]), (b1, ref[:2, 5:]), (b0, ref[:2, 2:5] - ref[:2, 5:])):
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-13 * np.max(np.abs(want)))


def test_each_run_gets_the_equivalent_of_its_own_set():
    base = st.EHSA.default()
    sets = [base.replace(GAP=gap, CLK=clk, valve_order=order, WSV=1e4)
            for gap in (5.0, 50.0) for clk in (0.0, 1e-12) for order in (1, 2)]
    P = np.array([p.to_array() for p in [*sets, *sets[::-1]]])
    got = np.array(equivalent_coefficients(base, P))
    for r, p in enumerate([*sets, *sets[::-1]]):
        m = equivalent(p).msd
        np.testing.assert_array_equal(got[:, r], [m.M, m.Kass, m.Krel, m.Crel, m.Cass])


def test_ema_batch_runs_are_the_single_runs():
    base = st.EMA.default()
    sets = [base, base.replace(GAP=2e5), base.replace(L=0.0), base.replace(KI=0.5),
            base.replace(FSJ=300.0, FDJ=200.0), base.replace(KT=2e7, BL=1e-5)]
    ds = simulate_batch(sets, command=STEP, load="step:1kN@0.005", t_end=T_END, every=5)
    for r, p in enumerate(sets):
        one = st.simulate(p, STEP, "step:1kN@0.005", T_END, every=5)
        for name in ("XJ", "DXJ", "I", "U", "XM", "wM"):
            np.testing.assert_array_equal(ds[name].values[r], one[name])
        for name, share in one.limits.items():
            assert ds[f"limit_{name}"].values[r] == share
    assert {"GAP", "L", "KI", "FSJ", "KT", "BL"} <= set(ds.coords)


def test_ema_metrics_are_the_comparison_with_the_equivalent():
    base = st.EMA.default()
    gaps = np.array([1e4, 6.25e4, 2e5])  # the last reaches the current limit
    ds = simulate_batch(base, vary={"GAP": gaps}, command=STEP, t_end=T_END, keep="metrics")
    for r, gap in enumerate(gaps):
        cmp = compare(base.replace(GAP=gap), STEP, t_end=T_END)
        assert ds.final.values[r] == cmp.full.position[-1]
        # the equivalent beside each run steps as st.simulate steps the MSD alone
        assert ds.max_diff.values[r] == np.max(np.abs(cmp.difference))
        assert ds.max_rel_diff.values[r] == cmp.max_rel_diff
    assert ds.limit_current.values[-1] > 0 and ds.limit_current.values[0] == 0


def test_coarse_step_in_a_batch_warns():
    base = st.EHSA.default()
    with pytest.warns(st.StepSizeWarning):
        simulate_batch(base, vary={"TSV": np.geomspace(1e-5, 1e-3, 100)}, command=STEP,
                       t_end=T_END, keep="metrics")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate_batch(base, vary={"TSV": np.geomspace(5e-5, 1e-3, 100)}, command=STEP,
                       t_end=T_END, keep="metrics")


@pytest.mark.parametrize("kwargs, error, words", [
    ({"keep": "all"}, ParameterError, "keep"),
    ({"vary": {"GAP": [1.0, 2.0], "AJ": [1e-3]}}, ParameterError, "different lengths"),
    ({"vary": {"GAP": [1.0, -2.0]}}, ParameterError, "GAP"),
    ({"vary": {"FDJ": [10.0, 500.0], "FSJ": [100.0, 100.0]}}, ParameterError, "FDJ"),
    ({"vary": {"friction": ["karnopp"]}}, ParameterError, "switch"),
    ({"vary": {"GAPP": [1.0]}}, ParameterError, "GAP"),
    ({"vary": {"GAP": [1.0, 2.0]}, "command": ["step:1mm"] * 3}, SignalError, "3 signals"),
    ({"every": 0}, ParameterError, "every"),
])
def test_bad_batches_are_refused(kwargs, error, words):
    with pytest.raises(error, match=words):
        simulate_batch(st.EHSA.default(), **{"command": STEP, "t_end": T_END, **kwargs})


def test_a_batch_is_of_one_model():
    with pytest.raises(ParameterError, match="one model"):
        simulate_batch([st.EHSA.default(), st.MSD()], command=STEP, t_end=T_END)


def test_text_values_are_checked_against_the_base_set():
    # FDJ <= FSJ holds against the base's FSJ = 300 N, not the default's FSJ = 0.
    base = st.EHSA.default().replace(FSJ=300.0, FDJ=100.0)
    ds = simulate_batch(base, vary={"FDJ": ["150 N", "0.2 kN"]}, command=STEP, t_end=0.002,
                        keep="final")
    assert list(ds.FDJ.values) == [150.0, 200.0]
    with pytest.raises(st.ParameterError, match="FDJ"):
        simulate_batch(base, vary={"FDJ": ["400 N"]}, command=STEP, t_end=0.002)
