"""What the command line's commands share: the parser that raises instead of exiting,
the parameter set from MODEL, --params and --set, argparse types for times and counts,
a progress bar, and the wording of the library's errors with flags for arguments
(flag_wording; main() applies it to every error). The commands (main and its groups)
import it; it imports none of them."""

import argparse
import contextlib
import re
import sys

from ..base.units import to_si
from ..errors import ParameterError, ServotwinError, UnitError
from ..params import MODELS

EXIT_BAD_INPUT = 2
T_END_HELP = ("duration [s] (default: sized to the actuator, 7.5 time constants of its "
              "equivalent's slowest mode, at least 0.05 s: 0.05 s for the paper's servo)")
PLOT_FORMATS = {".png", ".svg", ".pdf"}


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise ServotwinError(f"{self.prog}: {message}")

    def parse_known_args(self, args=None, namespace=None):
        """As argparse's, and the namespace keeps `flag_of`, {argument: flag} of the
        command run: a subcommand's parser returns first, so its flags are the ones kept."""
        namespace, extras = super().parse_known_args(args, namespace)
        if not hasattr(namespace, "flag_of"):
            namespace.flag_of = flags_of(self)
        return namespace, extras


def flags_of(parser):
    """{argument: flag} of a parser's options: t_end -> --t-end, phase_margin ->
    --phase-margin (the library's arguments are the options' dests)."""
    return {action.dest: long[0] for action in parser._actions
            if (long := [o for o in action.option_strings if o.startswith("--")])
            and action.dest not in ("help", "version")}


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


# The library's errors begin with the argument they are about: "command: ...",
# "samples 0: ...", "wn = 5 rad/s ...", "vary GAP: ...". The command line names the flag
# instead. An argument is taken as the head when a colon, an "=", a value (a quote, a
# digit, a sign, a bracket, a capital) or one word and a colon follows it, so that a
# message that merely begins with a word that is also an option is left as it is.
_HEAD = re.compile(r"(?P<argument>[a-z_][a-z0-9_]*)"
                   r"(?P<sep> = |=|:| (?=[\'\"0-9+\-.(\[<A-Z])| (?=[^\s:]+: ))")


def flag_wording(message, flag_of):
    """`message` with its leading argument (a key of `flag_of`, {argument: flag}) given
    as its flag: "wn = 5 rad/s ..." -> "--wn 5 rad/s ...", "command: ..." -> "--command:
    ...". A message about no argument, or one the command has no flag for, is kept."""
    m = _HEAD.match(message)
    if not m or m["argument"] not in flag_of:
        return message
    sep = " " if m["sep"] == " = " else m["sep"]
    return flag_of[m["argument"]] + sep + message[m.end():]


@contextlib.contextmanager
def flags(**flag_of):
    """Errors raised inside that begin with one of these arguments name its flag
    instead, for a call whose argument the command's flag feeds under another name:
    `with flags(spec="--vary"): sweep.axis(name, spec, cls)`."""
    try:
        yield
    except ServotwinError as exc:
        raise type(exc)(flag_wording(str(exc), flag_of)) from None
