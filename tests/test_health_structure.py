"""The prognosis interval against errors the scatter about the trend does not show:
draws already past the threshold at the last record (they cross there, not never),
in both directions, and the identification's scale error on changes, bounded by the
baseline's gap to the parameter file's formula. And the threshold's errors: the
library names its argument, the command line its flag."""

import numpy as np
import pytest

from servotwin import ParameterError
from servotwin.cli import main
from servotwin.monitoring.health import Threshold, prognose
from test_health import K0, _table


def _noisy(law, n, scatter, seed=0):
    x = np.arange(1, n + 1.0)
    return law(x) * (1 + scatter * np.random.default_rng(seed).standard_normal(n))


@pytest.mark.parametrize("law, threshold", [
    (lambda x: K0 * (1 - 0.2 / 19.3 * x), "Krel<80%"),  # falls through 0.8 K0 at 19.3
    (lambda x: K0 * (1 + 0.2 / 19.3 * x), "Krel>120%"),  # rises through 1.2 K0 at 19.3
])
def test_draws_past_the_threshold_at_the_last_record_cross_there(law, threshold):
    """The last record (19) is a third of a flight before the crossing: with 1 %
    scatter many draws are past the threshold there already. Counted as never crossing
    they made the interval's upper end infinite; they cross at the last record."""
    at_last = 0
    for seed in range(5):
        p = prognose(_table(_noisy(law, 19, 0.01, seed)), threshold, baseline=K0)
        lo, hi = p.interval
        assert np.isfinite(hi) and hi < 30.0 and lo <= p.crossing <= hi
        if not p.crossed:
            assert lo >= 19.0
            at_last += lo == 19.0
    assert at_last >= 1


def _slow(x):
    """The identified Krel falling 3 % slower than the truth, which crosses 80 % at 20."""
    return K0 * (1 - 0.97 * 0.01 * x)


def test_a_scale_error_the_formula_reveals_widens_the_interval_over_the_truth():
    y = _noisy(_slow, 14, 0.0005)
    alone = prognose(_table(y), "Krel<80%", baseline=K0)
    assert alone.structure is None
    assert alone.interval[0] > 20.0  # the trend alone misses the truth
    # The identified baseline is 4 % below the formula's: scale error up to 4 %.
    p = prognose(_table(y), "Krel<80%", baseline=K0, formula=K0 / 0.96)
    assert p.structure == pytest.approx(0.04)
    assert p.crossing == alone.crossing  # the prediction itself is the trend's
    assert p.interval[0] <= 20.0 <= p.interval[1]


def test_a_formula_that_agrees_adds_nothing():
    y = _noisy(_slow, 14, 0.0005)
    alone = prognose(_table(y), "Krel<80%", baseline=K0)
    p = prognose(_table(y), "Krel<80%", baseline=K0, formula=K0)
    assert p.structure == 0.0 and p.interval == pytest.approx(alone.interval, rel=1e-3)


def test_an_absolute_threshold_scales_with_the_error_too():
    """Cass rising 1 % a flight from 1e5 through 1.2e5 at 20, read 3 % low."""
    y = _noisy(lambda x: 0.97 * 1e5 * (1 + 0.01 * x), 14, 0.0005)
    table = _table(y).rename(columns=lambda c: c.replace("Krel", "Cass"))
    alone = prognose(table, "Cass>1.2e5")
    assert alone.interval[0] > 20.0
    p = prognose(table, "Cass>1.2e5", formula=1.2 * np.mean(y[:3]))
    assert p.interval[0] <= 20.0 <= p.interval[1]


@pytest.mark.parametrize("text", ["Krel<", "Krel<-5%"])
def test_python_errors_name_the_argument_and_the_cli_the_flag(text, tmp_path, capsys):
    with pytest.raises(ParameterError) as err:
        Threshold.parse(text)
    assert str(err.value).startswith("threshold: ") and "--threshold" not in str(err.value)
    record = tmp_path / "r.csv"
    record.write_text("t,ComC,XJ\n0,0,0\n0.001,0.001,0\n")
    assert main(["health", str(record), "--threshold", text, "--out",
                 str(tmp_path / "h")]) == 2
    line = capsys.readouterr().err
    assert line.startswith(f"servotwin: error: --threshold: {text!r}")
