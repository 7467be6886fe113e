"""The exported C99 monitor's cost per sample against the Python monitor's array replay.

    python benchmarks/monitor_export.py [--samples N] [--repeat R] [--cc gcc clang]
                                        [--json benchmarks/monitor_export.json]

For each actuator (the datasheet aileron EHSA, second-order valve and orifice law; the
datasheet aileron EMA, 3.5 mH coil) and each monitor (the bare equivalent, sigma given;
the calibrated one, its Laguerre model-error filter on), the same record (1e-4 s samples,
a sine command, a load step, transducer noise) goes through
  - Monitor.replay   one compiled call for the whole array (the Python library's path)
  - Monitor.update   one compiled call per sample from Python (a Python loop: context)
  - the exported monitor, stm_step per sample in a C loop, built with each compiler
    (-O2, strict C99); its residuals are checked against Monitor.replay's (1e-12 m)
Each time is the best of R repeats, in ns per sample, of the CPU time of the thread that
runs it (on a shared machine wall-clock time would count the time other processes hold
the core). The load average is printed.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path

import numpy as np

import servotwin as st
from servotwin.monitoring.evaluate import calibration_for

BENCH_C = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "servotwin_monitor.h"

int main(int argc, char **argv)
{
    long n, repeat, k, r;
    double *d, *res, best = 1e300, sink = 0.0;
    FILE *f;
    if (argc != 5)
        return 2;
    n = atol(argv[2]);
    repeat = atol(argv[3]);
    d = malloc(sizeof(double) * 3 * (size_t)n);
    res = malloc(sizeof(double) * (size_t)n);
    f = fopen(argv[1], "rb");
    if (!d || !res || !f || fread(d, sizeof(double), 3 * (size_t)n, f) != 3 * (size_t)n)
        return 2;
    fclose(f);
    for (r = 0; r < repeat; r++) {
        struct timespec a, b;
        stm_monitor m;
        double ns;
        stm_init(&m);
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
        for (k = 0; k < n; k++) {
            stm_step(&m, d[3 * k], d[3 * k + 1], d[3 * k + 2], &res[k]);
            sink += res[k];
        }
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
        ns = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / n;
        if (ns < best)
            best = ns;
    }
    f = fopen(argv[4], "wb");
    if (!f || fwrite(res, sizeof(double), (size_t)n, f) != (size_t)n)
        return 2;
    fclose(f);
    printf("%.6g %.17g\n", best, sink);
    free(d);
    free(res);
    return 0;
}
"""


def actuators():
    data = resources.files("servotwin") / "data"
    return {"datasheet aileron EHSA": st.EHSA.from_datasheet(
                str(data / "aileron_ehsa_datasheet.toml")),
            "datasheet aileron EMA": st.EMA.from_datasheet(
                str(data / "aileron_ema_datasheet.toml"))}


def record(p, n):
    t_end = n * 1e-4
    command = st.sine(2e-3, 2.0)
    r = st.simulate(p, command, st.step(2000.0, t0=t_end / 2), t_end=t_end - 1e-4 / 2,
                    dt=1e-5, every=10)
    xj = r["XJ"] + np.random.default_rng(1).normal(0.0, 1e-6, len(r.t))
    return np.ascontiguousarray(r["ComC"]), np.ascontiguousarray(xj), \
        np.ascontiguousarray(r["FR"])


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.thread_time()
        fn()
        times.append(time.thread_time() - t0)
    return min(times)


def exported(mon, y, z, f, cc, repeat, tmp):
    """ns per sample of the exported monitor built with `cc`, and its residuals."""
    folder = st.export_monitor(mon, Path(tmp) / f"mon_{cc}")
    (folder / "bench.c").write_text(BENCH_C)
    exe = folder / "bench"
    subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic",
                    "-D_POSIX_C_SOURCE=199309L", "-o", str(exe), str(folder / "bench.c"),
                    str(folder / "servotwin_monitor.c"), str(folder / "monitor.c"), "-lm"],
                   check=True)
    data, res = Path(tmp) / "record.bin", Path(tmp) / "residual.bin"
    np.column_stack([y, z, f]).astype(np.float64).tofile(data)
    done = subprocess.run([str(exe), str(data), str(len(y)), str(repeat), str(res)],
                          capture_output=True, text=True, check=True)
    return float(done.stdout.split()[0]), np.fromfile(res)


def measure(label, kind, mon, y, z, f, compilers, repeat):
    n = len(y)
    out = (np.empty(n), np.empty(n, dtype=np.uint8))
    replay = best(lambda: mon.fresh().replay(y, z, f, out=out), repeat) / n * 1e9
    residual = out[0].copy()

    def per_sample():
        m = mon.fresh()
        for k in range(min(n, 20_000)):
            m.update(y[k], z[k], f[k])

    row = {"actuator": label, "monitor": kind, "samples": n, "replay_ns": replay,
           "update_ns": best(per_sample, 3) / min(n, 20_000) * 1e9}
    with tempfile.TemporaryDirectory() as tmp:
        for cc in compilers:
            ns, r = exported(mon, y, z, f, cc, repeat, tmp)
            row[f"{cc}_ns"] = ns
            row[f"{cc}_residual_diff"] = float(np.max(np.abs(r - residual)))
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--cc", nargs="+", default=[c for c in ("gcc", "clang") if shutil.which(c)])
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args()
    missing = [c for c in args.cc if not shutil.which(c)]
    if missing or not args.cc:
        sys.exit(f"no compiler {' '.join(missing)}")
    load, rows = os.getloadavg()[0], []
    for label, p in actuators().items():
        y, z, f = record(p, args.samples)
        monitors = {"bare equivalent": st.Monitor.for_model(p, 1e-4, 3e-6),
                    "calibrated": st.Monitor.from_calibration(calibration_for(p), 1e-4)}
        for kind, mon in monitors.items():
            row = measure(label, kind, mon, y, z, f, args.cc, args.repeat)
            rows.append(row)
            text = "  ".join(f"{cc} {row[f'{cc}_ns']:.1f} ns ({row[f'{cc}_ns'] / row['replay_ns']:.2f} x, "
                             f"residual diff {row[f'{cc}_residual_diff']:.0e} m)" for cc in args.cc)
            print(f"{label}, {kind}: Monitor.replay {row['replay_ns']:.1f} ns, Monitor.update "
                  f"{row['update_ns']:.0f} ns; exported stm_step {text}", flush=True)
    print(f"{args.samples} samples, best of {args.repeat}; load average {load:.2f} -> "
          f"{os.getloadavg()[0]:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"load_average": load, "rows": rows},
                                              indent=1) + "\n")


if __name__ == "__main__":
    main()
