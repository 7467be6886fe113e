"""The monitoring commands of `servotwin`: monitor, identify, faults.

    servotwin monitor RECORD.csv [--model ehsa|ema|msd] [--calibration FILE.toml]
                                 [--out FILE.csv] [--json]
    servotwin monitor --stream [--model ...] [--strict]   samples t,ComC,XJ[,FR] on stdin
    servotwin monitor calibrate RECORD.csv ... [--params FILE] --out monitor.toml
    servotwin identify RECORD.csv [--model ...] [--json]
    servotwin faults evaluate [--model ehsa|ema] [--calibration FILE.toml] [--out DIR]
                              [--runs N] [--trials N] [--fault NAME ...] [--load]
    servotwin faults list [--model ehsa|ema]
    servotwin health RECORD.csv ... [--calibration FILE.toml] [--threshold 'Krel<80%']
                     --out DIR

`add_parsers(subparsers)` adds them to the main `servotwin` parser.
"""

import csv
import math
import os
import sys

from ..base.files import check_output, json_text
from ..errors import InputFileError, ParameterError, ServotwinError
from .common import _count, _Parser, load_params, progress

DEFAULT_FALSE_ALARM_RATE = 1e-4  # [1/s]
DEFAULT_STREAM_DT = 1e-4  # [s] the step a one-sample stream's monitor is built with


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


def _count_or_zero(text):
    return 0 if text.strip() == "0" else _count(text)


def add_parsers(subs):
    mon = subs.add_parser("monitor", help="replay a record (or a stream) through the "
                                          "monitor on the equivalent MSD")
    mon.add_argument("record", nargs="*", metavar="RECORD.csv",
                     help="CSV with columns t,ComC,XJ[,FR] (units in brackets allowed); "
                          "`monitor calibrate REC.csv ... --out monitor.toml` fits a "
                          "calibration to nominal records instead")
    mon.add_argument("--stream", action="store_true",
                     help="read samples from standard input, one CSV line each, after a "
                          "header line; print t,residual,flags per sample (a bad row is "
                          "reported on stderr, flagged 8 and skipped)")
    mon.add_argument("--strict", action="store_true",
                     help="with --stream: stop at the first bad row (exit 2)")
    mon.add_argument("--calibration", metavar="FILE.toml",
                     help="the calibration `monitor calibrate` wrote for this actuator")
    _add_model(mon)
    mon.add_argument("--sigma", type=_positive, default=None, metavar="M",
                     help="rms of the nominal residual [m] (default: calibrated on nominal "
                          "runs of the full model; 1.5e-6 for msd)")
    mon.add_argument("--false-alarm-rate", type=_positive, default=DEFAULT_FALSE_ALARM_RATE,
                     metavar="PER_S", help="alarms per second allowed in nominal running")
    mon.add_argument("--out", metavar="FILE", help="write t, residual, flags (.csv/.parquet); "
                     "with calibrate, the calibration (.toml)")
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
    ev.add_argument("--calibration", metavar="FILE.toml",
                    help="monitor with this calibration (default: one from 10 nominal "
                         "runs of the full model)")
    ev.add_argument("--isolation-trials", type=_count_or_zero, default=None, metavar="N",
                    help="try isolation on the first N detected runs of each fault "
                         "(default all; 0: none)")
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

    from .health import add_parser

    add_parser(subs, _add_model)


def _monitor(args, dt):
    """The monitor of a record sampled every `dt`: from --calibration; else calibrated on
    nominal runs of the full model (evaluate.calibration_for); --sigma or the MSD: the
    bare equivalent with that residual rms."""
    from ..monitoring.evaluate import calibration_for
    from ..monitoring.monitor import Monitor

    if args.calibration:
        return Monitor.from_calibration(args.calibration, dt)
    params = load_params(args)
    # The detector's settings are checked at once, before any calibration run.
    bare = Monitor.for_model(params, dt, args.sigma or 1.5e-6, args.false_alarm_rate)
    if args.sigma is None and args.model != "msd":
        return Monitor.from_calibration(calibration_for(params, args.false_alarm_rate), dt)
    return bare


def cmd_monitor(args):
    if args.record[:1] == ["calibrate"]:
        return _calibrate(args, args.record[1:])
    if args.stream == bool(args.record) or len(args.record) > 1:
        raise InputFileError("monitor: give either one RECORD.csv or --stream (or "
                             "`monitor calibrate RECORD.csv ...`)")
    if args.out:
        check_output(args.out)
    if args.stream:
        return _stream(args)
    from ..base import records

    rec = records.read(args.record[0])
    mon = _monitor(args, rec.dt)
    residual, flags = mon.replay(rec.ComC, rec.XJ, rec.FR)
    if args.out:
        import pandas as pd

        from ..base.files import write_table

        write_table(pd.DataFrame({"t": rec.t, "residual": residual, "flags": flags}),
                    args.out)
    first = mon.first_alarm
    summary = {"samples": len(rec.t), "dt": rec.dt, "sigma": mon.sigma,
               "max_abs_residual": float(abs(residual).max()),
               "alarm": mon.alarm, "first_alarm_t": None if first is None else
               float(rec.t[first]), "load_known": rec.FR is not None,
               "calibration": args.calibration}
    if args.json:
        print(json_text(summary))
        return
    when = "no alarm" if first is None else (f"first alarm at t = {rec.t[first]:.6g} s "
                                             f"({', '.join(mon.alarm)})")
    print(f"{len(rec.t)} samples at dt = {rec.dt:.4g} s; max |residual| "
          f"{summary['max_abs_residual']:.4g} m (sigma {mon.sigma:.3g} m); {when}")


def _calibrate(args, paths):
    from ..base import records
    from ..monitoring.calibrate import calibrate

    if not paths:
        raise InputFileError("monitor calibrate: give one or more nominal RECORD.csv")
    if not args.out or not args.out.lower().endswith(".toml"):
        raise InputFileError("monitor calibrate: give --out FILE.toml for the calibration")
    check_output(args.out, {".toml"})
    if os.path.abspath(args.out) in {os.path.abspath(p) for p in paths}:
        raise InputFileError(f"monitor calibrate: --out {args.out!r} names an input record")
    params = load_params(args) if (args.params or args.set or args.model != "ehsa") else None
    recs = [records.read(p) for p in paths]
    if params is None or args.model == "msd":
        print("servotwin: warning: monitor calibrate: no actuator parameters (--params): the "
              "records are not checked against its limits, nor against its equivalent for "
              "a fault present in all of them; with no load known the mass is held at the "
              "MSD default's, which biases Krel and Cass", file=sys.stderr)
    cal = calibrate(recs, params if args.model != "msd" else None, args.false_alarm_rate,
                    names=paths)
    cal.write(args.out)
    m = cal.msd
    held = " (held: no load known)" if cal.records["M_held"] else ""
    print(f"calibrated on {len(recs)} record(s), {sum(len(r.t) for r in recs)} samples at "
          f"dt = {cal.dt:.4g} s: Krel {m['Krel']:.4g} N/m, Cass {m['Cass']:.4g} N*s/m, "
          f"apparent mass {m['M']:.4g} kg{held}; noise {_noise_words(cal)}; after the fitted "
          "model-error filter, residual up to "
          f"{cal.bound0:.3g} m + {cal.bound_v:.3g} s x rate + {cal.bound_j:.3g} s x rate "
          f"change; wrote {args.out}")


def _noise_words(cal):
    measured = cal.records.get("sigma_measured")
    if measured is None:
        return f"{cal.sigma:.3g} m"
    return (f"{measured:.3g} m, taken as {cal.sigma:.3g} m: the least at which the monitor "
            "holds on its own records (noise-free records leave the model error at command "
            "steps unforgiven)")


def _stream(args):
    """Samples from stdin: the monitor starts once two samples fix the time step (at
    once with a calibration). A bad row is reported on stderr, printed with flag
    INVALID and no residual, and the prediction carried past it (--strict: stop)."""
    from ..base import records
    from ..monitoring.monitor import INVALID

    name = "standard input"
    lines = _lines(sys.stdin)
    head = next(lines, None)
    if head is None:
        raise InputFileError(f"{name}: no header; expected t,ComC,XJ[,FR]")
    names, scales = records.header(_cells(*head, name, 1), name)
    col = {n: j for j, n in enumerate(names)}
    state = _StreamState(args)
    print("t,residual,flags", flush=True)
    for number, line in enumerate(lines, start=2):
        cells = []
        try:
            cells = _cells(*line, name, number)
            if not any(c.strip() for c in cells):
                continue
            sample = _stream_sample(cells, names, scales, col, name, number, state)
        except ServotwinError as exc:
            if args.strict:
                for ts, r, flags in state.finish():
                    print(f"{ts:.10g},{r:.6g},{flags}", flush=True)
                raise
            print(f"servotwin: warning: {exc}; row skipped", file=sys.stderr, flush=True)
            t = _row_time(cells, col)
            state.skip(t, number)
            print(f"{'' if t is None else f'{t:.10g}'},,{INVALID}", flush=True)
            continue
        for ts, r, flags in state.feed(sample):
            print(f"{ts:.10g},{r:.6g},{flags}", flush=True)
    for ts, r, flags in state.finish():
        print(f"{ts:.10g},{r:.6g},{flags}", flush=True)
    when = "no alarm" if state.first_alarm_t is None else \
        f"first alarm at t = {state.first_alarm_t:.6g} s ({', '.join(state.mon.alarm)})"
    print(f"servotwin: monitor: {when}", file=sys.stderr)
    if state.bad:
        # Every good row was monitored; the exit status still says the input had bad ones.
        raise InputFileError(f"{name}: {len(state.bad)} bad row(s) skipped and flagged "
                             f"{INVALID} (first: row {state.bad[0]})")


MAX_LINE = 4096  # [bytes] a sample line is ~60: a longer one is junk, never held whole


def _lines(stream):
    """(text, None) for each line of `stream`, or (None, why) for a line that cannot be
    a sample: longer than MAX_LINE (its rest skipped in pieces, so that memory stays
    bounded whatever comes in) or not UTF-8. A BOM before the header is dropped."""
    source = getattr(stream, "buffer", stream)  # bytes from a terminal or a pipe
    first = True
    while line := source.readline(MAX_LINE + 1):
        newline = b"\n" if isinstance(line, bytes) else "\n"
        if len(line) > MAX_LINE and not line.endswith(newline):
            yield None, f"a line longer than {MAX_LINE} bytes"
            # Its rest is skipped only when the next line is asked for: a header that
            # long is refused at once, even from a stream that never ends (/dev/zero).
            while (piece := source.readline(MAX_LINE + 1)) and not piece.endswith(newline):
                pass
        elif isinstance(line, bytes):
            try:
                yield line.decode("utf-8-sig" if first else "utf-8"), None
            except UnicodeDecodeError as exc:
                yield None, f"not UTF-8 text (byte {exc.start})"
        else:
            yield line.removeprefix("\ufeff") if first else line, None
        first = False


def _cells(text, why, name, number):
    """The CSV cells of one line, or an InputFileError naming the line."""
    if why is not None:
        raise InputFileError(f"{name}, row {number}: {why}")
    try:
        return next(csv.reader([text]), [])
    except csv.Error as exc:
        raise InputFileError(f"{name}, row {number}: {exc}") from None


def _row_time(cells, col):
    """The time a bad row gives, if it gives a finite one."""
    try:
        value = float(cells[col["t"]])
    except (ValueError, IndexError):
        return None
    return value if math.isfinite(value) else None


def _stream_sample(cells, names, scales, col, name, number, state):
    from ..base import records

    v = [x * s for x, s in zip(records.parse_row(cells, len(names), name, number), scales)]
    if not all(math.isfinite(x) for x in v):
        raise InputFileError(f"{name}, row {number}: {','.join(cells)[:80]!r} is not all "
                             "finite numbers")
    for position in ("ComC", "XJ"):
        records.check_stroke(position, v[col[position]], name, number)
    t = v[col["t"]]
    state.check_time(t, name, number)
    return (t, v[col["ComC"]], v[col["XJ"]], v[col["FR"]] if "FR" in col else 0.0)


class _StreamState:
    """The stream's monitor, its time step and the samples that wait for it."""

    def __init__(self, args):
        self.args, self.mon, self.t_prev, self.dt = args, None, None, None
        self.pending, self.bad, self.skipped = [], [], 0
        self.first_alarm_t = None  # [s] on the stream's own clock, as a record's t
        if args.calibration:
            from ..monitoring.calibration import CalibrationFile
            from ..monitoring.monitor import Monitor

            self.calibration = CalibrationFile.read(args.calibration)
            self.dt = self.calibration.dt
            self.mon = Monitor.from_calibration(self.calibration)

    def check_time(self, t, name, number):
        if self.t_prev is None:
            return
        step = (t - self.t_prev) / (1 + self.skipped)
        if step <= 0:
            raise InputFileError(f"{name}, row {number}: time {t:g} s does not increase")
        from ..base.records import UNIFORM

        if self.dt is not None and abs(step - self.dt) > UNIFORM * self.dt + 1e-9 * abs(t):
            raise InputFileError(f"{name}, row {number}: time step {step:g} s differs "
                                 f"from {self.dt:g} s")

    def feed(self, sample):
        t = sample[0]
        if self.mon is None and self.t_prev is not None:
            self.dt = (t - self.t_prev) / (1 + self.skipped)
            self.mon = _monitor(self.args, self.dt)
        self.t_prev, self.skipped = t, 0
        self.pending.append(sample)
        return self._run() if self.mon is not None else []

    def _run(self):
        out = []
        for sample in self.pending:
            if sample is None:  # a bad row while the time step was still unknown
                self.mon.hold()
                continue
            ts, comc, xj, fr = sample
            r, flags = self.mon.update(comc, xj, fr)
            if self.first_alarm_t is None and self.mon.first_alarm is not None:
                self.first_alarm_t = ts
            out.append((ts, r, flags))
        self.pending = []
        return out

    def skip(self, t, number):
        """A bad row: the prediction is carried one step past it, unless its time shows
        it is no new sample (a repeated or earlier time)."""
        self.bad.append(number)
        if self.t_prev is None or (t is not None and t <= self.t_prev):
            return
        if self.mon is not None:
            self.mon.hold()
        else:
            self.pending.append(None)
        self.skipped += 1

    def finish(self):
        """A stream of one good sample: its residual does not depend on the time step
        (the monitor starts at the first sample's equilibrium)."""
        if self.mon is None and self.pending:
            self.mon = _monitor(self.args, DEFAULT_STREAM_DT)
            return self._run()
        return []


def cmd_identify(args):
    from ..base import records
    from ..monitoring.identify import COEFFICIENTS, PRIOR, explain, fit_msd

    rec = records.read(args.record)
    prior = load_params(args)
    try:
        fit = fit_msd(rec, prior=prior)
    except ParameterError as exc:  # the prior is the parameters given by these flags
        raise ParameterError(str(exc).replace(PRIOR, "prior (--set, --params)")) from None
    out = fit.to_dict()
    notes, warnings = explain(fit, rec, prior)
    out.update(notes=notes, warnings=warnings)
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
    for note in notes:
        print(f"note: {note}")
    for warning in warnings:
        print(f"warning: {warning}")


def cmd_faults_evaluate(args):
    from ..base.files import check_folder
    from ..monitoring.evaluate import evaluate, write
    from ..monitoring.faults import get

    for name in args.fault or []:
        get(args.model, name)  # an unknown name fails before any run
    check_folder(args.out)  # and so does an output folder that cannot be written
    calibration = None
    if args.calibration:
        from ..monitoring.calibrate import Calibration

        calibration = Calibration.read(args.calibration)
    ev = evaluate(load_params(args), nominal=args.runs, names=args.fault, trials=args.trials,
                  loaded=args.load, calibration=calibration,
                  isolation_trials=args.isolation_trials,
                  progress=progress("faults", "fault"))
    write(ev, args.out)
    print(ev.markdown(), end="")
    print(f"wrote table.csv, table.md, summary.json and delays.png to {args.out}")


def cmd_faults_list(args):
    from ..monitoring.faults import faults_for

    for name, f in faults_for(args.model).items():
        unit = f" {f.unit}" if f.unit else ""
        print(f"{name:14} {','.join(f.acts_on):14} {f.severity:g}{unit:12} {f.law:11} {f.doc}")

