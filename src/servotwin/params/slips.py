"""A user's slips named where they surface: a bare number is SI.

`servotwin params` shows GAP in mA/m and AJ in cm², so `--set GAP=865` (meant mA/m)
is 865 A/m, a thousand times the gain meant, and surfaces later as an unstable step or an
odd equivalent. A parameter set remembers which of its values came as bare numbers
(ParamSet.replace, --set, a parameter file); every error or warning raised on that set's
behalf carries, for those of its values whose usual unit is not SI,

    GAP = 865 A/m (a bare number is SI; '865 mA/m'?)

`named(p)` wraps a computation on `p` so that its ParameterError, StepSizeError and
warnings carry the hints too.
"""

import re
import warnings
from contextlib import contextmanager

from ..errors import ParameterError, StepSizeError, UnitError

# The errors a parameter's value can lead to (not a file or a signal given wrong).
CARRIERS = (ParameterError, StepSizeError, UnitError)


def slip_text(name, text, unit, display):
    """The hint for `name` given as the bare number `text`, read in SI `unit`."""
    return f"{name} = {text} {unit} (a bare number is SI; '{text} {display}'?)"


# Words of a message about what many parameters make together (the loop, its modes):
# any bare number may be behind it.
COMBINED = ("crossover", "Krel", "Cass", "Crel", "Kass", "mode", "equivalent", "unstable")


def with_slips(message, slips, names):
    """`message` with the hints `slips` ({name: hint}) of the parameters it names, or
    all of them when it names none of the set's (`names`) or speaks of what they make
    together (COMBINED); each hint once."""
    def mentions(name):
        return re.search(rf"(?<![\w.]){re.escape(name)}(?![\w])", message) is not None

    if any(mentions(n) for n in names) and not any(mentions(w) for w in COMBINED):
        chosen = [hint for n, hint in slips.items() if mentions(n)]
    else:
        chosen = list(slips.values())
    new = [hint for hint in chosen if hint not in message]
    return f"{message}; {'; '.join(new)}" if new else message


@contextmanager
def named(p):
    """Errors and warnings raised inside, on behalf of the parameter set `p`, carry the
    hints of its bare numbers (none: they pass unchanged). Warnings are shown once each,
    when the computation ends."""
    slips = p.slips() if p is not None and hasattr(p, "slips") else {}
    if not slips:
        yield
        return
    names = p.names()
    recorder = warnings.catch_warnings(record=True)
    caught = recorder.__enter__()
    warnings.simplefilter("always")
    try:
        yield
    except CARRIERS as exc:
        raise type(exc)(with_slips(str(exc), slips, names)) from None
    finally:
        recorder.__exit__(None, None, None)
        _warn_again(caught, slips, names)


def _warn_again(caught, slips, names):
    seen = set()
    for w in caught:
        message = str(w.message)
        if issubclass(w.category, UserWarning):
            message = with_slips(message, slips, names)
        if (message, w.category) not in seen:
            seen.add((message, w.category))
            warnings.warn_explicit(message, w.category, w.filename, w.lineno)
