"""servotwin against its peers, side by side in one process, on the same equations.

    python benchmarks/run.py            # everything, ~2 min on 2 cores
    python benchmarks/run.py --quick    # no 100,000-run Monte Carlo, fewer repeats
    OPENBLAS_NUM_THREADS=1 python benchmarks/run.py --quick --out benchmarks/results-openblas1.json
                                        # BLAS on one thread, for us and the peers alike
    python benchmarks/run.py --quick --against OLD/src --against-python OLD_VENV/bin/python
                                        # side by side with another servotwin (e.g. the
                                        # previous main), alternately, median of --rounds 3:
                                        # writes results.json and results-main.json
    python benchmarks/run.py --sections startup   # only these sections

Prints each target with its measured figure and writes benchmarks/results.json. A peer's
time is the best of --repeat calls (7 by default; the best is the least disturbed); one
of our runs, far shorter, the best of at least as many and of as many as take ~0.3 s
(best_ours). The load average before and after is recorded with the figures.
"""

import argparse
import importlib
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import warnings

import control
import numpy as np
import scipy
import scipy.signal
from scipy.integrate import solve_ivp

import servotwin as st
from servotwin import sweep
from servotwin.models import msd as msd_model
from servotwin.reference import ehsa as reference


def _module(new, old):
    """A module at its place in the subpackages, or in the flat layout of an older tree
    that --against runs this script on."""
    try:
        return importlib.import_module(f"servotwin.{new}")
    except ModuleNotFoundError:
        return importlib.import_module(f"servotwin.{old}")


cases = _module("analysis.paper", "paper").cases
simulate_batch = st.simulate_batch

simulate_module = _module("simulation.simulate", "simulate")

HERE = os.path.dirname(os.path.abspath(__file__))
STEP = "step:0.9mm"
ACCURACY = 1e-6  # matched accuracy: max |XJ - XJ_ref| <= 1e-6 of the peak
SAMPLE = 1e-4  # [s] the output grid on which accuracy is judged (501 samples in 0.05 s)


def best(f, repeat, clock=time.perf_counter):
    """The least time of `repeat` calls of f [s], wall time or `clock`'s (time.thread_time:
    the calling thread's CPU time, which a shared machine's other work does not add to)."""
    times = []
    for _ in range(repeat):
        start = clock()
        f()
        times.append(clock() - start)
    return min(times)


OURS_BUDGET = 0.3  # [s] of calls for each of our own short runs


def best_ours(f, repeat, clock=time.perf_counter):
    """The least time of at least `repeat` calls of one of our runs, and of as many as
    take ~OURS_BUDGET s (at most 1000). This VM's speed dips by 20-80 % for stretches of
    tens of ms (a fixed integer chain slows with it: docs/performance.md), so a best of 3
    of a 0.3 ms call is a sample of the machine's state more than of the code; the same
    rule times both codes of a side-by-side run. A peer's call (10-1000 ms) spans such
    stretches and keeps its best of `repeat`."""
    start = clock()
    f()
    once = max(clock() - start, 1e-6)
    return best(f, max(repeat, min(1000, int(OURS_BUDGET / once))), clock)


# ---------------------------------------------------------------------------------------
# MSD: one run of 1e5 steps
def msd_single(repeat):
    m = st.MSD()
    dt, n = 1e-5, 100_000
    t = np.arange(n + 1) * dt
    command = st.step(9e-4)
    u_right, _, u_left = simulate_module.inputs(command, st.signals.Zero(), t)
    a, b = msd_model.matrices(m)
    u = np.column_stack([command.value(t), command.rate(t), np.zeros_like(t)])
    lti = scipy.signal.lti(a, b, [[1.0, 0.0]], [[0.0, 0.0, 0.0]])
    ss = control.ss(a, b, [[1.0, 0.0]], [[0.0, 0.0, 0.0]])
    ours = msd_model.run(m, dt, u_right, u_left)[:, 0]
    x_lsim = scipy.signal.lsim(lti, u, t)[1]
    x_ctrl = control.forced_response(ss, t, u.T).outputs
    scale = np.max(np.abs(ours))
    out = {
        "steps": n,
        "ours_kernel_s": best_ours(lambda: msd_model.run(m, dt, u_right, u_left), repeat),
        "ours_simulate_s": best_ours(lambda: st.simulate(m, command, t_end=n * dt, dt=dt),
                                     repeat),
        "lsim_s": best(lambda: scipy.signal.lsim(lti, u, t), repeat),
        "forced_response_s": best(lambda: control.forced_response(ss, t, u.T), repeat),
        "max_diff_to_lsim": float(np.max(np.abs(ours - x_lsim)) / scale),
        "max_diff_to_forced_response": float(np.max(np.abs(ours - x_ctrl)) / scale),
    }
    for peer in ("lsim", "forced_response"):
        out[f"ratio_{peer}_kernel"] = out[f"{peer}_s"] / out["ours_kernel_s"]
        out[f"ratio_{peer}_simulate"] = out[f"{peer}_s"] / out["ours_simulate_s"]
    return out


# ---------------------------------------------------------------------------------------
# EHSA: the paper's step case at matched accuracy
def ehsa_rhs(p, comc):
    """The EHSA equations of the step case (first-order valve with its limit switch,
    current and pressure limits, incompressible, no leakage or friction) as a lean
    plain-Python right-hand side: states (XS, XJ, DXJ), a constant command `comc`."""
    GAP, GAS, CorM, K, TSV, XSM = p.GAP, p.GAS, p.CorM, p.GM / p.KSF, p.TSV, p.XSM
    GP, GQ, PSR, AJ, MJ, CJ, Kaer = p.GP, p.GQ, p.PSR, p.AJ, p.MJ, p.CJ, p.Kaer

    def rates(t, y, comc=comc):
        XS, XJ, DXJ = y
        cor = min(max(GAP * (comc - XJ) - (GAS + p.GAD) * DXJ, -CorM), CorM)
        xs = min(max(XS, -XSM), XSM)
        dxs = (K * cor - xs) / TSV
        if (xs >= XSM and dxs > 0) or (xs <= -XSM and dxs < 0):
            dxs = 0.0
        pj = min(max(GP * xs - GP / GQ * AJ * DXJ, -PSR), PSR)
        return [dxs, DXJ, (AJ * pj - CJ * DXJ - Kaer * XJ) / MJ]

    return rates


def ehsa_matched(repeat):
    p = st.EHSA.default()
    t_end = 0.05
    t_eval = np.arange(round(t_end / SAMPLE) + 1) * SAMPLE
    _, ref, _ = reference.solve(p, STEP, None, t_eval, t_end, rtol=1e-11)
    _, radau, _ = reference.solve(p, STEP, None, t_eval, t_end, rtol=1e-12, method="Radau")
    peak = float(np.max(np.abs(ref)))

    def error(xj):
        return float(np.max(np.abs(np.asarray(xj) - ref)) / peak)

    out = {"reference": "servotwin.reference.ehsa.solve, DOP853 rtol 1e-11",
           "reference_vs_radau_1e-12": error(radau), "peak_m": peak}
    # ours: the largest dt on the sample grid that meets the accuracy
    ours = None
    for dt in (1e-4, 5e-5, 2.5e-5, 2e-5, 1e-5, 5e-6):
        every = round(SAMPLE / dt)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = st.simulate(p, STEP, t_end=t_end, dt=dt, every=every)
        except st.StepSizeError:
            continue
        if error(r["XJ"]) <= ACCURACY:
            ours = {"dt": dt, "error": error(r["XJ"])}
            break
    # The command as a Signal, as the peers get their right-hand side built beforehand.
    command, every = st.step(9e-4), round(SAMPLE / ours["dt"])
    ours["s"] = best_ours(_quiet(lambda: st.simulate(p, command, t_end=t_end, dt=ours["dt"],
                                                     every=every)), repeat)
    ours["kernel_s"] = _kernel(p, t_end, ours["dt"], every, repeat)
    out["ours"] = ours
    rates = ehsa_rhs(p, 9e-4)
    check = solve_ivp(rates, (0, t_end), [0.0, 0.0, 0.0], method="DOP853", rtol=1e-11,
                      atol=1e-16, t_eval=t_eval)
    out["lean_rhs_vs_reference"] = error(check.y[1])
    peers = {}
    for method in ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"):
        peers[method] = _loosest(
            lambda rtol, method=method: solve_ivp(
                rates, (0, t_end), [0.0, 0.0, 0.0], method=method, rtol=rtol,
                atol=rtol * 1e-6, t_eval=t_eval).y[1], error, repeat)
    out["solve_ivp"] = peers
    fastest = min((v for v in peers.values() if v), key=lambda v: v["s"])
    out["fastest_solve_ivp"] = fastest
    out["ratio_fastest_solve_ivp"] = fastest["s"] / ours["s"]
    out["ratio_fastest_solve_ivp_kernel"] = fastest["s"] / ours["kernel_s"]
    out["input_output_response"] = _io_response(p, t_eval, error, repeat)
    io = out["input_output_response"]
    out["ratio_input_output_response"] = io["s"] / ours["s"] if io else None
    out["ratio_input_output_response_kernel"] = io["s"] / ours["kernel_s"] if io else None
    out["one_second_default_dt_s"] = best_ours(
        _quiet(lambda: st.simulate(p, command, t_end=1.0)), repeat * 3)
    out["one_second_default_dt_kernel_s"] = _kernel(p, 1.0, 1e-5, 1, repeat * 3)
    out["one_second_default_dt_kernel_cpu_s"] = _kernel(p, 1.0, 1e-5, 1, repeat * 3,
                                                        time.thread_time)
    return out


def _loosest(solve, error, repeat):
    """The loosest rtol (1e-3 ... 1e-12) meeting the accuracy, its error and best time."""
    for rtol in 10.0 ** -np.arange(3, 13):
        xj = solve(rtol)
        if error(xj) <= ACCURACY:
            return {"rtol": float(rtol), "error": error(xj),
                    "s": best(lambda rtol=rtol: solve(rtol), repeat)}
    return None


def _io_response(p, t_eval, error, repeat):
    rates = ehsa_rhs(p, 0.0)

    def update(t, x, u, params):
        return rates(t, x, u[0])  # the command ComC is the system's input

    sys_ = control.nlsys(update, lambda t, x, u, params: x[1], inputs=1, outputs=1, states=3,
                         name="ehsa")
    u = np.full_like(t_eval, 9e-4)

    def solve(rtol):
        return control.input_output_response(
            sys_, t_eval, u, [0.0, 0.0, 0.0],
            solve_ivp_kwargs={"rtol": rtol, "atol": rtol * 1e-6},
            solve_ivp_method="RK45").outputs

    return _loosest(solve, error, repeat)


def _kernel(p, t_end, dt, every, repeat, clock=time.perf_counter):
    """The compiled EHSA kernel alone on inputs sampled beforehand [s]."""
    from servotwin.models import ehsa

    n = round(t_end / dt)
    t = np.arange(n + 1) * dt
    u_right, u_mid, u_left = simulate_module.inputs(st.step(9e-4), st.signals.Zero(), t)
    P = p.to_array()
    out = np.empty((n // every + 1, len(ehsa.CHANNELS)))
    counts = np.zeros(len(ehsa.LIMITS), dtype=np.int64)
    return best_ours(lambda: ehsa.run(P, ehsa.initial_state(p), dt, u_right, u_mid, u_left,
                                      every, out, counts), repeat, clock)


def _quiet(f):
    def run():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return f()
    return run


# ---------------------------------------------------------------------------------------
# batches: state-steps per second with metrics only
def batches(repeat):
    n = 5000  # the paper's 0.05 s at dt = 1e-5
    runs = {"msd": 200_000, "ehsa": 4_000, "ema": 4_000}
    # States the default sets integrate: the MSD (x, v); the EHSA with a first-order
    # valve, incompressible (XS, XJ, DXJ: PJ is algebraic); the rigid EMA (I, XJ, DXJ).
    states = {"msd": 2, "ehsa": 3, "ema": 3}
    jobs = {"msd": (st.MSD(), {"Krel": np.linspace(1e7, 1e9, runs["msd"])}),
            "ehsa": (st.EHSA.default(), {"GAP": np.linspace(2.0, 20.0, runs["ehsa"])}),
            "ema": (st.EMA.default(), {"GAP": np.linspace(1e4, 1e5, runs["ema"])})}
    out = {"steps": n, "threads": _threads(), "states": states}
    for model, (base, vary) in jobs.items():
        def run(base=base, vary=vary):
            return simulate_batch(base, vary=vary, command=STEP, keep="metrics")

        run()
        seconds = best(run, repeat)
        out[model] = {"runs": runs[model], "s": seconds,
                      "run_steps_per_s": runs[model] * n / seconds,
                      "state_steps_per_s": states[model] * runs[model] * n / seconds}
    return out


def _threads():
    """The threads a batch uses: the C core's (all the cores this process may use), or
    numba's for the code before it."""
    try:
        from servotwin.models.core import threads
    except ImportError:
        import numba

        return numba.get_num_threads()
    return threads(True)


def _kernels():
    """What steps the models: the C core (its library) or numba (its version)."""
    try:
        from servotwin.models import core
    except ImportError:
        import numba

        return f"numba {numba.__version__}"
    return f"C core {core.lib._name.rsplit('/', 1)[-1]}"


# ---------------------------------------------------------------------------------------
# the paper's claim: the equivalent against the full model, one run each
def paper_claim(repeat):
    """Time per run of the full model and of its equivalent on the paper's cases. Both
    give the 501 samples of 0.05 s at 1e-4 s: the full model steps at the default dt
    (1e-5 s) and keeps every 10th sample; the equivalent, exact at any step, steps at the
    sampling interval itself ("matched sampling") - and, for reference, also at 1e-5 s."""
    rows = {}
    for model in ("ehsa", "ema"):
        for case in cases():
            command = st.signals.parse(case.command, "command") if case.command else None
            load = st.signals.parse(case.load, "load") if case.load else None
            rows[f"{model}_{case.name}"] = _claim(case.params(model), command, load,
                                                  case.t_end, repeat)
    return rows


def _claim(p, command, load, t_end, repeat):
    eq = st.equivalent(p).msd
    full = best_ours(_quiet(lambda: st.simulate(p, command, load, t_end, every=10)),
                     repeat * 3)
    same_dt = best_ours(lambda: st.simulate(eq, command, load, t_end, every=10), repeat * 3)
    matched = best_ours(lambda: st.simulate(eq, command, load, t_end, dt=SAMPLE), repeat * 3)
    return {"full_s": full, "equivalent_same_dt_s": same_dt,
            "equivalent_matched_sampling_s": matched, "ratio_same_dt": full / same_dt,
            "ratio_matched_sampling": full / matched}


# ---------------------------------------------------------------------------------------
# our single runs in CPU time: what a shared machine's load does not add to
def cpu_times(repeat):
    """The calling thread's CPU time (time.thread_time, the best of many calls) of our
    single runs: the figures our ratios to the peers and the paper's claim divide by.
    A single run steps on the calling thread, so its CPU time is its time on a free core."""
    p, e = st.EHSA.default(), st.EMA.default()
    command = st.step(9e-4)
    m = st.MSD()
    dt, n = 1e-5, 100_000
    t = np.arange(n + 1) * dt
    u_right, _, u_left = simulate_module.inputs(command, st.signals.Zero(), t)
    runs = {
        "msd_kernel_1e5_steps_s": lambda: msd_model.run(m, dt, u_right, u_left),
        "msd_simulate_1e5_steps_s": lambda: st.simulate(m, command, t_end=n * dt, dt=dt),
        "ehsa_simulate_1s_s": _quiet(lambda: st.simulate(p, command, t_end=1.0)),
        "ehsa_step_case_full_s": _quiet(lambda: st.simulate(p, command, None, 0.05, every=10)),
        "ema_step_case_full_s": _quiet(lambda: st.simulate(e, command, None, 0.05, every=10)),
        "ehsa_step_case_equivalent_matched_s": lambda: st.simulate(
            st.equivalent(p).msd, command, None, 0.05, dt=SAMPLE),
        "ema_step_case_equivalent_matched_s": lambda: st.simulate(
            st.equivalent(e).msd, command, None, 0.05, dt=SAMPLE),
    }
    out = {name: _cpu_best(f, repeat) for name, f in runs.items()}
    out["ehsa_kernel_1s_s"] = _kernel(p, 1.0, 1e-5, 1, repeat * 10, time.thread_time)
    return out


def _cpu_best(f, repeat):
    """The least CPU time of at least 10x `repeat` calls, and of as many as take ~0.5 s
    (the short runs need hundreds for one that no other process disturbed)."""
    start = time.thread_time()
    f()
    once = max(time.thread_time() - start, 1e-6)
    return best(f, max(10 * repeat, min(1000, int(0.5 / once))), time.thread_time)


# ---------------------------------------------------------------------------------------
# start-up: a new user's first calls (an empty numba cache for code that has one), and
# `servotwin simulate ehsa` once the cache is filled
FIRST_BATCH = ("import time, numpy as np; import servotwin as st; "
               "b = st.simulate_batch; t = time.perf_counter(); "
               "b(st.EHSA.default(), vary={'GAP': np.linspace(2.0, 20.0, 4000)}, "
               "command='step:0.9mm', keep='metrics'); print(time.perf_counter() - t)")


def startup(repeat):
    code = ("import time; t = time.perf_counter(); import servotwin as st; "
            "st.simulate(st.EHSA.default(), 'step:0.9mm'); a = time.perf_counter() - t; "
            "b = st.simulate_batch; import numpy as np; "
            "t = time.perf_counter(); b(st.EHSA.default(), vary={'GAP': np.ones(2)}, "
            "command='step:0.9mm', t_end=1e-3, keep='metrics'); "
            "print(a, time.perf_counter() - t)")
    exe = os.path.join(os.path.dirname(sys.executable), "servotwin")
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                              text=True, check=True).stdout.split()
        out["first_call_compile_simulate_s"] = float(cold[0])
        out["first_call_compile_batch_s"] = float(cold[1])
    for name, command in (("first_servotwin_simulate_ehsa_wall_s", [exe, "simulate", "ehsa"]),
                          ("first_servotwin_paper_wall_s", [exe, "paper", "--out", "paper"]),
                          ("first_4000_run_batch_process_wall_s",
                           [sys.executable, "-c", FIRST_BATCH])):
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            start = time.perf_counter()
            done = subprocess.run(command, env=env, cwd=cache, capture_output=True, text=True,
                                  check=True)
            out[name] = time.perf_counter() - start
            if name.startswith("first_4000"):
                out["first_4000_run_batch_s"] = float(done.stdout.split()[-1])
    subprocess.run([exe, "simulate", "ehsa"], capture_output=True, check=True)  # warm cache
    out["warm_servotwin_simulate_ehsa_wall_s"] = best(
        lambda: subprocess.run([exe, "simulate", "ehsa"], capture_output=True, check=True),
        repeat)
    return out


# ---------------------------------------------------------------------------------------
# a 100,000-run Monte Carlo of the step case, here and on a local Dask cluster
def monte_carlo(samples):
    p = st.EHSA.default()
    tolerances = [sweep.tolerance("AJ", "2%", p), sweep.tolerance("GP", "5%", p),
                  sweep.tolerance("TSV", "10%:normal", p)]
    vary = sweep.monte_carlo(p, tolerances, samples, seed=1)
    start = time.perf_counter()
    here = sweep.run(p, vary, STEP)
    t_here = time.perf_counter() - start
    start = time.perf_counter()
    there = sweep.run(p, vary, STEP, scheduler="local")
    t_there = time.perf_counter() - start
    return {"samples": samples, "here_s": t_here, "dask_local_cluster_s": t_there,
            "identical_metrics": bool(here.identical(there)),
            "workers": os.cpu_count(),
            "max_rel_diff_median": float(np.median(here.max_rel_diff.values))}


# ---------------------------------------------------------------------------------------
SECTIONS = ("msd_single", "ehsa_matched", "batches", "paper_claim", "cpu_times", "startup",
            "monte_carlo")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip the 100,000-run Monte Carlo")
    parser.add_argument("--repeat", type=int, default=7, help="repeats per timing (best of)")
    parser.add_argument("--out", default=os.path.join(HERE, "results.json"),
                        help="where to write the figures (JSON)")
    parser.add_argument("--sections", default=None, metavar="A,B",
                        help=f"only these sections, of {', '.join(SECTIONS)}")
    parser.add_argument("--against", metavar="SRC",
                        help="another servotwin's src folder (e.g. the previous main's): run "
                             "the sections on both, alternately, and print them side by side")
    parser.add_argument("--against-python", default=sys.executable, metavar="PYTHON",
                        help="the Python that runs --against (one with its dependencies)")
    parser.add_argument("--against-out", default=os.path.join(HERE, "results-main.json"),
                        help="where to write --against's figures (JSON)")
    parser.add_argument("--rounds", type=int, default=3,
                        help="with --against: rounds of both (median taken; default 3)")
    args = parser.parse_args()
    repeat = 3 if args.quick else args.repeat
    chosen = args.sections.split(",") if args.sections else None
    if args.against:
        from side_by_side import compare

        compare(os.path.abspath(__file__), args,
                chosen or ["msd_single", "ehsa_matched", "batches", "paper_claim", "cpu_times"])
        return
    results = {"machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(),
                           "python": platform.python_version(),
                           "load_average_before": os.getloadavg(),
                           # OpenBLAS threads on tiny matrices stall on a busy machine.
                           "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS")},
               "versions": {"servotwin": st.__version__, "numpy": np.__version__,
                            "scipy": scipy.__version__, "control": control.__version__,
                            "kernels": _kernels(), "servotwin_from": st.__file__}}
    results["machine"]["utc"] = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    _quiet(lambda: st.simulate(st.EHSA.default(), STEP))()  # compile or load the kernels
    sections = {"msd_single": lambda: msd_single(repeat),
                "ehsa_matched": lambda: ehsa_matched(repeat),
                "batches": lambda: batches(repeat),
                "paper_claim": lambda: paper_claim(repeat),
                "cpu_times": lambda: cpu_times(repeat),
                "startup": lambda: startup(repeat),
                "monte_carlo": lambda: monte_carlo(100_000)}
    if chosen is None:
        chosen = [name for name in SECTIONS if not (args.quick and name == "monte_carlo")]
    for name in chosen:
        start = time.perf_counter()
        results[name] = sections[name]()
        print(f"[{name}: {time.perf_counter() - start:.1f} s]", file=sys.stderr)
    results["machine"]["load_average_after"] = os.getloadavg()
    with open(args.out, "w") as fh:
        json.dump(results, fh, indent=2)
        fh.write("\n")
    report(results)


def report(r):
    lines = [(f"load average before {r['machine']['load_average_before']}, "
              f"after {r['machine']['load_average_after']}")]
    for name, lines_of in (("msd_single", _msd_lines), ("ehsa_matched", _ehsa_lines),
                           ("batches", _batch_lines), ("paper_claim", _claim_lines),
                           ("cpu_times", _cpu_lines),
                           ("startup", _startup_lines), ("monte_carlo", _monte_carlo_lines)):
        if name in r:
            lines += lines_of(r[name])
    print("\n".join(lines))


def _msd_lines(m):
    return [
        "MSD, one run of 1e5 steps (target >= 500x):",
        (f"  ours {m['ours_kernel_s'] * 1e3:.3f} ms (kernel on sampled inputs), "
        f"{m['ours_simulate_s'] * 1e3:.3f} ms (st.simulate with a Signal)"),
        (f"  scipy.signal.lsim {m['lsim_s'] * 1e3:.1f} ms: {m['ratio_lsim_kernel']:.0f}x kernel, "
        f"{m['ratio_lsim_simulate']:.0f}x simulate"),
        (f"  control.forced_response {m['forced_response_s'] * 1e3:.1f} ms: "
        f"{m['ratio_forced_response_kernel']:.0f}x kernel, "
        f"{m['ratio_forced_response_simulate']:.0f}x simulate"),
    ]


def _ehsa_lines(e):
    lines = [
        "EHSA step case, matched accuracy <= 1e-6 of the peak:",
        (f"  ours dt = {e['ours']['dt']:g} s, error {e['ours']['error']:.2g}, "
        f"{e['ours']['s'] * 1e3:.3f} ms"),
    ]
    for method, v in e["solve_ivp"].items():
        lines.append(f"  solve_ivp {method}: " + (f"rtol {v['rtol']:g}, {v['s'] * 1e3:.1f} ms"
                                                  if v else "did not reach the accuracy"))
    io = e["input_output_response"]
    return lines + [
        f"  ours, kernel alone: {e['ours']['kernel_s'] * 1e3:.3f} ms",
        (f"  fastest solve_ivp / ours = {e['ratio_fastest_solve_ivp']:.0f}x st.simulate, "
        f"{e['ratio_fastest_solve_ivp_kernel']:.0f}x kernel (target >= 20x)"),
        "  control.input_output_response: " + (
            f"rtol {io['rtol']:g}, {io['s'] * 1e3:.1f} ms, "
            f"{e['ratio_input_output_response']:.0f}x st.simulate, "
            f"{e['ratio_input_output_response_kernel']:.0f}x kernel (target >= 100x)"
            if io else "did not reach the accuracy"),
        (f"  1 s at the default dt: {e['one_second_default_dt_s'] * 1e3:.2f} ms with "
        f"st.simulate, {e['one_second_default_dt_kernel_s'] * 1e3:.2f} ms kernel "
        f"(target <= 5 ms; its CPU time {e['one_second_default_dt_kernel_cpu_s'] * 1e3:.2f} "
        "ms)"),
    ]


def _batch_lines(b):
    lines = [f"Batches, metrics only, {b['threads']} threads (targets MSD >= 2e9, EHSA >= 6e7):"]
    for model in ("msd", "ehsa", "ema"):
        v = b[model]
        lines.append(f"  {model}: {v['runs']} runs, {v['s']:.2f} s, {v['state_steps_per_s']:.3g} "
                     f"state-steps/s ({b['states'][model]} states), "
                     f"{v['run_steps_per_s']:.3g} run-steps/s")
    return lines


def _claim_lines(claim):
    lines = ["Paper's claim, full model / equivalent per run, 501 samples of 0.05 s:"]
    for name, v in claim.items():
        lines.append(f"  {name}: full {v['full_s'] * 1e3:.3f} ms; equivalent "
                     f"{v['equivalent_matched_sampling_s'] * 1e3:.3f} ms at dt 1e-4 "
                     f"({v['ratio_matched_sampling']:.1f}x), "
                     f"{v['equivalent_same_dt_s'] * 1e3:.3f} ms at dt 1e-5 "
                     f"({v['ratio_same_dt']:.1f}x)")
    return lines


def _cpu_lines(c):
    return ["Our single runs, CPU time of the calling thread:"] + [
        f"  {name}: {seconds * 1e3:.4f} ms" for name, seconds in c.items()]


def _startup_lines(s):
    return [
        (f"Start-up: first call {s['first_call_compile_simulate_s']:.2f} s (simulate), "
        f"{s['first_call_compile_batch_s']:.2f} s more (batch); warm "
        f"`servotwin simulate ehsa` {s['warm_servotwin_simulate_ehsa_wall_s']:.2f} s wall"),
        (f"Fresh install (empty numba cache): first `servotwin simulate ehsa` "
        f"{s['first_servotwin_simulate_ehsa_wall_s']:.2f} s wall (target <= 2 s), first "
        f"`servotwin paper` {s['first_servotwin_paper_wall_s']:.2f} s (target <= 8 s), "
        f"first 4,000-run batch {s['first_4000_run_batch_s']:.2f} s (target <= 2 s; "
        f"{s['first_4000_run_batch_process_wall_s']:.2f} s with the new process)"),
    ]


def _monte_carlo_lines(mc):
    return [(f"Monte Carlo {mc['samples']} runs: here {mc['here_s']:.1f} s, local "
             f"Dask cluster {mc['dask_local_cluster_s']:.1f} s, identical metrics: "
             f"{mc['identical_metrics']}")]


if __name__ == "__main__":
    main()
