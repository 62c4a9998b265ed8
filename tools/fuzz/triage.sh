#!/usr/bin/env bash
# Groups the findings of a fuzz target by what failed and where: reruns each input
# under build-fuzz/findings/TARGET/ (crashes, leaks, timeouts, out-of-memory) and
# prints one line per distinct failure: the count, the kind, the first frames
# outside the sanitizers, libFuzzer and the C++ library, and the smallest input.
#
#   tools/fuzz/triage.sh TARGET        # scene frames exr_header vdb_header
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${FUZZ_BUILD_DIR:-$here/build-fuzz}
t=${1:?usage: tools/fuzz/triage.sh TARGET}
program=$build/fuzz/${t}_fuzz
[ -x "$program" ] || { echo "triage: $program is not built (tools/fuzz/run.sh --build)" >&2; exit 2; }

# Full stacks through the uninstrumented libraries (they have no frame pointers).
export ASAN_OPTIONS=${ASAN_OPTIONS:-fast_unwind_on_malloc=0:malloc_context_size=40:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/tools/fuzz/lsan.supp:print_suppressions=0}
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi

malloc_limit=512 # as run.sh
[ "$t" != exr_header ] || malloc_limit=2048

signatures=$(mktemp)
trap 'rm -f "$signatures"' EXIT
find "$build/findings/$t" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) |
while read -r input; do
  report=$("$program" -runs=1 -timeout=60 -rss_limit_mb=2048 -malloc_limit_mb="$malloc_limit" "$input" 2>&1 || true)
  kind_pattern='ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer): [a-z-]+( [a-z-]+)?|runtime error: [a-z ]+'
  kind_pattern+='|fuzz invariant failed|terminate called after throwing an instance of [^ ]+|deadly signal|timeout'
  kind=$(grep -oE "$kind_pattern" <<<"$report" | head -1 || true)
  # Function names (no arguments, no file), without the sanitizers, libFuzzer,
  # the allocator and the C and C++ libraries.
  noise='^(__sanitizer|__asan|__lsan|__ubsan|__interceptor|fuzzer::|operator (new|delete)|std::|_start'
  noise+='|LLVMFuzzer|main$|malloc|calloc|realloc|abort|raise|__pthread|__assert|__libc)'
  frames=$(grep -E '^ +#[0-9]+ 0x[0-9a-f]+ in ' <<<"$report" |
    sed -E 's/^ +#[0-9]+ 0x[0-9a-f]+ in //; s/ \/[^ ]*$//; s/ \(\/.*//; s/\(.*//' |
    grep -vE "$noise" | head -3 | paste -sd '<' - || true)
  [ -n "$kind" ] || kind="passes now"
  printf '%s\t%s\t%s\t%s\n' "$kind" "${frames:-?}" "$(stat -c %s "$input")" "$input" >>"$signatures"
done
# count, kind, frames, smallest input
sort -t$'\t' -k1,2 -k3,3n "$signatures" |
  awk -F'\t' '{ key = $1 "\t" $2; if (!(key in n)) { order[++k] = key; small[key] = $4 " (" $3 " bytes)" } n[key]++ }
              END { for (i = 1; i <= k; ++i) printf "%4d  %s\n      %s\n", n[order[i]], order[i], small[order[i]] }'
