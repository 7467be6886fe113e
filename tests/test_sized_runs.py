"""A run given no duration lasts as long as the actuator takes to settle: 7.5 time
constants of its equivalent's slowest mode (at least the paper's 0.05 s, at most a
million steps), so a slow datasheet actuator's step is not cut off mid-rise."""

import math

import numpy as np
import pytest

import servotwin as st
from servotwin.cli import main
from servotwin.simulation.simulate import SETTLE_SPANS, SIZED_MAX_STEPS

AILERON = "../shared/examples/aileron.toml"


def test_an_msd_runs_seven_and_a_half_of_its_slowest_time_constants():
    # s^2 + 30 s + 200 = (s + 10)(s + 20): the slow mode decays at 10 1/s
    msd = st.MSD(M=1.0, Kass=0.0, Krel=200.0, Crel=0.0, Cass=30.0)
    r = st.simulate(msd, "step:1mm")
    assert r.time[-1] == pytest.approx(SETTLE_SPANS / 10.0, abs=1e-5)
    # x(t)/step = 1 - 2 exp(-10 t) + exp(-20 t): 0.11 % short at 0.75 s
    assert r.position[-1] == pytest.approx(1e-3 * (1 - 2 * math.exp(-7.5) + math.exp(-15)),
                                           rel=1e-6)


def test_the_papers_servos_keep_the_papers_duration():
    for p in (st.EHSA.default(), st.EMA.default(), st.MSD.default()):
        assert st.simulate(p, "step:0.9mm").time[-1] == pytest.approx(0.05)


def test_a_very_slow_actuator_is_capped_at_a_million_steps():
    msd = st.MSD(M=1.0, Kass=0.0, Krel=0.01, Crel=0.0, Cass=1.0)  # a 100 s time constant
    assert st.simulate(msd, "step:1mm", dt=1e-4, every=1000).time[-1] == \
        pytest.approx(SIZED_MAX_STEPS * 1e-4)


def test_no_spring_runs_the_papers_duration():
    msd = st.MSD(M=1.0, Kass=0.0, Krel=0.0, Crel=0.0, Cass=1.0)
    assert st.simulate(msd, "step:1mm").time[-1] == pytest.approx(0.05)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_a_datasheet_aileron_settles_within_its_default_run(capsys):
    p = st.EHSA.read(AILERON)
    m = st.equivalent(p).msd
    slowest = np.min(np.abs(np.roots([m.M, m.Cass + m.Crel, m.Kass + m.Krel]).real))
    cmp = st.compare(p, "step:1mm")
    assert cmp.full.time[-1] == pytest.approx(SETTLE_SPANS / slowest, rel=1e-4)
    gain = m.Krel / (m.Kass + m.Krel)
    assert cmp.full.position[-1] == pytest.approx(1e-3 * gain, rel=2e-3)  # settled
    assert main(["simulate", "ehsa", "--params", AILERON, "--command", "step:-1mm"]) == 0
    out = capsys.readouterr().out
    assert f"to t = {cmp.full.time[-1]:.6g} s" in out
    assert "final position -0.000999" in out  # the negative step settles too
