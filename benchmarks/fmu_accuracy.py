"""The exported FMUs against st.simulate (co-simulation), the adaptive references (model
exchange of the full models, FMPy's CVode) and the MSD's exact solution (model exchange
of the equivalents), as errors relative to the peak of XJ, on the paper's actuators and
on others (hand-derived and datasheet-built, second-order valves, the orifice law, mH
coils), for FMI 2.0 and 3.0; with fmpy.validate_fmu and ldd of each FMU.

    python benchmarks/fmu_accuracy.py [--fmi 2 3] [--json benchmarks/fmu_accuracy.json]

Scenarios: the paper's four cases (their parameter changes on the paper's actuators,
set as FMU start values; on the others their command and load as they stand), a held-out
one (a -20 mm/s ramp from 0.02 s, a 2 kN load from 0.1 s, 0.2 s) and, for the
second-order valves, `spool`: a step of the command, then one back past the start, which
drive the spool onto its stops and off them both ways. Must-show: co-simulation <= 1e-9,
model exchange <= 1e-4.
"""

import argparse
import json
import os
import subprocess
import tempfile
import time
import warnings
import zipfile
from importlib import resources
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import servotwin as st
from servotwin.analysis.paper import cases
from servotwin.models import signals
from servotwin.params.effect import IneffectiveParameterWarning
from servotwin.reference import ehsa as ref_ehsa
from servotwin.reference import ema as ref_ema

INPUT = [("time", float), ("ComC", float), ("dComC", float), ("FR", float)]
REFERENCE = {"ehsa": ref_ehsa, "ema": ref_ema}
KEYS = ("cs_full", "cs_equivalent", "me_full", "me_equivalent")
# ../shared/examples/aileron.toml and aileron_ema.toml, derived by hand from datasheets
AILERON = st.EHSA.default().replace(
    GAP=0.865, CorM=0.01, KSF=50.0, GM=1.9, valve_order=2, WSV=628.0, ZSV=0.7, XSM=3.8e-4,
    GQ=2.866, GP=5.45e10, PSR=207e5, compressible=True, BE=1.5e9, VJ=150e-6, AJ=30e-4,
    MJ=150.0, CJ=50.0, XJM=0.04)
AILERON_EMA = st.EMA.default().replace(
    GAP="60 V/mm", GAD=0.0, GAS=0.0, VSAT=270.0, KI=0.0, R=1.2, L="3.5 mH", KE="40 V/krpm",
    GM=0.62, ISAT=20.0, JM="2.2 kg*cm^2", CM=2e-5, TG="1.25 mm/turn", MJ=150.0, CJ=50.0,
    Kaer=0.0, XJM=0.04)


def _sheet(cls, name):
    return cls.from_datasheet(str(resources.files("servotwin") / "data" / name))


def actuators():
    """(label, parameter set, whether the paper's cases' changes apply, the spool
    scenario's command amplitude [m] and length [s] or None): the spool scenario steps
    the command by +amp, then by -2 amp at half its length, once the spool has left its
    first stop (the reference cannot restart a hold released at a step of the command)."""
    return [
        ("paper EHSA", st.EHSA.default(), True, None),
        ("paper EMA", st.EMA.default(), True, None),
        ("paper EHSA, 3000 rad/s valve, XSM 0.2 mm",
         st.EHSA.default().replace(valve_order=2, WSV=3000.0, XSM=2e-4), True, (9e-4, 0.05)),
        ("aileron EHSA (hand; 2nd-order valve, compressible)", AILERON, False, (0.02, 0.2)),
        ("aileron EHSA, null pressure gain (lightly damped 174 Hz)",
         AILERON.replace(GP=1.634e12), False, (0.02, 0.2)),
        ("aileron EHSA, CorM 20 mA (spool driven past its travel)",
         AILERON.replace(CorM=0.02), False, (0.02, 0.2)),
        ("datasheet EHSA (2nd-order valve, orifice law, compressible)",
         _sheet(st.EHSA, "aileron_ehsa_datasheet.toml"), False, (0.02, 0.2)),
        ("aileron EMA (hand; 3.5 mH coil)", AILERON_EMA, False, None),
        ("datasheet EMA (3.5 mH coil, 20 A limit)", _sheet(st.EMA, "aileron_ema_datasheet.toml"),
         False, None),
    ]


def scenarios(paper, spool):
    """(name, parameter changes' source, command, load, t_end, breakpoints)."""
    out = []
    for case in cases():
        out.append((case.name, case.changes if paper else {}, case.command, case.load,
                    case.t_end, (0.0,)))
    out.append(("held-out", {}, st.ramp(-0.02, t0=0.02), st.step(2000.0, t0=0.1), 0.2,
                (0.0, 0.02, 0.1)))
    if spool:
        amp, T = spool
        out.append(("spool", {}, st.step(amp) + st.step(-2 * amp, t0=T / 2), None, T,
                    (0.0, T / 2)))
    return out


def table(command, load, t_end, breaks):
    """FMPy's input table: each breakpoint with its left and right limits, the end; exact
    for steps and ramps (FMPy interpolates linearly between rows)."""
    c = signals.parse(command if command is not None else signals.Zero(), "command")
    f = signals.parse(load if load is not None else signals.Zero(), "load")
    rows = []
    for t in (*breaks, t_end):
        tt = np.array([t])
        for left in ((True, False) if 0.0 < t < t_end else (t > 0.0,)):
            rows.append((t, c.value(tt, left)[0], c.rate(tt, left)[0], f.value(tt, left)[0]))
    return np.array(rows, dtype=INPUT)


def error(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def python_libraries(path):
    """The Python libraries `ldd` lists for the FMU's binary (none expected)."""
    with zipfile.ZipFile(path) as z, tempfile.NamedTemporaryFile(suffix=".so") as so:
        so.write(z.read(next(n for n in z.namelist() if n.startswith("binaries/"))))
        so.flush()
        libs = subprocess.run(["ldd", so.name], capture_output=True, text=True,
                              check=True).stdout
    return [line.split()[0] for line in libs.splitlines() if "python" in line.lower()]


def run(label, p, paper, spool, fmi, folder, references):
    fmus = {eq: st.export_fmu(p, Path(folder) / f"{p.MODEL}_{int(eq)}_{fmi}.fmu", fmi=fmi,
                              equivalent=eq) for eq in (False, True)}
    checks = {eq: {"validate_fmu": validate_fmu(str(path)),
                   "python_libraries": python_libraries(path)} for eq, path in fmus.items()}
    rows = []
    for name, changes, command, load, t_end, breaks in scenarios(paper, spool):
        changes = changes.get(p.MODEL, {}) if changes else {}
        q = p.replace(**changes) if changes else p
        u = table(command, load, t_end, breaks)
        row = {"actuator": label, "fmi": fmi, "scenario": name}
        for eq in (False, True):
            model = st.equivalent(q).msd if eq else q
            start = model.as_dict() if eq else {k: getattr(q, k) for k in changes}
            r = st.simulate(model, command, load, t_end)
            cs = simulate_fmu(str(fmus[eq]), input=u, output_interval=1e-5, stop_time=t_end,
                              output=["XJ"], start_values=start, fmi_type="CoSimulation")
            row["cs_equivalent" if eq else "cs_full"] = error(cs["XJ"], r["x" if eq else "XJ"])
        msd = st.equivalent(q).msd
        me = simulate_fmu(str(fmus[True]), input=u, output_interval=1e-4, stop_time=t_end,
                          output=["XJ"], start_values=msd.as_dict(), fmi_type="ModelExchange",
                          solver="CVode", relative_tolerance=1e-8)
        exact = st.simulate(msd, command, load, t_end)  # matrix exponential: exact
        row["me_equivalent"] = error(me["XJ"], np.interp(me["time"], exact.t, exact["x"]))
        me = simulate_fmu(str(fmus[False]), input=u, output_interval=1e-4, stop_time=t_end,
                          output=["XJ"], start_values={k: getattr(q, k) for k in changes},
                          fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8)
        key = (label, name)
        if key not in references:
            references[key] = REFERENCE[p.MODEL].solve(q, command, load, me["time"], t_end,
                                                       rtol=1e-10)[1]
        row["me_full"] = error(me["XJ"], references[key])
        rows.append(row)
        print(f"FMI {fmi} {label[:40]:40} {name:8} CS full {row['cs_full']:.1e}  CS eq "
              f"{row['cs_equivalent']:.1e}  ME {row['me_full']:.1e}  ME eq "
              f"{row['me_equivalent']:.1e}", flush=True)
    return rows, {f"{label}, {'equivalent' if eq else 'full'}, FMI {fmi}": c
                  for eq, c in checks.items()}


def markdown(rows):
    head = ("| actuator | FMI | scenario | CS full vs st.simulate | CS equivalent vs "
            "st.simulate | ME full vs reference | ME equivalent vs exact |")
    lines = [head, "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['actuator']} | {r['fmi']}.0 | {r['scenario']} | {r['cs_full']:.1e} "
                     f"| {r['cs_equivalent']:.1e} | {r['me_full']:.1e} | "
                     f"{r['me_equivalent']:.1e} |")
    return "\n".join(lines)


def summary(rows):
    """The worst error of each actuator over its scenarios and both FMI versions."""
    lines = ["| actuator | scenarios | CS full | CS equivalent | ME full | ME equivalent |",
             "|---|---|---|---|---|---|"]
    for label in dict.fromkeys(r["actuator"] for r in rows):
        mine = [r for r in rows if r["actuator"] == label]
        names = ", ".join(dict.fromkeys(r["scenario"] for r in mine))
        worst = [max(r[k] for r in mine) for k in KEYS]
        lines.append(f"| {label} | {names} | " + " | ".join(f"{w:.1e}" for w in worst) + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmi", type=int, nargs="+", choices=(2, 3), default=[2, 3])
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args()
    warnings.simplefilter("ignore", IneffectiveParameterWarning)
    start, load = time.time(), os.getloadavg()[0]
    rows, checks, references = [], {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for fmi in args.fmi:
            for label, p, paper, spool in actuators():
                r, c = run(label, p, paper, spool, fmi, tmp, references)
                rows += r
                checks.update(c)
    bad = {k: v for k, v in checks.items() if v["validate_fmu"] or v["python_libraries"]}
    worst = {k: max(r[k] for r in rows) for k in KEYS}
    print(markdown(rows))
    print()
    print(summary(rows))
    print(f"\n{len(checks)} FMUs: validate_fmu problems and Python libraries in ldd: "
          f"{bad or 'none'}")
    print(f"worst: co-simulation full {worst['cs_full']:.1e}, equivalent "
          f"{worst['cs_equivalent']:.1e} (must be <= 1e-9); model exchange "
          f"{worst['me_full']:.1e}, equivalent {worst['me_equivalent']:.1e} (must be <= "
          f"1e-4); {time.time() - start:.0f} s, load "
          f"average {load:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, "checks": checks, "worst": worst},
                                              indent=1) + "\n")


if __name__ == "__main__":
    main()
