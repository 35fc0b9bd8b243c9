#!/usr/bin/env bash
# Guard for the dense interior point of bench_realtime_qp (n = 60, m = 120): builds the
# benchmark at an older commit (default 84da34c, before the dense path regressed) from a
# `git archive` of it in its own source and build folders, runs it and this tree's build
# alternately in one run, and prints the median CPU time per solve of each and their ratio.
# Exits 1 when this tree is less than REQUIRED (default 2) times faster.
#
#   scripts/bench_dense_guard.sh [BUILD_DIR] [OLD_COMMIT] [ROUNDS]
#   REQUIRED=2 scripts/bench_dense_guard.sh build 84da34c 5
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
old=${2:-84da34c}
rounds=${3:-5}
required=${REQUIRED:-2}
new_bin="$build/bin/bench_realtime_qp"
[ -x "$new_bin" ] || { echo "bench_dense_guard: $new_bin not built (cmake --build $build --target bench_realtime_qp)"; exit 2; }
old_src="${TMPDIR:-/tmp}/fmpc-guard-src-$old"
old_build="${TMPDIR:-/tmp}/fmpc-guard-build-$old"
if [ ! -d "$old_src" ]; then
  mkdir -p "$old_src"
  git archive "$old" | tar -x -C "$old_src"
fi
if [ ! -x "$old_build/bin/bench_realtime_qp" ]; then
  cmake -S "$old_src" -B "$old_build" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache >/dev/null
  cmake --build "$old_build" -j2 --target bench_realtime_qp >/dev/null
fi
old_bin="$old_build/bin/bench_realtime_qp"
run() {
  "$1" --benchmark_filter='BM_IpmDense/60$' --benchmark_min_time=1 --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c 'import json,sys; b=json.load(sys.stdin)["benchmarks"][0]; print(b["cpu_time"] if b["time_unit"]=="us" else b["cpu_time"]/1e3)'
}
olds=() news=()
for ((k = 0; k < rounds; ++k)); do
  olds+=("$(run "$old_bin")")
  news+=("$(run "$new_bin")")
done
/usr/bin/python3 - "$old" "$required" "${olds[*]}" "${news[*]}" <<'PY'
import statistics, sys
old, required = sys.argv[1], float(sys.argv[2])
o = [float(v) for v in sys.argv[3].split()]
n = [float(v) for v in sys.argv[4].split()]
mo, mn = statistics.median(o), statistics.median(n)
print("BM_IpmDense/60 cpu time per solve (us), %d alternating rounds" % len(o))
print("  %-8s %s  median %.0f" % (old, " ".join("%.0f" % v for v in o), mo))
print("  %-8s %s  median %.0f" % ("this", " ".join("%.0f" % v for v in n), mn))
print("  speed-up %.2fx (required %.1fx)" % (mo / mn, required))
sys.exit(0 if mo / mn >= required else 1)
PY
