"""Keep a random sample of a cosmic-ray session's pending mutants (tools/mutation.sh).

    python tools/mutation_sample.py SESSION.sqlite N [SEED]

Marks all but N of the pending mutants as skipped ("not sampled"), chosen by a seeded
draw over the mutants sorted by place and operator, so one seed picks the same sample
from the same source. A sample's kill rate estimates the module's: with n mutants run
and a rate p, its standard error is sqrt(p (1 - p) / n) (mutation_summary.py prints it).
"""

import random
import sys

from cosmic_ray.work_db import use_db
from cosmic_ray.work_item import WorkerOutcome, WorkResult


def _place(item):
    m = item.mutations[0]
    return (str(m.module_path), tuple(m.start_pos), m.operator_name, m.occurrence)


def main(session, size, seed=17):
    with use_db(session) as db:
        pending = sorted(db.pending_work_items, key=_place)
        if len(pending) <= size:
            return
        keep = {item.job_id for item in random.Random(seed).sample(pending, size)}
        for item in pending:
            if item.job_id not in keep:
                db.set_result(item.job_id, WorkResult(output="not sampled",
                                                      worker_outcome=WorkerOutcome.SKIPPED))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), *(int(a) for a in sys.argv[3:4]))
