"""The monitoring commands of `servotwin`: monitor, identify, faults.

    servotwin monitor RECORD.csv [--model ehsa|ema|msd] [--out FILE.csv] [--json]
    servotwin monitor --stream [--model ...]     samples t,ComC,XJ[,FR] on standard input
    servotwin identify RECORD.csv [--model ...] [--json]
    servotwin faults evaluate [--model ehsa|ema] [--out DIR] [--runs N] [--trials N]
                              [--fault NAME ...] [--load]
    servotwin faults list [--model ehsa|ema]

`add_parsers(subparsers)` adds them to the main `servotwin` parser.
"""

import csv
import math
import sys

from .cli import _count, _Parser, load_params, progress
from .errors import InputFileError
from .files import check_output, json_text

DEFAULT_FALSE_ALARM_RATE = 1e-4  # [1/s]


def _add_model(sub, choices=("ehsa", "ema", "msd")):
    sub.add_argument("--model", default="ehsa", choices=choices,
                     help="the actuator whose equivalent is used (default ehsa)")
    sub.add_argument("--params", metavar="FILE", help="TOML parameter file")
    sub.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="override a parameter, units allowed: --set GAP='1e5 mA/m'")


def _positive(text):
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value > 0 or value == float("inf"):
        import argparse

        raise argparse.ArgumentTypeError(f"{text!r} is not allowed; use a positive number")
    return value


def add_parsers(subs):
    mon = subs.add_parser("monitor", help="replay a record (or a stream) through the "
                                          "monitor on the equivalent MSD")
    mon.add_argument("record", nargs="?", metavar="RECORD.csv",
                     help="CSV with columns t,ComC,XJ[,FR] (units in brackets allowed)")
    mon.add_argument("--stream", action="store_true",
                     help="read samples from standard input, one CSV line each, after a "
                          "header line; print t,residual,flags per sample")
    _add_model(mon)
    mon.add_argument("--sigma", type=_positive, default=None, metavar="M",
                     help="rms of the nominal residual [m] (default: calibrated on nominal "
                          "runs of the full model; 1.5e-6 for msd)")
    mon.add_argument("--false-alarm-rate", type=_positive, default=DEFAULT_FALSE_ALARM_RATE,
                     metavar="PER_S", help="alarms per second allowed in nominal running")
    mon.add_argument("--out", metavar="FILE", help="write t, residual, flags (.csv/.parquet)")
    mon.add_argument("--json", action="store_true", help="print the summary as JSON")
    mon.set_defaults(func=cmd_monitor)

    ide = subs.add_parser("identify", help="fit the MSD coefficients to a record, with "
                                           "confidence intervals")
    ide.add_argument("record", metavar="RECORD.csv")
    _add_model(ide)
    ide.add_argument("--json", action="store_true", help="print JSON (SI)")
    ide.set_defaults(func=cmd_identify)

    flt = subs.add_parser("faults", help="the fault catalogue and the evaluation harness")
    fsubs = flt.add_subparsers(dest="faults_command", required=True, parser_class=_Parser)
    ev = fsubs.add_parser("evaluate", help="detection delay, false alarms and isolation: "
                                           "table and plot")
    ev.add_argument("--model", default="ehsa", choices=("ehsa", "ema"))
    ev.add_argument("--params", metavar="FILE", help="TOML parameter file")
    ev.add_argument("--set", action="append", metavar="KEY=VALUE")
    ev.add_argument("--out", default="servotwin-faults", metavar="DIR")
    ev.add_argument("--runs", type=_count, default=100, metavar="N",
                    help="nominal runs for the false-alarm count (default 100)")
    ev.add_argument("--trials", type=_count, default=3, metavar="N",
                    help="faulty runs per fault, each its own command and noise (default 3)")
    ev.add_argument("--fault", action="append", metavar="NAME",
                    help="evaluate only this fault (repeatable; default: all of the model's)")
    ev.add_argument("--load", action="store_true",
                    help="give every run a random external load, known to the monitor "
                         "(a leak needs a pressure to show in steady running)")
    ev.set_defaults(func=cmd_faults_evaluate)
    ls = fsubs.add_parser("list", help="the faults, what they act on, default severity")
    ls.add_argument("--model", default="ehsa", choices=("ehsa", "ema"))
    ls.set_defaults(func=cmd_faults_list)


def _monitor(args, dt):
    from .evaluate import calibrated_monitor
    from .monitor import Monitor

    params = load_params(args)
    if args.sigma is None and args.model != "msd":
        mon = calibrated_monitor(params, args.false_alarm_rate)
        if abs(mon.dt - dt) > 1e-9 * dt:
            sigma = mon.sigma
            mon = Monitor.for_model(params, dt, sigma, args.false_alarm_rate)
        return mon
    return Monitor.for_model(params, dt, args.sigma or 1.5e-6, args.false_alarm_rate)


def cmd_monitor(args):
    if args.stream == (args.record is not None):
        raise InputFileError("monitor: give either RECORD.csv or --stream")
    if args.out:
        check_output(args.out)
    if args.stream:
        return _stream(args)
    from . import records

    rec = records.read(args.record)
    mon = _monitor(args, rec.dt)
    residual, flags = mon.replay(rec.ComC, rec.XJ, rec.FR)
    if args.out:
        import pandas as pd

        from .files import write_table

        write_table(pd.DataFrame({"t": rec.t, "residual": residual, "flags": flags}),
                    args.out)
    first = mon.first_alarm
    summary = {"samples": len(rec.t), "dt": rec.dt, "sigma": mon.sigma,
               "max_abs_residual": float(abs(residual).max()),
               "alarm": mon.alarm, "first_alarm_t": None if first is None else
               float(rec.t[first]), "load_known": rec.FR is not None}
    if args.json:
        print(json_text(summary))
        return
    when = "no alarm" if first is None else (f"first alarm at t = {rec.t[first]:.6g} s "
                                             f"({', '.join(mon.alarm)})")
    print(f"{len(rec.t)} samples at dt = {rec.dt:.4g} s; max |residual| "
          f"{summary['max_abs_residual']:.4g} m (sigma {mon.sigma:.3g} m); {when}")


def _stream(args):
    """Samples from stdin: the monitor starts once two samples fix the time step."""
    from . import records

    name = "standard input"
    reader = csv.reader(sys.stdin)
    head = next(reader, None)
    if head is None:
        raise InputFileError(f"{name}: no header; expected t,ComC,XJ[,FR]")
    names, scales = records.header(head, name)
    col = {n: j for j, n in enumerate(names)}
    pending, mon, t_prev, dt = [], None, None, None
    print("t,residual,flags", flush=True)
    for number, cells in enumerate(reader, start=2):
        if not any(c.strip() for c in cells):
            continue
        v = [x * s for x, s in zip(records.parse_row(cells, len(names), name, number), scales)]
        if not all(math.isfinite(x) for x in v):
            raise InputFileError(f"{name}, row {number}: {','.join(cells)!r} is not all "
                                 "finite numbers")
        for position in ("ComC", "XJ"):
            records.check_stroke(position, v[col[position]], name, number)
        t = v[col["t"]]
        if t_prev is not None:
            step = t - t_prev
            if step <= 0:
                raise InputFileError(f"{name}, row {number}: time {t:g} s does not increase")
            if dt is None:
                dt = step
                mon = _monitor(args, dt)
            elif abs(step - dt) > records.UNIFORM * dt + 1e-9 * abs(t):
                raise InputFileError(f"{name}, row {number}: time step {step:g} s differs "
                                     f"from the first one {dt:g} s")
        t_prev = t
        pending.append((t, v[col["ComC"]], v[col["XJ"]], v[col["FR"]] if "FR" in col else 0.0))
        if mon is None:
            continue
        for ts, comc, xj, fr in pending:
            r, flags = mon.update(comc, xj, fr)
            print(f"{ts:.10g},{r:.6g},{flags}", flush=True)
        pending = []
    first = "none" if mon is None or mon.first_alarm is None else mon.first_alarm
    print(f"servotwin: monitor: first alarm at sample {first}", file=sys.stderr)


def cmd_identify(args):
    from . import records
    from .identify import COEFFICIENTS, fit_msd

    rec = records.read(args.record)
    fit = fit_msd(rec, prior=load_params(args))
    out = fit.to_dict()
    if args.json:
        print(json_text(out))
        return
    units = {"M": "kg", "Kass": "N/m", "Krel": "N/m", "Crel": "N*s/m", "Cass": "N*s/m"}
    for name in COEFFICIENTS:
        lo, hi = out[f"{name}_interval"]
        held = " (held: load unknown)" if out[f"{name}_fixed"] else ""
        print(f"{name:4} = {out[name]:.6g} {units[name]}  [{lo:.6g}, {hi:.6g}]{held}")
    print(f"rms residual {fit.rms:.4g} m over {fit.n} samples; "
          f"{int(100 * out['confidence'])} % intervals")


def cmd_faults_evaluate(args):
    from .evaluate import check_folder, evaluate, write
    from .faults import get

    for name in args.fault or []:
        get(args.model, name)  # an unknown name fails before any run
    check_folder(args.out)  # and so does an output folder that cannot be written
    ev = evaluate(load_params(args), nominal=args.runs, names=args.fault, trials=args.trials,
                  loaded=args.load, progress=progress("faults", "fault"))
    write(ev, args.out)
    print(ev.markdown(), end="")
    print(f"wrote table.csv, table.md, summary.json and delays.png to {args.out}")


def cmd_faults_list(args):
    from .faults import faults_for

    for name, f in faults_for(args.model).items():
        unit = f" {f.unit}" if f.unit else ""
        print(f"{name:14} {','.join(f.acts_on):14} {f.severity:g}{unit:12} {f.law:11} {f.doc}")

