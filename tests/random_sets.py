"""Random actuators and scenarios, broad but physical: EHSA and EMA, first- and
second-order valves, both valve laws, compressible or not, limits, friction, backlash,
loads up to beyond stall. Each set is built the way an engineer sizes one (a no-load
rate, a supply, a loop crossover), so that its numbers stay those of a real servo.
Used by tests/test_checks.py and benchmarks/disagreement_rule.py."""

import math

import numpy as np

from servotwin import EHSA, equivalent
from servotwin.analysis.linear import linearise
from servotwin.params import EMA


def _log(rng, lo, hi):
    return float(10 ** rng.uniform(math.log10(lo), math.log10(hi)))


def _gap_for(p, fc):
    """The GAP that puts the equivalent's crossover Krel/Cass at fc [Hz]."""
    k = equivalent(p.replace(GAP=1.0)).msd.Krel
    return 2 * math.pi * fc * equivalent(p).msd.Cass / k


def ehsa(rng):
    xsm, psr, aj = _log(rng, 1e-4, 1e-3), rng.uniform(70e5, 350e5), _log(rng, 5e-4, 5e-3)
    xjm = rng.uniform(0.02, 0.1)
    p = EHSA.default().replace(
        CorM=0.01, GM=50.0 * xsm / 0.01, KSF=50.0, XSM=xsm, PSR=psr, AJ=aj,
        MJ=_log(rng, 20, 500), CJ=_log(rng, 10, 5000), XJM=xjm,
        GQ=_log(rng, 0.05, 0.5) * aj / xsm, GP=psr / xsm * _log(rng, 1, 50),
        valve_law=str(rng.choice(["linear", "orifice"])))
    if rng.random() < 0.5:
        p = p.replace(valve_order=1, TSV=1 / (2 * math.pi * _log(rng, 30, 1000)))
    else:
        p = p.replace(valve_order=2, WSV=2 * math.pi * _log(rng, 40, 1000),
                      ZSV=rng.uniform(0.4, 1.0))
    if rng.random() < 0.5:
        p = p.replace(compressible=True, BE=rng.uniform(0.8e9, 1.8e9),
                      VJ=aj * xjm * rng.uniform(0.6, 2.0))
    if rng.random() < 0.3:
        p = p.replace(CLK=_log(rng, 1e-13, 1e-11))
    p = p.replace(GAP=_gap_for(p, _log(rng, 1, 30)))
    if rng.random() < 0.3:
        p = p.replace(Kaer=rng.uniform(0, 0.3) * equivalent(p).msd.Krel)
    if rng.random() < 0.3:
        fs = rng.uniform(0, 0.05) * aj * psr
        p = p.replace(FSJ=fs, FDJ=0.8 * fs)
    return p, aj * psr


def ema(rng):
    gm = _log(rng, 0.1, 2.0)
    p = EMA.default().replace(
        GM=gm, KE=gm, R=_log(rng, 0.2, 3.0), L=_log(rng, 1e-5, 1e-2), JM=_log(rng, 5e-5, 1e-3),
        TG=_log(rng, 2e-4, 3e-3), MJ=_log(rng, 20, 300), CJ=_log(rng, 10, 2000),
        VSAT=rng.uniform(28, 540), ISAT=_log(rng, 5, 150), XJM=rng.uniform(0.02, 0.1))
    if rng.random() < 0.3:
        p = p.replace(KI=_log(rng, 0.5, 50))
    if rng.random() < 0.3:
        p = p.replace(KT=_log(rng, 1e6, 1e8), BL=0.0 if rng.random() < 0.5
                      else _log(rng, 1e-5, 2e-4))
    p = p.replace(GAP=_gap_for(p, _log(rng, 1, 30)))
    if rng.random() < 0.3:
        p = p.replace(Kaer=rng.uniform(0, 0.3) * equivalent(p).msd.Krel)
    if rng.random() < 0.3:
        fs = rng.uniform(0, 0.05) * p.GM * p.ISAT / p.TG
        p = p.replace(FSJ=fs, FDJ=0.8 * fs)
    return p, p.GM * p.ISAT / p.TG


def stable(p):
    """Whether the loop of `p`, linearised about rest, is stable (a drawn crossover can
    be beyond what the valve or coil lag allows: no engineer flies that servo)."""
    return bool(np.max(np.linalg.eigvals(linearise(p).A).real) < 0)


def case(rng):
    """(params, command, load, t_end): a random actuator with a stable loop on a random
    step or ramp, with or without a load step, run for eight of its crossover time
    constants."""
    while True:
        p, stall = (ehsa if rng.random() < 0.5 else ema)(rng)
        if stable(p):
            break
    sign = 1.0 if rng.random() < 0.5 else -1.0
    if rng.random() < 0.25:
        command = f"ramp:{sign * p.XJM * _log(rng, 0.1, 10):.6g}"
    else:
        command = f"step:{sign * p.XJM * _log(rng, 1e-4, 0.3):.6g}"
    load = None if rng.random() < 0.6 else f"step:{rng.uniform(-1.2, 1.2) * stall:.6g}"
    m = equivalent(p).msd
    t_end = float(min(max(8 * m.Cass / m.Krel, 0.02), 1.0))
    return p, command, load, t_end
