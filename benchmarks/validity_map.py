"""Time the default 40 x 40 validity map (full model + equivalent at every point).

    python benchmarks/validity_map.py [ehsa|ema] [--n 40] [--workers 2]

Prints the wall time of the map in the process pool (spawned workers, one BLAS thread
each, their start-up included) and, for the ratio, the time of two rows run in this
process, extrapolated to the grid. This process keeps the BLAS threads it was started
with: run it with OPENBLAS_NUM_THREADS=1 to see the serial time without their contention.
"""

import argparse
import time

from servotwin import EHSA, validity
from servotwin.params import EMA

MODELS = {"ehsa": EHSA, "ema": EMA}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model", nargs="?", default="ehsa", choices=sorted(MODELS))
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    p = MODELS[args.model].default()
    x, y = validity.default_axes(p, args.n)
    validity.validity_map(p, x, validity.axis(p, y.name, y.values[0], y.values[1], 2),
                          workers=1)  # compile / load the kernels outside the timing
    start = time.perf_counter()
    m = validity.validity_map(p, x, y, workers=args.workers)
    pool = time.perf_counter() - start
    row = validity.axis(p, y.name, y.values[len(y.values) // 2], y.values[-1], 2)
    start = time.perf_counter()
    validity.validity_map(p, x, row, workers=1)
    serial = (time.perf_counter() - start) / 2 * args.n
    print(f"{args.model} {args.n}x{args.n} validity map: {pool:.1f} s in the pool "
          f"({pool / args.n**2 * 1e3:.1f} ms per point); one process, extrapolated from "
          f"the upper rows: {serial:.1f} s (ratio {serial / pool:.2f})")
    print(m.boundary(0.01))
    print(m.boundary(0.05))


if __name__ == "__main__":
    main()
