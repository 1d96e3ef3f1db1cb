#!/usr/bin/env bash
# Installs the Debian packages roboplace needs to build, test, benchmark and fuzz (clang with
# its sanitizer and libFuzzer runtimes); idempotent:
# packages already present are left alone, and nothing is fetched when all are there.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git ca-certificates
  libeigen3-dev libceres-dev liburdfdom-dev liburdfdom-headers-dev libfcl-dev libccd-dev
  libtinyxml-dev liburdfdom-tools  # the cell URDF (planner/src/io/cell_urdf.cc), check_urdf in its test
  libcgal-dev libgmp-dev libmpfr-dev libnlopt-cxx-dev libnlopt-dev libyaml-cpp-dev
  nlohmann-json3-dev libcli11-dev libfmt-dev libedit-dev libassimp-dev
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev
  clang libclang-rt-14-dev clang-tidy tmux
  pybind11-dev python3-dev python3-numpy python3-pytest  # python/: the module and its tests
  slurm-wlm munge  # tests/slurm: the job scripts of docs/sweeps.md under a private Slurm
)
# Optional extras: --with-browser adds Chromium for the report screenshot test.
if [[ "${1:-}" == "--with-browser" ]]; then
  packages+=(chromium)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
