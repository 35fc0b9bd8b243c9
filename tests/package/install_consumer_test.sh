#!/usr/bin/env bash
# The installed package, as another project sees it: `cmake --install BUILD --prefix P` into a
# temporary prefix, examples/cmake_consumer configured with find_package(FootstepMPC) against
# P only, built and run (a QP and one footstep MPC plan); the installed fmpc binary and data/
# used; the installed Python module imported from P (not from the build tree).
#
#   tests/package/install_consumer_test.sh BUILD_DIR SOURCE_DIR [python|no-python]
# (no-python: the build has no Python module, FMPC_BUILD_PYTHON=OFF).
set -uo pipefail
BUILD=$(realpath "$1")
SRC=$(realpath "$2")
PYTHON_MODULE=${3:-python}
fail() { echo "FAIL: $*"; exit 1; }
WORK=$(mktemp -d /tmp/fmpc_install.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
P="$WORK/prefix"

cmake --install "$BUILD" --prefix "$P" >"$WORK/install.log" 2>&1 ||
  { tail -20 "$WORK/install.log"; fail "cmake --install failed"; }
for f in lib/cmake/FootstepMPC/FootstepMPCConfig.cmake lib/cmake/FootstepMPC/FootstepMPCConfigVersion.cmake \
         lib/cmake/FootstepMPC/FootstepMPCTargets.cmake bin/fmpc include/fmpc/miqp/ipm.hpp \
         include/fmpc/mpc/mpc_problem.hpp share/FootstepMPC/data/mpc/plan_1.yaml; do
  [ -e "$P/$f" ] || fail "$f not installed"
done
echo "install: $(find "$P" -type f | wc -l) files under the prefix"

# The consumer sees only the prefix (and the system), never the source or build tree.
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$SRC/examples/cmake_consumer" -B "$WORK/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$P" "${launcher[@]}" >"$WORK/configure.log" 2>&1 ||
  { cat "$WORK/configure.log"; fail "the consumer project did not configure against the prefix"; }
grep -R -q "$BUILD\|$SRC/miqp" "$WORK/consumer/CMakeCache.txt" "$P/lib/cmake/FootstepMPC" &&
  fail "the installed package refers to the build or source tree"
cmake --build "$WORK/consumer" -j 2 >"$WORK/build.log" 2>&1 ||
  { tail -30 "$WORK/build.log"; fail "the consumer project did not build"; }
"$WORK/consumer/consumer" || fail "the consumer program failed"

# The installed binary with the installed data.
"$P/bin/fmpc" plan "$P/share/FootstepMPC/data/mpc/plan_1.yaml" --out "$WORK/plan" --no-plot \
  >"$WORK/plan.log" 2>&1 || { cat "$WORK/plan.log"; fail "installed fmpc plan failed"; }
[ -s "$WORK/plan/plan.json" ] || fail "installed fmpc plan wrote no plan.json"

if [ "$PYTHON_MODULE" = no-python ]; then
  echo "package: ok (built without the Python module)"
  exit 0
fi
# The installed Python module, from a folder outside both trees.
site=$(find "$P/lib" -type d -name footstep_mpc -path '*-packages/*' | head -1)
[ -n "$site" ] || fail "footstep_mpc not installed under $P/lib"
( cd "$WORK" && PYTHONPATH="$(dirname "$site")" /usr/bin/python3 -c "
import footstep_mpc, sys
assert footstep_mpc.__file__.startswith('$P'), footstep_mpc.__file__
r = footstep_mpc.solve_qp([[2.0, 0.0], [0.0, 2.0]], [-2.0, -4.0], G=[[1.0, 1.0]], h=[1.0])
assert r.status == 'solved' and abs(r.x[0]) < 1e-6 and abs(r.x[1] - 1.0) < 1e-6, r
print('python: imported', footstep_mpc.__file__)
" ) || fail "the installed Python module did not import or solve"
echo "package: ok"
