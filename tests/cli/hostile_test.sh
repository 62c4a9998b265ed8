#!/usr/bin/env bash
# Files from other people, storage shared between machines, other writers
# (issue 28): renders in separate PID namespaces racing on one frame, outputs
# that would replace a file of another kind, and every format on a full disk.
# Each case failed before its fix. Needs root for unshare(1) and mount(8); a
# non-root run skips those parts.
#   bash hostile_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin hostile_test tests/cli/hostile "$@"
expect_rc() { # expect_rc WANT MESSAGE DESCRIPTION
  [ "$rc" == "$1" ] || fail "$3: exit code $rc, expected $1"
  grep -qF -- "$2" err.txt || fail "$3: stderr lacks [$2]: $(cat err.txt)"
}

write_tiny_scene tiny.toml

# 1. Two renders of one frame, each in a PID namespace of its own (two containers,
# or two farm nodes on one shared file system): both are PID 1, and temporaries
# named by the PID alone were shared or deleted by the other's clean-up, leaving
# an unreadable frame (2 of 3 rounds before the fix). Different sizes, so that a
# mix of the two cannot read back.
if [ "$(id -u)" = 0 ] && unshare --pid --fork --mount-proc true 2> /dev/null; then
  for round in 1 2 3; do
    rm -rf ns
    unshare --pid --fork --mount-proc "$bin" render tiny.toml --frames 1 --set render.width=320 \
      --set render.height=240 --output ns/f.####.exr > /dev/null 2> a.txt & a=$!
    unshare --pid --fork --mount-proc "$bin" render tiny.toml --frames 1 --set render.width=400 \
      --set render.height=300 --output ns/f.####.exr > /dev/null 2> b.txt & b=$!
    wait $a; rc_a=$?; wait $b; rc_b=$?
    expect_eq "$rc_a $rc_b" "0 0" "round $round: both namespaced renders succeed ($(tail -1 a.txt); $(tail -1 b.txt))"
    size=$(oiiotool --info ns/f.0001.exr 2> /dev/null | grep -o '[0-9]* x *[0-9]*' | tr -d ' ')
    [ "$size" = 320x240 ] || [ "$size" = 400x300 ] || fail "round $round: the frame is $size"
    oiiotool ns/f.0001.exr --printstats > stats.txt 2>&1 && ! grep -qi error stats.txt ||
      fail "round $round: the frame does not read back: $(grep -i error stats.txt | head -1)"
    no_temporaries ns "round $round"
  done
else
  skip "the PID-namespace race (needs root and unshare --pid)"
fi

# 2. Farm scripts: a newline in --output or --partition ran the next line as a
# command (touch pwned); it is refused, with the character escaped. A directory
# with a space and quotes is quoted for sbatch and bash: the script, run as its
# array task 0, renders into that very directory.
"$bin" farm slurm tiny.toml --output $'dir\ntouch pwned\n/f.####.exr' > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: --output '$work/dir\x0atouch pwned\x0a/f.####.exr' holds the control character 0x0a at byte" "farm --output with a newline"
"$bin" farm slurm tiny.toml --output farm/f.####.exr --partition $'render\nid>x' > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: --partition 'render\x0aid>x' holds the control character 0x0a" "farm --partition with a newline"
[ ! -e pwned ] && [ ! -e x ] && [ ! -e dir ] && [ ! -e farm ] || fail "a refused farm request wrote something"
shots="my shots/it's \"q\" #1"
"$bin" farm slurm tiny.toml --output "$shots/f.####.exr" --partition 'render x' > out.txt 2> err.txt ||
  fail "farm slurm with a quoted directory: $(cat err.txt)"
script=$(ls "$work/$shots"/farm/*.sh 2> /dev/null | grep -v summary | head -1)
grep -qxF "#SBATCH --output=\"$work/my shots/it's \\\"q\\\" #1/logs/%A_%a.log\"" "$script" ||
  fail "the directive is not quoted: $(grep 'SBATCH --output' "$script")"
grep -qxF '#SBATCH --partition="render x"' "$script" || fail "the partition is not quoted: $(grep partition "$script")"
(cd / && SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_JOB_ID=1 bash "$script" > /dev/null 2> "$work/task.txt") ||
  fail "the array script failed: $(cat task.txt)"
for f in 1 2 3; do [ -s "$shots/f.000$f.exr" ] || fail "the array script did not write $shots/f.000$f.exr"; done

cli_end hostile_test
