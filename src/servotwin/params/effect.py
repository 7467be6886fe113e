"""Which parameters act in a parameter set's configuration.

A second-order valve reads WSV and ZSV, not TSV; an incompressible fluid has no bulk
modulus BE or chamber volume VJ; Borello's friction algorithm has no stick band DV; a rigid
transmission no contact damping CT. Such a parameter has no effect: varying it in a batch,
sweep or validity map would run the same model many times and show a flat line, so it is
refused there; setting it (ParamSet.replace, --set, a parameter file) to a value other
than its default gets an IneffectiveParameterWarning.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ParameterError


class IneffectiveParameterWarning(UserWarning):
    """A parameter set to a value that the chosen configuration does not use."""


@dataclass(frozen=True)
class Rule:
    """`name` has no effect when `holds(p)`; the rule reads the parameters `depends`."""

    depends: tuple
    holds: Callable
    why: str
    instead: str


def _no_friction(p):
    return p.FSJ == 0 and p.FDJ == 0


_NO_FRICTION = Rule(("FSJ", "FDJ"), _no_friction, "with no friction (FSJ = FDJ = 0)",
                    "set FSJ, FDJ first")
_FRICTION = {
    "DV": (Rule(("friction",), lambda p: p.friction == "borello",
                "with friction = 'borello' (DV is the band of Karnopp's law)",
                "use friction = 'karnopp' to vary it"), _NO_FRICTION),
    "friction": (_NO_FRICTION,),
}
_FIRST = Rule(("valve_order",), lambda p: p.valve_order == 1,
              "with valve_order = 1 (a first-order valve reads TSV)", "vary TSV instead")
_COMPRESSIBLE = Rule(("compressible",), lambda p: not p.compressible,
                     "with compressible = false (no hydraulic capacity)",
                     "set compressible = true to vary it")

RULES = {
    "ehsa": {
        "TSV": (Rule(("valve_order",), lambda p: p.valve_order == 2,
                     "with valve_order = 2 (a second-order valve reads WSV, ZSV)",
                     "vary WSV or ZSV instead"),),
        "WSV": (_FIRST,),
        "ZSV": (_FIRST, Rule(("WSV",), lambda p: math.isinf(p.WSV),
                             "with WSV = inf (an instant valve)", "set a finite WSV first")),
        "BE": (_COMPRESSIBLE,),
        "VJ": (_COMPRESSIBLE,),
        **_FRICTION,
    },
    "ema": {
        "CT": (Rule(("KT",), lambda p: math.isinf(p.KT),
                    "with a rigid transmission (KT = inf)", "set a finite KT first"),),
        **_FRICTION,
    },
}


def inactive(p, name, varied=()):
    """The rule by which `name` has no effect on the set `p`, or None. A rule reading a
    parameter in `varied` does not apply: that parameter may make `name` act in some runs."""
    for rule in RULES.get(p.MODEL, {}).get(name, ()):
        if not set(rule.depends) & set(varied) and rule.holds(p):
            return rule
    return None


def refuse_inactive(p, names, where):
    """ParameterError for the first of `names` (varied together) that has no effect on `p`."""
    for name in names:
        rule = inactive(p, name, names)
        if rule is not None:
            raise ParameterError(f"{where} {name}: {name} has no effect {rule.why}, so every "
                                 f"run would be the same; {rule.instead}")
