"""What the C core samples is the command given (issue 17, the mutation run's survivors
in models/signal_spec.py and models/full.py, docs/mutation.md)."""

import numpy as np
import pytest

import servotwin as st
from servotwin.models import ehsa, full


@pytest.mark.parametrize("command", [st.chirp(1e-4, 5.0, 80.0), st.chirp(-1e-4, 5.0, 80.0, t1=0.03),
                                     st.chirp(1e-4, 80.0, 5.0, t1=0.03, t0=0.005)],
                         ids=["to the end", "negative, ends early", "falling, late start"])
@pytest.mark.parametrize("p", [st.MSD(), st.EHSA.default()], ids=["msd", "ehsa"])
def test_the_core_samples_a_chirp_as_the_signal_defines_it(p, command):
    r = st.simulate(p, command, t_end=0.05)
    seen = r["y"] if p.MODEL == "msd" else r["ComC"]
    assert seen == pytest.approx(command.value(r.t), rel=1e-9, abs=1e-12 * 1e-4)


def test_a_run_with_inputs_of_the_wrong_length_names_the_lengths_it_expects():
    n = 10
    with pytest.raises(ValueError, match=r"inputs of 11, 10, 11 rows of 3 expected"):
        full.run(None, None, np.zeros(5), 1e-5, np.zeros((n + 1, 3)), np.zeros((n, 3)),
                 np.zeros((n, 3)), 1, np.zeros((n + 1, len(ehsa.CHANNELS))),
                 np.zeros(len(ehsa.LIMITS), dtype=np.int64), len(ehsa.CHANNELS),
                 len(ehsa.LIMITS))


@pytest.mark.parametrize("command", [st.chirp(2e-4, 5.0, 60.0, t1=0.03, t0=0.002),
                                     st.chirp(-2e-4, 5.0, 60.0, t1=0.04),
                                     st.table([0.0, 0.01, 0.03], [0.0, 3e-4, -2e-4])],
                         ids=["chirp", "negative chirp", "table"])
def test_a_derivative_gain_reads_the_command_rate_the_reference_reads(command):
    # GAD acts on the command's rate: the core samples the rate of a chirp and a table
    # itself; the adaptive reference takes it from the signal (servotwin.models.signals). The
    # chirps end at a given t1: one whose sweep spans "the run" (t1 None) takes its span
    # from the times it is evaluated at, which the reference's pointwise calls do not give.
    import warnings

    from servotwin.reference import ehsa as reference

    p = st.EHSA.default().replace(GAD=0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = st.simulate(p, command, t_end=0.04)
    _, xj, _ = reference.solve(p, command, None, r.t, 0.04, rtol=1e-10)
    assert np.max(np.abs(r["XJ"] - xj)) <= 1e-4 * np.max(np.abs(xj))


class _Sampled(st.signals.Signal):
    """`signal` as a user's own Signal: the core cannot sample it, so the MSD steps on
    its values and rates sampled by servotwin.models.signals (whose rate is the derivative of
    its value: test_signals.py)."""

    def __init__(self, signal):
        self.signal = signal

    def value(self, t, left=False):
        return self.signal.value(t, left)

    def rate(self, t, left=False):
        return self.signal.rate(t, left)


@pytest.mark.parametrize("command", [st.chirp(2e-4, 5.0, 60.0), st.chirp(-2e-4, 60.0, 5.0, t1=0.03, t0=0.004),
                                     st.sine(-3e-4, 40.0, t0=0.003),
                                     st.table([0.0, 0.01, 0.03], [0.0, 3e-4, -2e-4])],
                         ids=["chirp", "falling chirp, negative", "negative sine", "table"])
def test_the_core_samples_a_commands_rate_as_the_signal_defines_it(command):
    # Crel: the MSD reads the command's rate (its right and left limits at each step),
    # which the core samples itself; the same MSD on the signal sampled by
    # servotwin.models.signals moves the same.
    p = st.MSD(Krel=5e7, Crel=4e4, Cass=1e5)
    core = st.simulate(p, command, t_end=0.04)
    sampled = st.simulate(p, _Sampled(command), t_end=0.04)
    assert core["x"] == pytest.approx(sampled["x"], rel=1e-9, abs=1e-12 * np.max(np.abs(sampled["x"])))
