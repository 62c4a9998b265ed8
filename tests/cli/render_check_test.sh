#!/usr/bin/env bash
# End-to-end tests of `hamilton check` and `hamilton render` on the command line:
# the check round trip, exact error messages and exit codes, no output touched on
# error, frame lists and patterns, --vdb, stdout free of progress.
#   bash render_check_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin render_check_test tests/cli/render_check "$@"

# 1. check prints TOML that loads back to the same scene (every example scene).
for scene in "$src"/scenes/*.toml; do
  "$bin" check "$scene" > a.toml || fail "check $scene"
  "$bin" check a.toml > b.toml || fail "check of the check output of $scene"
  cmp -s a.toml b.toml || fail "check round trip of $scene differs"
done

# --set may come before the scene and be repeated; each takes one value.
"$bin" check --set fractal.slice=0.2 --set fractal.max_iterations=7 "$src/scenes/classic.toml" > set.toml \
  || fail "check with --set before SCENE"
grep -qx 'slice = 0.2' set.toml || fail "--set fractal.slice=0.2 not applied"
grep -qx 'max_iterations = 7' set.toml || fail "--set fractal.max_iterations=7 not applied"

# 2. Errors: exact message, exit code 2, nothing on stdout.
printf '[fractal]\nmax_iteration = 12\n' > typo.toml
out=$("$bin" check typo.toml 2> err.txt); rc=$?
expect_eq "$rc" 2 "exit code of a bad key"
expect_eq "$out" "" "stdout on error"
expect_eq "$(cat err.txt)" "hamilton: typo.toml:2:1: unknown key 'max_iteration' in [fractal]; did you mean 'max_iterations'?" "bad key message"

"$bin" check "$src/scenes/classic.toml" --set camera.fov=0 > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of a bad --set"
expect_eq "$(cat err.txt)" "hamilton: --set camera.fov=0: camera.fov: expected a value in [0.001, 179.9], got 0" "bad --set message"

# check refuses what render refuses (one validation, core/validate.h), at the value to blame.
printf '[camera]\nposition = [0, 0, 0]\nlook_at = [0, 0, 0]\n' > coincide.toml
printf '[camera]\nup = [0, 0, 0]\n' > zero-up.toml
printf '[camera]\nposition = [0, 4, 0]\nup = [0, 1, 0]\n' > parallel-up.toml
for cmd in check render; do
  "$bin" $cmd coincide.toml > /dev/null 2> err.txt; rc=$?
  expect_eq "$rc" 2 "exit code of $cmd with position = look_at"
  expect_eq "$(cat err.txt)" "hamilton: coincide.toml:3:11: camera: position and look_at coincide at [0, 0, 0]" "$cmd position = look_at"
  "$bin" $cmd zero-up.toml > /dev/null 2> err.txt; rc=$?
  expect_eq "$rc" 2 "exit code of $cmd with a zero up"
  expect_eq "$(cat err.txt)" "hamilton: zero-up.toml:2:6: camera.up: the zero vector has no direction" "$cmd zero up"
  "$bin" $cmd parallel-up.toml > /dev/null 2> err.txt; rc=$?
  expect_eq "$rc" 2 "exit code of $cmd with up along the view"
  expect_eq "$(cat err.txt)" "hamilton: parallel-up.toml:3:6: camera.up: [0, 1, 0] is parallel to the view direction [0, -1, 0]" "$cmd parallel up"
done
[ ! -e "$work/out" ] || fail "a refused render created output"

# 3. A failing render touches no output: no directory, no file; it exits 2 and says
#    what is wrong, at the value to blame.
"$bin" render typo.toml --output "$work/never/julia.####.exr" > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of render with a bad scene"
expect_eq "$(cat err.txt)" "hamilton: typo.toml:2:1: unknown key 'max_iteration' in [fractal]; did you mean 'max_iterations'?" "render bad key message"
[ ! -e "$work/never" ] || fail "render with a bad scene created output"
"$bin" render "$src/scenes/classic.toml" --set render.width=-1 --output "$work/never/a.####.exr" > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of render with a bad --set"
expect_eq "$(cat err.txt)" "hamilton: --set render.width=-1: render.width: expected a value in [1, 65536], got -1" "bad --set width message"
[ ! -e "$work/never" ] || fail "render with a bad --set created output"
"$bin" render "$src/scenes/classic.toml" --frames 3-1 --output "$work/never/a.####.exr" > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of render with a bad frame list"
expect_eq "$(cat err.txt)" "hamilton: invalid frame list '3-1' at '3-1': the range is reversed (3 > 1); write 1-3" "bad frame list message"
[ ! -e "$work/never" ] || fail "render with a bad frame list created output"

# 4. Frame lists, both pattern styles, --vdb, stdout carries nothing.
cat > tiny.toml <<'TOML'
# A tiny animated scene for the command-line test.
[volume]
voxel_size = 0.046875
[render]
width = 32
height = 24
[output]
image = "rel/julia.####.exr"
[animation]
frames = [1, 3]
[[animation.track]]
target = "fractal.slice"
keys = [{ frame = 1, value = -0.2 }, { frame = 3, value = 0.2 }]
TOML
out=$("$bin" render tiny.toml --frames 1-3x2 --output "seq/julia.%04d.exr" --vdb "seq/julia_####.vdb" --threads 1 2> log.txt)
expect_eq "$?" 0 "render exit code ($(cat log.txt))"
expect_eq "$out" "" "render stdout"
for f in 0001 0003; do
  [ -f "seq/julia.$f.exr" ] || fail "seq/julia.$f.exr missing"
  [ -f "seq/julia_$f.vdb" ] || fail "seq/julia_$f.vdb missing"
done
[ ! -e seq/julia.0002.exr ] || fail "frame 2 rendered though not in 1-3x2"
grep -q "^frame 3 (2 of 2) " log.txt || fail "progress line: $(cat log.txt)"
grep -q "^hamilton: 2 frames (2 rendered, 0 skipped) in .* s: build .* s (2 volumes), render .* s, write .* s" log.txt \
  || fail "summary line: $(cat log.txt)"
# Without --frames: the scene's range; paths in the scene are relative to the scene file.
mkdir -p sub && cp tiny.toml sub/ && (cd / && "$bin" render "$work/sub/tiny.toml" > /dev/null 2>&1) \
  || fail "render of the scene's own range"
for f in 0001 0002 0003; do [ -f "sub/rel/julia.$f.exr" ] || fail "sub/rel/julia.$f.exr missing"; done
# --resume skips them all.
"$bin" render sub/tiny.toml --resume 2> log.txt > /dev/null
grep -q "3 frames (0 rendered, 3 skipped)" log.txt || fail "resume summary: $(cat log.txt)"
# A pattern without a placeholder cannot take several frames.
"$bin" render tiny.toml --output one.exr > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of a pattern without a placeholder"
expect_eq "$(cat err.txt)" "hamilton: '$work/one.exr' has no frame placeholder (# or %04d) but 3 frames are rendered" "pattern message"

cli_end render_check_test
