#!/usr/bin/env bash
# Hamilton's one set-up script: installs every dependency from Debian packages
# when missing, configures and builds; then, by its argument,
#   tools/setup.sh            set up and build everything (command, tests, benchmarks)
#   tools/setup.sh render     install only what building and rendering need, build
#                             the hamilton command, render scenes/classic.toml
#   tools/setup.sh test       set up and build everything, run the whole test suite (ctest);
#                             under CI (CI=true, as .ci/run sets it) with -Werror, and
#                             then also builds everything but the benchmarks with
#                             clang-14 -O0 -Werror in build-clang (compiled, not run)
#   tools/setup.sh bench      ... and run the benchmarks under tools/bench
#   tools/setup.sh sanitize   build the test suite with ASan+UBSan in build-sanitize
#                             and run it there (ctest arguments may follow)
# Running it twice is harmless and fast: packages already installed are skipped,
# and Ninja rebuilds only what changed; builds go through ccache when it is
# installed. Environment: BUILD_DIR (default build), CLANG_BUILD_DIR (default
# build-clang), HAMILTON_SKIP_APT=1 to skip the package step, CI=true for the CI
# checks of `test`.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
action=${1:-build}
build=${BUILD_DIR:-$here/build}
cmake_args=(-DCMAKE_BUILD_TYPE=Release)
# Warnings are errors under CI only: a developer's `test` on a newer compiler, with
# warnings of its own, still builds and runs the suite (the warnings are printed),
# and build/, which `build`, `bench` and `render` share, keeps one set of flags.
ci=false
case "${CI:-}" in true|TRUE|True|1) [ "$action" != test ] || ci=true ;; esac
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
if [ "$action" = sanitize ]; then
  # AddressSanitizer + UndefinedBehaviorSanitizer (gcc), asserts on, no benchmarks.
  # float-cast-overflow is not part of "undefined": a double out of an integer's
  # range cast to it (max_iterations = 9223372036854775807 did, issue 28).
  # The options below are also needed at build time: gtest_discover_tests runs
  # every test program once to list its tests.
  build=${BUILD_DIR:-$here/build-sanitize}
  sanitize_flags="-fsanitize=address,undefined,float-cast-overflow"
  sanitize_flags+=" -fno-sanitize-recover=undefined,float-cast-overflow -fno-omit-frame-pointer"
  cmake_args=(-DCMAKE_BUILD_TYPE=Sanitize -DHAMILTON_BUILD_BENCHMARKS=OFF
    "-DCMAKE_CXX_FLAGS_SANITIZE=-O2 -g1 $sanitize_flags"
    "-DCMAKE_EXE_LINKER_FLAGS_SANITIZE=$sanitize_flags")
  # No single allocation above 4 GiB: a test that goes astray fails at once instead
  # of filling the machine's memory (a check reading a corrupt 4 GiB length under
  # ASan took 23 GB before the kernel killed it).
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:max_allocation_size_mb=4096}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/tools/fuzz/lsan.supp:print_suppressions=0}
  if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
    export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
  fi
fi

# Two groups of Debian 12 packages. `render` installs only the first: what
# building the hamilton command and rendering need, plus oiiotool and iv
# (openimageio-tools) to look at the EXR. Every other action also installs the
# second: what the test suite and the benchmarks use.
render_packages=(
  build-essential cmake ninja-build pkg-config
  libopenvdb-dev libboost-iostreams-dev
  libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev
  libtbb-dev libembree-dev libtomlplusplus-dev libcli11-dev
  fonts-dejavu-core  # the frame labels of `hamilton preview --sheet`
)
test_packages=(
  git libgtest-dev libgmock-dev googletest libbenchmark-dev
  python3 libopenvdb-tools
)
# Peers used by tests and benchmarks (Blender round trip, POV-Ray comparison,
# the Slurm farm test, the HTML report screenshot, movies from sequences).
test_packages+=(blender povray slurmctld slurmd slurm-client munge chromium ffmpeg)
# The fuzz targets (tools/fuzz/run.sh): clang with libFuzzer and the sanitizer
# runtimes, llvm-symbolizer for readable stacks. clang-14 also makes the second
# warnings build of `test` under CI.
test_packages+=(clang-14 libclang-rt-14-dev llvm-14)
packages=("${render_packages[@]}")
if [ "$action" = render ]; then
  # No test suite and no benchmarks: configure without them, build the command.
  suite_args=(-DHAMILTON_BUILD_TESTS=OFF -DHAMILTON_BUILD_BENCHMARKS=OFF)
  targets=(--target hamilton)
else
  packages+=("${test_packages[@]}")
  suite_args=(-DHAMILTON_BUILD_TESTS=ON)
  [ "$action" = sanitize ] || suite_args+=(-DHAMILTON_BUILD_BENCHMARKS=ON)
  targets=()
fi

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

$ci && suite_args+=(-DHAMILTON_WERROR=ON)
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja "${cmake_args[@]}" "${suite_args[@]}" "${launcher[@]}" >&2
elif $ci && ! grep -q '^HAMILTON_WERROR:BOOL=ON$' "$build/CMakeCache.txt"; then
  cmake "$build" "${suite_args[@]}" >&2
elif [ "$action" != render ] && grep -Eq '^HAMILTON_BUILD_(TESTS|BENCHMARKS):BOOL=OFF$' "$build/CMakeCache.txt" &&
     { [ "$action" != sanitize ] || grep -q '^HAMILTON_BUILD_TESTS:BOOL=OFF$' "$build/CMakeCache.txt"; }; then
  # Configured by `render` (no tests, no benchmarks): turn them on.
  cmake "$build" "${suite_args[@]}" >&2
fi
# Two cores and OpenVDB's heavy headers: cap parallel compiles by memory too.
jobs=${HAMILTON_JOBS:-$(nproc)}
cmake --build "$build" -j "$jobs" "${targets[@]}" >&2

case "$action" in
  build) ;;
  render)
    shift || true
    "$build/hamilton" render "$here/scenes/classic.toml" "$@"
    ;;
  test)
    status=0
    (cd "$build" && ctest --output-on-failure -j "$jobs" --timeout 1500) || status=$?
    if $ci; then
      # Clang's warnings beside GCC's: the libraries, the command and the tests, at
      # -O0 (its warnings come from the front end, not the optimiser), test lists
      # read when ctest runs, not at build time. Nothing here is run.
      clang_build=${CLANG_BUILD_DIR:-$here/build-clang}
      if [ ! -f "$clang_build/build.ninja" ]; then
        cmake -S "$here" -B "$clang_build" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 \
          -DCMAKE_BUILD_TYPE=Warnings -DCMAKE_CXX_FLAGS_WARNINGS=-O0 -DHAMILTON_WERROR=ON \
          -DHAMILTON_BUILD_TESTS=ON -DHAMILTON_BUILD_BENCHMARKS=OFF \
          -DCMAKE_GTEST_DISCOVER_TESTS_DISCOVERY_MODE=PRE_TEST "${launcher[@]}" >&2
      fi
      cmake --build "$clang_build" -j "$jobs" >&2 || status=$?
    fi
    exit "$status"
    ;;
  sanitize)
    shift || true
    cd "$build"
    ctest --output-on-failure -j "$jobs" --timeout 3000 "$@"
    ;;
  bench)
    for b in "$build"/bench/*; do
      [ -x "$b" ] || continue
      echo "== $(basename "$b")"
      "$b"
    done
    ;;
  *)
    echo "setup: unknown action '$action' (expected build, render, test, bench or sanitize)" >&2
    exit 2
    ;;
esac
