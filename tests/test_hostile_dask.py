"""A Dask sweep past its deadline stops with one line instead of waiting for ever; an
address that answers nothing is reported."""


import numpy as np
import pytest

from servotwin import MSD, sweep
from servotwin.errors import DaskError

distributed = pytest.importorskip("distributed")


def test_a_sweep_past_its_deadline_stops_with_a_dask_error():
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        vary = {"M": np.linspace(100.0, 300.0, 20_000)}
        with pytest.raises(DaskError, match="deadline of 1 s"):
            sweep.run(MSD.default(), vary, "step:1mm", t_end=0.5, chunk=50,
                      scheduler=cluster.scheduler_address, deadline=1)
