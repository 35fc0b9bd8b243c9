#!/usr/bin/env bash
# Installs the Debian 12 packages FootstepMPC needs. Idempotent: installs only what is missing,
# and runs `apt-get update` only when something is missing. Must run as root (or via sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  clang clang-format libclang-rt-14-dev
  libeigen3-dev libsuitesparse-dev coinor-libipopt-dev coinor-libbonmin-dev zlib1g-dev
  libyaml-cpp-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libsundials-dev libcgal-dev libgmp-dev libmpfr-dev libnlopt-cxx-dev
  python3-matplotlib python3-numpy
  python3-dev pybind11-dev python3-pytest python3-scipy python3-pandas python3-yaml
  slurm-wlm munge parallel
  liburdfdom-dev libmujoco-dev libqhull-dev libdart-dev libdart-utils-urdf-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
