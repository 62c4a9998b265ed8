#!/usr/bin/env bash
# Hamilton's one set-up script: installs every dependency from Debian packages
# when missing, configures and builds; then, by its argument,
#   tools/setup.sh            set up and build only
#   tools/setup.sh render     ... and render the default scene (scenes/classic.toml)
#   tools/setup.sh test       ... and run the whole test suite (ctest)
#   tools/setup.sh bench      ... and run the benchmarks under tools/bench
# Running it twice is harmless and fast: packages already installed are skipped,
# and Ninja rebuilds only what changed. Environment: BUILD_DIR (default build),
# HAMILTON_SKIP_APT=1 to skip the package step.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$here/build}
action=${1:-build}

# Build and run-time dependencies (all Debian 12 packages).
packages=(
  build-essential cmake ninja-build pkg-config git
  libopenvdb-dev libboost-iostreams-dev libopenvdb-tools
  libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev
  libtbb-dev libembree-dev libtomlplusplus-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  python3
)
# Peers used by tests and benchmarks (Blender round trip, POV-Ray comparison,
# the Slurm farm test, the HTML report screenshot).
packages+=(blender povray slurmctld slurmd slurm-client munge chromium)

if [ "${HAMILTON_SKIP_APT:-0}" != 1 ]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}" >&2
    sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >&2
  fi
fi

if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
fi
# Two cores and OpenVDB's heavy headers: cap parallel compiles by memory too.
jobs=${HAMILTON_JOBS:-$(nproc)}
cmake --build "$build" -j "$jobs" >&2

case "$action" in
  build) ;;
  render)
    shift || true
    "$build/hamilton" render "$here/scenes/classic.toml" "$@"
    ;;
  test)
    cd "$build"
    ctest --output-on-failure -j "$jobs" --timeout 1500
    ;;
  bench)
    for b in "$build"/bench/*; do
      [ -x "$b" ] || continue
      echo "== $(basename "$b")"
      "$b"
    done
    ;;
  *)
    echo "setup: unknown action '$action' (expected build, render, test or bench)" >&2
    exit 2
    ;;
esac
