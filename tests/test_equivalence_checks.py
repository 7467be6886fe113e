"""The equivalence's validity checks mean what they say, on the full models.

- linear_step: a command step just under it reaches no limit; just over it, the
  controller's limit (EHSA amplifier current, EMA drive current with L = 0);
- rate_limit: a large step runs the unloaded surface at it;
- lag_x_crossover: the note appears where the equivalent's step error passes ~1 %.
"""

import numpy as np
import pytest

import servotwin as st

CASES = {"ehsa": (st.EHSA.default(), "current"),
         "ema": (st.EMA.default().replace(L=0.0), "current"),
         # The inner current loop leaves the stall current at Uc/R: the same step limit.
         "ema_current_loop": (st.EMA.default().replace(L=0.0, KI=1.0), "current")}


@pytest.mark.parametrize("model", CASES)
def test_linear_step_is_where_the_first_limit_starts(model):
    p, limit = CASES[model]
    step = st.equivalent(p).checks["linear_step"]
    below = st.simulate(p, st.step(0.99 * step), t_end=0.005)
    above = st.simulate(p, st.step(1.01 * step), t_end=0.005)
    assert below.limits_reached == []
    assert limit in above.limits_reached


@pytest.mark.parametrize("model", CASES)
def test_rate_limit_is_the_saturated_unloaded_rate(model):
    p = CASES[model][0].replace(XJM=np.inf)
    r = st.simulate(p, st.step(0.5), t_end=0.1)
    assert np.max(np.abs(r["DXJ"])) == pytest.approx(st.equivalent(p).checks["rate_limit"],
                                                     rel=2e-3)


@pytest.mark.parametrize("TSV, noted", [(5e-5, False), (1e-4, True), (4e-4, True)])
def test_lag_note_marks_a_step_error_over_one_percent(TSV, noted):
    p = st.EHSA.default().replace(TSV=TSV)
    cmp = st.compare(p, "step:0.5mm", t_end=0.05, dt=1e-5)
    assert any("TSV" in note for note in cmp.eq.notes) == noted
    assert (cmp.max_rel_diff > 0.01) == noted
