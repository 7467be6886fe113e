"""The analysis subcommands of `servotwin`: freqresp, validity, design.

`add_parsers(subparsers)` adds them to the main `servotwin` parser.
"""

import math

from ..base.files import check_output, json_text
from ..base.units import from_si, to_si
from ..errors import ParameterError
from .common import PLOT_FORMATS, _add_params, _count, _seconds, flags, load_params


def _list(text):
    return [s.strip() for s in text.split(",") if s.strip()]


def _rad_s(name, text):
    """A frequency in rad/s, or in Hz when it says so; None stays None."""
    if text is None:
        return None
    if text.strip().lower().endswith("hz"):
        return 2.0 * math.pi * to_si(name, text, "Hz")
    return to_si(name, text, "rad/s")


def _fraction(name, text):
    """A ratio, or a percentage with '%'; None stays None."""
    if text is None:
        return None
    text = text.strip()
    if text.endswith("%"):
        try:
            return float(text[:-1]) / 100.0
        except ValueError:
            raise ParameterError(f"{name}: {text!r} is not a percentage") from None
    return to_si(name, text, "")


def add_parsers(subs):
    """Add freqresp, validity and design to the `servotwin` subparsers."""
    fr = subs.add_parser("freqresp", help="Bode plots: MSD, linearised and measured full model")
    _add_params(fr)
    fr.add_argument("--amplitudes", type=_list, default=None, metavar="A,B,...",
                    help="sine amplitudes of the measured curves, units allowed (default: "
                         "0.01, 1 and 3 times the one that reaches the rate limit)")
    fr.add_argument("--out", metavar="FILE", help="write the Bode figure (.png, .svg, .pdf)")
    fr.add_argument("--json", action="store_true",
                    help="print every curve as JSON: w, gain, phase, bandwidths, margins, "
                         "peaks at the resonances, the limits reached")
    fr.set_defaults(func=cmd_freqresp)

    va = subs.add_parser("validity", help="where the equivalent MSD may be trusted: a map")
    _add_params(va)
    va.add_argument("--x", metavar="NAME:LO:HI[:N]",
                    help="x axis: amplitude, slope, load, load_share or a parameter (default: "
                         "amplitude about the design step, or load_share with the orifice law)")
    va.add_argument("--y", metavar="NAME:LO:HI[:N]",
                    help="y axis (default: WSV of a second-order valve, TSV of a first-order "
                         "one, L of an EMA, over its value /10 .. x10)")
    va.add_argument("--t-end", type=_seconds, default=None, metavar="T",
                    help="run length [s] (default: 8 of the equivalent's slowest time "
                         "constants, at least 0.05 s)")
    va.add_argument("--json", action="store_true",
                    help="print the grid, the errors, the limits and the boundary as JSON")
    va.add_argument("--n", type=_count, default=40,
                    help="points per axis when NAME:LO:HI gives no N (default 40)")
    va.add_argument("--out", default="servotwin-validity", metavar="DIR",
                    help="folder for validity.png, validity.csv, boundary.txt")
    va.set_defaults(func=cmd_validity)

    de = subs.add_parser("design", help="GAP, GAD, GAS for a wanted bandwidth (and "
                         "overshoot) or wn and zeta, checked on the full model")
    _add_params(de)
    de.add_argument("--wn", metavar="W", help="natural frequency [rad/s, or Hz with the unit]")
    de.add_argument("--zeta", metavar="Z", help="damping ratio")
    de.add_argument("--bandwidth", metavar="W",
                    help="-3 dB bandwidth [rad/s, or Hz with the unit]")
    de.add_argument("--overshoot", metavar="OS",
                    help="step overshoot, a fraction or a percentage (5%%)")
    de.add_argument("--phase-margin", metavar="DEG", type=float, default=None,
                    help="least phase margin of the linearised full loop [deg]; when the "
                         "design has less, the nearest bandwidth that has it is named")
    de.add_argument("--fit", choices=["full", "equivalent"], default="full",
                    help="meet --bandwidth on the full model linearised about rest (default) "
                         "or on the equivalent alone")
    de.add_argument("--damping", choices=["GAS", "GAD"], default="GAS",
                    help="the gain that provides the damping (default GAS)")
    de.add_argument("--step", default="0.9mm", metavar="AMP",
                    help="command step the design is checked with (default 0.9mm)")
    de.add_argument("--json", action="store_true", help="print JSON; gains in SI")
    de.set_defaults(func=cmd_design)


def cmd_freqresp(args):
    from ..analysis import freqresp

    if args.out:
        check_output(args.out, PLOT_FORMATS, "--out")
    p = load_params(args)
    if args.amplitudes is not None and (not args.amplitudes or p.MODEL == "msd"):
        raise ParameterError("--amplitudes: the measured sweeps need a full model (ehsa, "
                             "ema) and at least one amplitude")
    amplitudes = [freqresp.amplitude(a) for a in args.amplitudes] if args.amplitudes else None
    fr = freqresp.analyse(p, amplitudes)
    if args.out:
        fr.plot(args.out, _name(args))
    if args.json:
        print(json_text(fr.to_dict()))
        return
    for r in fr.table():
        flag = f"   reaches {', '.join(r['limits_reached'])}" if r["limits_reached"] else ""
        print(f"{r['curve']:<28} -3 dB {_hz(r['bandwidth_3db'])}   -90 deg "
              f"{_hz(r['bandwidth_90'])}{flag}")


def _name(args):
    """The actuator's name for titles: its parameter file's stem, or 'default'."""
    import os

    return os.path.splitext(os.path.basename(args.params))[0] if args.params else "default"


def _hz(w):
    if w is None or not math.isfinite(w):
        return "not reached"
    return f"{w:.4g} rad/s ({w / (2 * math.pi):.4g} Hz)"


def cmd_validity(args):
    from ..analysis import validity
    from ..base.files import check_folder

    check_folder(args.out)  # before the map is computed
    p = load_params(args)
    with flags(axis="--x"):
        x = validity.parse_axis(p, args.x, args.n) if args.x else None
    with flags(axis="--y"):
        y = validity.parse_axis(p, args.y, args.n) if args.y else None
    m = validity.validity_map(p, x, y, t_end=args.t_end, n=args.n)
    text = validity.write(m, args.out, _name(args))
    if args.json:
        print(json_text(m.to_dict()))
        return
    print(text, end="")
    print(f"wrote validity.png, validity.csv and boundary.txt to {args.out}")


def cmd_design(args):
    from ..analysis.design import design, targets_given

    if not targets_given(args.wn, args.zeta, args.bandwidth, args.overshoot):
        raise ParameterError("design: give --wn and --zeta, or --bandwidth (and optionally "
                             "--overshoot)")
    d = design(load_params(args), _rad_s("--wn", args.wn), _fraction("--zeta", args.zeta),
               _rad_s("--bandwidth", args.bandwidth), _fraction("--overshoot", args.overshoot),
               args.damping, args.step, args.phase_margin, args.fit)
    if args.json:
        print(json_text(d.to_dict()))
        return
    for name, value in d.gains.items():
        spec = d.params.spec(name)
        print(f"{name} = {from_si(value, spec.unit, spec.display):.6g} {spec.display}")
    bw, mg = d.bandwidth, d.margins
    target = f"target {_hz(bw['target'])}, " if bw["target"] else ""
    print(f"equivalent: wn = {d.equivalent.wn:.6g} rad/s, zeta = {d.equivalent.zeta:.4g}\n"
          f"-3 dB bandwidth: {target}full model {_hz(bw['full'])}, equivalent "
          f"{_hz(bw['equivalent'])}\n"
          f"margins of the linearised full loop: gain {_db(mg['gain_margin_db'])} at "
          f"{_hz(mg['phase_crossover'])}, phase {_deg(mg['phase_margin_deg'])} at "
          f"{_hz(mg['gain_crossover'])}\n"
          f"check on a {d.step * 1e3:g} mm step: overshoot {d.msd_metrics['overshoot']:.2%} "
          f"(MSD), {d.full_metrics['overshoot']:.2%} (full); max rel diff "
          f"{d.comparison.max_rel_diff:.2%}; limits reached: "
          f"{', '.join(d.limits_reached) or 'none'}\n"
          f"pass back with: {' '.join('--set ' + s for s in d.to_dict()['set'])}")
    for text in d.unreachable:
        print(f"cannot reach: {text}")
    if "gains" in d.nearest:
        print("the nearest with the phase margin: "
              + " ".join(f"--set {k}={v!r}" for k, v in d.nearest["gains"].items()))
    for note in d.notes:
        print(f"note: {note}")


def _db(value):
    return "none (no phase crossover)" if not math.isfinite(value) else f"{value:.3g} dB"


def _deg(value):
    return "none (no gain crossover)" if not math.isfinite(value) else f"{value:.3g} deg"
