#!/usr/bin/env bash
# Makes the plan-icp figures: the ICP/CMP/CoM reference of dynamics::IcpPlanner (heel/toe CMPs,
# cubic double-support smoothing) for the 4-step 0.2 m straight plan and the 8-step plan turning
# 0.2 rad per step, with the Atlas-like robot. Each figure folder holds the CSV it was drawn from
# and plan_icp.png / plan_icp.svg (see docs/figures.md, docs/experiments.md).
#
# usage: scripts/make_issue4_figures.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  a configured build tree with bin/fmpc built (default: build)
#   OUT_DIR    where the figure folders go (default: BUILD_DIR/figures/issue4)
# Needs /usr/bin/python3 with matplotlib (scripts/setup.sh installs python3-matplotlib).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$build/figures/issue4}"
fmpc="$build/bin/fmpc"
if [ ! -x "$fmpc" ]; then
  echo "make_issue4_figures: $fmpc not found; build it first: cmake --build $build --target fmpc" >&2
  exit 2
fi

"$fmpc" plan-icp "$root/data/plans/straight_4x0.2m.yaml" --robot atlas --dt 0.005 \
  --out "$out/straight_4x0.2m"
"$fmpc" plan-icp "$root/data/plans/turning_8x0.2rad.yaml" --robot atlas --dt 0.005 \
  --out "$out/turning_8x0.2rad"

echo "make_issue4_figures: figures in $out/*/plan_icp.{png,svg}"
