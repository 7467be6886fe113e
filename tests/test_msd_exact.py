"""The MSD's exact stepping against closed-form solutions, at any step."""

import numpy as np
import pytest

import servotwin as st
from analytic import ramp_y, step_force, step_y

SETS = {
    "paper step (ζ = 1.60)": st.MSD(),
    "paper stiff (ζ = 0.43)": st.MSD(Krel=5e8, Kass=2e8),
    "with Crel": st.MSD(Krel=5e7, Crel=4e4, Cass=1e5),
    "light damping": st.MSD(M=10.0, Krel=1e6, Cass=50.0),
}
DTS = [1e-6, 1e-5, 7.3e-5, 1e-3]


def _error(x, exact):
    return np.max(np.abs(x - exact)) / np.max(np.abs(exact))


@pytest.mark.parametrize("dt", DTS)
@pytest.mark.parametrize("name", SETS)
def test_step_matches_closed_form_at_any_dt(name, dt):
    p = SETS[name]
    r = st.simulate(p, st.step(9e-4), t_end=0.02, dt=dt)
    assert _error(r["x"], step_y(p, 9e-4, r.t)) <= 1e-9


@pytest.mark.parametrize("dt", DTS)
@pytest.mark.parametrize("name", SETS)
def test_ramp_matches_closed_form_at_any_dt(name, dt):
    p = SETS[name]
    r = st.simulate(p, st.ramp(0.1), t_end=0.02, dt=dt)
    assert _error(r["x"], ramp_y(p, 0.1, r.t)) <= 1e-9


@pytest.mark.parametrize("dt", DTS)
@pytest.mark.parametrize("name", SETS)
def test_load_step_matches_closed_form_at_any_dt(name, dt):
    p = SETS[name]
    r = st.simulate(p, load=st.step(8000.0), t_end=0.02, dt=dt)
    # The MSD sees F = -FR: a positive load pushes the mass back.
    assert _error(r["x"], step_force(p, -8000.0, r.t)) <= 1e-9
    assert np.all(r["F"] == -8000.0)


def test_late_step_on_the_grid_is_exact():
    p = SETS["with Crel"]
    r = st.simulate(p, st.step(1e-3, t0=0.004), t_end=0.02, dt=1e-4)
    exact = np.where(r.t >= 0.004, step_y(p, 1e-3, np.maximum(r.t - 0.004, 0.0)), 0.0)
    assert _error(r["x"], exact) <= 1e-9


def test_statespace_has_the_papers_inputs():
    ss = st.equivalent(st.MSD()).to_statespace()
    assert ss.input_labels == ["y", "dy", "F"]
    assert ss.state_labels == ["x", "v"]
