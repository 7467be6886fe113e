"""The hand-made direction mutants of issue 17 and their kind in the EMA, batch and C
paths (docs/mutation.md), each applied to a scratch copy and run against the tests that
should kill it:

    python tools/mutants_by_hand.py [NAME-FRAGMENT ...]

prints KILLED or SURVIVED per mutant; the tree itself is never changed. A mutant of the
C core (src/servotwin/core) is built as tools/mutate_c.py builds its mutants (-O1, in a
scratch directory) and loaded through SERVOTWIN_CORE; a mutant of a Python module runs
on a scratch copy of src/ and tests/ with the unmutated core built the same way.
"""
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mutate_c import CORE, Build, blank_comments, includes

SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (name, file, source text, its mutant, the tests that kill it)
MUTANTS = [
    ('monitor threshold one-sided (update)', 'src/servotwin/core/monitor.c',
     'int flags = (fabs(u) > s[MON_C])',
     'int flags = (u > s[MON_C])',
     'tests/test_directions.py -k threshold'),
    ('monitor threshold one-sided (replay)', 'src/servotwin/core/monitor.c',
     'int fl = (fabs(u) > c)',
     'int fl = (u > c)',
     'tests/test_directions.py -k threshold'),
    ('metrics overshoot without direction (|change|)', 'src/servotwin/analysis/metrics.py',
     'u = (x - x[0]) / change',
     'u = (x - x[0]) / abs(change)',
     "tests/test_directions.py -k 'overshoots_22_6 or falling'"),
    ('metrics overshoot without direction (max x)', 'src/servotwin/analysis/metrics.py',
     '"overshoot": max(0.0, float(np.max(u)) - 1.0)}',
     '"overshoot": max(0.0, float(np.max(x) - x[-1]) / change)}',
     "tests/test_directions.py -k 'overshoots_22_6 or falling'"),
    ('batch overshoot sign slipped (bottom - final)', 'src/servotwin/core/full_batch.h',
     'return st_max(final - bottom, 0.0) / -final;',
     'return st_max(bottom - final, 0.0) / -final;',
     "tests/test_directions.py -k 'msd_batch'"),
    ('batch overshoot sign slipped (/ final)', 'src/servotwin/core/full_batch.h',
     'return st_max(final - bottom, 0.0) / -final;',
     'return st_max(final - bottom, 0.0) / final;',
     "tests/test_directions.py -k 'msd_batch'"),
    ('msd_batch peak one-sided', 'src/servotwin/core/batch.c',
     'int bigger = fabs(x[i]) > fabs(peak[i]);',
     'int bigger = x[i] > peak[i];',
     "tests/test_directions.py -k 'msd_batch'"),
    ('full_batch peak one-sided', 'src/servotwin/core/full_batch.h',
     'if (fabs(XJ) > fabs(e->peak)) {',
     'if (XJ > e->peak) {',
     "tests/test_directions.py -k 'full_batch'"),
    ('metrics limit use one-sided', 'src/servotwin/analysis/metrics.py',
     'peak = float(np.max(np.abs(result[name])))',
     'peak = float(np.max(result[name]))',
     "tests/test_directions.py -k 'negative_step_uses'"),
    ('metrics peak rate one-sided', 'src/servotwin/analysis/metrics.py',
     'peak = float(np.max(np.abs(rate)))',
     'peak = float(np.max(rate))',
     "tests/test_directions.py -k 'negative_step_uses or no_load_speed'"),
    ('ehsa current-limit count one-sided', 'src/servotwin/core/ehsa.c',
     'counts[0] += fabs(r[5]) > K->CorM;',
     'counts[0] += r[5] > K->CorM;',
     'tests/test_directions.py -k ehsa_is_odd'),
    ('ema voltage-limit count one-sided', 'src/servotwin/core/ema.c',
     'counts[0] += fabs(r[5]) > K->VSAT;',
     'counts[0] += r[5] > K->VSAT;',
     'tests/test_directions.py -k ema_is_odd'),
    ('ema end-stop count one-sided', 'src/servotwin/core/ema.c',
     'counts[3] += fabs(x[3]) >= K->XJM;',
     'counts[3] += x[3] >= K->XJM;',
     'tests/test_directions.py -k ema_is_odd'),
    ('clip one-sided (EHSA, EMA)', 'src/servotwin/core/components.h',
     'return st_min(st_max(x, -limit), limit);',
     'return st_min(x, limit);',
     "tests/test_directions.py -k 'is_odd'"),
    ('end stop without its negative side', 'src/servotwin/core/components.h',
     '} else if (*x < -limit) {\n        *x = -limit;\n        *v = st_max(*v, 0.0);\n    }',
     '}',
     "tests/test_directions.py -k 'negative_end_stop'"),
    ('breakaway one-sided', 'src/servotwin/core/components.h',
     'int stuck = fabs(active) <= FSJ;',
     'int stuck = active <= FSJ;',
     "tests/test_directions.py -k 'static_friction'"),
    ('ehsa pressure gain without the leakage factor', 'src/servotwin/core/ehsa.c',
     'K->px = P[EHSA_GP] / lam;',
     'K->px = P[EHSA_GP];',
     'tests/test_terms.py'),
    ('ehsa valve damping without the leakage factor', 'src/servotwin/core/ehsa.c',
     'K->pv = P[EHSA_GP] / P[EHSA_GQ] * P[EHSA_AJ] / lam;',
     'K->pv = P[EHSA_GP] / P[EHSA_GQ] * P[EHSA_AJ];',
     'tests/test_terms.py -k damper'),
    ('ehsa compressible leakage dropped', 'src/servotwin/core/ehsa.c',
     'K->leak = P[EHSA_GQ] / P[EHSA_GP] + P[EHSA_CLK];',
     'K->leak = P[EHSA_GQ] / P[EHSA_GP];',
     "tests/test_terms.py -k 'compressible or True'"),
    ('ehsa compressible leakage sign', 'src/servotwin/core/ehsa.c',
     'K->leak = P[EHSA_GQ] / P[EHSA_GP] + P[EHSA_CLK];',
     'K->leak = P[EHSA_GQ] / P[EHSA_GP] - P[EHSA_CLK];',
     "tests/test_terms.py -k 'compressible or True'"),
    ('equivalent Cass without the leakage factor', 'src/servotwin/equivalence/derive.py',
     'Cass=p.CJ + p.GP / p.GQ * p.AJ**2 / lam + p.GAS * gain',
     'Cass=p.CJ + p.GP / p.GQ * p.AJ**2 + p.GAS * gain',
     'tests/test_terms.py -k damper'),
    ('equivalent forgets Kaer', 'src/servotwin/equivalence/derive.py',
     'msd = MSD(M=p.MJ, Kass=p.Kaer,',
     'msd = MSD(M=p.MJ, Kass=0.0,',
     'tests/test_paper_numbers.py -k stiff'),
    ('ehsa dynamic friction halved', 'src/servotwin/core/ehsa.c',
     ': K->FDJ * fdir;',
     ': 0.5 * K->FDJ * fdir;',
     'tests/test_ehsa_physics.py -k coulomb'),
    ('ema back-EMF from the surface, not the rotor', 'src/servotwin/core/ema.c',
     'double vm = K->rigid ? DXJ : VM;',
     'double vm = DXJ;',
     'tests/test_terms.py -k ema'),
    ('ema current loop on the wrong sign', 'src/servotwin/core/ema.c',
     'double u_raw = a - K->KI * i;',
     'double u_raw = a + K->KI * i;',
     'tests/test_terms.py -k ema'),
    ('metrics settling interpolation (e0 + e1)', 'src/servotwin/analysis/metrics.py',
     '(e0 - band) / (e0 - e1)',
     '(e0 - band) / (e0 + e1)',
     'tests/test_metric_laws.py'),
    ('metrics slope from the right limit', 'src/servotwin/analysis/metrics.py',
     'command.rate(t[-1:], left=True)',
     'command.rate(t[-1:], left=False)',
     'tests/test_metric_laws.py'),
    ('a full run starts XJ from the third state (EHSA: PJ)', 'src/servotwin/core/full_batch.h',
     '            x[j] = x0[j];         ',
     '            x[j] = x0[j == 3 ? 2 : j];',
     'tests/test_directions.py -k segments'),
    ('ehsa counts sticking with no static friction', 'src/servotwin/core/ehsa.c',
     'counts[4] += K->FSJ > 0.0',
     'counts[4] += K->FSJ > -1.0',
     'tests/test_directions.py -k never_sticks'),
    ('metrics slope guard over one step, not the run', 'src/servotwin/analysis/metrics.py',
     '/ (t[-1] - t[0])',
     '/ (t[+1] - t[0])',
     'tests/test_metric_laws.py'),
    ('metrics crossing one interval late', 'src/servotwin/analysis/metrics.py',
     'return float(t[k - 1] + (level - u[k - 1])',
     'return float(t[k - 0] + (level - u[k - 1])',
     'tests/test_metric_laws.py'),
    ('metrics start one sample late', 'src/servotwin/analysis/metrics.py',
     'return int(active[0]) if active.size else 0',
     'return int(active[1]) if active.size else 0',
     'tests/test_metric_laws.py'),
    ('msd velocity written one row early', 'src/servotwin/core/msd.c',
     '                v[row] = vs;',
     '                v[row - 1] = vs;',
     'tests/test_terms.py -k velocity'),
    ('msd initial kick from the rate, not the wall', 'src/servotwin/core/msd.c',
     'vs = v0 + g[16] * (c.vr[0] - c.vl[0]);',
     'vs = v0 + g[16] * (c.rr[0] - c.vl[0]);',
     'tests/test_terms.py -k kick'),
    ('ema four-case friction only with both FSJ and FDJ', 'src/servotwin/core/ema.c',
     '(K->FSJ > 0.0 || K->FDJ > 0.0)',
     '(K->FSJ > 0.0 && K->FDJ > 0.0)',
     'tests/test_directions.py -k alone'),
    ("equivalence note's residual error ratio/(1 - ratio)", 'src/servotwin/equivalence/derive.py',
     '{ratio / (1 + ratio):.1%}',
     '{ratio / (1 - ratio):.1%}',
     'tests/test_terms.py -k stiffness_note'),
    ('karnopp hold only for a friction above 1 N', 'src/servotwin/core/components.h',
     'return (FSJ > 0.0 && fabs(v) < DV',
     'return (FSJ > 1.0 && fabs(v) < DV',
     'tests/test_terms_c.py -k karnopp'),
    ('cusum sums allowed below zero', 'src/servotwin/core/monitor.c',
     'static inline double positive(double x) { return x > 0.0 ? x : 0.0; }',
     'static inline double positive(double x) { return x > -1.0 ? x : 0.0; }',
     'tests/test_terms_monitor.py -k cusum'),
    ('replay forgets the model-error filter state', 'src/servotwin/core/monitor.c',
     '    for (int j = 0; j < 2 * ST_LAGUERRE; j++)\n        s[MON_L0 + j] = phi[j];\n    s[MON_ALARM] = (double)alarm;',
     '    s[MON_ALARM] = (double)alarm;',
     'tests/test_terms_monitor.py -k two_parts'),
    ('ema kick into a compliant rotor times its mass', 'src/servotwin/core/ema.c',
     'x[2] = x[2] + push * K->irotor;',
     'x[2] = x[2] + push / K->irotor;',
     'tests/test_terms_c.py -k kick'),
    ('laguerre features written to the first row only', 'src/servotwin/core/monitor.c',
     'out[2 * ST_LAGUERRE * k + j] = phi[j];',
     'out[2 / ST_LAGUERRE * k + j] = phi[j];',
     'tests/test_terms_monitor.py -k dc_gain'),
    ("MSD step's load term from the wrong coefficient", 'src/servotwin/core/msd.h',
     'g[15 * stride] * l[2]',
     'g[16 * stride] * l[2]',
     'tests/test_terms_c.py -k batch'),
    ("batch equivalent's first kick divided by the jump", 'src/servotwin/core/full_batch.h',
     'e->v = g[16 * runs] * (ur[0] - ul[0]);',
     'e->v = g[16 * runs] / (ur[0] - ul[0]);',
     'tests/test_terms_c.py -k batch'),
    ("second-order valve's lag 3 ZSV/WSV", 'src/servotwin/equivalence/derive.py',
     'lag = 0.0 if math.isinf(p.WSV) else 2.0 * p.ZSV / p.WSV',
     'lag = 0.0 if math.isinf(p.WSV) else 3.0 * p.ZSV / p.WSV',
     'tests/test_terms_equivalence.py'),
    ('friction note only with both FSJ and FDJ', 'src/servotwin/equivalence/derive.py',
     'if getattr(p, "FSJ", 0.0) > 0 or getattr(p, "FDJ", 0.0) > 0:',
     'if getattr(p, "FSJ", 0.0) > 0 and getattr(p, "FDJ", 0.0) > 0:',
     'tests/test_terms_equivalence.py'),
    ("msd kick on sampled inputs with the jump's sign slipped", 'src/servotwin/core/msd.c',
     'kick * (u_right[3 * (k + 1)] - ul[0])',
     'kick * (u_right[3 * (k + 1)] + ul[0])',
     'tests/test_terms_c.py -k own_step'),
    ("msd batch reads the load for the command's rate", 'src/servotwin/core/batch.c',
     'r1 = ur[3 * k + 1], r2',
     'r1 = ur[3 * k + 2], r2',
     'tests/test_terms_c.py -k ramp_and_a_load'),
    ('chirp encoded as a sine', 'src/servotwin/models/signal_spec.py',
     'STEP, RAMP, SINE, CHIRP, TABLE = 1, 2, 3, 4, 5',
     'STEP, RAMP, SINE, CHIRP, TABLE = 1, 2, 3, 3, 5',
     'tests/test_terms_signals.py -k chirp'),
    ("chirp's end taken as the run's", 'src/servotwin/models/signal_spec.py',
     't1 = t_last if part.t1 is None else part.t1',
     't1 = t_last if part.t1 is not None else part.t1',
     'tests/test_terms_signals.py -k chirp'),
    ("chirp's rate sign slipped (right limit)", 'src/servotwin/core/signal.c',
     's[2] += t >= t0 ? rate : 0.0;\n    s[3] += t > t0 ? rate : 0.0;\n}',
     's[2] -= t >= t0 ? rate : 0.0;\n    s[3] += t > t0 ? rate : 0.0;\n}',
     'tests/test_terms_signals.py -k rate'),
]


def _run(tests, cwd, library):
    env = dict(os.environ, SERVOTWIN_CORE=str(library), PYTHONDONTWRITEBYTECODE="1",
               PYTHONPATH=os.path.join(cwd, "src"))
    return subprocess.run(f"{sys.executable} -m pytest -x -q -p no:cacheprovider {tests}",
                          shell=True, cwd=cwd, env=env, capture_output=True, text=True,
                          check=False).returncode


def main(selected=None):
    work = tempfile.mkdtemp(prefix="kill17-")
    for d in ("src", "tests"):
        shutil.copytree(os.path.join(SRC, d), os.path.join(work, d),
                        ignore=shutil.ignore_patterns("__pycache__", ".hypothesis", "_core*"))
    shutil.copy(os.path.join(SRC, "pyproject.toml"), work)
    sources = {p.name: blank_comments(p.read_text()) for p in sorted(CORE.iterdir())
               if p.suffix in (".c", ".h")}
    os.mkdir(os.path.join(work, "build"))
    build = Build(os.path.join(work, "build"), sources)
    original = pathlib.Path(work, "core.so")
    build.link({}, original)
    for name, path, old, new, tests in MUTANTS:
        if selected and not any(s in name for s in selected):
            continue
        if path.startswith("src/servotwin/core/"):
            core = os.path.basename(path)
            text = sources[core]
            assert text.count(old) == 1, (name, text.count(old))
            objects = build.mutant(core, text.replace(old, new), includes(core, sources))
            assert objects is not None, (name, "does not compile")
            library = pathlib.Path(work, "mutant.so")
            build.link(objects, library)
            rc = _run(tests, work, library)
        else:
            f = pathlib.Path(work, path)
            orig = f.read_text()
            assert orig.count(old) == 1, (name, orig.count(old))
            f.write_text(orig.replace(old, new))
            rc = _run(tests, work, original)
            f.write_text(orig)
        verdict = {0: "SURVIVED", 1: "KILLED  "}.get(rc, f"rc={rc}  ")
        print(f"{verdict} {name}  [{path}]  by {tests}", flush=True)
    shutil.rmtree(work)


if __name__ == "__main__":
    main(sys.argv[1:])
