#!/usr/bin/env bash
# One entry point for the README's Quick start:
#   scripts/run.sh demo   set up, build, run the demo (the main job: MPC vs ICP comparison report
#                         and a footstep-plan figure in build/demo)
#   scripts/run.sh test   set up, build, run the whole test suite
# BUILD_DIR (default: build) and JOBS (default: nproc) may be set in the environment.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-demo}
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

bash scripts/setup.sh
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"

case "$mode" in
  demo)
    "$BUILD_DIR/bin/fmpc" demo --out "$BUILD_DIR/demo"
    ;;
  test)
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
    ;;
  *)
    echo "usage: scripts/run.sh demo|test" >&2
    exit 2
    ;;
esac
