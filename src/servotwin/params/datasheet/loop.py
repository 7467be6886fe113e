"""The position loop of a datasheet-built set: not on any component's datasheet.

An optional [loop] table gives it: `GAP` (and GAD, GAS) directly, or `bandwidth`, the
loop crossover Krel/Cass of the equivalent (paper eqs. 4-10) from which GAP follows.
Without either, the crossover is sized from the actuator itself, the least of:

  - a tenth of the fastest lag's corner (the servovalve's WSV or 1/TSV; the winding's
    (R+KI)/L), so that the lag costs the loop about 6 degrees of phase at crossover;
  - Cass/(1.96*M), which keeps the equivalent's damping ratio at 0.7 or more;
  - for a compressible EHSA, half the hydraulic stability limit Kc/C + CJ/MJ (Routh on
    the third-order loop of piston, chamber capacity C = VJ/(2*BE) and null flow-pressure
    coefficient Kc = GQ/GP): a gain margin of 2.
"""

import math

from ...errors import ParameterError
from .sheet import Entry

SCHEMA = {
    "ehsa": {
        "bandwidth": Entry(("Hz", "rad/s"), '"5 Hz"', required=False),
        "GAP": Entry(("A/m",), '"865 mA/m"', required=False),
        "GAD": Entry(("A*s/m",), '"0 mA*s/m"', required=False, zero_ok=True),
        "GAS": Entry(("A*s/m",), '"0 mA*s/m"', required=False, zero_ok=True),
        "current_limit": Entry(("A",), '"10 mA"', required=False),
    },
    "ema": {
        "bandwidth": Entry(("Hz", "rad/s"), '"5 Hz"', required=False),
        "GAP": Entry(("V/m",), '"60 V/mm"', required=False),
        "GAD": Entry(("V*s/m",), '"0 V*s/m"', required=False, zero_ok=True),
        "GAS": Entry(("V*s/m",), '"0 V*s/m"', required=False, zero_ok=True),
        "KI": Entry(("V/A",), '"0 V/A"', required=False, zero_ok=True),
    },
}
LAG_SHARE = 0.1  # crossover per lag corner
MIN_ZETA = 0.7  # of the equivalent
GAIN_MARGIN = 2.0  # on the hydraulic stability limit


def ehsa(sheet, v, src, base):
    """GAP (and GAD, GAS, CorM) of an EHSA whose other values `v` are read."""
    current, _ = sheet.get("servovalve", "rated_current")
    v["CorM"], _ = sheet.get("loop", "current_limit", current)
    src["CorM"] = ("loop: " + sheet.text("loop", "current_limit")
                   if sheet.has("loop", "current_limit") else
                   "servovalve: " + sheet.text("servovalve", "rated_current"))
    _derivative_gains(sheet, v, src)
    gain = v["GM"] / base.KSF * v["GP"] * v["AJ"]  # piston force per ampere [N/A]
    cass = v["CJ"] + v["GP"] / v["GQ"] * v["AJ"] ** 2 + v["GAS"] * gain
    corner = v["WSV"] if v["valve_order"] == 2 else 1.0 / v["TSV"]
    limits = {"a tenth of the valve corner": LAG_SHARE * corner,
              "equivalent damping ratio >= 0.7": cass / (4 * MIN_ZETA**2 * v["MJ"])}
    if v["compressible"]:
        capacity = v["VJ"] / (2.0 * v["BE"])
        limits["half the hydraulic stability limit Kc/C + CJ/MJ"] = (
            (v["GQ"] / v["GP"] / capacity + v["CJ"] / v["MJ"]) / GAIN_MARGIN)
    _gap(sheet, v, src, gain, cass, limits)


def ema(sheet, v, src):
    """GAP (and GAD, GAS, KI) of an EMA whose other values `v` are read."""
    _derivative_gains(sheet, v, src)
    v["KI"], _ = sheet.get("loop", "KI", 0.0)
    src["KI"] = ("loop: " + sheet.text("loop", "KI") if sheet.has("loop", "KI") else
                 "no [loop] KI: a voltage drive")
    tg2 = v["TG"] ** 2
    gain = v["GM"] / (v["R"] * v["TG"])  # surface force per volt of demand [N/V]
    cass = (v["CJ"] + v["CM"] / tg2 + v["GM"] * v["KE"] / ((v["R"] + v["KI"]) * tg2)
            + v["GAS"] * gain)
    mass = v["MJ"] + v["JM"] / tg2
    limits = {"equivalent damping ratio >= 0.7": cass / (4 * MIN_ZETA**2 * mass)}
    if v["L"] > 0:
        limits["a tenth of the winding corner (R+KI)/L"] = (
            LAG_SHARE * (v["R"] + v["KI"]) / v["L"])
    _gap(sheet, v, src, gain, cass, limits)


def _derivative_gains(sheet, v, src):
    for name in ("GAD", "GAS"):
        v[name], _ = sheet.get("loop", name, 0.0)
        src[name] = ("loop: " + sheet.text("loop", name) if sheet.has("loop", name) else
                     "no [loop] entry: 0")


def _gap(sheet, v, src, gain, cass, limits):
    """GAP from [loop] GAP, [loop] bandwidth or the least of `limits` (crossovers, rad/s)."""
    if sheet.has("loop", "GAP") and sheet.has("loop", "bandwidth"):
        raise ParameterError(f"{sheet.name}: loop.GAP and loop.bandwidth both given; they "
                             "contradict (GAP sets the bandwidth): give one")
    if sheet.has("loop", "GAP"):
        v["GAP"], _ = sheet.get("loop", "GAP")
        src["GAP"] = "loop: " + sheet.text("loop", "GAP")
        return
    if sheet.has("loop", "bandwidth"):
        value, unit = sheet.get("loop", "bandwidth")
        wc = 2.0 * math.pi * value if unit == "Hz" else value
        why = f"loop: {sheet.text('loop', 'bandwidth')}"
    else:
        reason = min(limits, key=limits.get)
        wc = limits[reason]
        why = (f"no [loop] GAP or bandwidth: sized from the actuator by {reason}, the "
               "least of " + ", ".join(f"{k} ({x:.4g} rad/s)" for k, x in limits.items()))
    # Three digits: the loop is a choice, not a datasheet value, and reads as one.
    v["GAP"] = float(f"{wc * cass / gain:.3g}")
    src["GAP"] = (f"a crossover Krel/Cass of {wc:.4g} rad/s ({wc / (2 * math.pi):.3g} Hz), "
                  f"GAP to 3 digits; {why}")
