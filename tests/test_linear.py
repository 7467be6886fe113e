"""Linear models against their transfer functions derived by hand from the equations."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import servotwin as st
from servotwin.analysis import linear
from servotwin.errors import ParameterError
from servotwin.params import EMA

W = np.geomspace(1.0, 1e5, 60)  # [rad/s]


def msd_tf(p, s):
    """x/y with y' = s·y (paper eq. 1)."""
    return (p.Crel * s + p.Krel) / (p.M * s**2 + (p.Cass + p.Crel) * s + p.Kass + p.Krel)


def positive(lo, hi):
    return hs.floats(lo, hi, allow_nan=False, allow_infinity=False, allow_subnormal=False)


@settings(max_examples=40, deadline=None)
@given(M=positive(1.0, 1e3), Kass=positive(0.0, 1e8), Krel=positive(1e5, 1e9),
       Crel=positive(0.0, 1e5), Cass=positive(1e2, 1e6))
def test_msd_bode_is_the_analytic_transfer_function(M, Kass, Krel, Crel, Cass):
    p = st.MSD(M=M, Kass=Kass, Krel=Krel, Crel=Crel, Cass=Cass)
    s = 1j * W
    exact = msd_tf(p, s)
    sys = linear.msd_statespace(p)
    assert np.max(np.abs(linear.frequency_response(sys, W) / exact - 1)) < 1e-9
    tf = linear.msd_tf(p)
    h = np.array([tf(si)[0] for si in s])  # columns y, dy, F
    assert np.max(np.abs((h[:, 0] + s * h[:, 1]) / exact - 1)) < 1e-9
    force = 1.0 / (p.M * s**2 + (p.Cass + p.Crel) * s + p.Kass + p.Krel)
    assert np.max(np.abs(h[:, 2] / force - 1)) < 1e-9


def test_msd_statespace_names_its_signals():
    sys = linear.msd_statespace(st.MSD())
    assert sys.input_labels == ["y", "dy", "F"]
    assert sys.state_labels == ["x", "v"]
    assert sys.output_labels == ["x"]
    assert linear.msd_tf(st.MSD()).input_labels == ["y", "dy", "F"]


@pytest.mark.parametrize("changes", [{}, {"GAD": 0.2, "Kaer": 3e7},
                                     {"GAS": 0.05, "GAP": 100.0, "CJ": 2000.0}])
def test_ideal_ehsa_linearisation_is_its_msd(changes):
    p = st.EHSA.default().replace(**changes).ideal()
    lin = linear.linearise(p)
    assert lin.state_labels == ["XJ", "DXJ"]
    msd = st.equivalent(p).msd
    s = 1j * W
    cmd = linear.frequency_response(lin, W)
    assert np.max(np.abs(cmd / msd_tf(msd, s) - 1)) < 1e-6
    force = 1.0 / (msd.M * s**2 + (msd.Cass + msd.Crel) * s + msd.Kass + msd.Krel)
    load = np.array([lin(si)[lin.output_labels.index("XJ"), 2] for si in s])
    # FR opposes positive motion: the MSD sees F = -FR
    assert np.max(np.abs(load / -force - 1)) < 1e-6


def test_transfer_functions_of_the_default_ehsa():
    """python-control's polynomial forms of the linearised default: the MSD's own poles
    and gains when the valve is instant."""
    p = st.EHSA.default().ideal()
    lin = linear.linearise(p)
    m = st.equivalent(p).msd
    s = 1j * W
    den = m.M * s**2 + m.Cass * s + m.Krel
    assert np.max(np.abs(linear.command_tf(lin)(s) / (m.Krel / den) - 1)) < 1e-6
    assert np.max(np.abs(linear.load_tf(lin)(s) / (-1.0 / den) - 1)) < 1e-6


def test_first_order_valve_adds_its_lag():
    """(M s² + Cass s)(TSV s + 1) XJ = Krel (ComC - XJ), from E2-E5 with GAD = GAS = 0."""
    p = st.EHSA.default()
    lin = linear.linearise(p)
    assert lin.input_labels == ["ComC", "dComC", "FR"]
    assert lin.state_labels == ["XS", "XJ", "DXJ"]
    m = st.equivalent(p).msd
    s = 1j * W
    exact = m.Krel / ((m.M * s**2 + m.Cass * s) * (p.TSV * s + 1) + m.Krel)
    assert np.max(np.abs(linear.frequency_response(lin, W) / exact - 1)) < 1e-6


def test_options_add_their_states():
    p = st.EHSA.default()
    assert linear.linearise(p.replace(compressible=True)).state_labels == ["XS", "PJ", "XJ",
                                                                           "DXJ"]
    assert linear.linearise(p.replace(valve_order=2)).state_labels == ["XS", "VS", "XJ", "DXJ"]


def test_compressible_servo_still_has_unit_static_gain():
    """With Kaer = 0 the position loop integrates: XJ follows ComC at zero frequency."""
    lin = linear.linearise(st.EHSA.default().replace(compressible=True, CLK=1e-12))
    assert abs(linear.frequency_response(lin, [0.0])[0] - 1.0) < 1e-9


def test_saturated_amplifier_has_no_incremental_gain():
    """At an error beyond CorM/GAP the current is at its limit: the command has no effect."""
    p = st.EHSA.default()
    a, b, _ = linear.jacobians(p, inputs=(5 * p.CorM / p.GAP, 0.0, 0.0))
    assert np.all(b[:, 0] == 0.0)
    assert np.all(a[:, 3] == 0.0)  # nor has XJ through the current


def test_linearise_refuses_the_msd():
    with pytest.raises(ParameterError, match="not a full model"):
        linear.linearise(st.MSD())


@pytest.mark.parametrize("changes", [{}, {"GAD": 5.0, "GAS": 20.0, "Kaer": 3e7},
                                     {"KI": 2.0, "GAP": 1e5}])
def test_ideal_ema_linearisation_is_its_msd(changes):
    p = EMA.default().replace(**changes).ideal()
    lin = linear.linearise(p)
    assert lin.state_labels == ["XJ", "DXJ"]  # the rigid rotor repeats the surface
    s = 1j * W
    cmd = linear.frequency_response(lin, W)
    assert np.max(np.abs(cmd / msd_tf(st.equivalent(p).msd, s) - 1)) < 1e-6


def test_ema_inductance_adds_its_lag():
    """L dI/dt = GAP (ComC - XJ) - R I - KE XJ'/TG and (M s² + Cv s + Kaer) XJ = GM I/TG
    with M = MJ + JM/TG², Cv = CJ + CM/TG² give XJ/ComC =
    (GM GAP/TG) / ((M s² + Cv s + Kaer)(L s + R) + (GM/TG)(GAP + KE s/TG))."""
    p = EMA.default().replace(Kaer=1e7)
    lin = linear.linearise(p)
    assert lin.state_labels == ["I", "XJ", "DXJ"]
    s = 1j * W
    m = p.MJ + p.JM / p.TG**2
    cv = p.CJ + p.CM / p.TG**2
    k = p.GM / p.TG
    exact = k * p.GAP / ((m * s**2 + cv * s + p.Kaer) * (p.L * s + p.R)
                         + k * (p.GAP + p.KE * s / p.TG))
    assert np.max(np.abs(linear.frequency_response(lin, W) / exact - 1)) < 1e-6


def test_compliant_ema_keeps_its_rotor_states():
    lin = linear.linearise(EMA.default().replace(KT=1e8))
    assert lin.state_labels == ["I", "XM", "VM", "XJ", "DXJ"]
    assert abs(linear.frequency_response(lin, [0.0])[0] - 1.0) < 1e-9


def test_a_pole_at_zero_has_no_dc_gain_and_a_response_off_it():
    # no spring: M x'' = Crel (y' - x') - Cass x', a pole at s = 0; off it x/y is
    # Crel / (M s + Crel + Cass)
    p = st.MSD(M=2.0, Kass=0.0, Krel=0.0, Crel=3.0, Cass=4.0)
    sys = linear.msd_statespace(p)
    with pytest.raises(np.linalg.LinAlgError):
        linear.frequency_response(sys, [0.0])
    w = np.array([0.5, 2.0, 8.0])
    exact = 3.0 / (2.0 * 1j * w + 7.0)
    assert np.max(np.abs(linear.frequency_response(sys, w) / exact - 1)) < 1e-12
