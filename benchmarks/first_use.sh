#!/bin/bash
# A new user's first calls on a fresh install, each in a new process in an empty folder
# with empty matplotlib and numba caches; one line per figure with its wall and CPU time
# and the load average read just before (the machine may be shared).
#
#   python3 -m venv /tmp/fresh && /tmp/fresh/bin/pip install .
#   benchmarks/first_use.sh /tmp/fresh/bin [TAG] [BASELINE_SUMMARY_MD]
set -u
BIN=$1
TAG=${2:-first-use}
BASELINE=${3:-}
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
cd "$d"
export MPLCONFIGDIR=$d/mpl NUMBA_CACHE_DIR=$d/numba

timed() {
    local load
    load=$(cut -d' ' -f1 /proc/loadavg)
    /usr/bin/time -f "%e %U %S" -o "$d/time" "$@" > "$d/out" 2> "$d/err" || {
        echo "failed: $*"; cat "$d/err"; return 1; }
    read -r wall user sys < "$d/time"
    echo "wall $wall cpu $(echo "$user + $sys" | bc) load $load"
}

echo "$TAG simulate_ehsa $(timed "$BIN/servotwin" simulate ehsa)"
echo "$TAG paper $(timed "$BIN/servotwin" paper --out paper)"
batch=$(timed "$BIN/python" -c "import time, numpy as np; import servotwin as st; from servotwin.simulation.batch import simulate_batch as b; t = time.perf_counter(); b(st.EHSA.default(), vary={'GAP': np.linspace(2.0, 20.0, 4000)}, command='step:0.9mm', keep='metrics'); print(time.perf_counter() - t)")
echo "$TAG batch4000 in-process $(tail -1 "$d/out") s; process $batch"
if [ -n "$BASELINE" ]; then
    if diff -q paper/summary.md "$BASELINE" > /dev/null; then
        echo "$TAG paper summary.md identical to $BASELINE"
    else
        echo "$TAG paper summary.md DIFFERS from $BASELINE"
    fi
fi
