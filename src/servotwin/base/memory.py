"""The one memory estimate, checked before any array of runs × samples is made.

A request is refused, in one line, when its estimated peak is above BUDGET_SHARE of the
machine's physical memory (on the 24 GiB development machine: 4.8 GiB, so that with
the interpreter and the libraries, ~0.4 GiB, the largest accepted request stays under a
quarter of the memory). The estimate counts every array the request makes at once:

- per time step of the inputs (every sample the models read, whatever `every` keeps):
  the time grid, the command, its rate and the load as right limits, at midpoints and
  as left limits, and the temporaries a signal's sampling makes (STEP_BYTES);
- per kept sample and channel: the kernel's output, the table or figure written from it
  (KEPT_BYTES);
- per run of a batch: its row of parameters and its metrics (RUN_BYTES per value).

The constants are measured peaks (docs/robustness.md, benchmarks/fuzz_cli.py) rounded
up, so the estimate is an upper bound of what the run uses.
"""

import os

from ..errors import ResourceError

BUDGET_SHARE = 0.20
STEP_BYTES = 120  # [B] per input time step, per distinct command/load (86 measured)
KEPT_BYTES = 48  # [B] per kept sample and channel: kernel output, table, figure (40 measured)
RUN_BYTES = 40  # [B] per value held per run (parameters, metrics, their table)
GIB = 2.0**30


def physical():
    """The machine's physical memory [B]."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # not a POSIX system: assume 8 GiB
        return 8 * 2**30


def budget():
    """The largest estimated peak [B] a request may have."""
    return BUDGET_SHARE * physical()


def estimate(steps, kept=0, channels=0, signals=1, runs=1, per_run=0):
    """The estimated peak [B] of `runs` runs of `steps` time steps, keeping `kept`
    samples of `channels` channels each, with `signals` distinct inputs sampled in full
    and `per_run` values (parameters, metrics) held per run."""
    return (float(steps + 1) * STEP_BYTES * signals
            + float(runs) * (kept * channels * KEPT_BYTES + per_run * RUN_BYTES))


def check(nbytes, what, hint):
    """Refuse a request whose estimated peak `nbytes` is above the budget; `what` names
    the request, `hint` says how to shrink it."""
    if nbytes > budget():
        raise ResourceError(f"{what} would need about {nbytes / GIB:.3g} GiB of memory, "
                            f"more than the {budget() / GIB:.3g} GiB allowed "
                            f"({BUDGET_SHARE:.0%} of this machine's {physical() / GIB:.3g} "
                            f"GiB); {hint}")
    return nbytes
