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

import math
import os
import sys
import zlib
from dataclasses import dataclass

import numpy as np

from .batch import simulate_batch
from .errors import OutputFileError, ParameterError
from .files import atomic_path, check_output
from .params import slips
from .params.effect import refuse_inactive
from .simulate import DEFAULT_DT, DEFAULT_T_END, steps
from .units import to_si

SCALES = ("lin", "log")
DISTRIBUTIONS = ("uniform", "normal")
# Run-steps per chunk: about half a second of a core (EHSA 3.6e7 run-steps/s on 2 threads)
RUN_STEPS_PER_TASK = {"ehsa": 1e7, "ema": 1e7, "msd": 3e8}
OUTPUTS = {".nc", ".parquet", ".csv"}
FIGURES = {".png", ".svg", ".pdf"}


# sweep axes ------------------------------------------------------------------------
def axis(name, spec, cls):
    """The values of one axis: ``START:STOP[:lin|log]:N`` or ``V1,V2,...``; values may
    carry units (``1e3 mA/m:1e5 mA/m:log:40``), a bare number is SI."""
    _numeric(cls, name, "--vary")
    if ":" not in spec:
        return np.array([_value(cls, name, item) for item in spec.split(",")])
    parts = spec.split(":")
    scale = parts[2].strip().lower() if len(parts) == 4 else "lin"
    if len(parts) not in (3, 4) or scale not in SCALES:
        raise ParameterError(f"--vary {name}={spec!r}: expected START:STOP[:lin|log]:N or "
                             "V1,V2,...")
    try:
        count = int(parts[-1])
    except ValueError:
        count = 0
    if count < 1:
        raise ParameterError(f"--vary {name}={spec!r}: N = {parts[-1]!r} must be a whole "
                             "number >= 1")
    start, stop = _value(cls, name, parts[0]), _value(cls, name, parts[1])
    if scale == "log":
        if start <= 0 or stop <= 0:
            raise ParameterError(f"--vary {name}={spec!r}: a log axis needs positive bounds")
        return np.geomspace(start, stop, count)
    return np.linspace(start, stop, count)


def _numeric(cls, name, option):
    """An unknown name fails (with suggestions), and so does a switch: it has no range."""
    if cls.spec(name).choices is not None:
        raise ParameterError(f"{option} {name}: a switch ({', '.join(map(str, cls.spec(name).choices))}) "
                             f"has no range or tolerance; use --set {name}=...")


def _value(cls, name, text):
    return float(to_si(name, text.strip(), cls.spec(name).unit))


def grid(axes):
    """The full grid of `axes` ({name: values}) as vary arrays, the last axis fastest."""
    names = list(axes)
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
    optionally followed by ``:uniform`` or ``:normal``."""
    cls = type(base)
    _numeric(cls, name, "--tolerance")
    refuse_inactive(base, [name], "--tolerance")
    text, _, dist = spec.partition(":")
    dist = dist.strip().lower() or "uniform"
    if dist not in DISTRIBUTIONS:
        raise ParameterError(f"--tolerance {name}={spec!r}: distribution {dist!r} is not "
                             f"allowed; use {' or '.join(DISTRIBUTIONS)}")
    text = text.strip()
    nominal = getattr(base, name)
    if text.endswith("%"):
        try:
            width = float(text[:-1]) / 100.0 * abs(nominal)
        except ValueError:
            raise ParameterError(f"--tolerance {name}={spec!r}: {text!r} is not a "
                                 "percentage") from None
    else:
        width = _value(cls, name, text)
    if not math.isfinite(width) or width < 0:
        raise ParameterError(f"--tolerance {name}={spec!r}: the width must be finite and "
                             ">= 0")
    return Tolerance(name, width, dist)


def monte_carlo(base, tolerances, samples, seed):
    """vary arrays of `samples` draws of each Tolerance around `base`'s values."""
    if not isinstance(samples, int) or samples < 1:
        raise ParameterError(f"--samples {samples!r}: use a whole number >= 1")
    if not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"--seed {seed!r}: use a whole number >= 0")
    return {t.name: t.draw(getattr(base, t.name), samples, seed) for t in tolerances}


# running ---------------------------------------------------------------------------
def run(base, vary, command=None, load=None, t_end=DEFAULT_T_END, dt=DEFAULT_DT,
        keep="metrics", chunk=None, scheduler=None, progress=False, attrs=None):
    """All runs of `vary` ({name: values}, one per run) over `base`, in chunks.

    scheduler: None for this machine; "local" for a Dask LocalCluster of one worker
    process per core; "tcp://HOST:PORT" for a running Dask scheduler.
    """
    refuse_inactive(base, list(vary), "vary")  # before any chunk starts
    with slips.named(base):
        return _run(base, vary, command, load, t_end, dt, keep, chunk, scheduler, progress,
                    attrs)


def _run(base, vary, command, load, t_end, dt, keep, chunk, scheduler, progress, attrs):
    import xarray as xr

    runs = len(next(iter(vary.values()))) if vary else 1
    size = chunk or chunk_size(base, t_end, dt)
    if not isinstance(size, int) or size < 1:
        raise ParameterError(f"--chunk {size!r}: use a whole number >= 1")
    bounds = [(lo, min(runs, lo + size)) for lo in range(0, runs, size)]
    jobs = [{k: v[lo:hi] for k, v in vary.items()} for lo, hi in bounds]
    args = (command, load, t_end, dt, keep)
    if scheduler is None:
        parts = [_chunk(base, part, *args, True) for part in _bar(jobs, progress, runs)]
    else:
        parts = _on_dask(scheduler, base, jobs, args, progress, runs)
    ds = xr.concat(parts, dim="run") if len(parts) > 1 else parts[0]
    ds = ds.assign_coords(run=np.arange(runs))  # xr.concat keeps the first part's attrs
    ds.attrs.update(attrs or {})
    return ds


def chunk_size(base, t_end, dt):
    """Runs per chunk: about half a second of a core."""
    return max(1, int(RUN_STEPS_PER_TASK.get(base.MODEL, 2e7) // steps(t_end, dt)))


def _chunk(base, vary, command, load, t_end, dt, keep, parallel):
    return simulate_batch(base, vary=vary, command=command, load=load, t_end=t_end, dt=dt,
                          keep=keep, parallel=parallel)


def _bar(jobs, progress, runs):
    from tqdm import tqdm

    bar = tqdm(total=runs, unit="run", desc="sweep", file=sys.stderr, disable=not progress)
    for job in jobs:
        yield job
        bar.update(len(next(iter(job.values()))) if job else 1)
    bar.close()


def _on_dask(scheduler, base, jobs, args, progress, runs):
    from distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    cluster = None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=None)
        client = Client(cluster)
    elif scheduler.startswith("tcp://"):
        try:
            client = Client(scheduler, timeout="10s")
        except OSError as exc:
            raise ParameterError(f"--scheduler {scheduler!r}: cannot reach it ({exc})") from None
    else:
        raise ParameterError(f"--scheduler {scheduler!r}: use 'local' or tcp://HOST:PORT")
    try:
        futures = [client.submit(_chunk, base, part, *args, False, pure=False)
                   for part in jobs]
        with tqdm(total=runs, unit="run", desc="sweep (dask)", file=sys.stderr,
                  disable=not progress) as bar:
            for future in as_completed(futures):
                bar.update(future.result().sizes["run"])
        return [f.result() for f in futures]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# files and figures -------------------------------------------------------------------
def write(ds, path):
    """A sweep's Dataset as netCDF (.nc), Parquet or CSV (one row per run, the attrs in
    the Parquet metadata), whole or not at all."""
    ext = check_output(path, OUTPUTS)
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


def figure(ds, metric, axes, path):
    """A heat-map of `metric` over two sweep axes, a line over one, or (no axes: Monte
    Carlo) its histogram; written whole or not at all."""
    from .plots import finish, plt

    check_output(path, FIGURES, "--plot")
    if metric not in ds.data_vars:
        raise OutputFileError(f"--metric {metric!r}: not in the results; use one of "
                              f"{', '.join(ds.data_vars)}")
    values = ds[metric].values
    unit = ds[metric].attrs.get("units", "")
    unit = "-" if unit in ("1", "") else unit  # CF writes a ratio as "1"; a reader, as "-"
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    names = list(axes)
    if len(names) == 2:
        a, b = (np.asarray(axes[n]) for n in names)
        mesh = ax.pcolormesh(b, a, values.reshape(len(a), len(b)), shading="nearest")
        fig.colorbar(mesh, ax=ax, label=f"{metric} [{unit}]")
        ax.set_xlabel(f"{names[1]} [{ds[names[1]].attrs['units']}]")
        ax.set_ylabel(f"{names[0]} [{ds[names[0]].attrs['units']}]")
        _log_axes(ax, a, b)
    elif len(names) == 1:
        a = np.asarray(axes[names[0]])
        ax.plot(a, values, "o-", ms=3)
        ax.set_xlabel(f"{names[0]} [{ds[names[0]].attrs['units']}]")
        ax.set_ylabel(f"{metric} [{unit}]")
        _log_axes(ax, None, a)
    else:
        ax.hist(values, bins=min(100, max(10, int(math.sqrt(len(values))))))
        ax.set_xlabel(f"{metric} [{unit}]")
        ax.set_ylabel("runs")
        seed = ds.attrs.get("seed")
        ax.set_title(f"{len(values)} runs" + (f", seed {seed}" if seed is not None else ""))
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"{ds.attrs['model'].upper()}: {metric}")
    finish(fig, path)


def _log_axes(ax, rows, cols):
    for values, setter in ((rows, ax.set_yscale), (cols, ax.set_xscale)):
        if values is not None and len(values) > 2 and np.all(values > 0):
            ratios = values[1:] / values[:-1]
            if np.allclose(ratios, ratios[0]) and not np.isclose(ratios[0], 1.0):
                setter("log")


__all__ = ["Tolerance", "axis", "chunk_size", "figure", "grid", "monte_carlo",
           "run", "tolerance", "write"]
