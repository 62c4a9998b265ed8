# Shared by the command-line test scripts (tests/cli/*_test.sh, tests/mesh/mesh_cli_test.sh);
# sourced, never run. Every script is called as SCRIPT HAMILTON_BIN SOURCE_DIR BUILD_DIR:
#
#   source "$2/tests/cli/cli_testing.sh"
#   cli_begin NAME WORK_SUBDIR "$@"     # bin, src, build; a fresh $work, entered
#   ... cases: fail MESSAGE, skip MESSAGE, expect_eq GOT WANT WHAT,
#       no_temporaries DIR WHAT, write_tiny_scene FILE ...
#   cli_end NAME                        # exit 1 if any failed, else 77 if any skipped
#
# A failure is counted and reported, and the script goes on, so one run lists
# every broken case. A skipped case (a prerequisite missing here, such as root
# for mount(8)) is reported too, and makes the whole script exit 77, which ctest
# shows as skipped (SKIP_RETURN_CODE in CMakeLists.txt), so that a run that could
# not try a case does not read as a pass.

cli_begin() {
  bin=$3 src=$4 build=$5
  work=$build/$2
  rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
  failures=0
  skipped=()
}
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
skip() { echo "SKIPPED: $*" >&2; skipped+=("$*"); }
expect_eq() { [ "$1" == "$2" ] || fail "$3: expected [$2], got [$1]"; }
no_temporaries() { [ -z "$(find "$1" -name '.*.tmp-*')" ] || fail "$2: temporaries left: $(find "$1" -name '.*.tmp-*')"; }
# write_tiny_scene FILE: the small, fast animated scene of the tests (64 voxels across,
# 64x48 pixels, frames 1-3 with the slice from -0.1 to 0.1).
write_tiny_scene() {
  cat > "$1" <<'TOML'
# A test scene: small and quick, three frames.
[volume]
voxel_size = 0.046875
[render]
width = 64
height = 48
[animation]
frames = [1, 3]
[[animation.track]]
target = "fractal.slice"
keys = [{ frame = 1, value = -0.1 }, { frame = 3, value = 0.1 }]
TOML
}
cli_end() {
  if [ "$failures" -ne 0 ]; then
    echo "$1: $failures failures" >&2
    exit 1
  fi
  if [ "${#skipped[@]}" -ne 0 ]; then
    echo "$1: the cases run passed; skipped: ${skipped[*]}"
    exit 77
  fi
  echo "$1: all cases passed"
  exit 0
}
