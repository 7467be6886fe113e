"""benchmarks/run.py --against SRC: this servotwin and another (e.g. the previous main's
numba kernels), the same sections of run.py in new processes, alternately, for a few
rounds; each figure is the median of its rounds. Alternating keeps both codes under the
same load on a shared machine; a time ratio to a peer (scipy, python-control) is taken
within each process, against the peer's time measured beside it, and also against the
peer's best over all rounds of both codes (POOLED).

    python benchmarks/run.py --against /path/to/main/src --against-python /venv/bin/python
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

WORSE = 0.10  # a ratio more than 10 % below main's, or a time 10 % above, is flagged

# The ratios to a peer, each also against the peer's best time over every round of both
# codes (`*_pooled_peer`): the peer is the same code in both (same Python, numpy, scipy,
# python-control), so its best anywhere is its speed, and a pooled ratio changes only
# with our time. Within one process a peer's best of 3 calls of 5-50 ms moves by up to
# 1.8x with the load (LSODA 5.0 ms in our processes, 9.1 ms in main's, in one run).
# (section, ratio, the peer's time, our time), as paths into a section's figures.
POOLED = (
    ("msd_single", "ratio_lsim_kernel", ("lsim_s",), ("ours_kernel_s",)),
    ("msd_single", "ratio_lsim_simulate", ("lsim_s",), ("ours_simulate_s",)),
    ("msd_single", "ratio_forced_response_kernel", ("forced_response_s",), ("ours_kernel_s",)),
    ("msd_single", "ratio_forced_response_simulate", ("forced_response_s",),
     ("ours_simulate_s",)),
    ("ehsa_matched", "ratio_fastest_solve_ivp", ("fastest_solve_ivp", "s"), ("ours", "s")),
    ("ehsa_matched", "ratio_fastest_solve_ivp_kernel", ("fastest_solve_ivp", "s"),
     ("ours", "kernel_s")),
    ("ehsa_matched", "ratio_input_output_response", ("input_output_response", "s"),
     ("ours", "s")),
    ("ehsa_matched", "ratio_input_output_response_kernel", ("input_output_response", "s"),
     ("ours", "kernel_s")),
)


def compare(script, args, sections):
    codes = {"ours": (sys.executable, dict(os.environ)),
             "main": (args.against_python, {**os.environ, "PYTHONPATH": args.against})}
    rounds = {"ours": [], "main": []}
    for r in range(args.rounds):
        order = ("ours", "main") if r % 2 == 0 else ("main", "ours")
        for code in order:
            rounds[code].append(_one(script, args, sections, *codes[code]))
            machine = rounds[code][-1]["machine"]
            print(f"[round {r + 1} {code}: {machine['utc']} UTC, load average "
                  f"{machine['load_average_before'][0]:.1f} -> "
                  f"{machine['load_average_after'][0]:.1f}]", file=sys.stderr)
    medians = {code: _median(rounds[code]) for code in rounds}
    _pool(rounds, medians)
    for code, out in (("ours", args.out), ("main", args.against_out)):
        medians[code]["rounds"] = [{"machine": r["machine"], "versions": r["versions"]}
                                   for r in rounds[code]]
        with open(out, "w") as fh:
            json.dump(medians[code], fh, indent=2)
            fh.write("\n")
    print(_table(medians["main"], medians["ours"], sections, args.rounds))


def _get(tree, path):
    for key in path:
        tree = tree.get(key) if isinstance(tree, dict) else None
    return tree


def _pool(rounds, medians):
    """Each POOLED ratio against the peer's best time over all rounds of both codes."""
    for section, ratio, peer, ours in POOLED:
        times = [_get(r, (section, *peer)) for runs in rounds.values() for r in runs]
        times = [t for t in times if isinstance(t, (int, float))]
        for code in medians:
            mine = _get(medians[code], (section, *ours))
            if times and mine and section in medians[code]:
                medians[code][section][f"{ratio}_pooled_peer"] = min(times) / mine


def _one(script, args, sections, python, env):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "results.json")
        command = [python, script, "--sections", ",".join(sections), "--out", out,
                   "--repeat", str(args.repeat)] + (["--quick"] if args.quick else [])
        subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL)
        with open(out) as fh:
            return json.load(fh)


def _median(runs):
    """The runs' common structure, each number the median of its values."""
    first = runs[0]
    if isinstance(first, dict):
        return {k: _median([r[k] for r in runs]) for k in first if all(k in r for r in runs)}
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in runs)
    return statistics.median(runs) if numbers and not isinstance(first, list) else first


def _leaves(tree, path=()):
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(tree, (int, float)) and not isinstance(tree, bool):
        yield path, tree


def _kind(section, path):
    """'time' (ours, lower is better), 'rate' (higher is better: a ratio to a peer, a
    throughput), 'peer' (a peer's time: the same code in both, never flagged) or None
    (not a performance figure)."""
    key = path[-1]
    if key.startswith("ratio") or key.endswith("per_s"):
        return "rate"
    if not (key.endswith("_s") or key == "s"):
        return None
    ours = section not in ("msd_single", "ehsa_matched") or any(
        p.startswith(("ours", "one_second")) for p in path)
    return "time" if ours else "peer"


def _table(main, ours, sections, rounds):
    lines = [f"Side by side, median of {rounds} rounds (main = --against):",
             f"  {'figure':<62} {'main':>11} {'ours':>11}  ours vs main"]
    flagged = []
    for section in sections:
        ours_leaves = dict(_leaves(ours.get(section, {})))
        for path, theirs in _leaves(main.get(section, {})):
            kind = _kind(section, path)
            if kind is None or path not in ours_leaves:
                continue
            mine = ours_leaves[path]
            if kind in ("time", "peer"):
                change = f"{theirs / mine:.2f}x faster" if mine else ""
                worse = kind == "time" and mine > theirs * (1 + WORSE)
                change += " (peer)" if kind == "peer" else ""
            else:
                change = f"{(mine / theirs - 1) * 100:+.0f} %" if theirs else ""
                worse = mine < theirs * (1 - WORSE)
            name = ".".join((section,) + path)
            lines.append(f"  {name:<62} {_fmt(theirs, kind):>11} {_fmt(mine, kind):>11}  "
                         f"{change}{'  WORSE' if worse else ''}")
            if worse:
                flagged.append(name)
    lines.append(f"Worse than main by more than {WORSE:.0%}: "
                 + (", ".join(flagged) if flagged else "none"))
    lines.append(f"(written {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC)")
    return "\n".join(lines)


def _fmt(value, kind):
    return f"{value * 1e3:.4g} ms" if kind in ("time", "peer") else f"{value:.4g}"
