"""The parameters as the page shows them: grouped as the paper groups the servo's
blocks, each value as text in its display unit (the unit the parameter files use).

A field's text is read as the command line reads ``--set NAME=TEXT``, with one
difference a form needs: a bare number is in the unit shown beside the field, not SI
(``2e4`` beside ``mA/m`` is 2e4 mA/m). Text with a unit is read as written. The errors
are the library's own, word for word.
"""

import functools
import math
from dataclasses import dataclass

from ..base.units import from_si, to_si

# The paper's blocks (Fig. 4 for the EHSA, Fig. 8 for the EMA). A name a set does not
# have is left out, so a group may list a field that only some versions carry.
GROUPS = {
    "ehsa": (
        ("controller", ("GAP", "GAD", "GAS", "CorM")),
        ("servovalve", ("GM", "KSF", "valve_order", "TSV", "WSV", "ZSV", "XSM", "GQ", "GP",
                        "PSR", "valve_law", "CLK")),
        ("actuator", ("compressible", "BE", "VJ", "AJ", "MJ", "CJ", "XJM", "FSJ", "FDJ",
                      "friction", "DV")),
        ("load", ("Kaer",)),
    ),
    "ema": (
        ("controller", ("GAP", "GAD", "GAS")),
        ("drive", ("VSAT", "KI", "R", "L", "KE", "GM", "ISAT")),
        ("actuator", ("JM", "CM", "TG", "KT", "CT", "BL", "MJ", "CJ", "XJM", "FSJ", "FDJ",
                      "friction", "DV")),
        ("load", ("Kaer",)),
    ),
}
OTHER = "other"  # the group of a field that GROUPS does not place


@dataclass(frozen=True)
class Field:
    """One parameter on the page: `unit` the display unit ('' for none), `choices` the
    texts of a switch's values (None for a number)."""

    name: str
    unit: str
    doc: str
    choices: tuple | None


def groups(cls):
    """[(group, [Field, ...]), ...] for the parameter set class `cls`, in the paper's
    order; fields no group names come last, under OTHER."""
    names = cls.names()
    placed = []
    out = []
    for title, members in GROUPS.get(cls.MODEL, ()):
        fields = [field(cls, n) for n in members if n in names]
        placed += [f.name for f in fields]
        if fields:
            out.append((title, fields))
    rest = [field(cls, n) for n in names if n not in placed]
    if rest:
        out.append((OTHER, rest))
    return out


def field(cls, name):
    spec = cls.spec(name)
    choices = None if spec.choices is None else tuple(choice_text(c) for c in spec.choices)
    return Field(name, spec.display, spec.doc, choices)


def choice_text(value):
    """A switch's value as a file writes it: true, 1, borello."""
    return str(value).lower() if isinstance(value, bool) else str(value)


def text_of(p, name):
    """The value of `name` in the set `p` as the field shows it: a number in the display
    unit (6 significant digits; the set keeps the exact value), or a switch's text."""
    spec = p.spec(name)
    value = getattr(p, name)
    if spec.choices is not None:
        return choice_text(value)
    return number_text(from_si(value, spec.unit, spec.display))


def number_text(x):
    """Short text of a float to 6 digits, as the parameter files write it: 1e4, 0.05,
    2.5e-3, 625, inf (an exponent outside 1e-4 <= |x| < 1e4)."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x != 0 and not 1e-4 <= abs(x) < 1e4:
        mantissa, _, exponent = f"{x:.5e}".partition("e")
        mantissa = mantissa.rstrip("0").rstrip(".")
        return f"{mantissa}e{int(exponent)}"
    return f"{x:.6g}"


def value_of(cls, name, text):
    """What `text` typed in the field `name` stands for: a switch's text as it is (for
    ParamSet.replace), a number in SI (a bare number read in the display unit)."""
    spec = cls.spec(name)
    text = text.strip()
    if spec.choices is not None:
        return text
    if spec.display:
        try:
            if math.isfinite(float(text)):
                text = f"{text} {spec.display}"
        except ValueError:
            pass
    return si(name, text, spec.unit)


# pint takes milliseconds to read an amount: a slider's texts are read once each.
@functools.lru_cache(maxsize=4096)
def si(name, text, unit):
    """`text` in the SI `unit`, as the library reads it (its UnitError if it cannot).
    Infinities pass: the parameter set checks the range, where inf turns a limit off."""
    return to_si(name, text, unit, finite=False)
