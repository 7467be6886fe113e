"""Time the default 40 x 40 validity map (full model + equivalent at every point).

    python benchmarks/validity_map.py [ehsa|ema] [--n 40]

Prints the wall time of the map (kernels compiled or loaded beforehand), and for the
ratio the time of the same grid run point by point with servotwin.analysis.compare (the
equivalent simulated afresh at each point instead of summed from its unit runs). BLAS
threads spin against each other on a busy machine: run with
OPENBLAS_NUM_THREADS=1 to see the time without that contention.
"""

import argparse
import time

from servotwin import EHSA
from servotwin.analysis import validity
from servotwin.analysis.compare import compare
from servotwin.params import EMA

MODELS = {"ehsa": EHSA, "ema": EMA}


def point_by_point(p, x, y):
    """Seconds for the grid through compare() at every point."""
    start = time.perf_counter()
    for yv in y.values:
        for xv in x.values:
            q, drive, dt = validity.point(p, x, y, xv, yv)
            compare(q, *validity.inputs_of(drive), dt=dt)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model", nargs="?", default="ehsa", choices=sorted(MODELS))
    ap.add_argument("--n", type=int, default=40)
    args = ap.parse_args()
    p = MODELS[args.model].default()
    x, y = validity.default_axes(p, args.n)
    validity.validity_map(p, x, validity.axis(p, y.name, y.values[0], y.values[-1], 2))
    # (that compiled or loaded the kernels outside the timing)
    start = time.perf_counter()
    m = validity.validity_map(p, x, y)
    took = time.perf_counter() - start
    naive = point_by_point(p, x, y)
    print(f"{args.model} {args.n}x{args.n} validity map: {took:.1f} s "
          f"({took / args.n**2 * 1e3:.2f} ms per point); compare() at every point: "
          f"{naive:.1f} s (ratio {naive / took:.1f})")
    print(m.boundary(0.01))
    print(m.boundary(0.05))


if __name__ == "__main__":
    main()
