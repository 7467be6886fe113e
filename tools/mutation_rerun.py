"""Run the survivors of a finished cosmic-ray session again, on the tests as they are now
(tools/mutation.sh --survivors): after new tests are written, only the mutants that
survived need another run. Each survivor's result in the session is replaced, so
mutation_summary.py then gives the kill rate with the new tests.

    python tools/mutation_rerun.py SESSION.sqlite CONFIG.toml

Run from the tree the session mutates (module paths are relative to it).
"""

import sys

from cosmic_ray.config import load_config
from cosmic_ray.mutating import mutate_and_test
from cosmic_ray.work_db import use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome


def main(session, config_path):
    config = load_config(config_path)
    with use_db(session) as db:
        survivors = [(item, result) for item, result in db.completed_work_items
                     if result.worker_outcome == WorkerOutcome.NORMAL
                     and result.test_outcome != TestOutcome.KILLED]
        for k, (item, _) in enumerate(survivors, 1):
            result = mutate_and_test(item.mutations, config.test_command, config.timeout)
            db.set_result(item.job_id, result)
            m = item.mutations[0]
            outcome = result.test_outcome or result.worker_outcome
            print(f"{k}/{len(survivors)} {m.module_path}:{m.start_pos[0]} {m.operator_name} "
                  f"({m.occurrence}): {outcome.value}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
