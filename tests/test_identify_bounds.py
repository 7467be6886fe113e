"""Identification with a coefficient on its bound: records made by the MSD itself with
Crel = 0 (the formula's, exact), so that a fitted Crel lands on its lower bound 0 in
about half of them. The bound is information: Krel's interval is then that of a fit
with Crel held at 0, not one widened by a move the bound forbids, and it still holds
the truth. A prior whose Crel is a rounding error from 0 fits as one at 0."""

import numpy as np
import pytest

from servotwin import EHSA, equivalent, simulate
from servotwin.base.records import Record
from servotwin.monitoring import evaluate, identify

FORMULA = equivalent(EHSA.default()).msd  # Crel = 0: no derivative gain


def _record(i):
    command = evaluate.random_command(np.random.default_rng(100 + i), 0.1)
    run = simulate(FORMULA, command=command, t_end=0.1, dt=1e-5, every=10)
    noisy = run["x"] + 1e-6 * np.random.default_rng(i).standard_normal(len(run.t))
    return Record(run.t, run["y"], noisy)


@pytest.fixture(scope="module")
def fits():
    out = []
    for i in range(8):
        rec = _record(i)
        out.append((identify.fit_msd(rec, prior=FORMULA.replace(Crel=1e-18)),
                    identify.fit_msd(rec, prior=FORMULA, fixed={"Crel": 0.0})))
    return out


def test_a_prior_crel_of_a_rounding_error_is_fitted_not_called_stuck(fits):
    assert all("Crel" in free.values for free, _ in fits)


def test_krel_interval_with_crel_on_its_bound_is_the_held_fit_s(fits):
    on_bound = [(free, held) for free, held in fits if free.values["Crel"] < 1e-6]
    off_bound = [(free, held) for free, held in fits if free.values["Crel"] > 1.0]
    assert on_bound and off_bound  # both cases are in the sample
    for free, held in on_bound:
        assert free.stderr["Krel"] == pytest.approx(held.stderr["Krel"], rel=0.05)
    # Off the bound Crel is a free direction, correlated with Krel: a wider interval.
    for free, held in off_bound:
        assert free.stderr["Krel"] > 1.5 * held.stderr["Krel"]


def test_intervals_still_hold_the_truth_and_say_crel_is_not_told_from_zero(fits):
    for free, _ in fits:
        lo, hi = free.interval("Krel")
        assert lo < FORMULA.Krel < hi
        lo, hi = free.interval("Crel")
        assert lo < 0.0 < hi  # the record cannot tell Crel from 0, and explain says so
