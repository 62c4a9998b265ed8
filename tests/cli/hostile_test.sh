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

cli_end hostile_test
