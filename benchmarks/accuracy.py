"""The accuracy figures the tests bound, measured: how close each model comes to its
independent check. Run: python benchmarks/accuracy.py  (writes benchmarks/accuracy.json)

- MSD (exact stepping) against the closed-form second-order solution, at several dt;
- each full model at its default dt against the adaptive reference (solve_ivp DOP853,
  rtol 1e-10) on the paper's four cases;
- each full model in ideal mode against its equivalent MSD on the four cases;
- each default full model against its equivalent (the paper's agreement).
Errors are max|difference| / max|reference|.
"""

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))  # the closed-form solutions live with the tests

import servotwin as st
from analytic import ramp_y, step_force, step_y
from servotwin.analysis import paper
from servotwin.reference import ehsa as ehsa_reference
from servotwin.reference import ema as ema_reference

REFERENCES = {"ehsa": ehsa_reference, "ema": ema_reference}


def error(x, exact):
    return float(np.max(np.abs(x - exact)) / np.max(np.abs(exact)))


def msd_errors():
    p = st.MSD()
    out = {}
    for dt in (1e-6, 1e-5, 1e-4, 1e-3):
        r1 = st.simulate(p, st.step(9e-4), t_end=0.05, dt=dt)
        r2 = st.simulate(p, st.ramp(0.1), t_end=0.05, dt=dt)
        r3 = st.simulate(p, None, st.step(8e3), t_end=0.05, dt=dt)
        out[f"{dt:g}"] = max(error(r1["x"], step_y(p, 9e-4, r1.t)),
                             error(r2["x"], ramp_y(p, 0.1, r2.t)),
                             error(r3["x"], step_force(p, -8e3, r3.t)))
    return out


def reference_errors(model):
    out = {}
    for case in paper.cases():
        p = case.params(model)
        r = st.simulate(p, case.command, case.load, case.t_end)
        _, xj, _ = REFERENCES[model].solve(p, case.command, case.load, r.t[::10],
                                                   case.t_end, rtol=1e-10)
        out[case.name] = error(r["XJ"][::10], xj)
    return out


def ideal_errors(model):
    out = {}
    for case in paper.cases():
        cmp = st.compare(case.params(model).ideal(), case.command, case.load, case.t_end)
        out[case.name] = error(cmp.full.position, cmp.equivalent.position)
    return out


def agreement(model):
    return {case.name: case.run(model).max_rel_diff for case in paper.cases()}


def main():
    results = {"msd_vs_closed_form_by_dt": msd_errors()}
    for model in ("ehsa", "ema"):
        results[f"{model}_vs_reference"] = reference_errors(model)
        results[f"{model}_ideal_vs_msd"] = ideal_errors(model)
        results[f"{model}_vs_equivalent"] = agreement(model)
    for name, values in results.items():
        print(f"{name:28} " + "  ".join(f"{k} {v:.2e}" for k, v in values.items()))
    (HERE / "accuracy.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
