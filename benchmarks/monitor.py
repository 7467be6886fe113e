"""Cost of the streaming monitor: per update() call, and samples per second on arrays.

    python benchmarks/monitor.py [--samples N]

Targets (issue 6): under 1 us per update() call from Python, over 1e8 samples/s on
arrays (replay). Measured against a plain-Python loop of the same recurrence in the
same run, so that the ratio travels between machines. The machine may be shared: each
figure is the best of several repeats, and the load average is printed with them.
"""

import argparse
import os

import numpy as np
from run import best  # benchmarks/run.py: the least time of several repeats

from servotwin import EHSA
from servotwin.monitoring.monitor import Monitor


def python_loop(mon, y, z):
    """The monitor's recurrence in plain Python, without the load terms and the step test
    (no load, no steps here): a lighter loop than the compiled one, so the ratio is if
    anything modest. The peer the compiled paths are set against."""
    s = mon.state()
    a00, a01, a10, a11 = s["a00"], s["a01"], s["a10"], s["a11"]
    px0, px1, pv0, pv1 = s["px0"], s["px1"], s["pv0"], s["pv1"]
    inv, k, h, c = s["inv_sigma"], s["k"], s["h"], s["c"]
    x, v, y0, gp, gm, alarms = 0.0, 0.0, 0.0, 0.0, 0.0, 0
    for yk, zk in zip(y.tolist(), z.tolist()):
        x, v = a00 * x + a01 * v + px0 * y0 + px1 * yk, a10 * x + a11 * v + pv0 * y0 + pv1 * yk
        y0 = yk
        u = (zk - x) * inv
        gp = max(0.0, gp + u - k)
        gm = max(0.0, gm - u - k)
        alarms += abs(u) > c or gp > h or gm > h
    return alarms


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20_000_000)
    args = ap.parse_args()
    mon = Monitor.for_model(EHSA.default(), 1e-4, sigma=1.5e-6)
    rng = np.random.default_rng(0)
    n = args.samples
    y = 1e-4 * np.sin(np.arange(n) * 1e-3)
    z = y + 1e-6 * rng.standard_normal(n)
    mon.replay(y[:10], z[:10])  # compile / load the cache outside the timing

    # In RAM (n samples) and in cache (chunks of 1e5 samples, as on board a record
    # arrives in blocks): the long replay is bound by memory bandwidth.
    replay = best(lambda: mon.fresh().replay(y, z), 5)
    buffers = (np.empty(n), np.empty(n, dtype=np.uint8))
    filled = best(lambda: mon.fresh().replay(y, z, out=buffers), 5)
    chunk = 100_000
    yc, zc = y[:chunk].copy(), z[:chunk].copy()
    cached = best(lambda: mon.fresh().replay(yc, zc), 50)
    calls = 200_000
    ys, zs = y[:calls].tolist(), z[:calls].tolist()

    def stream():
        update = mon.fresh().update
        for a, b in zip(ys, zs):
            update(a, b, 0.0)

    per_call = best(stream, 5) / calls
    peer_n = 200_000
    peer = best(lambda: python_loop(mon, y[:peer_n], z[:peer_n]), 3) / peer_n
    print(f"load average (1, 5, 15 min): {os.getloadavg()}")
    print(f"replay of {n:.3g} samples: {n / replay:.3g} samples/s "
          f"({replay / n * 1e9:.2f} ns/sample; target > 1e8 samples/s)")
    print(f"replay of {n:.3g} samples into preallocated arrays (out=): {n / filled:.3g} "
          f"samples/s ({filled / n * 1e9:.2f} ns/sample)")
    print(f"replay of {chunk:.0e}-sample blocks (in cache): {chunk / cached:.3g} samples/s "
          f"({cached / chunk * 1e9:.2f} ns/sample)")
    print(f"update(): {per_call * 1e9:.0f} ns per call from Python (target < 1000 ns)")
    print(f"plain-Python loop of the recurrence: {peer * 1e9:.0f} ns/sample; replay is "
          f"{peer / (replay / n):.0f}x faster, update() {peer / per_call:.2f}x")


if __name__ == "__main__":
    main()
