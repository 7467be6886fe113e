"""Sweeps and Monte Carlo: axes, draws, chunks, Dask, files, figures and the command."""

import numpy as np
import pytest
import xarray as xr

import servotwin as st
from servotwin import sweep
from servotwin.cli.commands import main
from servotwin.errors import OutputFileError, ParameterError
from servotwin.simulation.batch import simulate_batch

STEP = "step:0.9mm"
T_END = 0.01
EHSA = st.EHSA


def test_axes_read_bounds_with_units_and_scales():
    np.testing.assert_allclose(sweep.axis("GAP", "1e3 mA/m:1e5 mA/m:log:3", EHSA), [1, 10, 100])
    np.testing.assert_allclose(sweep.axis("TSV", "0:1e-4:5", EHSA), [0, 2.5e-5, 5e-5,
                                                                    7.5e-5, 1e-4])
    np.testing.assert_allclose(sweep.axis("AJ", "10 cm^2, 20 cm^2", EHSA), [1e-3, 2e-3])


@pytest.mark.parametrize("spec, words", [("1:2:cubic:3", "START:STOP"), ("1:2:0", "N"),
                                         ("0:1:log:3", "positive"), ("1:2:3:4:5", "START")])
def test_bad_axes_are_refused(spec, words):
    with pytest.raises(ParameterError, match=words):
        sweep.axis("GAP", spec, EHSA)


def test_grid_is_the_outer_product_last_axis_fastest():
    g = sweep.grid({"GAP": np.array([1.0, 2.0]), "TSV": np.array([1e-5, 2e-5, 3e-5])})
    assert list(g["GAP"]) == [1, 1, 1, 2, 2, 2]
    assert list(g["TSV"]) == [1e-5, 2e-5, 3e-5] * 2


def test_monte_carlo_is_reproducible_and_each_parameter_its_own_stream():
    p = EHSA.default()
    aj, gp = sweep.tolerance("AJ", "2%", p), sweep.tolerance("GP", "0.1e10:normal", p)
    a = sweep.monte_carlo(p, [aj, gp], 2000, seed=7)
    b = sweep.monte_carlo(p, [gp, aj], 2000, seed=7)
    c = sweep.monte_carlo(p, [aj], 2000, seed=8)
    np.testing.assert_array_equal(a["AJ"], b["AJ"])
    np.testing.assert_array_equal(a["GP"], b["GP"])
    assert not np.array_equal(a["AJ"], c["AJ"])
    assert np.all(np.abs(a["AJ"] - p.AJ) <= 0.02 * p.AJ)
    assert np.ptp(a["AJ"]) > 0.039 * p.AJ  # 2000 uniform draws fill the band


def test_a_normal_tolerance_is_a_3_sigma_band():
    p = EHSA.default()
    draws = sweep.monte_carlo(p, [sweep.tolerance("GP", "6%:normal", p)], 100_000, seed=1)["GP"]
    assert np.std(draws) == pytest.approx(0.02 * p.GP, rel=0.02)
    assert np.mean(draws) == pytest.approx(p.GP, rel=1e-3)


@pytest.mark.parametrize("spec, words", [("2%:gauss", "distribution"), ("x%", "percentage"),
                                         ("-1 mm", "width")])
def test_bad_tolerances_are_refused(spec, words):
    with pytest.raises(ParameterError, match=words):
        sweep.tolerance("XSM", spec, EHSA.default())


@pytest.mark.parametrize("spec", ["0", "-0", "-0%", "0 mm:normal"])
def test_a_zero_width_of_either_sign_draws_the_nominal_value(spec):
    base = st.EHSA.default()
    draws = sweep.monte_carlo(base, [sweep.tolerance("XJM", spec, base)], 5, seed=1)
    assert np.all(draws["XJM"] == base.XJM)


def test_chunks_do_not_change_the_runs():
    p = EHSA.default()
    vary = sweep.grid({"GAP": np.linspace(5, 40, 4), "TSV": np.geomspace(3e-5, 3e-4, 5)})
    one = sweep.run(p, vary, STEP, t_end=T_END, chunk=1000)
    many = sweep.run(p, vary, STEP, t_end=T_END, chunk=3)
    assert one.identical(many)
    assert one.identical(simulate_batch(p, vary=vary, command=STEP, t_end=T_END,
                                        keep="metrics"))


def test_a_dask_cluster_of_two_worker_processes_gives_identical_metrics():
    distributed = pytest.importorskip("distributed")
    p = EHSA.default()
    tolerances = [sweep.tolerance("AJ", "2%", p), sweep.tolerance("GAP", "10%:normal", p)]
    vary = sweep.monte_carlo(p, tolerances, 60, seed=3)
    here = sweep.run(p, vary, STEP, t_end=T_END, chunk=15)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        there = sweep.run(p, vary, STEP, t_end=T_END, chunk=15,
                          scheduler=cluster.scheduler_address)
    assert here.identical(there)


def test_an_unknown_scheduler_is_refused():
    with pytest.raises(ParameterError, match="scheduler"):
        sweep.run(EHSA.default(), {"GAP": np.array([5.0])}, STEP, t_end=T_END,
                  scheduler="udp://x")


def _sweep(argv, capsys):
    code = main(["sweep", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_command_writes_a_grid_to_netcdf_and_a_heat_map(tmp_path, capsys):
    out, plot = tmp_path / "s.nc", tmp_path / "s.png"
    code, text, _ = _sweep(["ehsa", "--vary", "GAP=5:50:log:3", "--vary", "TSV=5e-5,1e-4",
                            "--command", STEP, "--t-end", "0.01", "--metric", "overshoot",
                            "--out", str(out), "--plot", str(plot)], capsys)
    assert code == 0 and "6 runs" in text and "overshoot" in text
    ds = xr.open_dataset(out)
    assert ds.sizes["run"] == 6 and {"GAP", "TSV"} <= set(ds.coords)
    assert ds.attrs["servotwin_version"] == st.__version__
    assert plot.read_bytes()[:4] == b"\x89PNG"


def test_command_monte_carlo_to_parquet_carries_the_seed(tmp_path, capsys):
    import pandas as pd

    out, plot = tmp_path / "mc.parquet", tmp_path / "mc.svg"
    argv = ["msd", "--tolerance", "Krel=5%", "--samples", "50", "--seed", "11", "--command",
            STEP, "--t-end", "0.01", "--out", str(out), "--plot", str(plot)]
    assert _sweep(argv, capsys)[0] == 0
    frame = pd.read_parquet(out)
    assert len(frame) == 50 and frame.attrs["seed"] == "11"
    again = tmp_path / "again.parquet"
    assert _sweep(argv[:-4] + ["--out", str(again)], capsys)[0] == 0
    pd.testing.assert_frame_equal(frame, pd.read_parquet(again))
    assert b"<svg" in plot.read_bytes()[:400]


@pytest.mark.parametrize("argv, words", [
    (["ehsa"], "--vary"),
    (["ehsa", "--vary", "GAP=1:2:3", "--tolerance", "AJ=1%"], "not both"),
    (["ehsa", "--vary", "GAP=1:2:3", "--metric", "speed"], "speed"),
    (["ehsa", "--vary", "GAP=1:2:3", "--out", "x.txt"], ".nc"),
    (["ehsa", "--vary", "GAPP=1:2:3"], "GAP"),
    (["ehsa", "--tolerance", "AJ=2%", "--samples", "0"], "--samples"),
    (["ehsa", "--tolerance", "friction=2%"], "switch"),
    (["ehsa", "--vary", "friction=karnopp"], "switch"),
    (["ehsa", "--vary", "GAP=1:2:2", "--vary", "TSV=1e-5:2e-5:2", "--vary", "CJ=1:2:2",
      "--plot", "x.png"], "one or two"),
])
def test_command_bad_input_is_one_line_and_exit_2(argv, words, capsys):
    code, _, err = _sweep(argv, capsys)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1


def test_unwritable_outputs_fail_before_any_run(tmp_path, capsys):
    with pytest.raises(OutputFileError):
        sweep.write(xr.Dataset(), tmp_path / "missing" / "s.nc")
    # On the command line the output is refused before the runs: a huge Monte Carlo
    # that did run first would not return here.
    code, _, err = _sweep(["ehsa", "--tolerance", "AJ=2%", "--samples", "1000000000",
                           "--out", str(tmp_path / "missing" / "s.nc")], capsys)
    assert code == 2 and "missing" in err


def test_command_sweeps_the_ema(capsys):
    code, text, _ = _sweep(["ema", "--vary", "GAP=2e4:2e5:log:3", "--command", STEP,
                            "--t-end", "0.01", "--metric", "limit_current"], capsys)
    assert code == 0 and "ema: 3 runs" in text and "limit_current" in text
