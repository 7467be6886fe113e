"""Why the EHSA kernel's time drifts between calls: the machine or the code?

    python benchmarks/drift.py [--calls 200]
    taskset -c 1 python benchmarks/drift.py        # on one core
    SERVOTWIN_CORE=/path/to/other/_core.so python benchmarks/drift.py   # another build
    PYTHONPATH=OLD/src OLD_VENV/bin/python benchmarks/drift.py          # numba's kernels

Alternates the EHSA's 1e5 steps at dt = 1e-5 s (the kernel alone, on inputs sampled
beforehand) with the MSD's 1e5 steps, a chain of floating-point latencies that does the
same work on every call: a clock of the machine's speed at that moment. CPU time of the
calling thread, per call. If the EHSA's slow calls are the machine's, the two times rise
together (correlation near 1) and their ratio stays put while each spreads; if they are
the code's (denormals, branch patterns, alignment), the ratio spreads as the EHSA does.
Also counts the subnormal numbers in the run's outputs (denormals cost ~100 cycles each).
"""

import argparse
import importlib
import os
import time
import warnings

import numpy as np

import servotwin as st
from servotwin.models import ehsa, msd

simulate_module = importlib.import_module("servotwin.simulation.simulate")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200, help="calls of each kernel")
    args = parser.parse_args()
    p, m, dt, n = st.EHSA.default(), st.MSD(), 1e-5, 100_000
    t = np.arange(n + 1) * dt
    ur, um, ul = simulate_module.inputs(st.step(9e-4), st.signals.Zero(), t)
    P = p.to_array()
    out = np.empty((n + 1, len(ehsa.CHANNELS)))
    counts = np.zeros(len(ehsa.LIMITS), dtype=np.int64)

    def run_ehsa():
        ehsa.run(P, ehsa.initial_state(p), dt, ur, um, ul, 1, out, counts)

    run_ehsa()
    msd.run(m, dt, ur, ul)
    full, clock = [], []
    for _ in range(args.calls):
        start = time.thread_time()
        run_ehsa()
        full.append(time.thread_time() - start)
        start = time.thread_time()
        msd.run(m, dt, ur, ul)
        clock.append(time.thread_time() - start)
    full, clock = np.array(full), np.array(clock)
    levels = (0, 10, 50, 90, 100)
    print(f"load average {os.getloadavg()[0]:.2f}, cores {sorted(os.sched_getaffinity(0))}, "
          f"{args.calls} calls each, CPU time of the thread [ms] at percentiles {levels}:")
    print("  EHSA 1e5 steps:", _row(full * 1e3, levels))
    print("  MSD 1e5 steps (the clock):", _row(clock * 1e3, levels))
    print("  EHSA / MSD:", _row(full / clock, levels))
    print(f"  correlation of the two times: {np.corrcoef(full, clock)[0, 1]:.2f}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = st.simulate(p, st.step(9e-4), t_end=1.0)
    tiny = np.finfo(float).tiny
    sub = {name: int(np.sum((v != 0) & (np.abs(v) < tiny))) for name, v in r.channels.items()}
    print(f"  subnormal numbers in the 1 s run's outputs: {sum(sub.values())} "
          f"(smallest nonzero |value| "
          f"{min(np.min(np.abs(v[v != 0])) for v in r.channels.values() if np.any(v)):.3g})")


def _row(values, levels):
    return " ".join(f"{x:.3g}" for x in np.percentile(values, levels))


if __name__ == "__main__":
    main()
