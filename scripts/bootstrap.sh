#!/usr/bin/env bash
# Installs the Debian 12 packages MMCA builds against (only those missing), configures and builds.
#   scripts/bootstrap.sh            # preset 'dev' (or 'ci' when CI=true), into build/
#   MMCA_PRESET=asan scripts/bootstrap.sh
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake ninja-build g++ ccache pkg-config
  libeigen3-dev libsundials-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  coinor-libipopt-dev nlohmann-json3-dev libcli11-dev catch2
  graphviz libgraphviz-dev liborocos-kdl-dev libbenchmark-dev
  libzmq3-dev cppzmq-dev libsodium-dev libopenmpi-dev openmpi-bin
  python3-dev pybind11-dev python3-numpy python3-scipy python3-matplotlib
  chromium libjs-d3 libjs-vega gcovr clang-tidy-14   # gcovr: scripts/coverage.sh; clang-tidy-14: preset tidy
  dpkg-dev file
  libgsl-dev libglpk-dev bison flex   # bench/reach/flowstar.sh builds Flow* with them
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "bootstrap: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# ccache: key on paths relative to the checkout, so a fresh clone elsewhere reuses the cache.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true

preset=${MMCA_PRESET:-$([[ ${CI:-} == true ]] && echo ci || echo dev)}
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)"
