"""`servotwin sweep`: a grid sweep or a Monte Carlo over tolerances, here or on Dask.

    servotwin sweep ehsa --vary "GAP=1e3 mA/m:1e5 mA/m:log:40" --vary TSV=1e-5:1e-3:log:40 \
        --command step:0.9mm --metric max_rel_diff --out sweep.nc --plot sweep.png
    servotwin sweep ehsa --tolerance AJ=2% --tolerance GP=5%:normal --samples 100000 \
        --seed 1 --command step:0.9mm --scheduler local --out mc.parquet --plot mc.png

Bare numbers are SI, as in --set. Every run keeps its metrics only (reduced inside the
compiled kernel); --out gets one row per run with the varied parameters.
"""

import argparse
import os
import sys
import time

import numpy as np

from ..analysis import sweep
from ..analysis.metrics import keys as of_result_keys
from ..base.files import check_output
from ..errors import ParameterError
from ..simulation.batch import metric_names
from ..simulation.simulate import sized, steps
from . import common as cli

MODELS = ("ehsa", "ema", "msd")


def add_parsers(subparsers):
    """Add the `sweep` subcommand to the `servotwin` parser's subparsers."""
    from ..simulation.simulate import DEFAULT_DT

    sub = subparsers.add_parser("sweep", help="a parameter sweep or a Monte Carlo over "
                                "tolerances, metrics per run")
    sub.add_argument("model", choices=MODELS, help="ehsa, ema or msd")
    sub.add_argument("--params", metavar="FILE", help="TOML parameter file")
    sub.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="override a parameter, units allowed: --set GAP='1e5 mA/m'")
    sub.add_argument("--ideal", action="store_true",
                     help="instant valve, no limits, no friction: the linear limit")
    sub.add_argument("--vary", action="append", metavar="NAME=SPEC", default=[],
                     help="a sweep axis: START:STOP[:lin|log]:N or V1,V2,... (units "
                          "allowed, bare numbers SI); two axes make a grid")
    sub.add_argument("--tolerance", action="append", metavar="NAME=TOL", default=[],
                     help="Monte Carlo: 2%% or an absolute width (0.01mm), optionally "
                          ":uniform (default) or :normal (width = 3 sigma)")
    sub.add_argument("--samples", type=cli._count, default=1000, metavar="N",
                     help="Monte Carlo runs (default 1000)")
    sub.add_argument("--seed", type=_seed, default=0, metavar="S",
                     help="Monte Carlo seed (default 0); the same seed gives the same runs")
    sub.add_argument("--command", default=None, metavar="SPEC", help="position command")
    sub.add_argument("--load", default=None, metavar="SPEC", help="external load FR")
    sub.add_argument("--t-end", type=cli._seconds, default=None, metavar="T",
                     help=cli.T_END_HELP)
    sub.add_argument("--dt", type=cli._seconds, default=DEFAULT_DT, metavar="DT",
                     help=f"time step [s] (default {DEFAULT_DT})")
    sub.add_argument("--metric", action="append", default=[], metavar="NAME",
                     help="metric to print and plot (the first): final, peak, t_peak, "
                          "overshoot, max_diff, max_rel_diff, limit_* (in the kernel), or any "
                          "key of metrics.of_result: rise_time, settling_time_2, peak_rate, "
                          "peak_rate_use, XS_use, ... (from each run's trajectory)")
    sub.add_argument("--out", metavar="FILE", help="write the runs as .nc, .parquet or .csv")
    sub.add_argument("--plot", metavar="FILE",
                     help="heat-map (2 axes), line (1 axis) or histogram (Monte Carlo)")
    sub.add_argument("--scheduler", metavar="ADDRESS",
                     help="run on Dask: 'local' (a cluster on this machine) or tcp://HOST:PORT")
    sub.add_argument("--chunk", type=cli._count, default=None, metavar="N",
                     help="runs per compiled batch (per Dask task); default ~1 s of a core")
    sub.set_defaults(func=cmd_sweep)
    return sub


def cmd_sweep(args):
    if args.out:
        check_output(args.out, sweep.OUTPUTS, "--out")
    if args.plot:
        check_output(args.plot, sweep.FIGURES, "--plot")
    base = cli.load_params(args)
    args.t_end = sized(base, args.t_end, args.dt)
    axes, vary, attrs = _runs(args, base)
    metrics = _metrics(args, base)
    kernel = metric_names(base)
    extra = [name for name in metrics if name not in kernel]
    long = _announce(base, vary, args)
    start = time.perf_counter()
    with cli.flags(vary="--tolerance" if args.tolerance else "--vary"):  # the runs' source
        ds = sweep.run(base, vary, args.command, args.load, args.t_end, args.dt,
                       chunk=args.chunk, scheduler=args.scheduler,
                       progress=sys.stderr.isatty() or long, attrs=attrs, extra=extra)
    seconds = time.perf_counter() - start
    if args.out:
        sweep.write(ds, args.out)
    if args.plot:
        name = f"{args.params} " if args.params else ""
        scenario = (f"{name}command {args.command or 'none'}, load {args.load or 'none'}")
        sweep.figure(ds, metrics[0], axes, args.plot, scenario)
    where = f"on Dask ({args.scheduler})" if args.scheduler else "on this machine"
    print(f"{base.MODEL}: {ds.sizes['run']} runs of {args.t_end:g} s in {seconds:.3g} s {where}")
    for name in metrics:
        v = ds[name].values
        unit = ds[name].attrs.get("units", "")
        unit = "" if unit == "1" else f" {unit}"  # "1": a ratio, as CF writes it
        print(f"{name}: min {v.min():.6g}, median {np.median(v):.6g}, max {v.max():.6g}{unit}")
    if args.command is None and args.load is None:
        print("servotwin: warning: sweep: no --command and no --load: every run rests at "
              "zero, so its metrics are all 0; give e.g. --command step:1mm", file=sys.stderr)


LONG = 10.0  # [s] a sweep expected to take longer says so and shows its progress


def _announce(base, vary, args):
    """For a long sweep, one line on stderr with its size and expected duration (a
    terminal or not); True when it is long."""
    runs = len(next(iter(vary.values()))) if vary else 1
    n = steps(args.t_end, args.dt)
    cores = os.cpu_count() or 1
    seconds = runs * n / sweep.RATE[base.MODEL] / cores
    if seconds <= LONG:
        return False
    print(f"servotwin: sweep: {runs} runs of {n} steps, about {seconds:.2g} s on {cores} "
          "cores here (Ctrl-C stops it cleanly)", file=sys.stderr)
    return True


def _runs(args, base):
    cls = type(base)
    if args.vary and args.tolerance:
        raise ParameterError("--vary and --tolerance: give a sweep or a Monte Carlo, not both")
    if args.tolerance:
        with cli.flags(spec="--tolerance"):
            tolerances = [sweep.tolerance(*_pair(item, "--tolerance", cls), base)
                          for item in args.tolerance]
        vary = sweep.monte_carlo(base, tolerances, args.samples, args.seed)
        attrs = {"seed": args.seed, "samples": args.samples,
                 "tolerances": "; ".join(args.tolerance)}
        return {}, vary, attrs
    if not args.vary:
        raise ParameterError("sweep: give --vary NAME=SPEC (a sweep) or --tolerance NAME=TOL "
                             "(a Monte Carlo)")
    axes = {}
    for item in args.vary:
        name, spec = _pair(item, "--vary", cls)
        if name in axes:
            raise ParameterError(f"--vary {name}: given twice; give each axis once")
        with cli.flags(spec="--vary"):
            axes[name] = sweep.axis(name, spec, cls)
    if args.plot and len(axes) > 2:
        raise ParameterError(f"--plot: a figure shows one or two --vary axes, not {len(axes)}")
    return axes, sweep.grid(axes), {"vary": "; ".join(args.vary)}


def _metrics(args, base):
    """The metrics asked for, checked before any run; by default the first one."""
    known = list(dict.fromkeys([*metric_names(base), *of_result_keys(base)]))
    for name in args.metric:
        if name not in known:
            raise ParameterError(f"--metric {name!r} is not known; use one of "
                                 f"{', '.join(known)}")
    return args.metric or [known[0] if base.MODEL == "msd" else "max_rel_diff"]


def _seed(text):
    """An argparse type: a whole number >= 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed; use a whole number >= 0")
    return value


def _pair(item, option, cls):
    """(NAME, SPEC) of a --vary or --tolerance; a switch is refused with the flag that
    sets it (the library's error says to set it on the parameter set)."""
    name, sep, spec = item.partition("=")
    if not sep or not name.strip() or not spec.strip():
        raise ParameterError(f"{option} {item!r}: expected NAME=SPEC")
    name, spec = name.strip(), spec.strip()
    choices = cls.spec(name).choices
    if choices is not None:
        raise ParameterError(f"{option} {name}={spec!r}: {name} is a switch "
                             f"({', '.join(map(str, choices))}) and has no range or "
                             f"tolerance; give it one value with --set {name}=...")
    return name, spec

