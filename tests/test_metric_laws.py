"""The laws the response metrics obey whatever the run: exact on a piecewise-linear
record (linear interpolation between samples is then exact), invariant to when the
input starts and to the command's scale, NaN where a metric does not apply."""

import math

import numpy as np
import pytest

import servotwin as st
from servotwin.analysis.metrics import of_result, step_metrics
from servotwin.simulation.results import Result

T0 = 0.5  # [s] the records below start here, not at 0
# A piecewise-linear record on an uneven grid, its kinks on samples: falling from 2 at T0
# to 1.5 at T0 + 0.5 and on to 0 at T0 + 1, dipping to -0.5 at T0 + 1.25, back up through
# -0.2 at T0 + 2 and -0.02 at T0 + 2.25 to 0 at T0 + 2.5, then still.
T = T0 + np.array([0.0, 0.1, 0.3, 0.5, 0.6, 0.85, 1.0, 1.25, 1.5, 2.0, 2.25, 2.5, 3.0])
X = np.interp(T - T0, [0.0, 0.5, 1.0, 1.25, 2.0, 2.25, 2.5, 3.0],
              [2.0, 1.5, 0.0, -0.5, -0.2, -0.02, 0.0, 0.0])


def test_step_metrics_are_exact_between_samples_of_a_linear_record():
    # u = (x - 2)/(-2): 0.5·(t - T0) to 0.25 at T0 + 0.5, then 1.5 per second to 1: 10 %
    # at T0 + 0.2 and 90 % at T0 + 0.5 + 0.65/1.5, each between samples of a different
    # spacing. |u - 1| = |x|/2 enters the 5 % band (|x| = 0.1) and the 2 % band
    # (|x| = 0.04) on the segment from -0.2 to -0.02, at T0 + 2 + 0.25·0.1/0.18 and
    # T0 + 2 + 0.25·0.16/0.18, timed from the record's start; the dip overshoots by 25 %.
    m = step_metrics(T, X)
    assert m["rise_time"] == pytest.approx(0.5 + 0.65 / 1.5 - 0.2, rel=1e-12)
    assert m["settling_time_2"] == pytest.approx(2.0 + 0.25 * 0.16 / 0.18, rel=1e-12)
    assert m["settling_time_5"] == pytest.approx(2.0 + 0.25 * 0.1 / 0.18, rel=1e-12)
    assert m["overshoot"] == pytest.approx(0.25, rel=1e-12)


def test_step_metrics_mirror_and_shift():
    # x -> a - x or x -> x + b changes nothing measured on the change
    m = step_metrics(T, X)
    for y in (7.0 - X, X + 3.0, -X):
        assert step_metrics(T, y) == pytest.approx(m, rel=1e-12)


def test_no_change_gives_no_step_metrics():
    for r in (st.simulate(st.MSD()), st.simulate(st.EHSA.default(), t_end=0.005)):
        m = of_result(r, kind="step")
        assert all(math.isnan(m[k]) for k in ("rise_time", "settling_time_2",
                                              "settling_time_5", "overshoot"))
        assert m["final"] == 0.0 and m["steady_state_error"] == 0.0


@pytest.mark.parametrize("kind", ["command", "load"])
def test_a_late_input_gives_the_metrics_of_one_at_zero(kind):
    # The MSD is time-invariant: an input 10 ms late gives the same response 10 ms late,
    # and the step metrics are timed from the input's start.
    p = st.MSD(Kass=2e8, Krel=5e8)
    spec = "step:0.09mm" if kind == "command" else "step:-8kN"
    args = {kind: spec}
    late = {kind: st.step(spec.split(":")[1], t0=0.01)}
    now = of_result(st.simulate(p, **args, t_end=0.05))
    then = of_result(st.simulate(p, **late, t_end=0.06))
    for key in ("rise_time", "settling_time_2", "settling_time_5", "overshoot", "final",
                "steady_state_error"):
        assert then[key] == pytest.approx(now[key], rel=1e-6), key
    assert now["rise_time"] > 0.0 and now["settling_time_2"] > 0.0


@pytest.mark.parametrize("factor", [1e-7, 1e-3, 1.0, 1e3])
def test_the_kind_is_decided_whatever_the_command_scale(factor):
    # A ramp still moving at the end is a ramp, a settled step a step, at any scale: the
    # lag and the position scale with the command, the lag time does not.
    p = st.MSD(Krel=5e8)
    ramp = of_result(st.simulate(p, st.ramp(0.1 * factor)))
    assert ramp["ramp_lag"] == pytest.approx(p.Cass * 0.1 * factor / p.Krel, rel=0.01)
    assert ramp["ramp_lag_time"] == pytest.approx(p.Cass / p.Krel, rel=0.01)
    step = of_result(st.simulate(p, st.step(1e-3 * factor)))
    assert math.isnan(step["ramp_lag"]) and step["final"] == pytest.approx(1e-3 * factor)


def test_final_is_the_position_at_the_last_sample_of_a_ramp():
    # Past its transient (e^-50 here) the MSD follows a ramp at the steady lag
    # Cass·slope/Krel exactly: at t_end = 0.05 s it is at 0.1·0.05 - that.
    p = st.MSD(Krel=5e8)
    m = of_result(st.simulate(p, "ramp:0.1", t_end=0.05))
    lag = p.Cass * 0.1 / p.Krel
    assert m["final"] == pytest.approx(0.1 * 0.05 - lag, rel=1e-9)
    assert m["steady_state_error"] == pytest.approx(lag, rel=1e-9)


def test_the_slope_of_a_given_command_is_its_rate_at_the_end():
    # A ramp that starts at 10 ms: at the first samples the command is still, at the end
    # it moves at 0.1 m/s, which is what the lag time divides by.
    p = st.MSD(Krel=5e8)
    command = st.ramp(0.1, t0=0.01)
    m = of_result(st.simulate(p, command), command=command)
    assert m["ramp_lag"] == pytest.approx(p.Cass * 0.1 / p.Krel, rel=0.01)
    assert m["ramp_lag_time"] == pytest.approx(p.Cass / p.Krel, rel=0.01)


def test_the_slope_is_the_rate_arriving_at_the_last_sample():
    # A table ramping at 0.1 m/s up to t_end and held after it: at the end it still
    # moves (its left rate), so the run is a ramp, its lag Cass·0.1/Krel.
    p = st.MSD(Krel=5e8)
    command = st.table([0.0, 0.05], [0.0, 0.005])
    m = of_result(st.simulate(p, command, t_end=0.05), command=command)
    assert m["ramp_lag"] == pytest.approx(p.Cass * 0.1 / p.Krel, rel=0.01)
    assert m["ramp_lag_time"] == pytest.approx(p.Cass / p.Krel, rel=0.01)


def _record(t, y, x, F=None):
    n = len(t)
    return Result("msd", st.MSD(), np.asarray(t, float),
                  {"y": np.asarray(y, float), "F": np.zeros(n) if F is None else F,
                   "x": np.asarray(x, float), "v": np.zeros(n)},
                  {"y": "m", "F": "N", "x": "m", "v": "m/s"})


def test_a_two_sample_record_is_read_as_a_step():
    m = of_result(_record([0.0, 1e-3], [1e-3, 2e-3], [0.0, 1e-3]))
    assert math.isnan(m["ramp_lag"])
    assert m["steady_state_error"] == pytest.approx(1e-3)


def test_a_three_sample_ramp_is_a_ramp():
    m = of_result(_record([0.0, 1e-3, 2e-3], [0.0, 1e-4, 2e-4], [0.0, 0.5e-4, 1.5e-4]))
    assert m["ramp_lag"] == pytest.approx(0.5e-4, rel=1e-12)
    assert m["ramp_lag_time"] == pytest.approx(0.5e-4 / 0.1, rel=1e-9)


def test_step_metrics_start_at_the_first_sample_with_an_input():
    # the command steps at sample 2; the position jumps to 0.5 at sample 3, peaks at 1.2
    t = np.arange(8) * 1e-3
    x = [0.0, 0.0, 0.0, 0.5, 1.2, 1.0, 1.0, 1.0]
    m = of_result(_record(t, [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0], x))
    assert m["overshoot"] == pytest.approx(0.2, rel=1e-12)
    assert m["settling_time_5"] == pytest.approx(2.75e-3, rel=1e-9)  # from t = 2 ms
    # no input at all (a free response): measured from the first sample
    free = of_result(_record(t, np.zeros(8), [0.0, 0.5, 1.2, 1.0, 1.0, 1.0, 1.0, 1.0]))
    assert free["overshoot"] == pytest.approx(0.2, rel=1e-12)


def test_a_ramp_slow_against_its_run_is_still_a_ramp():
    # a millionth of the command's range over the run is motion, not roundoff
    t = np.arange(5001) * 1e-5
    y = 1e-3 + 1e-9 * t / t[-1]
    m = of_result(_record(t, y, y - 1e-9))
    assert m["ramp_lag"] == pytest.approx(1e-9, rel=1e-3)


def test_a_limit_switched_off_is_never_used():
    # An infinite limit gives a use of 0, however large the signal it would limit.
    p = st.EHSA.default().replace(CorM=math.inf, XSM=math.inf, PSR=math.inf, XJM=math.inf)
    m = of_result(st.simulate(p, "step:-5mm", t_end=0.01))
    assert m["peak_Cor"] == pytest.approx(p.GAP * 5e-3, rel=1e-9)
    assert m["Cor_use"] == 0.0 and m["XS_use"] == 0.0 and m["PJ_use"] == 0.0
    assert m["XJ_use"] == 0.0 and m["peak_rate_use"] == 0.0
