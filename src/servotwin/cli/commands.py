"""The `servotwin` command line. Bad input: one line on stderr, exit status 2."""

import argparse
import math
import os
import re
import signal
import sys
import warnings

import numpy as np

from .. import __version__
from ..base import interrupt
from ..base.files import check_output, json_text
from ..errors import OutputFileError, ParameterError, ServotwinError
from ..params import MODELS, slips
from ..params.slips import with_slips
from .common import (
    EXIT_BAD_INPUT,
    PLOT_FORMATS,
    T_END_HELP,
    _add_params,
    _count,
    _Parser,
    _seconds,
    flag_wording,
    flags,
    load_params,
    progress,
)


def _add_scenario(sub):
    from ..simulation.simulate import DEFAULT_DT

    sub.add_argument("--ideal", action="store_true",
                     help="instant valve, no limits, no friction: the linear limit")
    sub.add_argument("--command", default=None, metavar="SPEC",
                     help="position command, e.g. step:0.9mm, ramp:0.1@0.01, sine:1mm,5Hz")
    sub.add_argument("--load", default=None, metavar="SPEC",
                     help="external load FR (positive opposes positive motion), e.g. step:8kN")
    sub.add_argument("--t-end", type=_seconds, default=None, metavar="T",
                     help=T_END_HELP)
    sub.add_argument("--dt", type=_seconds, default=DEFAULT_DT, metavar="DT",
                     help=f"time step [s] (default {DEFAULT_DT})")
    sub.add_argument("--every", type=_count, default=1, metavar="N",
                     help="keep every N-th sample")
    sub.add_argument("--out", metavar="FILE", help="write the run as .csv or .parquet")
    sub.add_argument("--plot", metavar="FILE", help="write a figure (.png, .svg, .pdf)")


OWN_COMMANDS = ("paper", "simulate", "equivalent", "compare", "params")


def parser(command=None):
    """The command line's parser; for `command`, one of OWN_COMMANDS, only this file's
    commands: the other groups' modules (health imports scipy.optimize and scipy.stats,
    0.7 s) are not imported for a `servotwin simulate`."""
    top = _Parser(prog="servotwin", description="Flight-control servo actuators and their "
                  "equivalent two-input mass-spring-damper (EHSA, EMA).")
    top.add_argument("--version", action="version", version=f"servotwin {__version__}")
    subs = top.add_subparsers(dest="command_name", required=True, parser_class=_Parser)

    paper = subs.add_parser("paper", help="the paper's four cases: figures, CSVs, agreement table")
    paper.add_argument("--out", default="servotwin-paper", metavar="DIR")
    paper.add_argument("--format", default="png", choices=["png", "svg", "pdf"])
    paper.set_defaults(func=cmd_paper)

    sim = subs.add_parser("simulate", help="simulate one model on one scenario")
    _add_params(sim)
    _add_scenario(sim)
    sim.add_argument("--x0", action="append", metavar="STATE=VALUE|trim",
                     help="initial state, units allowed: --x0 XJ=2mm --x0 DXJ=10mm/s; or "
                          "--x0 trim (at rest under the load at t = 0)")
    sim.set_defaults(func=cmd_simulate, name="simulate")

    eq = subs.add_parser("equivalent", help="the equivalent mass-spring-damper coefficients")
    _add_params(eq)
    eq.add_argument("--ideal", action="store_true", help="of the model's linear limit")
    eq.add_argument("--json", action="store_true", help="print JSON (SI)")
    eq.set_defaults(func=cmd_equivalent)

    cmp = subs.add_parser("compare", help="a full model against its equivalent on one scenario")
    _add_params(cmp)
    _add_scenario(cmp)
    cmp.add_argument("--json", action="store_true", help="print the agreement as JSON")
    cmp.set_defaults(func=cmd_compare, name="compare")

    par = subs.add_parser("params", help="print a model's parameter file (TOML): the defaults "
                          "or a datasheet's")
    par.add_argument("model", choices=sorted(MODELS))
    par.add_argument("--datasheet", metavar="FILE",
                     help="build the set from a datasheet (TOML: [servovalve], [cylinder] or "
                          "[motor], [drive], [transmission], [load]; see --example-datasheet)")
    par.add_argument("--example-datasheet", action="store_true",
                     help="print the example datasheet shipped with servotwin (an aileron)")
    par.set_defaults(func=cmd_params)

    if command in OWN_COMMANDS:
        return top
    # The analysis, scale and monitoring commands live beside this file, one group each.
    from . import analysis, export, monitor, sweep

    for group in (sweep, analysis, monitor, export):
        group.add_parsers(subs)
    from ..app import command as app_command

    app_command.add_parser(subs)
    return top


def _check_outputs(args):
    if args.out is not None:
        check_output(args.out, what="--out")
    if args.plot is not None:
        check_output(args.plot, PLOT_FORMATS, "--plot")


def cmd_simulate(args):
    from ..simulation.simulate import simulate

    _check_outputs(args)
    r = simulate(load_params(args), args.command, args.load, args.t_end, args.dt, args.every,
                 x0=_x0(args.x0))
    if args.out:
        r.write(args.out)
    if args.plot:
        r.plot(path=args.plot)
    pos = r.position
    peak = pos[np.argmax(np.abs(pos))]  # with its sign: a negative step peaks below zero
    print(f"{r.model}: {len(r.t)} samples to t = {r.t[-1]:.6g} s; final position "
          f"{pos[-1]:.6g} m, peak {peak:.6g} m; limits reached: "
          f"{', '.join(r.limits_reached) or 'none'}")
    _warn_at_rest(args)


def _warn_at_rest(args):
    if args.command is None and args.load is None and not getattr(args, "x0", None):
        print(f"servotwin: warning: {args.name}: no --command, no --load and no --x0: the "
              "servo rests at zero throughout; give e.g. --command step:0.9mm",
              file=sys.stderr)


def _x0(items):
    """--x0 STATE=VALUE ... as a dict, or "trim"."""
    if not items:
        return None
    if items == ["trim"]:
        return "trim"
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"--x0 {item!r}: expected STATE=VALUE (e.g. XJ=2mm) or trim, "
                                 "alone")
        out[key.strip()] = value.strip()
    return out


def cmd_equivalent(args):
    from ..equivalence.derive import equivalent

    eq = equivalent(load_params(args))
    if args.json:
        print(json_text(eq.to_dict()))
        return
    m = eq.msd
    print(f"M    = {m.M:.6g} kg\nKass = {m.Kass:.6g} N/m\nKrel = {m.Krel:.6g} N/m\n"
          f"Crel = {m.Crel:.6g} N*s/m\nCass = {m.Cass:.6g} N*s/m\n"
          f"zeta = {_zeta(eq.zeta)}\nwn   = {eq.wn:.6g} rad/s")
    _print_checks(eq.checks)
    for note in eq.notes:
        print(f"note: {_with_slips(args, note)}")


def _zeta(zeta):
    # equivalence.equivalent refuses an overflowing zeta: an infinite one is no spring.
    return f"{zeta:.4g}" if math.isfinite(zeta) else "none (Kass + Krel = 0: no spring)"


def cmd_compare(args):
    from ..analysis.compare import compare

    _check_outputs(args)
    cmp = compare(load_params(args), args.command, args.load, args.t_end, args.dt, args.every)
    s = cmp.summary()  # before any file: a summary that fails leaves none
    if args.out:
        from ..base.files import write_table

        write_table(cmp.to_pandas(), args.out)
    if args.plot:
        cmp.plot(path=args.plot)
    if args.json:
        print(json_text(s))
        return
    print("\n".join(cmp.report(s)))
    _print_checks(s["checks"])
    for note in s["notes"]:
        print(f"note: {_with_slips(args, note)}")
    _warn_at_rest(args)


# What an infinite check means, in words (the JSON writes it as null).
UNBOUNDED = {"rate_limit": "none (no finite rate: the valve or drive limits nothing)",
             "Kass_over_Krel": "unbounded (Krel = 0)",
             "linear_step": "unbounded (no command step reaches a limit)"}


def _print_checks(checks):
    """The equivalence's validity checks, one per line (see equivalence.derive)."""
    from ..equivalence.derive import CHECK_UNITS

    for name, value in checks.items():
        unit = CHECK_UNITS.get(name, "")
        if not math.isfinite(value):
            print(f"check: {name} = {UNBOUNDED.get(name, 'beyond the float range')}")
            continue
        print(f"check: {name} = {value:.4g}{' ' + unit if unit else ''}")


def cmd_params(args):
    from ..params import datasheet

    cls = MODELS[args.model]
    if args.example_datasheet and args.datasheet:
        raise ParameterError("params: give --datasheet FILE or --example-datasheet, not both")
    if args.example_datasheet:
        print(datasheet.example(args.model).read_text(encoding="utf-8"), end="")
    elif args.datasheet:
        print(datasheet.to_toml(cls, args.datasheet), end="")
    else:
        print(cls.default().to_toml(), end="")


def cmd_paper(args):
    from ..analysis import paper

    with flags(fmt="--format"):
        rows = paper.run(args.out, args.format, progress=progress("paper cases", "run"))
    print(paper.table(rows), end="")
    print(f"wrote {len(rows)} figures and CSVs, summary.md and summary.json to {args.out}")


def _one_line_warnings(args):
    """A warning display of one line; it names the bare numbers of the set loaded."""
    def show(message, category, filename, lineno, file=None, line=None):
        text = str(message)
        if issubclass(category, UserWarning):
            text = _with_slips(args, text)
        print(f"servotwin: warning: {text}", file=sys.stderr)
    return show


def _with_slips(args, message):
    p = getattr(args, "loaded", None)
    return with_slips(message, p.slips(), p.names()) if p is not None else message


def input_paths(args):
    """The files a command reads: --params, --calibration, its records, the tables of
    csv: signals."""
    paths = []
    for name in ("params", "calibration", "datasheet", "record", "records"):
        given = getattr(args, name, None)
        paths += given if isinstance(given, list) else [given]
    for option in ("command", "load"):
        spec = getattr(args, option, None)
        if isinstance(spec, str):
            paths += [m.group(1).strip() for m in _CSV.finditer(spec)]
    return [p for p in paths if p]


_CSV = re.compile(r"csv:(.*?)(?=\+(?:step|ramp|sine|chirp|csv):|$)")


def check_paths(args):
    """Before any work: no output may name an input (it would be replaced), and an
    output given as '' is refused rather than silently not written."""
    outputs = {f"--{name}": getattr(args, name) for name in ("out", "plot")
               if isinstance(getattr(args, name, None), str)}
    for option, path in outputs.items():
        if not path.strip():
            raise OutputFileError(f"{option}: an empty name; give a file or folder name")
        for source in input_paths(args):
            if _same(path, source):
                raise OutputFileError(f"{option} {path!r} names an input ({source!r}); "
                                      "give another name: an input is never overwritten")


def _same(a, b):
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (yet)
        return os.path.realpath(a) == os.path.realpath(b)


def _beyond_float(exc):
    return (f"the computation went beyond the float range ({type(exc).__name__}: {exc}); "
            "the inputs are beyond what the models can compute: look at the values far "
            "from the defaults")


def main(argv=None):
    """The command line on `argv` (default sys.argv); returns the exit status. Called
    with an explicit argv (from another program), an interrupt is passed on to it once
    the outputs are cleaned up, as if main had not caught it."""
    if argv is None:
        # A command-line process writes figures and never shows them: Agg, which needs
        # no display, unless the user's MPLBACKEND says otherwise. A program that calls
        # main(argv) keeps its own backend.
        os.environ.setdefault("MPLBACKEND", "Agg")
    stopped = None
    status = _main(argv)
    if isinstance(status, interrupt.Interrupted):
        stopped, status = status, status.status
    if stopped is not None and argv is not None:
        signal.raise_signal(stopped.signum)  # the caller's own handler, restored by now
    return status


def _main(argv):
    # Scoped, so that a program calling main() gets its own warning display back.
    with warnings.catch_warnings(), interrupt.handled():
        args = argparse.Namespace()
        warnings.showwarning = _one_line_warnings(args)
        try:
            words = sys.argv[1:] if argv is None else argv
            parser(words[0] if words else None).parse_args(argv, namespace=args)
            check_paths(args)
            args.func(args)
            sys.stdout.flush()  # a closed pipe shows here, inside the handler below
        except ServotwinError as exc:
            text = _with_slips(args, str(exc)) if isinstance(exc, slips.CARRIERS) else str(exc)
            text = flag_wording(text, getattr(args, "flag_of", {}))
            print(f"servotwin: error: {text}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except (OverflowError, ZeroDivisionError, FloatingPointError) as exc:
            # Allowed values whose combination overflows a float: bad input all the same.
            print(f"servotwin: error: {_beyond_float(exc)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except interrupt.Interrupted as exc:
            # Every `finally` has run: temporaries are gone, folder outputs dropped.
            print(f"servotwin: interrupted ({exc}); no output was written", file=sys.stderr)
            return exc
        except BrokenPipeError:
            # The reader (e.g. `| head`) has gone: stop quietly, as a Unix tool does.
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
