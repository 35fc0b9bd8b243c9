#!/usr/bin/env bash
# A sweep sharded with GNU parallel exactly as docs/sweeps.md shows (4 shards, 2 at a time, one
# thread each, --resume), merged, and compared byte for byte with a single local run. The same
# parallel line is then run a second time: every shard is complete, so nothing is recomputed
# and the merged table is unchanged.
#
#   tests/cluster/parallel_sweep_test.sh FMPC_BINARY SOURCE_DIR [SPEC]
#
# Exit code 0 on success, 1 on a failed check, 77 (ctest: skipped) without GNU parallel.
set -uo pipefail
FMPC=$(realpath "$1")
SRC=$(realpath "$2")
SPEC=$(realpath "${3:-$SRC/data/sweeps/capturability_atlas.yaml}")
fail() { echo "FAIL: $*"; exit 1; }
command -v parallel >/dev/null || { echo "SKIP: GNU parallel not found (Debian package parallel: scripts/setup.sh)"; exit 77; }
parallel --version 2>/dev/null | head -1 | grep -q "GNU parallel" || { echo "SKIP: 'parallel' is not GNU parallel"; exit 77; }

WORK=$(mktemp -d /tmp/fmpc_parallel.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
run_shards() {
  parallel --will-cite -j 2 "$FMPC" sweep "$SPEC" --out out/shard_{} \
    --shard {}/4 --jobs 1 --resume --progress lines ::: 1 2 3 4 >"$WORK/parallel_$1.log" 2>&1 ||
    { cat "$WORK/parallel_$1.log"; fail "parallel run $1 failed"; }
}
run_shards 1
"$FMPC" sweep merge --out out/merged out/shard_* >/dev/null || fail "merge failed"
"$FMPC" sweep "$SPEC" --out local --jobs 2 --progress lines >local.log 2>&1 || fail "local run failed"
cmp local/results.csv out/merged/results.csv || fail "merged results.csv differs from the local run"

run_shards 2
grep -q "0 cases computed" "$WORK/parallel_2.log" || { cat "$WORK/parallel_2.log"; fail "the rerun recomputed cases"; }
rm -rf out/merged
"$FMPC" sweep merge --out out/merged out/shard_* >/dev/null || fail "second merge failed"
cmp local/results.csv out/merged/results.csv || fail "merged results.csv changed after the rerun"
echo "parallel: $(($(wc -l <local/results.csv) - 1)) rows from 4 shards, byte-identical to the local run (and after a resumed rerun)"
