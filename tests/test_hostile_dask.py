"""A Dask sweep whose only worker is killed, or past its deadline, stops with one line
instead of waiting for ever; an address that answers nothing is reported."""

import subprocess
import sys
import time

import numpy as np
import pytest

from servotwin import MSD, sweep
from servotwin.errors import DaskError

distributed = pytest.importorskip("distributed")

HARD_TIMEOUT = 300  # [s] a sweep that hangs is killed: the suite never waits for ever


def _worker(address):
    """One worker without a nanny: killed, nothing brings it back."""
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                             "--no-nanny", "--nthreads", "1", "--no-dashboard"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _results_flowing(client, cli, count=10):
    """Wait until `count` tasks have finished on the worker (results held there and
    being fetched, so the kill loses some), failing rather than waiting for ever."""
    start = time.monotonic()
    while len(client.who_has()) < count:
        if cli.poll() is not None or time.monotonic() - start > HARD_TIMEOUT:
            pytest.fail(f"no task finished (sweep exit {cli.poll()}): {cli.stderr.read()}")
        time.sleep(0.1)


def _long_sweep(address, out):
    """20,000 tasks of a few ms on the scheduler at `address`: the client fetches results
    all the time, so a kill lands on some in flight (one worker: minutes of work)."""
    return subprocess.Popen(
        [sys.executable, "-m", "servotwin.cli", "sweep", "msd", "--vary", "M=100:300:20000",
         "--command", "step:1mm", "--t-end", "0.01", "--chunk", "1", "--scheduler", address,
         "--out", str(out)],
        cwd=out.parent, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _errors_of_a_failed_run(cli, stderr):
    """The error lines of a sweep that exited 2 with no traceback."""
    assert cli.returncode == 2, stderr
    assert "Traceback" not in stderr
    return [line for line in stderr.splitlines() if "error" in line.lower()]


def test_a_cli_sweep_whose_only_worker_is_killed_stops_with_one_line(tmp_path):
    out = tmp_path / "runs.parquet"
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster.scheduler_address) as client:
        worker = _worker(cluster.scheduler_address)
        cli = None
        try:
            client.wait_for_workers(1, timeout=HARD_TIMEOUT)
            cli = _long_sweep(cluster.scheduler_address, out)
            _results_flowing(client, cli)
            worker.kill()
            try:
                stdout, stderr = cli.communicate(timeout=HARD_TIMEOUT)
            except subprocess.TimeoutExpired:
                pytest.fail(f"the sweep still waits {HARD_TIMEOUT} s after its worker died")
        finally:
            worker.kill()
            worker.wait()
            if cli is not None and cli.poll() is None:
                cli.kill()
                cli.wait()
    errors = _errors_of_a_failed_run(cli, stderr)
    assert len(errors) == 1, stderr
    assert errors[0].startswith("servotwin: error: --scheduler")
    assert "workers are gone" in errors[0] and "tcp://127.0.0.1:" in errors[0]
    assert stdout == ""
    assert list(tmp_path.iterdir()) == []  # no output, no temporary


def test_a_cli_sweep_whose_scheduler_is_killed_stops_with_one_line(tmp_path):
    """Before: one error line, but after it distributed's own traceback of the client's
    reconnection cancelled as it closed."""
    out = tmp_path / "runs.parquet"
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                                  "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                  "--scheduler-file", str(tmp_path.parent / "scheduler.json")],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = cli = None
    try:
        with distributed.Client(scheduler_file=str(tmp_path.parent / "scheduler.json"),
                                timeout=HARD_TIMEOUT) as client:
            address = client.scheduler.address
            worker = _worker(address)
            client.wait_for_workers(1, timeout=HARD_TIMEOUT)
            cli = _long_sweep(address, out)
            _results_flowing(client, cli)
        scheduler.kill()
        try:
            _, stderr = cli.communicate(timeout=HARD_TIMEOUT)
        except subprocess.TimeoutExpired:
            pytest.fail(f"the sweep still waits {HARD_TIMEOUT} s after its scheduler died")
    finally:
        for process in (scheduler, worker, cli):
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()
    errors = _errors_of_a_failed_run(cli, stderr)
    assert len(errors) == 1 and "the scheduler is gone" in errors[0], stderr  # or sending
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_past_its_deadline_stops_with_a_dask_error():
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        vary = {"M": np.linspace(100.0, 300.0, 20_000)}
        with pytest.raises(DaskError, match="deadline of 1 s"):
            sweep.run(MSD.default(), vary, "step:1mm", t_end=0.5, chunk=50,
                      scheduler=cluster.scheduler_address, deadline=1)


def test_a_sweep_with_no_worker_at_all_says_so(monkeypatch):
    monkeypatch.setattr(sweep, "WORKERS_GRACE", 1)
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        with pytest.raises(DaskError, match="none ever joined"):
            sweep.run(MSD.default(), {"M": np.linspace(100.0, 300.0, 4)}, "step:1mm",
                      t_end=0.05, chunk=2, scheduler=cluster.scheduler_address)

