"""The export commands of `servotwin`: FMUs and the on-board monitor.

    servotwin export fmu MODEL [--params FILE] [--set K=V ...] [--equivalent] [--fmi 2|3]
                               [--dt DT] [--out NAME.fmu]
    servotwin export monitor [--model ehsa|ema|msd] [--params FILE | --calibration FILE.toml]
                             [--set K=V ...] [--sigma M] [--dt DT] --out DIR

`add_parsers(subparsers)` adds them to the main `servotwin` parser.
"""

from ..errors import ParameterError
from .common import _add_params, _Parser, _seconds, flags, load_params
from .monitor import DEFAULT_FALSE_ALARM_RATE, DEFAULT_STREAM_DT, _add_model, _positive


def add_parsers(subs):
    exp = subs.add_parser("export", help="the models out of Python: an FMU, the on-board "
                                         "monitor as C99")
    kinds = exp.add_subparsers(dest="kind", required=True, parser_class=_Parser)
    fmu = kinds.add_parser("fmu", help="an FMU (FMI 2.0 or 3.0, model exchange and "
                                       "co-simulation) of a model for one parameter set")
    _add_params(fmu)
    fmu.add_argument("--equivalent", action="store_true",
                     help="export the equivalent mass-spring-damper of the EHSA or EMA")
    fmu.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="FMI version (2)")
    fmu.add_argument("--dt", type=_seconds, default=None,
                     help="the full model's fixed core step (default: 1e-5 s or the "
                          "step-size guard's accurate step, the smaller)")
    fmu.add_argument("--out", metavar="NAME.fmu", help="default: MODEL[_equivalent].fmu")
    fmu.set_defaults(func=cmd_fmu)
    mon = kinds.add_parser("monitor", help="C99 source of the monitor for one actuator, "
                                           "with an example replaying a CSV record")
    _add_model(mon)
    mon.add_argument("--calibration", metavar="FILE.toml",
                     help="the calibration `monitor calibrate` wrote for this actuator")
    mon.add_argument("--sigma", type=_positive, default=None, metavar="M",
                     help="residual rms [m]: the bare equivalent's monitor (default: "
                          "calibrated on nominal runs of the full model)")
    mon.add_argument("--false-alarm-rate", type=_positive, default=DEFAULT_FALSE_ALARM_RATE,
                     metavar="PER_S", help="alarms per second of nominal running")
    mon.add_argument("--dt", type=_seconds, default=None,
                     help=f"the record's sample time (default: the calibration's, else "
                          f"{DEFAULT_STREAM_DT:g} s)")
    mon.add_argument("--out", required=True, metavar="DIR", help="the folder to write")
    mon.set_defaults(func=cmd_monitor)


def cmd_fmu(args):
    from ..export import export_fmu

    p = load_params(args)
    if args.equivalent and args.model == "msd":
        raise ParameterError("--equivalent: the msd model is its own equivalent")
    out = args.out or f"{args.model}{'_equivalent' if args.equivalent else ''}.fmu"
    with flags(path="--out"):
        path = export_fmu(p, out, fmi=args.fmi, equivalent=args.equivalent, dt=args.dt)
    what = f"the equivalent MSD of the {args.model.upper()}" if args.equivalent else \
        args.model.upper()
    print(f"wrote {path}: FMI {args.fmi}.0 model exchange and co-simulation of {what}")


def cmd_monitor(args):
    from ..export import export_monitor
    from ..monitoring.monitor import Monitor
    from .monitor import _monitor

    if args.calibration and (args.params or args.set):
        raise ParameterError("export monitor: give --calibration or --params/--set, not both")
    if args.calibration:
        mon = Monitor.from_calibration(args.calibration, args.dt)
    else:
        mon = _monitor(args, args.dt or DEFAULT_STREAM_DT)
    out = export_monitor(mon, args.out)
    print(f"wrote {out}: the monitor at dt = {mon.dt:g} s (sigma {mon.sigma:.3g} m); "
          f"`make -C {out}` builds the example `replay RECORD.csv`")

