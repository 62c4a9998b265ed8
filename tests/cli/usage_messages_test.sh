#!/usr/bin/env bash
# End-to-end tests of the command line's first-hour messages, each exact: "did you
# mean" for misspelled commands, options and subcommands; a scene that cannot be
# read says why in the system's words; a reversed frame range; --frames outside
# the animation range warns in one line and still renders.
#   bash usage_messages_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin usage_messages_test tests/cli/usage_messages "$@"
# run EXPECTED_CODE EXPECTED_STDERR ARGS...: nothing on stdout, that exit code, that message.
run() {
  local code=$1 message=$2; shift 2
  local out rc
  out=$("$bin" "$@" 2> err.txt); rc=$?
  expect_eq "$rc" "$code" "exit code of hamilton $*"
  expect_eq "$out" "" "stdout of hamilton $*"
  expect_eq "$(cat err.txt)" "$message" "stderr of hamilton $*"
}
scene=$src/scenes/classic.toml

# 1. Commands: the nearest within max(1, length / 3) edits (util/spelling.h).
run 2 "hamilton: unknown command 'rendr'; did you mean 'render'? (see 'hamilton --help')" rendr
run 2 "hamilton: unknown command 'cehck'; did you mean 'check'? (see 'hamilton --help')" cehck
run 2 "hamilton: unknown command '--verison'; did you mean '--version'? (see 'hamilton --help')" --verison
run 2 "hamilton: unknown command 'xyzzy' (see 'hamilton --help')" xyzzy

# 2. Options, in every command; the misspelling is named even when it leaves a
#    required option unset (volume's --output), and --name=value is read as --name.
run 2 "hamilton: render: unknown option '--frmaes'; did you mean '--frames'? (see 'hamilton render --help')" \
  render "$scene" --frmaes 1-3
run 2 "hamilton: render: unknown option '--outptu'; did you mean '--output'? (see 'hamilton render --help')" \
  render "$scene" --outptu=x.####.exr
run 2 "hamilton: volume: unknown option '--otuput'; did you mean '--output'? (see 'hamilton volume --help')" \
  volume "$scene" --otuput x.vdb
run 2 "hamilton: check: unknown option '--sett'; did you mean '--set'? (see 'hamilton check --help')" \
  check "$scene" --sett fractal.slice=0.1
run 3 "hamilton: diff: unknown option '--fial'; did you mean '--fail'? (see 'hamilton diff --help')" \
  diff a.exr b.exr --fial 0.1
run 2 "hamilton: farm: unknown option '--chnuk'; did you mean '--chunk'? (see 'hamilton farm --help')" \
  farm slurm "$scene" --chnuk 5 --output x.####.exr
run 2 "hamilton: farm: unknown subcommand 'slrum'; did you mean 'slurm'? (see 'hamilton farm --help')" \
  farm slrum "$scene" --output x.####.exr
run 2 "hamilton: render: unknown option '--zzzzzz' (see 'hamilton render --help')" render "$scene" --zzzzzz
# A stray value is not an option: CLI11's own message stays.
run 2 "hamilton: render: The following argument was not expected: extra.toml (see 'hamilton render --help')" \
  render "$scene" extra.toml

# 3. A scene that cannot be read, in the system's words, before anything else.
run 2 "hamilton: cannot read scene 'nosuch.toml': No such file or directory" render nosuch.toml --frames 1-3
run 2 "hamilton: cannot read scene 'nosuch.toml': No such file or directory" check nosuch.toml
run 2 "hamilton: cannot read scene 'nosuch.toml': No such file or directory" volume nosuch.toml --output x.vdb
run 2 "hamilton: cannot read scene 'nosuch.toml': No such file or directory" \
  farm status nosuch.toml --output x.####.exr
mkdir -p adir
run 2 "hamilton: cannot read scene 'adir': Is a directory" render adir
cp "$scene" locked.toml && chmod 000 locked.toml
if [ "$(id -u)" != 0 ]; then
  run 2 "hamilton: cannot read scene 'locked.toml': Permission denied" check locked.toml
elif command -v setpriv > /dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups "$bin" --version > /dev/null 2>&1; then
  # root reads any file: ask as nobody.
  out=$(setpriv --reuid=65534 --regid=65534 --clear-groups "$bin" check locked.toml 2>&1); rc=$?
  expect_eq "$rc" 2 "exit code of an unreadable scene"
  expect_eq "$out" "hamilton: cannot read scene 'locked.toml': Permission denied" "unreadable scene"
else
  echo "skipped: permission denied (running as root without setpriv)"
fi

# 4. A reversed frame range says so, and renders nothing.
run 2 "hamilton: invalid frame list '5-1' at '5-1': the range is reversed (5 > 1); write 1-5" \
  render "$scene" --frames 5-1 --output "$work/never/a.####.exr"
[ ! -e "$work/never" ] || fail "a reversed range created output"

# 5. --frames outside the animation range: one warning line that gives the range;
#    the frames still render (tracks hold their end values). A still never warns.
cat > tiny.toml <<'TOML'
[volume]
voxel_size = 0.09375
[render]
width = 16
height = 12
[animation]
frames = [1, 3]
[[animation.track]]
target = "fractal.slice"
keys = [{ frame = 1, value = -0.2 }, { frame = 3, value = 0.2 }]
TOML
"$bin" render tiny.toml --frames 2-5 --direct --threads 1 --output "seq/t.####.exr" > /dev/null 2> log.txt
expect_eq "$?" 0 "render outside the range ($(cat log.txt))"
expect_eq "$(grep -c warning log.txt)" 1 "warning lines"
expect_eq "$(grep warning log.txt)" \
  "hamilton: warning: --frames 2-5: 2 of 4 frames outside the scene's animation range 1-3 (its tracks hold their end values there)" \
  "range warning"
for f in 0002 0003 0004 0005; do [ -f "seq/t.$f.exr" ] || fail "seq/t.$f.exr missing"; done
"$bin" render tiny.toml --frames 1-3 --direct --threads 1 --output "seq/t.####.exr" > /dev/null 2> log.txt
expect_eq "$(grep -c warning log.txt)" 0 "warnings inside the range"
grep -v '^\[animation\]\|^frames\|^\[\[animation\|^target\|^keys' tiny.toml > still.toml
"$bin" render still.toml --frames 7 --direct --threads 1 --output "seq/s.####.exr" > /dev/null 2> log.txt
expect_eq "$?" 0 "render of a still ($(cat log.txt))"
expect_eq "$(grep -c warning log.txt)" 0 "warnings for a still"

cli_end usage_messages_test
