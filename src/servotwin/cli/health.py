"""`servotwin health RECORD... --out DIR`: prognosis across records, one per flight
(servotwin.monitoring.health does the work)."""

from .common import load_params


def add_parser(subs, add_model):
    h = subs.add_parser("health", help="prognosis across records (one per flight): track "
                                       "the equivalent's coefficients, fit the trend, "
                                       "flights left until a threshold")
    h.add_argument("records", nargs="+", metavar="RECORD.csv",
                   help="one record per flight, in time order (or see --order)")
    add_model(h)
    h.add_argument("--calibration", metavar="FILE.toml",
                   help="the nominal calibration: its equivalent starts each fit and is "
                        "the baseline of a relative threshold")
    h.add_argument("--threshold", default="Krel<80%", metavar="EXPR",
                   help="e.g. 'Krel<80%%' (of the baseline, default) or 'Cass>2e5' (SI)")
    h.add_argument("--order", metavar="COLUMN",
                   help="order the records by this column's first value (e.g. flight "
                        "hours); default: the order given, flights 1, 2, ...")
    h.add_argument("--out", required=True, metavar="DIR")
    h.set_defaults(func=cmd_health)


def cmd_health(args):
    from ..base import records
    from ..base.files import check_folder
    from ..monitoring.health import Threshold, markdown, prognose, track, write
    from ..monitoring.monitor import apparent

    threshold = Threshold.parse(args.threshold)  # its error names --threshold (main)
    check_folder(args.out)
    baseline = formula = None
    if args.calibration:
        from ..monitoring.calibrate import Calibration

        cal = Calibration.read(args.calibration)
        prior = cal.prior()
        baseline = cal.msd[threshold.name]
        formula = cal.formula.get(threshold.name)
    else:
        prior = load_params(args)
        if args.model != "msd" and (args.params or args.set):
            formula = getattr(apparent(prior), threshold.name)
    recs = [records.read(p) for p in args.records]
    table = track(recs, prior, args.order)
    prognosis = prognose(table, threshold, baseline, formula=formula)
    write(table, prognosis, args.out)
    print(markdown(table, prognosis), end="")
    print(f"wrote table.csv, table.md, summary.json and trend.png to {args.out}")
