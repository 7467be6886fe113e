#!/usr/bin/env bash
# Mutation testing of the physics and analysis modules with cosmic-ray (docs/mutation.md).
#
#   tools/mutation.sh                  every module of tools/mutation/*.toml, one by one
#   tools/mutation.sh metrics ehsa     only these sessions
#   MUTATION_SAMPLE=80 tools/mutation.sh ehsa   a seeded random sample of 80 mutants
#                                      (an estimate of the kill rate, in less time)
#   tools/mutation.sh --survivors metrics   only the survivors of the last session, on
#                                      the tests as they are now (after writing tests)
#
# Each session mutates a scratch copy of the working tree (never the tree itself, so an
# interrupted run leaves no mutant behind), runs the module's fast test selection once
# unmutated (the baseline must pass), then once per mutant, and writes
# $MUTATION_DIR/<name>.txt (the report: every mutant, its diff and whether it was killed)
# and a line of $MUTATION_DIR/summary.txt (time, mutants, kill rate). Mutants of @njit code run with NUMBA_DISABLE_JIT=1:
# the kernels execute as the Python they are written in, so no mutant waits for a
# recompile and none is masked by numba's cache, which tracks the file a kernel is
# defined in but not the files it inlines (a mutant of components.py would otherwise
# leave the cached EHSA and EMA kernels as they were).
set -euo pipefail
survivors=0
if [ "${1:-}" = "--survivors" ]; then
    survivors=1
    shift
fi
root=$(cd "$(dirname "$0")/.." && pwd)
work=${MUTATION_DIR:-${TMPDIR:-/tmp}/servotwin-mutation}
if [ $# -eq 0 ]; then
    set -- $(cd "$root/tools/mutation" && ls *.toml | grep -v '^operators.toml$' | sed 's/\.toml$//')
fi
mkdir -p "$work"
tree="$work/tree"
rm -rf "$tree"
mkdir -p "$tree"
(cd "$root" && tar --exclude=__pycache__ --exclude=.hypothesis -cf - pyproject.toml src tests) \
    | tar -xf - -C "$tree"
export NUMBA_DISABLE_JIT=1 PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$tree/src"
cd "$tree"
for name in "$@"; do
    config="$work/$name.toml"
    session="$work/$name.sqlite"
    cat "$root/tools/mutation/$name.toml" "$root/tools/mutation/operators.toml" > "$config"
    if [ $survivors -eq 1 ]; then
        start=$(date +%s)
        python "$root/tools/mutation_rerun.py" "$session" "$config"
        cr-report --show-diff "$session" > "$work/$name.txt"
        echo "$name (survivors run again): $(( $(date +%s) - start )) s," \
             "$(python "$root/tools/mutation_summary.py" "$session")" | tee -a "$work/summary.txt"
        continue
    fi
    rm -f "$session"
    start=$(date +%s)
    cosmic-ray init "$config" "$session"
    cr-filter-operators "$session" "$config"
    if grep -q 'line-filter' "$config"; then
        cr-filter-lines --config "$config" "$session"
    fi
    if [ -n "${MUTATION_SAMPLE:-}" ]; then
        python "$root/tools/mutation_sample.py" "$session" "$MUTATION_SAMPLE"
    fi
    cosmic-ray baseline "$config"
    cosmic-ray exec "$config" "$session"
    cr-report --show-diff "$session" > "$work/$name.txt"
    echo "$name: $(( $(date +%s) - start )) s, $(python "$root/tools/mutation_summary.py" "$session")" \
        | tee -a "$work/summary.txt"
done
