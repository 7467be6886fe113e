"""The hand-made direction mutants of issue 17 and their kind in the EMA, batch and
kernel paths (docs/mutation.md), each applied to a scratch copy of the tree and run
against the tests that should kill it:

    python tools/mutants_by_hand.py [NAME-FRAGMENT ...]

prints KILLED or SURVIVED per mutant; the tree itself is never changed. Run under
NUMBA_DISABLE_JIT=1, as tools/mutation.sh runs (no recompile, no stale kernel cache).
"""
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (name, file, source text, its mutant, the tests that kill it)
MUTANTS = [
    ('monitor threshold one-sided (_advance)', 'src/servotwin/monitor.py',
     '    if abs(u) > s[C]:',
     '    if u > s[C]:',
     'tests/test_directions.py -k threshold'),
    ('monitor threshold one-sided (_replay)', 'src/servotwin/monitor.py',
     'fl = int(abs(u) > c)',
     'fl = int(u > c)',
     'tests/test_directions.py -k threshold'),
    ('metrics overshoot without direction (|change|)', 'src/servotwin/metrics.py',
     'u = (x - x[0]) / change',
     'u = (x - x[0]) / abs(change)',
     "tests/test_directions.py -k 'overshoots_22_6 or falling'"),
    ('metrics overshoot without direction (max x)', 'src/servotwin/metrics.py',
     '"overshoot": max(0.0, float(np.max(u)) - 1.0)}',
     '"overshoot": max(0.0, float(np.max(x) - x[-1]) / change)}',
     "tests/test_directions.py -k 'overshoots_22_6 or falling'"),
    ('msd_batch overshoot sign slipped (bottom - final)', 'src/servotwin/models/msd_batch.py',
     'return max(final - bottom, 0.0) / -final',
     'return max(bottom - final, 0.0) / -final',
     "tests/test_directions.py -k 'msd_batch'"),
    ('msd_batch overshoot sign slipped (/ final)', 'src/servotwin/models/msd_batch.py',
     'return max(final - bottom, 0.0) / -final',
     'return max(final - bottom, 0.0) / final',
     "tests/test_directions.py -k 'msd_batch'"),
    ('msd_batch peak one-sided', 'src/servotwin/models/msd_batch.py',
     'bigger = abs(x) > abs(peak)',
     'bigger = x > peak',
     "tests/test_directions.py -k 'msd_batch'"),
    ('full_batch peak one-sided', 'src/servotwin/models/full_batch.py',
     'if abs(XJ) > abs(peak):',
     'if XJ > peak:',
     "tests/test_directions.py -k 'full_batch'"),
    ('metrics limit use one-sided', 'src/servotwin/metrics.py',
     'peak = float(np.max(np.abs(result[name])))',
     'peak = float(np.max(result[name]))',
     "tests/test_directions.py -k 'negative_step_uses'"),
    ('metrics peak rate one-sided', 'src/servotwin/metrics.py',
     'peak = float(np.max(np.abs(rate)))',
     'peak = float(np.max(rate))',
     "tests/test_directions.py -k 'negative_step_uses or no_load_speed'"),
    ('ehsa current-limit count one-sided', 'src/servotwin/models/ehsa.py',
     'if abs(r[5]) > K[K_CORM]:',
     'if r[5] > K[K_CORM]:',
     'tests/test_directions.py -k ehsa_is_odd'),
    ('ema voltage-limit count one-sided', 'src/servotwin/models/ema.py',
     'if abs(r[5]) > P[VSAT]:',
     'if r[5] > P[VSAT]:',
     'tests/test_directions.py -k ema_is_odd'),
    ('ema end-stop count one-sided', 'src/servotwin/models/ema.py',
     'if abs(XJ) >= P[XJM]:',
     'if XJ >= P[XJM]:',
     'tests/test_directions.py -k ema_is_odd'),
    ('clip one-sided (EHSA, EMA)', 'src/servotwin/models/components.py',
     'return min(max(x, -limit), limit)',
     'return min(x, limit)',
     "tests/test_directions.py -k 'is_odd'"),
    ('end stop without its negative side', 'src/servotwin/models/components.py',
     '    if x < -limit:\n        return -limit, max(v, 0.0)\n',
     '',
     "tests/test_directions.py -k 'negative_end_stop'"),
    ('breakaway one-sided', 'src/servotwin/models/components.py',
     'stuck = abs(active) <= FSJ',
     'stuck = active <= FSJ',
     "tests/test_directions.py -k 'static_friction'"),
    ('ehsa pressure gain without the leakage factor', 'src/servotwin/models/ehsa.py',
     'P[WSV] ** 2, 2.0 * P[ZSV] * P[WSV], P[GP] / lam,',
     'P[WSV] ** 2, 2.0 * P[ZSV] * P[WSV], P[GP],',
     'tests/test_terms.py'),
    ('ehsa valve damping without the leakage factor', 'src/servotwin/models/ehsa.py',
     'P[GP] / P[GQ] * P[AJ] / lam,',
     'P[GP] / P[GQ] * P[AJ],',
     'tests/test_terms.py -k damper'),
    ('ehsa compressible leakage dropped', 'src/servotwin/models/ehsa.py',
     'P[GQ] / P[GP] + P[CLK]',
     'P[GQ] / P[GP]',
     "tests/test_terms.py -k 'compressible or True'"),
    ('ehsa compressible leakage sign', 'src/servotwin/models/ehsa.py',
     'P[GQ] / P[GP] + P[CLK]',
     'P[GQ] / P[GP] - P[CLK]',
     "tests/test_terms.py -k 'compressible or True'"),
    ('equivalent Cass without the leakage factor', 'src/servotwin/equivalence.py',
     'Cass=p.CJ + p.GP / p.GQ * p.AJ**2 / lam + p.GAS * gain',
     'Cass=p.CJ + p.GP / p.GQ * p.AJ**2 + p.GAS * gain',
     'tests/test_terms.py -k damper'),
    ('equivalent forgets Kaer', 'src/servotwin/equivalence.py',
     'msd = MSD(M=p.MJ, Kass=p.Kaer,',
     'msd = MSD(M=p.MJ, Kass=0.0,',
     'tests/test_paper_numbers.py -k stiff'),
    ('ehsa dynamic friction halved', 'src/servotwin/models/ehsa.py',
     'ff = K[K_FDJ] * fdir',
     'ff = 0.5 * K[K_FDJ] * fdir',
     'tests/test_ehsa_physics.py -k coulomb'),
    ('ema back-EMF from the surface, not the rotor', 'src/servotwin/models/ema.py',
     'vm = DXJ if rigid else VM',
     'vm = DXJ',
     'tests/test_terms.py -k ema'),
    ('ema current loop on the wrong sign', 'src/servotwin/models/ema.py',
     'u_raw = a - P[KI] * i',
     'u_raw = a + P[KI] * i',
     'tests/test_terms.py -k ema'),
    ('metrics settling interpolation (e0 + e1)', 'src/servotwin/metrics.py',
     '(e0 - band) / (e0 - e1)',
     '(e0 - band) / (e0 + e1)',
     'tests/test_metric_laws.py'),
    ('metrics slope from the right limit', 'src/servotwin/metrics.py',
     'command.rate(t[-1:], left=True)',
     'command.rate(t[-1:], left=False)',
     'tests/test_metric_laws.py'),
    ('ehsa run starts XJ from the pressure state', 'src/servotwin/models/ehsa.py',
     'x0[0], x0[1], x0[2], x0[3], x0[4]\n    borello',
     'x0[0], x0[1], x0[2], x0[2], x0[4]\n    borello',
     'tests/test_directions.py -k segments'),
    ('ehsa counts sticking with no static friction', 'src/servotwin/models/ehsa.py',
     'if K[K_FSJ] > 0.0 and (stuck',
     'if K[K_FSJ] > -1.0 and (stuck',
     'tests/test_directions.py -k never_sticks'),
    ('metrics slope guard over one step, not the run', 'src/servotwin/metrics.py',
     '/ (t[-1] - t[0])',
     '/ (t[+1] - t[0])',
     'tests/test_metric_laws.py'),
    ('metrics crossing one interval late', 'src/servotwin/metrics.py',
     'return float(t[k - 1] + (level - u[k - 1])',
     'return float(t[k - 0] + (level - u[k - 1])',
     'tests/test_metric_laws.py'),
    ('metrics start one sample late', 'src/servotwin/metrics.py',
     'return int(active[0]) if active.size else 0',
     'return int(active[1]) if active.size else 0',
     'tests/test_metric_laws.py'),
    ('msd velocity written one row early', 'src/servotwin/models/msd.py',
     '        out[k + 1, 1] = v',
     '        out[k + 0, 1] = v',
     'tests/test_terms.py -k velocity'),
    ('msd initial kick from the rate, not the wall', 'src/servotwin/models/msd.py',
     'kick * (u_right[0, 0] - u_left[0, 0])',
     'kick * (u_right[0, 0] - u_left[0, 1])',
     'tests/test_terms.py -k kick'),
    ('ema four-case friction only with both FSJ and FDJ', 'src/servotwin/models/ema.py',
     '(P[FSJ] > 0.0 or P[FDJ] > 0.0)',
     '(P[FSJ] > 0.0 and P[FDJ] > 0.0)',
     'tests/test_directions.py -k alone'),
    ("equivalence note's residual error ratio/(1 - ratio)", 'src/servotwin/equivalence.py',
     '{ratio / (1 + ratio):.1%}',
     '{ratio / (1 - ratio):.1%}',
     'tests/test_terms.py -k stiffness_note'),
]


def main(selected=None):
    work = tempfile.mkdtemp(prefix="kill17-")
    for d in ("src", "tests"):
        shutil.copytree(os.path.join(SRC, d), os.path.join(work, d),
                        ignore=shutil.ignore_patterns("__pycache__", ".hypothesis"))
    shutil.copy(os.path.join(SRC, "pyproject.toml"), work)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONDONTWRITEBYTECODE="1",
               PYTHONPATH=os.path.join(work, "src"))
    for name, path, old, new, tests in MUTANTS:
        if selected and not any(s in name for s in selected):
            continue
        f = pathlib.Path(work, path)
        orig = f.read_text()
        assert orig.count(old) == 1, (name, orig.count(old))
        f.write_text(orig.replace(old, new))
        rc = subprocess.run(f"python -m pytest -x -q -p no:cacheprovider {tests}", shell=True,
                            cwd=work, env=env, capture_output=True, text=True,
                            check=False).returncode
        f.write_text(orig)
        verdict = {0: "SURVIVED", 1: "KILLED  "}.get(rc, f"rc={rc}  ")
        print(f"{verdict} {name}  [{path}]  by {tests}", flush=True)
    shutil.rmtree(work)


if __name__ == "__main__":
    main(sys.argv[1:])
