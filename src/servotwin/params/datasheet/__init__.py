"""Parameter sets from datasheets (EHSA: servovalve and cylinder; EMA: motor, drive and
screw).

    p = st.EHSA.from_datasheet("sheet.toml")       # or a dict of tables
    servotwin params ehsa --datasheet sheet.toml   # the whole parameter file, sources named

A datasheet is TOML, a table per component: [servovalve] and [cylinder] for the EHSA;
[motor], [drive], [transmission] and [load] for the EMA; an optional [loop] for either
(see loop.py for the position loop chosen when it is absent). Amounts carry their units
as engineers write them ("38 L/min", "3000 psi", "5 mm/rev", "40 V/krpm", "100 Hz");
only ratios (a damping ratio, a gear ratio) are bare numbers. A missing, unknown or
contradictory entry is one ParameterError naming it. `example(model)` is the path of a
datasheet shipped with servotwin (the aileron actuators of the examples).
"""

import dataclasses
import re
from importlib import resources

from ...errors import ParameterError
from ..effect import inactive
from . import ehsa, ema
from .sheet import Sheet

BUILDERS = {"ehsa": ehsa, "ema": ema}
EXAMPLES = {"ehsa": "aileron_ehsa_datasheet.toml", "ema": "aileron_ema_datasheet.toml"}


def from_datasheet(cls, source):
    """The parameter set (of `cls`, EHSA or EMA) that the datasheet `source` gives."""
    return build(cls, source)[0]


def build(cls, source):
    """(parameter set, {name: where its value came from}, the datasheet's name)."""
    module = BUILDERS.get(cls.MODEL)
    if module is None:
        raise ParameterError(f"datasheet: the {cls.MODEL} model is not built from "
                             f"datasheets; use one of {', '.join(BUILDERS)}")
    sheet = Sheet.load(source, module.SCHEMA)
    base = cls.default()
    try:
        values, sources = module.build(sheet, base)
    except ArithmeticError as exc:  # e.g. a spool travel so small that GM/KSF is 0
        raise ParameterError(f"{sheet.name}: its amounts give no finite parameter set "
                             f"({exc}); look for a value off by orders of magnitude") from None
    try:
        # SI values computed here, not typed by the user: no bare-number hints.
        p = dataclasses.replace(base, **values)
    except ParameterError as exc:
        named = [f"{n} from {s}" for n, s in sources.items()
                 if re.search(rf"\b{re.escape(n)}\b", str(exc))]
        raise ParameterError(f"{sheet.name}: {exc}" + (f" ({'; '.join(named)})" if named
                                                       else "")) from None
    for name in p.names():
        if name not in sources:
            rule = inactive(p, name)
            sources[name] = "servotwin default, not on a datasheet" + (
                f"; no effect {rule.why}" if rule else "")
    return p, sources, sheet.name


def to_toml(cls, source):
    """The parameter file of the datasheet `source`: every parameter with its unit and,
    in a comment above it, the datasheet entries it came from."""
    p, sources, name = build(cls, source)
    built = f"built from {name}; above each value, the entries it came from."
    header = (built,
              "The position loop (GAP) is not on a datasheet: [loop] GAP or bandwidth sets it.",
              f"Read it back with {cls.__name__}.read(FILE), or --params FILE.")
    return p.to_toml(sources=sources, header=header)


def example(model):
    """The path of the example datasheet of `model` shipped with servotwin."""
    if model not in EXAMPLES:
        raise ParameterError(f"model {model!r}: no example datasheet; use one of "
                             f"{', '.join(EXAMPLES)}")
    return resources.files("servotwin") / "data" / EXAMPLES[model]
