"""Sweeps and Monte Carlo: many runs of one model, in compiled batches, here or on Dask.

    axes = {"GAP": sweep.axis("GAP", "1:100:log:40", EHSA)}
    ds = sweep.run(p, sweep.grid(axes), command="step:0.9mm")             # this machine
    ds = sweep.run(p, sweep.monte_carlo(p, {"AJ": "2%"}, 100_000, seed=1),
                   command="step:0.9mm", scheduler="local")               # a Dask cluster

The runs are split into chunks; each chunk is one compiled call (simulate_batch). Here
the chunks go one after the other, each over all cores; on Dask each chunk is a task
that runs on one thread of a worker. A run's result does not depend on its chunk, so
both give identical numbers. Results are simulate_batch's Dataset (dimension `run`),
with the sweep's axes or the Monte Carlo draws as coordinates and, in attrs, the
parameter set, the servotwin version, the seed and the tolerances.
"""

import contextlib
import logging
import math
import os
import re
import sys
import time
import zlib
from dataclasses import dataclass

import numpy as np

from ..base import memory, numbers
from ..base.files import atomic_path, check_output
from ..base.units import to_si
from ..errors import DaskError, OutputFileError, ParameterError
from ..params import slips
from ..params.effect import refuse_inactive
from ..simulation.batch import _si_array, simulate_batch
from ..simulation.simulate import DEFAULT_DT, sized, steps

SCALES = ("lin", "log")
DISTRIBUTIONS = ("uniform", "normal")
# Run-steps per chunk: about half a second of a core (EHSA 3.6e7 run-steps/s on 2 threads)
RUN_STEPS_PER_TASK = {"ehsa": 1e7, "ema": 1e7, "msd": 3e8}
OUTPUTS = {".nc", ".parquet", ".csv"}
EXTRA_RUNS = 256  # runs per chunk whose trajectories are kept for metrics.of_batch
FIGURES = {".png", ".svg", ".pdf"}
# Run-steps per second and core, metrics kept, as measured on the 2-core development
# machine under load (a full model's runs include its equivalent's): for estimates.
RATE = {"ehsa": 1e6, "ema": 1e6, "msd": 6e6}
METRICS_HELD = 16  # metrics and limit fractions kept per run, at most


# sweep axes ------------------------------------------------------------------------
def axis(name, spec, cls):
    """The values of one axis: ``START:STOP[:lin|log]:N`` or ``V1,V2,...``; values may
    carry units (``1e3 mA/m:1e5 mA/m:log:40``), a bare number is SI. An error names the
    spec (``spec GAP='...'``); the command line's, its --vary."""
    _numeric(cls, name, spec)
    if ":" not in spec:
        return np.array([_value(cls, name, item) for item in spec.split(",")])
    parts = spec.split(":")
    scale = parts[2].strip().lower() if len(parts) == 4 else "lin"
    if len(parts) not in (3, 4) or scale not in SCALES:
        raise ParameterError(f"spec {name}={spec!r}: expected START:STOP[:lin|log]:N or "
                             "V1,V2,...")
    try:
        count = int(parts[-1])
    except ValueError:
        count = 0
    if count < 1:
        raise ParameterError(f"spec {name}={spec!r}: N = {parts[-1]!r} must be a whole "
                             "number >= 1")
    check_runs(count, 1, f"spec {name}={spec!r}")
    start, stop = _value(cls, name, parts[0]), _value(cls, name, parts[1])
    if scale == "log":
        if start <= 0 or stop <= 0:
            raise ParameterError(f"spec {name}={spec!r}: a log axis needs positive bounds")
        return np.geomspace(start, stop, count)
    return np.linspace(start, stop, count)


def _numeric(cls, name, spec):
    """An unknown name fails (with suggestions), and so does a switch: it has no range."""
    if cls.spec(name).choices is not None:
        raise ParameterError(f"spec {name}={spec!r}: {name} is a switch "
                             f"({', '.join(map(str, cls.spec(name).choices))}) and has no "
                             "range or tolerance; set it on the parameter set instead")


def _value(cls, name, text):
    return float(to_si(name, text.strip(), cls.spec(name).unit))


def grid(axes):
    """The full grid of `axes` ({name: values}) as vary arrays, the last axis fastest."""
    names = list(axes)
    check_runs(math.prod(len(axes[n]) for n in names), len(names),
               f"a grid of {' x '.join(str(len(axes[n])) for n in names)} runs")
    mesh = np.meshgrid(*(np.asarray(axes[n], float) for n in names), indexing="ij")
    return {n: m.ravel() for n, m in zip(names, mesh)}


# Monte Carlo -----------------------------------------------------------------------
@dataclass(frozen=True)
class Tolerance:
    """A parameter drawn around its nominal value: uniform in nominal ± width, or
    normal with 3σ = width (a tolerance read as a 3σ band)."""

    name: str
    width: float
    distribution: str = "uniform"

    def draw(self, nominal, samples, seed):
        # One generator per parameter, from (seed, name): the draws of a parameter do
        # not depend on which others are drawn or in what order.
        rng = np.random.default_rng([seed, zlib.crc32(self.name.encode())])
        if self.distribution == "normal":
            return nominal + rng.normal(0.0, self.width / 3.0, samples)
        return nominal + rng.uniform(-self.width, self.width, samples)


def tolerance(name, spec, base):
    """``2%`` (of the nominal value), ``0.01 mm`` (absolute, units allowed), each
    optionally followed by ``:uniform`` or ``:normal``. An error names the spec
    (``spec AJ='...'``); the command line's, its --tolerance."""
    cls = type(base)
    _numeric(cls, name, spec)
    refuse_inactive(base, [name], "spec")
    if numbers.is_number(spec):  # an absolute width in SI
        spec = repr(numbers.real(f"spec {name}", spec, cls.spec(name).unit))
    if not isinstance(spec, str):
        raise ParameterError(f"spec {name}={spec!r}: expected a width such as 2% or "
                             "0.01mm, optionally :uniform or :normal")
    text, _, dist = spec.partition(":")
    dist = dist.strip().lower() or "uniform"
    if dist not in DISTRIBUTIONS:
        raise ParameterError(f"spec {name}={spec!r}: distribution {dist!r} is not "
                             f"allowed; use {' or '.join(DISTRIBUTIONS)}")
    text = text.strip()
    nominal = getattr(base, name)
    if text.endswith("%"):
        try:
            width = float(text[:-1]) / 100.0 * abs(nominal)
        except ValueError:
            raise ParameterError(f"spec {name}={spec!r}: {text!r} is not a "
                                 "percentage") from None
    else:
        width = _value(cls, name, text)
    if not math.isfinite(width) or width < 0 or not math.isfinite(abs(nominal) + 2 * width):
        raise ParameterError(f"spec {name}={spec!r}: the width must be finite, "
                             ">= 0 and keep the draws within the float range")
    return Tolerance(name, abs(width), dist)  # a width of -0 draws as 0 (numpy refuses -0)


def monte_carlo(base, tolerances, samples, seed):
    """vary arrays of `samples` draws of each Tolerance around `base`'s values."""
    if not isinstance(samples, int) or samples < 1:
        raise ParameterError(f"samples {samples!r}: use a whole number >= 1")
    if not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed {seed!r}: use a whole number >= 0")
    check_runs(samples, len(tolerances), f"samples {samples}")
    return {t.name: t.draw(getattr(base, t.name), samples, seed) for t in tolerances}


# running ---------------------------------------------------------------------------
def run(base, vary, command=None, load=None, t_end=None, dt=DEFAULT_DT,
        keep="metrics", chunk=None, scheduler=None, progress=False, attrs=None, deadline=None,
        extra=()):
    """All runs of `vary` ({name: values}, one per run) over `base`, in chunks.

    extra: metrics.of_result keys to add to the kernel's metrics (rise_time, peak_rate,
    ...), computed from each run's trajectory (metrics.of_batch).

    scheduler: None for this machine; "local" for a Dask LocalCluster of one worker
    process per core; "tcp://HOST:PORT" for a running Dask scheduler.
    deadline: the longest [s] a Dask sweep may take (default task_deadline); a sweep
    whose workers are all gone stops after WORKERS_GRACE seconds with a DaskError.
    """
    refuse_inactive(base, list(vary), "vary")  # before any chunk starts
    t_end = sized(base, t_end, dt)  # None: the run `base` settles in (simulate.sized_t_end)
    with slips.named(base):
        return _run(base, vary, command, load, t_end, dt, keep, chunk, scheduler, progress,
                    attrs, deadline, extra)


def _run(base, vary, command, load, t_end, dt, keep, chunk, scheduler, progress, attrs,
         deadline=None, extra=()):
    import xarray as xr

    if scheduler is not None:
        scheduler_address(scheduler)  # a malformed address fails before any work
    runs = len(next(iter(vary.values()))) if vary else 1
    check_runs(runs, len(vary), f"{runs} runs")
    for name, values in vary.items():  # every run's values, before the first chunk runs
        _si_array(type(base), name, values)
    size = chunk_size(base, t_end, dt, bool(extra)) if chunk is None else chunk
    if not isinstance(size, int) or size < 1:
        raise ParameterError(f"chunk {size!r}: use a whole number >= 1")
    bounds = [(lo, min(runs, lo + size)) for lo in range(0, runs, size)]
    jobs = [{k: v[lo:hi] for k, v in vary.items()} for lo, hi in bounds]
    args = (command, load, t_end, dt, keep, tuple(extra))
    if scheduler is None:
        parts = _here(base, jobs, args, progress, runs)
    else:
        parts = _on_dask(scheduler, base, jobs, args, progress, runs, deadline)
    ds = xr.concat(parts, dim="run") if len(parts) > 1 else parts[0]
    ds = ds.assign_coords(run=np.arange(runs))  # xr.concat keeps the first part's attrs
    ds.attrs.update(attrs or {})
    return ds


def check_runs(runs, varied, what):
    """Refuse, before any array of them is made, more runs than the memory holds: per
    run its varied values, its metrics, their gathered and written copies."""
    memory.check(memory.estimate(0, runs=runs, per_run=3 * (varied + METRICS_HELD)), what,
                 "ask for fewer runs, or run the sweep in parts")


def chunk_size(base, t_end, dt, trajectories=False):
    """Runs per chunk: about half a second of a core (at most EXTRA_RUNS when each run's
    trajectory is kept for metrics.of_batch)."""
    size = max(1, int(RUN_STEPS_PER_TASK.get(base.MODEL, 2e7) // steps(t_end, dt)))
    return min(size, EXTRA_RUNS) if trajectories else size


def _interval():
    """Seconds between progress updates: live on a terminal, sparse in a log file."""
    return 0.1 if sys.stderr.isatty() else 10.0


def _chunk(base, vary, command, load, t_end, dt, keep, extra, parallel):
    ds = simulate_batch(base, vary=vary, command=command, load=load, t_end=t_end, dt=dt,
                        keep=keep, parallel=parallel)
    if extra:
        from .metrics import of_batch

        ds = ds.assign(of_batch(base, vary, command, load, t_end, dt, extra, parallel))
    return ds


def _here(base, jobs, args, progress, runs):
    """The chunks one after the other on this machine; the bar is closed (its last line
    written) before any error or interrupt goes on up."""
    from tqdm import tqdm

    parts = []
    with tqdm(total=runs, unit="run", desc="sweep", file=sys.stderr, disable=not progress,
              mininterval=_interval()) as bar:
        for job in jobs:
            parts.append(_chunk(base, job, *args, True))
            bar.update(len(next(iter(job.values()))) if job else 1)
    return parts


def _on_dask(scheduler, base, jobs, args, progress, runs, deadline=None):
    from distributed import Client, LocalCluster
    from tqdm import tqdm

    address = scheduler_address(scheduler)
    cluster = None
    if address == "local":
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(address, timeout=f"{CONNECT_TIMEOUT}s")
        except OSError as exc:
            raise DaskError(f"scheduler {scheduler!r}: cannot reach it ({exc})") from None
    with _quiet_client():
        try:
            futures = _submit(client, scheduler, base, jobs, args)
            if deadline is None:
                deadline = task_deadline(base, args[2], args[3], runs)
            with tqdm(total=runs, unit="run", desc="sweep (dask)", file=sys.stderr,
                      disable=not progress, mininterval=_interval()) as bar:
                return _gather(client, futures, deadline, scheduler, bar)
        finally:
            _close(client)
            if cluster is not None:
                cluster.close()


def _close(client):
    """Close the client; with its scheduler gone, distributed's reconnection may race
    the close (RuntimeError: dictionary changed size during iteration, or a timeout):
    the sweep's own result or error is what counts then."""
    try:
        client.close()
    except (RuntimeError, OSError, TimeoutError):
        pass


def _submit(client, scheduler, base, jobs, args):
    """One task per chunk; a scheduler that goes while they are sent is one line."""
    from distributed.client import ClosedClientError

    try:
        return [client.submit(_chunk, base, part, *args, False, pure=False) for part in jobs]
    except (ClosedClientError, OSError) as exc:
        raise DaskError(f"scheduler {scheduler!r}: the scheduler is gone while the tasks "
                        f"were sent ({type(exc).__name__}); restart it and its workers and "
                        "run again") from None


QUIET = ("distributed", "distributed.client")  # the client's loggers (the rest inherit)


@contextlib.contextmanager
def _quiet_client():
    """distributed's own reports in this process of a lost task ("rescheduling") or a
    lost scheduler (tracebacks of the comms closing) off while the sweep runs and closes:
    _gather says what happened itself, in one line."""
    loggers = [logging.getLogger(name) for name in QUIET]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


CONNECT_TIMEOUT = 10  # [s] for a scheduler to answer
WORKERS_GRACE = 10  # [s] a sweep waits for a worker when none is left, then stops
POLL = 1.0  # [s]


def task_deadline(base, t_end, dt, runs):
    """The longest a Dask sweep may take [s]: 20 times the run-steps at one core's
    measured pace (RATE), plus a minute for the start."""
    return 60.0 + 20.0 * runs * steps(t_end, dt) / RATE[base.MODEL]


def _gather(client, futures, deadline, scheduler, bar):
    """The futures' results, in order, each fetched as soon as its task is done (a
    result left on a worker would be lost with it); stop with one line when the workers
    are gone or the deadline has passed.

    A task whose worker dies, finished or not, goes back to the scheduler; with no worker
    left, distributed waits for one for ever (a blocking result() never returns). So the
    results are fetched in the background (as_completed) and this loop only polls them,
    the workers and the clock."""
    from distributed import as_completed

    order = {future.key: i for i, future in enumerate(futures)}
    results = [None] * len(futures)
    left = set(order)
    fetched = as_completed(futures, with_results=True, raise_errors=True)
    start = alone_since = time.monotonic()
    seen, checked = set(), -POLL
    while left:
        # A task's own error is raised here, as it was raised on the worker.
        for future, result in fetched.next_batch(block=False):
            if future.status != "finished":  # cancelled: the client or scheduler closed
                raise DaskError(_cancelled(client, scheduler, future, len(left),
                                           len(futures)))
            results[order[future.key]] = result
            left.discard(future.key)
            bar.update(result.sizes["run"])
        now = time.monotonic()
        if left and now - checked >= POLL:
            checked = now
            workers = set(client.scheduler_info().get("workers", {}))
            if workers:
                seen |= workers
                alone_since = now
            elif now - alone_since > WORKERS_GRACE:
                raise DaskError(_gone(scheduler, seen, len(left), len(futures)))
            if now - start > deadline:
                raise DaskError(f"scheduler {scheduler!r}: {len(left)} of {len(futures)} "
                                f"tasks not done within the deadline of {deadline:.0f} s; "
                                "are the workers busy or stuck?")
        if left and not fetched.has_ready():
            time.sleep(POLL / 10)
    return results


def _cancelled(client, scheduler, future, left, total):
    if client.status != "running":  # the connection closed: Dask cancels every task
        return (f"scheduler {scheduler!r}: the scheduler is gone (the connection closed, "
                f"client {client.status}) with {left} of {total} tasks not done; restart "
                "it and its workers and run again")
    return (f"scheduler {scheduler!r}: task {future.key} was {future.status} by Dask "
            f"with {left} of {total} tasks not done; run again")


def _gone(scheduler, seen, left, total):
    """What happened when no worker is left: who was there, and what is not done."""
    who = (f"{', '.join(sorted(seen))} left (killed or stopped)" if seen
           else "none ever joined")
    return (f"scheduler {scheduler!r}: the Dask workers are gone: {who} and no worker "
            f"came in {WORKERS_GRACE} s; {left} of {total} tasks not done; restart the "
            "workers and run again")


_HOST = re.compile(r"^(?=.{1,253}$)([A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?)"
                   r"(\.[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*$")


def scheduler_address(text):
    """'local', or tcp://HOST:PORT checked (a valid host name or IP address, a port in
    1-65535) so that a malformed address fails at once, in one line."""
    allowed = "use 'local' or tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786"
    if not isinstance(text, str):
        raise ParameterError(f"scheduler {text!r}: {allowed}")
    if text == "local":
        return text
    m = re.fullmatch(r"tcp://(\[[^\]]*\]|[^:/\[\]]*):([0-9]{1,5})/?", text)
    if not m:
        raise ParameterError(f"scheduler {text!r}: {allowed}")
    host, port = m.group(1), int(m.group(2))
    if not 1 <= port <= 65535:
        raise ParameterError(f"scheduler {text!r}: port {port} is not in 1-65535")
    if not _valid_host(host):
        raise ParameterError(f"scheduler {text!r}: {host!r} is not a host name or an IP "
                             "address")
    return text


def _valid_host(host):
    import ipaddress

    if host.startswith("["):
        try:
            return ipaddress.ip_address(host[1:-1]).version == 6
        except ValueError:
            return False
    if re.fullmatch(r"[0-9.]+", host):  # all digits and dots: must be an IPv4 address
        try:
            ipaddress.IPv4Address(host)
            return True
        except ValueError:
            return False
    return bool(_HOST.match(host))


# files and figures -------------------------------------------------------------------
def write(ds, path):
    """A sweep's Dataset as netCDF (.nc), Parquet or CSV (one row per run, the attrs in
    the Parquet metadata), whole or not at all."""
    ext = check_output(path, OUTPUTS, "path")
    with atomic_path(path) as tmp:
        if ext == ".nc":
            ds.to_netcdf(tmp)
        else:
            frame = ds.to_dataframe().reset_index()
            frame.attrs = {k: str(v) for k, v in ds.attrs.items()}
            if ext == ".parquet":
                frame.to_parquet(tmp, index=False)
            else:
                frame.to_csv(tmp, index=False, float_format="%.10g")


def figure(ds, metric, axes, path, scenario=None):
    """A heat-map of `metric` over two sweep axes, a line over one, or (no axes: Monte
    Carlo) its histogram, axes in the parameters' display units; `scenario` (words) goes
    into the title; written whole or not at all."""
    from ..base.plots import display, engineering, finish, heatmap, plt
    from ..params import MODELS

    check_output(path, FIGURES, "path")
    cls = MODELS[ds.attrs["model"]]
    if metric not in ds.data_vars:
        raise OutputFileError(f"metric {metric!r}: not in the results; use one of "
                              f"{', '.join(ds.data_vars)}")
    values = ds[metric].values
    unit = ds[metric].attrs.get("units", "")
    unit = "-" if unit in ("1", "") else unit  # CF writes a ratio as "1"; a reader, as "-"
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    names = list(axes)
    if len(names) == 2:
        (a, ua), (b, ub) = (display(cls, n, axes[n]) for n in names)
        heatmap(ax, fig, b, a, values.reshape(len(a), len(b)), f"{names[1]} [{ub}]",
                f"{names[0]} [{ua}]", f"{metric} [{unit}]", (_is_log(b), _is_log(a)))
    elif len(names) == 1:
        a, ua = display(cls, names[0], axes[names[0]])
        ax.plot(a, values, "o-", ms=3)
        ax.set_xlabel(f"{names[0]} [{ua}]")
        ax.set_ylabel(f"{metric} [{unit}]")
        ax.set_xscale("log" if _is_log(a) else "linear")
        engineering(ax)
    else:
        ax.hist(values, bins=min(100, max(10, int(math.sqrt(len(values))))))
        ax.set_xlabel(f"{metric} [{unit}]")
        ax.set_ylabel("runs")
        seed = ds.attrs.get("seed")
        ax.set_title(f"{len(values)} runs" + (f", seed {seed}" if seed is not None else ""))
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"{ds.attrs['model'].upper()}: {metric}"
                 + (f" ({scenario}, {ds.attrs.get('t_end', 0) * 1e3:g} ms)" if scenario else ""),
                 fontsize=10)
    finish(fig, path)


def _is_log(values):
    """Whether sweep values are evenly spaced in log (a log axis), not in lin."""
    values = np.asarray(values, float)
    if len(values) <= 2 or not np.all(values > 0):
        return False
    ratios = values[1:] / values[:-1]
    return bool(np.allclose(ratios, ratios[0]) and not np.isclose(ratios[0], 1.0))


__all__ = ["Tolerance", "axis", "chunk_size", "figure", "grid", "monte_carlo",
           "run", "tolerance", "write"]
