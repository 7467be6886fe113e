"""The equivalence's validity checks in words, as the page lists them.

Each check of `Equivalent.checks` (equivalence.py) becomes one row: its value in a unit
a reader knows, a verdict (True: the equivalent holds on this point; False: it may not;
None: a fact, not a test) and a sentence that says what the number means for this run.
The limits the full run reached follow, one row each. The library's own notes (what
`servotwin compare` prints as `note:` lines) are kept word for word beside them.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..equivalence.derive import LAG_LIMIT, RULES, STIFFNESS_LIMIT, crossover
from ..params import EHSA

DECADE = 10.0  # a mode a decade above the crossover leaves the loop alone


@dataclass(frozen=True)
class Check:
    name: str
    value: str
    ok: bool | None
    words: str


def rows(cmp):
    """The check rows of the Comparison `cmp`, then one row per limit the full run
    reached."""
    eq, p = cmp.eq, cmp.full.params
    wc = crossover(eq.msd)
    out = []
    for name, value in eq.checks.items():
        maker = MAKERS.get(name, _plain)
        out.append(maker(name, value, cmp, p, wc))
    for name, share in cmp.full.limits.items():
        if share > 0:
            out.append(Check(f"limit: {name}", f"{share:.1%} of the steps", False,
                             f"the full model held at its {name} limit; the equivalent, "
                             "which has no limits, does not follow it there"))
    return out


def notes(cmp):
    """The library's notes on this run, as `servotwin compare` prints them."""
    return [*cmp.eq.notes, *cmp.limit_notes()]


def _lag(name, value, cmp, p, wc):
    lag_name = RULES[type(p)](p)[2]
    kind = "servovalve" if isinstance(p, EHSA) else "electrical"
    return Check(name, f"{lag_name} = {_time(value)}", None,
                 f"the {kind} lag, which the equivalent leaves out")


def _lag_x_crossover(name, value, cmp, p, wc):
    head = f"lag × crossover Krel/Cass ({wc:.4g} rad/s)"
    if value <= LAG_LIMIT:
        return Check(name, f"{value:.3g}", True,
                     f"{head} ≤ {LAG_LIMIT:g}: the lag is small against the loop; the "
                     "equivalent follows a step within about 1 %")
    return Check(name, f"{value:.3g}", False,
                 f"{head} > {LAG_LIMIT:g}: the equivalent, which has no lag, may miss a "
                 "step response by more than 1 %")


def _stiffness(name, value, cmp, p, wc):
    if math.isinf(value):
        return Check(name, "inf", False, "Krel = 0: the loop does not hold the surface")
    residual = value / (1.0 + value)
    words = f"the servo leaves a residual error of {residual:.2%} of the command"
    if value <= STIFFNESS_LIMIT:
        return Check(name, f"{value:.3g}", True,
                     f"≤ {STIFFNESS_LIMIT:g}: Kass ≪ Krel as paper §1 asks; {words}")
    return Check(name, f"{value:.3g}", False,
                 f"> {STIFFNESS_LIMIT:g}: {words} (paper §1 asks Kass ≪ Krel)")


def _linear_step(name, value, cmp, p, wc):
    limits = "CorM, XSM" if isinstance(p, EHSA) else "VSAT, ISAT"
    error = cmp.equivalent.channels["y"] - cmp.equivalent.position
    peak = float(np.max(np.abs(error)))
    head = (f"the largest position error the controller passes without reaching a "
            f"limit ({limits}); the equivalent's error peaks at {_mm(peak)}")
    if peak <= value:
        return Check(name, _mm(value), True, f"{head}: within it")
    return Check(name, _mm(value), False,
                 f"{head}: beyond it, so the full model saturates where the equivalent "
                 "keeps growing linearly")


def _rate_limit(name, value, cmp, p, wc):
    peak = float(np.max(np.abs(cmp.equivalent.channels["v"])))
    head = (f"the unloaded surface's largest rate; the equivalent moves at up to "
            f"{peak * 1e3:.4g} mm/s")
    if peak <= value:
        return Check(name, f"{value * 1e3:.4g} mm/s", True, f"{head}: within it")
    return Check(name, f"{value * 1e3:.4g} mm/s", False,
                 f"{head}: beyond it, so the full model is rate-limited there")


def _mode(what):
    def make(name, value, cmp, p, wc):
        head = f"the {what} natural frequency against the crossover {wc:.4g} rad/s"
        if value >= DECADE * wc:
            return Check(name, f"{value:.4g} rad/s", True,
                         f"{head}: a decade or more above it, it leaves the loop alone")
        return Check(name, f"{value:.4g} rad/s", False,
                     f"{head}: within a decade of it, so it shapes a response of which "
                     "the equivalent knows nothing")
    return make


def _plain(name, value, cmp, p, wc):
    return Check(name, f"{value:.4g}", None, "")


MAKERS = {"lag": _lag, "lag_x_crossover": _lag_x_crossover, "Kass_over_Krel": _stiffness,
          "linear_step": _linear_step, "rate_limit": _rate_limit,
          "hydraulic_wn": _mode("hydraulic"), "transmission_wn": _mode("transmission")}


def _time(s):
    return f"{s * 1e6:.4g} µs" if s < 1e-3 else f"{s * 1e3:.4g} ms"


def _mm(m):
    return "inf" if math.isinf(m) else f"{m * 1e3:.4g} mm"
