"""The kill rate of a cosmic-ray session, and its survivors (tools/mutation.sh).

    python tools/mutation_summary.py SESSION.sqlite [--survivors]

cr-rate counts the mutants the filters skipped as survivors; this counts only the
mutants that ran. A mutant that times out counts as killed (cosmic-ray's rule: the
tests did not pass). --survivors lists each survivor as module:line operator
(occurrence), the form docs/mutation.md keeps them in, then its diff.
"""

import json
import math
import subprocess
import sys


def results(session):
    dump = subprocess.run(["cosmic-ray", "dump", session], check=True, capture_output=True,
                          text=True).stdout
    for line in dump.splitlines():
        item, result = json.loads(line)
        yield item["mutations"][0], result or {}


def main(session, survivors=False):
    ran = killed = pending = 0
    left = []
    for mutation, result in results(session):
        if result.get("worker_outcome") == "skipped":
            continue
        if not result:
            pending += 1
            continue
        ran += 1
        if result["test_outcome"] == "killed":
            killed += 1
        else:
            left.append((mutation, result))
    rate = killed / ran if ran else float("nan")
    error = math.sqrt(rate * (1.0 - rate) / ran) if ran else float("nan")
    print(f"{ran} mutants run, {killed} killed, {len(left)} survived, {pending} pending: "
          f"kill rate {100 * rate:.1f} % (standard error of a sample {100 * error:.1f} %)")
    if survivors:
        for mutation, result in sorted(left, key=lambda m: m[0]["start_pos"]):
            print(f"\n{mutation['module_path']}:{mutation['start_pos'][0]} "
                  f"{mutation['operator_name']} ({mutation['occurrence']}) "
                  f"[{result['test_outcome']}]")
            print(result.get("diff") or "")


if __name__ == "__main__":
    main(sys.argv[1], "--survivors" in sys.argv[2:])
