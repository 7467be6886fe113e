"""A Dask sweep whose workers are killed stops with one line instead of waiting for
ever; an address that answers nothing is reported."""

import subprocess
import sys
import threading

import numpy as np
import pytest

from servotwin import MSD, sweep
from servotwin.errors import DaskError

distributed = pytest.importorskip("distributed")


def test_a_sweep_whose_only_worker_is_killed_stops_with_a_dask_error(monkeypatch):
    monkeypatch.setattr(sweep, "WORKERS_GRACE", 2)
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker",
                                   cluster.scheduler_address, "--no-nanny", "--nthreads", "1",
                                   "--no-dashboard"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            with distributed.Client(cluster.scheduler_address) as client:
                client.wait_for_workers(1, timeout=120)
            # ~3 min of work for one worker: it is killed well before the end.
            vary = {"M": np.linspace(100.0, 300.0, 20_000)}
            killer = threading.Timer(8.0, worker.kill)
            killer.start()
            with pytest.raises(DaskError, match="workers are gone"):
                sweep.run(MSD.default(), vary, "step:1mm", t_end=0.5, chunk=50,
                          scheduler=cluster.scheduler_address, deadline=1200)
            killer.join()
        finally:
            worker.kill()
            worker.wait()


def test_a_sweep_past_its_deadline_stops_with_a_dask_error():
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        vary = {"M": np.linspace(100.0, 300.0, 20_000)}
        with pytest.raises(DaskError, match="deadline of 1 s"):
            sweep.run(MSD.default(), vary, "step:1mm", t_end=0.5, chunk=50,
                      scheduler=cluster.scheduler_address, deadline=1)
