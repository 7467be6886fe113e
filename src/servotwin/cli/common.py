"""What the command line's commands share: the parser that raises instead of exiting,
the parameter set from MODEL, --params and --set, argparse types for times and counts,
and a progress bar. The commands (main and its groups) import it; it imports none of them."""

import argparse
import sys

from ..base.units import to_si
from ..errors import ParameterError, ServotwinError, UnitError
from ..params import MODELS

EXIT_BAD_INPUT = 2
PLOT_FORMATS = {".png", ".svg", ".pdf"}


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise ServotwinError(f"{self.prog}: {message}")


def load_params(args):
    """The parameter set from the model's defaults, a file and --set overrides. It is
    kept on `args`: main() names its bare numbers in any error or warning that follows."""
    cls = MODELS[args.model]
    try:
        p = cls.read(args.params) if args.params else cls.default()
    except ServotwinError as exc:
        raise type(exc)(f"--params: {exc}") from None
    changes = {}
    for item in args.set or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"--set {item!r}: expected KEY=VALUE, e.g. GAP='1e5 mA/m'")
        changes[key.strip()] = value.strip()
    p = p.replace(**changes)
    args.loaded = p
    if getattr(args, "ideal", False):
        if not hasattr(p, "ideal"):
            raise ParameterError(f"--ideal: the {args.model} model is linear already")
        p = p.ideal()
    return p


def _seconds(text):
    """An argparse type: a time, bare in s or with a unit ('10 us')."""
    try:
        return to_si("time", text, "s", finite=False)  # steps() names t_end or dt
    except UnitError:
        # argparse names the option itself; this says what was wrong with the value.
        raise argparse.ArgumentTypeError(f"{text!r} is not a time; give seconds, e.g. 1e-5 "
                                         "or '10 us'") from None


MAX_COUNT = 10**9  # runs, samples, points: beyond any request the memory budget admits


def _count(text):
    """An argparse type: a whole number >= 1 (and at most MAX_COUNT)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed; use a whole number >= 1")
    if value > MAX_COUNT:
        raise argparse.ArgumentTypeError(f"{_short(text)} is not allowed; use a whole number "
                                         f"<= {MAX_COUNT:.0e}")
    return value


def _short(text):
    return repr(text) if len(text) <= 30 else f"a number of {len(text)} digits"


def _add_params(sub):
    sub.add_argument("model", choices=sorted(MODELS), help="ehsa, ema or msd")
    sub.add_argument("--params", metavar="FILE", help="TOML parameter file")
    sub.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="override a parameter, units allowed: --set GAP='1e5 mA/m'")



def progress(desc, unit):
    """A progress wrapper for long loops: a bar on a terminal, silent otherwise."""
    def wrap(items):
        from tqdm import tqdm

        return tqdm(items, desc=desc, unit=unit, file=sys.stderr,
                    disable=not sys.stderr.isatty())
    return wrap


# The library's errors name its arguments; the command line names its flags instead.
FLAGS = (("command rate", "--command rate"), ("command", "--command"), ("load", "--load"),
         ("x0", "--x0"))


def flag_wording(message):
    """`message` with a leading argument name ("command: ...") given as its flag."""
    for argument, flag in FLAGS:
        if message.startswith(f"{argument}: "):
            return flag + message[len(argument):]
    return message
