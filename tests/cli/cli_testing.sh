# Shared by the command-line test scripts (tests/cli/*_test.sh, tests/mesh/mesh_cli_test.sh);
# sourced, never run. Every script is called as SCRIPT HAMILTON_BIN SOURCE_DIR BUILD_DIR:
#
#   source "$2/tests/cli/cli_testing.sh"
#   cli_begin NAME WORK_SUBDIR "$@"     # bin, src, build; a fresh $work, entered
#   ... cases: fail MESSAGE, expect_eq GOT WANT WHAT, no_temporaries DIR WHAT ...
#   cli_end NAME                        # the count of failures; exit 1 if any
#
# A failure is counted and reported, and the script goes on, so one run lists
# every broken case.

cli_begin() {
  bin=$3 src=$4 build=$5
  work=$build/$2
  rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
  failures=0
}
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
expect_eq() { [ "$1" == "$2" ] || fail "$3: expected [$2], got [$1]"; }
no_temporaries() { [ -z "$(find "$1" -name '.*.tmp-*')" ] || fail "$2: temporaries left: $(find "$1" -name '.*.tmp-*')"; }
cli_end() {
  if [ "$failures" -ne 0 ]; then
    echo "$1: $failures failures" >&2
    exit 1
  fi
  echo "$1: all cases passed"
  exit 0
}
