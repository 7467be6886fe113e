"""The disagreement rule on random actuators: wherever compare finds more than 5 %
between a full model and its equivalent, at least one equivalence check names a cause.

    python benchmarks/disagreement_rule.py [--n 500] [--seed 0] [--json out.json]

Draws --n random parameter sets and scenarios (tests/random_sets.py: EHSA and EMA,
both valve orders and laws, compressible or not, limits, friction, backlash, loads up
to beyond stall), runs servotwin.analysis.compare on each and prints how many exceeded 5 %, how
many of those had a flagged check (and which), and every set that broke the rule.
"""

import argparse
import collections
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from tqdm import tqdm

import random_sets
from servotwin import compare
from servotwin.analysis.linear import accurate_dt
from servotwin.errors import ServotwinError

RULE = 0.05


def one(rng):
    p, command, load, t_end = random_sets.case(rng)
    cmp = compare(p, command, load, t_end=t_end, dt=accurate_dt(p))
    causes = [c for c in cmp.causes() if c.flagged]
    return {"model": p.MODEL, "law": getattr(p, "valve_law", "-"),
            "compressible": getattr(p, "compressible", False), "command": command,
            "load": load, "t_end": t_end, "max_rel_diff": cmp.max_rel_diff,
            "causes": [c.name for c in causes], "params": p.to_toml()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="write every case here")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    rows, refused = [], 0
    start = time.perf_counter()
    for _ in tqdm(range(args.n), file=sys.stderr, disable=not sys.stderr.isatty()):
        try:
            rows.append(one(rng))
        except ServotwinError as exc:
            refused += 1
            print(f"refused: {exc}", file=sys.stderr)
    seconds = time.perf_counter() - start
    over = [r for r in rows if r["max_rel_diff"] > RULE]
    broken = [r for r in over if not r["causes"]]
    kinds = collections.Counter((r["model"], r["law"], r["compressible"]) for r in rows)
    named = collections.Counter(name for r in over for name in r["causes"])
    print(f"{len(rows)} sets in {seconds:.0f} s ({refused} refused by servotwin, each named above)")
    for (model, law, comp), count in sorted(kinds.items()):
        print(f"  {model:4} law {law:7} compressible {comp!s:5}: {count}")
    print(f"{len(over)} exceeded {RULE:.0%}; {len(over) - len(broken)} of them had a named "
          f"cause; {len(broken)} broke the rule")
    print("causes named on those: " + ", ".join(f"{k} {v}" for k, v in named.most_common()))
    for r in broken:
        print(f"BROKEN: {r['max_rel_diff']:.3g} {r['command']} {r['load']}\n{r['params']}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
