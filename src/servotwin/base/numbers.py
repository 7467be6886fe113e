"""The one gate every plain number passes on its way in.

A number is a Python int or float or a numpy integer or floating scalar; a bool is not
(``t_end=True`` would run as 1 s). It must fit a float (an integer of 400 digits does
not) and be finite, unless the caller allows +inf (a limit switched off) or any
non-finite value (a caller that words its own range message, e.g. a parameter set).
"""

import math

import numpy as np

from ..errors import ParameterError

NUMBER_TYPES = (int, float, np.integer, np.floating)


def is_number(value):
    """Whether `value` is a plain number (bools and numpy bools are not)."""
    return isinstance(value, NUMBER_TYPES) and not isinstance(value, (bool, np.bool_))


def real(name, value, unit="", *, error=ParameterError, allow_inf=False, finite=True):
    """`value` as a float, checked; `error` is the servotwin error raised, naming `name`.

    allow_inf: +inf passes (a limit that is off). finite=False: NaN and infinities pass,
    for callers that refuse them with their own wording.
    """
    shown = f" {unit}" if unit else ""
    if not is_number(value):
        raise error(f"{name}: {_short(value)} is not a number; give a value in "
                    f"{unit or 'no unit'}")
    try:
        x = float(value)
    except OverflowError:
        raise error(f"{name}: {_short(value)}{shown} is beyond the float range "
                    f"(|x| <= {np.finfo(float).max:.4g}); give a finite value") from None
    if finite and not math.isfinite(x) and not (allow_inf and x == math.inf):
        allowed = "a finite value or inf" if allow_inf else "a finite value"
        raise error(f"{name} = {x!r}{shown} is not allowed; give {allowed}")
    return x


def whole(name, value, lo=1, hi=None, *, error=ParameterError):
    """`value` as an int in [lo, hi]: a Python or numpy integer, not a bool or a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise error(f"{name} = {_short(value)} is not allowed; use a whole number >= {lo}")
    n = int(value)
    if n < lo or (hi is not None and n > hi):
        upto = f" and <= {hi}" if hi is not None else ""
        raise error(f"{name} = {_short(n)} is not allowed; use a whole number >= {lo}{upto}")
    return n


def _short(value):
    """repr(value), cut short: a 401-digit integer is not worth a screenful."""
    if isinstance(value, int) and abs(value) >= 10**30:
        digits = len(str(abs(value))) if value.bit_length() < 13000 else \
            int(value.bit_length() * math.log10(2))  # str() refuses > 4300 digits
        return f"an integer of {digits} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
