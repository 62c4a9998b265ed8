#!/usr/bin/env bash
# Builds the libFuzzer targets of tools/fuzz with clang-14, ASan and UBSan into
# build-fuzz (HAMILTON_FUZZ=ON, no tests or benchmarks), makes the seed corpus, and
# runs each target for a set time:
#
#   tools/fuzz/run.sh [SECONDS] [TARGET...]     # default 60 s each, every target
#   tools/fuzz/run.sh 600 scene frames          # targets: scene frames exr_header vdb_header vdb_read
#   tools/fuzz/run.sh 0                         # replay the regression inputs only
#   tools/fuzz/run.sh --build                   # build and make the seeds only
#
# First every target replays its regression inputs, tests/fuzz/TARGET/* (inputs
# that failed once: fixed ones stay fixed, open ones are reported until fixed).
# Each target runs in libFuzzer's fork mode with -ignore_crashes, so one finding
# does not end the run: every crash, leak, timeout and out-of-memory input is kept
# under build-fuzz/findings/TARGET/; the grown corpus stays in build-fuzz/corpus/TARGET
# (the next run starts from it). Reproduce a finding with
#   build-fuzz/fuzz/TARGET_fuzz build-fuzz/findings/TARGET/crash-...
# Seeds: tools/fuzz/corpus/TARGET (committed, small), scenes/*.toml, and a 16x16
# EXR and a coarse VDB rendered by build/hamilton (or build-fuzz/hamilton) into
# build-fuzz/seeds/.
#
# Environment: FUZZ_BUILD_DIR (default build-fuzz), FUZZ_PARALLEL (targets run at
# once, default 1), HAMILTON_JOBS (compile jobs, default nproc), FUZZ_FLAGS (more
# libFuzzer flags), FUZZ_NO_BUILD=1 (run what is built). Exit status 1 when a
# regression input fails or build-fuzz/findings/ holds anything for the targets run.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${FUZZ_BUILD_DIR:-$here/build-fuzz}
jobs=${HAMILTON_JOBS:-$(nproc)}
parallel=${FUZZ_PARALLEL:-1}
all_targets=(scene frames exr_header vdb_header vdb_read)

build_only=0
seconds=60
if [ "${1:-}" = --build ]; then
  build_only=1
  shift
elif [[ "${1:-}" =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  if [ ! -f "$here/tools/fuzz/${t}_fuzz.cpp" ]; then
    echo "fuzz: no target '$t' (expected one of ${all_targets[*]})" >&2
    exit 2
  fi
done

# --- build -------------------------------------------------------------------------
command -v clang++-14 >/dev/null || { echo "fuzz: clang++-14 missing (tools/setup.sh installs it)" >&2; exit 2; }
flags="-O1 -gline-tables-only -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined"
flags+=" -fno-sanitize-recover=undefined -Wno-unknown-warning-option"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_BUILD_TYPE=Fuzz "-DCMAKE_CXX_FLAGS_FUZZ=$flags" \
    "-DCMAKE_EXE_LINKER_FLAGS_FUZZ=-fsanitize=address,undefined" \
    -DHAMILTON_FUZZ=ON -DHAMILTON_BUILD_TESTS=OFF -DHAMILTON_BUILD_BENCHMARKS=OFF >&2
fi
# The seeds come from a hamilton command: the normal build's when there is one
# (a Release build renders them faster), else this build's.
hamilton=$here/build/hamilton
[ -x "$hamilton" ] || hamilton=$build/hamilton
programs=()
for t in "${targets[@]}"; do programs+=("${t}_fuzz"); done
[ "$hamilton" != "$build/hamilton" ] || programs+=(hamilton)
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  cmake --build "$build" -j "$jobs" --target "${programs[@]}" >&2
fi

# The sanitizers: abort on the first report, symbolized stacks. libFuzzer adds
# its own leak check (-detect_leaks=1) after each input.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/tools/fuzz/lsan.supp:print_suppressions=0}
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi

# --- seeds -------------------------------------------------------------------------
seeds=$build/seeds
mkdir -p "$seeds"/{scene,frames,exr_header,vdb_header,vdb_read}
cp "$here"/scenes/*.toml "$seeds/scene/"
if [ -x "$hamilton" ] && { [ ! -f "$seeds/exr_header/classic.0001.exr" ] ||
                             [ ! -f "$seeds/vdb_header/classic.0001.vdb" ]; }; then
  # 16x16 frames (4 KB); volumes of one octant, 15^3 voxels (35-50 KB: a box
  # across the origin has eight root children, and their node masks alone take
  # 200 KB). The direct render names another render mode; the escape-mode volume
  # is stored as half floats; a cut copy starts the header check's search.
  small=(--set render.width=16 --set render.height=16 --set volume.voxel_size=0.1
         --set 'volume.bounds=[[0, 0, 0], [1.5, 1.5, 1.5]]' --threads 1)
  "$hamilton" render "$here/scenes/classic.toml" "${small[@]}" --frames 1 \
    --output "$seeds/exr_header/classic.####.exr" --vdb "$seeds/vdb_header/classic.####.vdb" >&2
  "$hamilton" render "$here/scenes/classic.toml" "${small[@]}" --frames 2 --direct \
    --output "$seeds/exr_header/direct.####.exr" >&2
  "$hamilton" render "$here/scenes/classic.toml" "${small[@]}" --frames 3 \
    --set fractal.surface=escape --set volume.half_float=true \
    --output "$seeds/exr_header/escape.####.exr" --vdb "$seeds/vdb_header/escape.####.vdb" >&2
  head -c 3000 "$seeds/vdb_header/classic.0001.vdb" >"$seeds/vdb_header/cut.vdb"
fi
cp "$seeds"/vdb_header/* "$seeds/vdb_read/" 2>/dev/null || true
[ "$build_only" = 0 ] || exit 0

# Per target: inputs longer than max_len teach nothing (a frame list, a scene, a
# small file); malloc_limit MiB is the largest single allocation that is no finding:
# no input of at most 64 KB should need more than 512 MiB, and failing at the malloc
# is faster than filling gigabytes first. OpenEXR allocates what a header attribute
# says it holds, up to 2^31 bytes, by design (openexr#248, #436).
limits_for() {
  max_len=65536 malloc_limit=512
  case $1 in frames) max_len=256 ;; scene) max_len=16384 ;; exr_header) malloc_limit=2048 ;; esac
}

# --- regression inputs -----------------------------------------------------------
status=0
mkdir -p "$build/logs"
for t in "${targets[@]}"; do
  passed=0 failed=()
  limits_for "$t"
  for input in "$here/tests/fuzz/$t"/*; do
    [ -f "$input" ] || continue
    if "$build/fuzz/${t}_fuzz" -rss_limit_mb=2048 -malloc_limit_mb="$malloc_limit" "$input" \
         >"$build/logs/replay-$t-$(basename "$input").log" 2>&1; then
      passed=$((passed + 1))
    else
      failed+=("$(basename "$input")")
    fi
  done
  [ $((passed + ${#failed[@]})) -gt 0 ] || continue
  echo "fuzz: $t replays tests/fuzz/$t: $passed pass, ${#failed[@]} fail" \
    "${failed[*]:+(${failed[*]}; logs in $build/logs/replay-$t-*)}" >&2
  [ ${#failed[@]} = 0 ] || status=1
done
[ "$seconds" -gt 0 ] || exit $status

# --- runs --------------------------------------------------------------------------
fuzz_one() {
  local t=$1 log=$build/logs/$1.log
  mkdir -p "$build/corpus/$t" "$build/findings/$t" "$build/logs"
  local max_len malloc_limit
  limits_for "$t"
  local dict=()
  [ -f "$here/tools/fuzz/$t.dict" ] && dict=("-dict=$here/tools/fuzz/$t.dict")
  local seed_dirs=("$here/tools/fuzz/corpus/$t" "$seeds/$t")
  local existing=()
  for d in "${seed_dirs[@]}"; do [ -d "$d" ] && existing+=("$d"); done
  # -timeout: seconds per input (ASan on a busy machine is slow); 2 GiB in all.
  # The outer timeout also kills: a fork-mode job can hang in libFuzzer's own
  # timeout handler, and its parent then waits for it for ever.
  # shellcheck disable=SC2086
  timeout --signal=INT --kill-after=60 $((seconds + 120)) "$build/fuzz/${t}_fuzz" \
    -fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1 \
    -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 -malloc_limit_mb="$malloc_limit" \
    -max_len="$max_len" \
    -print_final_stats=1 "${dict[@]}" -artifact_prefix="$build/findings/$t/" ${FUZZ_FLAGS:-} \
    "$build/corpus/$t" "${existing[@]}" >"$log" 2>&1 || true
}

summary() {
  local t=$1 log=$build/logs/$1.log
  # Fork mode prints "#EXECS: cov: C ft: F corp: N exec/s: R oom/timeout/crash: a/b/c time: Ts".
  local last
  last=$(grep -E '^#[0-9]+: cov:' "$log" | tail -1 || true)
  local files bytes findings slow
  files=$(find "$build/corpus/$t" -type f | wc -l)
  bytes=$(du -sk "$build/corpus/$t" | cut -f1)
  findings=$(count_findings "$t")
  slow=$(find "$build/findings/$t" -type f -name 'slow-unit-*' | wc -l)
  printf '%-11s %s\n' "$t" "${last:-no statistics (see $log)}"
  printf '%-11s corpus %s inputs (%s KiB); findings %s, slow inputs %s (over 10 s) in %s\n' "" \
    "$files" "$bytes" "$findings" "$slow" "$build/findings/$t/"
}

# Crashes, leaks, timeouts and out-of-memory inputs (slow inputs are only noted).
count_findings() {
  find "$build/findings/$1" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
    -o -name 'oom-*' \) | wc -l
}

echo "fuzz: ${targets[*]}, ${seconds} s each, ${parallel} at once; logs in $build/logs/" >&2
running=0
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$parallel" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait

for t in "${targets[@]}"; do
  summary "$t"
  [ "$(count_findings "$t")" = 0 ] || status=1
done
exit $status
